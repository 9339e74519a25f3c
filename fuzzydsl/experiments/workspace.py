"""The reachable upright workspace of a robot, and where a path leaves it.

With the tip held upright (pitch = yaw = 0, as in the paper's experiments) the robot is
symmetric about its base axis: turning every section's bending direction by the same angle
turns the tip about the axis. The workspace is therefore a region of the ``(rho, z)`` half
plane (``rho`` = horizontal distance of the tip from the axis), found here by sampling the base
and middle bends within their limits with the base bending towards +X (the tip section then
keeps the tip upright, within its own limit), and kept as the lowest and highest tip height
per ``rho`` bin. Sampling can only miss reachable points, so the bounds are conservative (the
true region is at least as large), by less than the sampling step (checked in the tests
against a finer grid).

:func:`check_path` reports the samples of a path outside it and by how much (mm below the
lowest / above the highest reachable height at their ``rho``, or beyond the largest ``rho``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from fuzzydsl.robot import kinematics
from fuzzydsl.robot.config import RobotConfig

#: Width of a ``rho`` bin, mm.
RHO_BIN_MM = 0.5


@dataclass(frozen=True)
class Workspace:
    """Lowest / highest upright tip height per ``rho`` bin (``NaN``: no sample there)."""

    rho_mm: np.ndarray       # (K,) bin centres
    z_min_mm: np.ndarray     # (K,)
    z_max_mm: np.ndarray     # (K,)
    rho_max_mm: float

    def bounds(self, rho: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """``(z_min, z_max)`` at ``rho`` (linear between bins; NaN beyond ``rho_max``)."""
        r = np.asarray(rho, dtype=float)
        ok = np.isfinite(self.z_min_mm)
        lo = np.interp(r, self.rho_mm[ok], self.z_min_mm[ok])
        hi = np.interp(r, self.rho_mm[ok], self.z_max_mm[ok])
        out = r > self.rho_max_mm
        return np.where(out, np.nan, lo), np.where(out, np.nan, hi)

    def shortfall(self, position_mm: np.ndarray) -> np.ndarray:
        """How far (mm) each point ``(..., 3)`` is outside the workspace (0 inside): below
        the lowest / above the highest height at its ``rho``; beyond ``rho_max``, the
        distance to the nearest point of the boundary at ``rho_max``."""
        p = np.asarray(position_mm, dtype=float)
        rho = np.hypot(p[..., 0], p[..., 1])
        lo, hi = self.bounds(np.minimum(rho, self.rho_max_mm))
        below = np.maximum(lo - p[..., 2], 0.0)
        above = np.maximum(p[..., 2] - hi, 0.0)
        beyond = np.maximum(rho - self.rho_max_mm, 0.0)
        return np.hypot(np.maximum(below, above), beyond)

    def sample_inside(self, rng: np.random.Generator, n: int, margin_mm: float = 1.0,
                      max_rho_mm: float | None = None) -> np.ndarray:
        """``n`` points ``(n, 3)`` drawn uniformly (in ``rho``, angle and height) at least
        ``margin_mm`` inside the workspace's height bounds and ``rho_max`` (and within
        ``max_rho_mm`` of the axis when given)."""
        out = np.empty((n, 3))
        k = 0
        top = self.rho_max_mm - margin_mm
        if max_rho_mm is not None:
            top = min(top, max_rho_mm)
        while k < n:
            rho = rng.uniform(0.0, top, 4 * n)
            lo, hi = self.bounds(rho)
            ok = np.isfinite(lo) & (hi - lo > 2 * margin_mm)
            z = rng.uniform(0.0, 1.0, 4 * n)
            z = np.where(ok, lo + margin_mm + z * (hi - lo - 2 * margin_mm), np.nan)
            ang = rng.uniform(0.0, 2 * math.pi, 4 * n)
            pts = np.stack([rho * np.cos(ang), rho * np.sin(ang), z], -1)[ok]
            take = min(n - k, len(pts))
            out[k:k + take] = pts[:take]
            k += take
        return out


def upright_workspace(robot: RobotConfig, n_theta: int = 41, n_phi: int = 96) -> Workspace:
    """The workspace of ``robot`` sampled with ``n_theta`` bending angles per section and
    ``n_phi`` directions of the middle section (the base bends towards +X: symmetry)."""
    sec = robot.geometry.sections
    tb = np.linspace(0.0, math.radians(sec[0].max_bending_deg), n_theta)
    tm = np.linspace(0.0, math.radians(sec[1].max_bending_deg), n_theta)
    pm = np.linspace(0.0, 2 * math.pi, n_phi, endpoint=False)
    b, m, p = np.meshgrid(tb, tm, pm, indexing="ij")
    w01 = np.stack([np.stack([b, 0 * b], -1),
                    kinematics.bend_from_theta_phi(m, p)], axis=-2).reshape(-1, 2, 2)
    w2 = kinematics.upright_tip_bend(w01)
    ok = np.hypot(w2[:, 0], w2[:, 1]) <= math.radians(sec[2].max_bending_deg) + 1e-12
    w = np.concatenate([w01, w2[:, None, :]], axis=1)[ok]
    tips = kinematics.forward(w, robot.geometry.lengths_mm).tip_position
    rho = np.hypot(tips[:, 0], tips[:, 1])
    rho_max = float(rho.max())
    k = int(math.ceil(rho_max / RHO_BIN_MM)) + 1
    idx = np.minimum((rho / RHO_BIN_MM).astype(int), k - 1)
    zmin = np.full(k, np.inf)
    zmax = np.full(k, -np.inf)
    np.minimum.at(zmin, idx, tips[:, 2])
    np.maximum.at(zmax, idx, tips[:, 2])
    # a bin's extreme may fall between the grid's samples (near the axis only a few shapes
    # land in each bin): take it over the bin and its neighbours (+-RHO_BIN_MM; the bounds
    # change by < 0.3 mm per mm of rho)
    pad_lo = np.concatenate([[np.inf], zmin, [np.inf]])
    pad_hi = np.concatenate([[-np.inf], zmax, [-np.inf]])
    zmin = np.minimum(np.minimum(pad_lo[:-2], pad_lo[1:-1]), pad_lo[2:])
    zmax = np.maximum(np.maximum(pad_hi[:-2], pad_hi[1:-1]), pad_hi[2:])
    zmin[~np.isfinite(zmin)] = np.nan
    zmax[~np.isfinite(zmax)] = np.nan
    centres = (np.arange(k) + 0.5) * RHO_BIN_MM
    centres[0] = 0.0
    return Workspace(centres, zmin, zmax, rho_max)


def check_path(ws: Workspace, position_mm: np.ndarray, t_s: np.ndarray | None = None,
               pitch_deg: np.ndarray | None = None, yaw_deg: np.ndarray | None = None,
               tolerance_mm: float = 0.0) -> dict[str, Any]:
    """Which samples of a path are outside ``ws`` (more than ``tolerance_mm``) and by how
    much; also whether it asks for a tilted tip (the workspace is the upright one)."""
    short = ws.shortfall(position_mm)
    out = np.flatnonzero(short > tolerance_mm)
    tilted = False
    for a in (pitch_deg, yaw_deg):
        if a is not None and np.abs(np.asarray(a)).max() > 0.0:
            tilted = True
    report: dict[str, Any] = {
        "samples": int(len(short)),
        "outside": int(len(out)),
        "max_shortfall_mm": float(short.max()) if len(short) else 0.0,
        "outside_samples": [
            {"index": int(i), **({"t_s": float(t_s[i])} if t_s is not None else {}),
             "position_mm": [float(x) for x in position_mm[i]],
             "shortfall_mm": float(short[i])} for i in out[:50]],
        "tilted_tip": tilted,
    }
    return report


def format_check(name: str, report: dict[str, Any]) -> str:
    """A few lines for the terminal about :func:`check_path`'s report."""
    if not report["outside"]:
        line = f"path {name}: all {report['samples']} samples inside the upright workspace"
        if report["tilted_tip"]:
            line += " (checked as if upright: the path asks for a tilted tip)"
        return line
    items = report["outside_samples"]
    spans = _runs([s["index"] for s in items])
    first = ", ".join(f"{a}-{b}" if a != b else f"{a}" for a, b in spans[:6])
    more = "" if report["outside"] <= len(items) else f" (first {len(items)} listed in JSON)"
    return (f"path {name}: {report['outside']} of {report['samples']} samples OUTSIDE the "
            f"reachable upright workspace, by up to {report['max_shortfall_mm']:.2f} mm "
            f"(samples {first}{more}); they are run as given, not clipped")


def _runs(idx: list[int]) -> list[tuple[int, int]]:
    runs: list[tuple[int, int]] = []
    for i in idx:
        if runs and i == runs[-1][1] + 1:
            runs[-1] = (runs[-1][0], i)
        else:
            runs.append((i, i))
    return runs
