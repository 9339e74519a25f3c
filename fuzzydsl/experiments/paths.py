"""Desired tip paths: the built-in circle and dual loop (figure-eight), and CSV paths.

A path is a time series of the desired tip pose in the base frame: position (mm) and pitch /
yaw (degrees, the plant's convention, ``fuzzydsl/robot/README.md``). Between samples it is
interpolated linearly; before the first / after the last sample it holds the end pose.

Built-in paths (the paper's Fig. 11 gives shapes but no sizes; these are chosen so that the tip
can follow them with the orientation held at zero, as in the paper, well inside the bending
limits of the 165 mm robot: on either path the PCC inverse kinematics with the tip upright
bends base, middle and tip by at most about 24°, 38° and 24° (the middle most where the dual
loop crosses the axis), against the YAML's limit of 60° per section; the cables' elasticity
makes the controller command about a quarter more than that; tests/experiments/test_paths.py
checks the margin):

* ``circle``: radius 15 mm about the base axis at height z = 162 mm, one turn in 40 s
  (counter-clockwise seen from +Z, starting at +X), tip speed 2.36 mm/s;
* ``dual-loop``: a figure-eight (lemniscate of Gerono) ``x = A sin(ωt)``,
  ``y = (A/2) sin(2ωt)``, A = 20 mm (40 mm x 20 mm), at z = 162 mm, one period in 60 s,
  tip speed at most 2.96 mm/s (where it crosses the axis).

A CSV path has a header row with the columns ``t,x,y,z,pitch,yaw`` (s, mm, mm, mm, deg, deg;
any order, other columns ignored) and strictly increasing ``t``.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path as FsPath
from typing import Any

import numpy as np

from fuzzydsl.errors import FzError, Span

CSV_COLUMNS: tuple[str, ...] = ("t", "x", "y", "z", "pitch", "yaw")
BUILTIN: tuple[str, ...] = ("circle", "dual-loop", "helix", "steps")


@dataclass(frozen=True)
class TipPath:
    """Samples of a desired tip pose: ``t_s (N,)``, ``position_mm (N, 3)``, angles ``(N,)``."""

    name: str
    t_s: np.ndarray
    position_mm: np.ndarray
    pitch_deg: np.ndarray
    yaw_deg: np.ndarray
    description: str = ""

    @property
    def duration_s(self) -> float:
        """Time from the first sample to the last."""
        return float(self.t_s[-1] - self.t_s[0])

    def sample(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Desired position ``(..., 3)``, pitch and yaw ``(...)`` at times ``t`` (linear)."""
        tt = np.asarray(t, dtype=float)
        pos = np.stack([np.interp(tt, self.t_s, self.position_mm[:, i]) for i in range(3)], -1)
        return pos, np.interp(tt, self.t_s, self.pitch_deg), np.interp(tt, self.t_s, self.yaw_deg)


def _sampled(name: str, description: str, period_s: float, rate_hz: float, fn) -> TipPath:
    n = max(2, int(round(period_s * rate_hz)) + 1)
    t = np.linspace(0.0, period_s, n)
    pos = fn(t)
    zeros = np.zeros(n)
    return TipPath(name, t, pos, zeros, zeros.copy(), description)


def circle(
    radius_mm: float = 15.0, height_mm: float = 162.0, period_s: float = 40.0,
    rate_hz: float = 100.0,
) -> TipPath:
    """A horizontal circle about the base axis, starting at +X, counter-clockwise, orientation 0."""
    w = 2.0 * math.pi / period_s

    def fn(t: np.ndarray) -> np.ndarray:
        return np.stack([radius_mm * np.cos(w * t), radius_mm * np.sin(w * t),
                         np.full_like(t, height_mm)], -1)

    desc = (f"circle r={radius_mm:g} mm at z={height_mm:g} mm, {period_s:g} s per turn "
            f"({radius_mm * w:.2f} mm/s)")
    return _sampled("circle", desc, period_s, rate_hz, fn)


def dual_loop(
    half_width_mm: float = 20.0, height_mm: float = 162.0, period_s: float = 60.0,
    rate_hz: float = 100.0,
) -> TipPath:
    """A figure-eight ``x = A sin ωt, y = A/2 sin 2ωt`` at constant height, orientation 0."""
    w = 2.0 * math.pi / period_s
    a = half_width_mm

    def fn(t: np.ndarray) -> np.ndarray:
        return np.stack([a * np.sin(w * t), 0.5 * a * np.sin(2.0 * w * t),
                         np.full_like(t, height_mm)], -1)

    desc = (f"dual loop (figure-eight) {2 * a:g} x {a:g} mm at z={height_mm:g} mm, "
            f"{period_s:g} s per period (up to {a * w * math.sqrt(2):.2f} mm/s)")
    return _sampled("dual-loop", desc, period_s, rate_hz, fn)


def helix(
    radius_mm: float = 10.0, top_mm: float = 162.0, drop_mm: float = 4.0, turns: float = 2.0,
    period_s: float = 30.0, rate_hz: float = 100.0,
) -> TipPath:
    """A descending helix about the base axis: ``turns`` turns of ``period_s`` each, from
    ``top_mm`` down by ``drop_mm`` at a constant rate, starting at +X, orientation 0."""
    w = 2.0 * math.pi / period_s
    total = turns * period_s

    def fn(t: np.ndarray) -> np.ndarray:
        return np.stack([radius_mm * np.cos(w * t), radius_mm * np.sin(w * t),
                         top_mm - drop_mm * t / total], -1)

    speed = math.hypot(radius_mm * w, drop_mm / total)
    desc = (f"helix r={radius_mm:g} mm from z={top_mm:g} down {drop_mm:g} mm in {turns:g} "
            f"turns of {period_s:g} s ({speed:.2f} mm/s)")
    return _sampled("helix", desc, total, rate_hz, fn)


#: The corners of :func:`steps`: 5 mm steps along +X, +Y, -Z, -X, +Z, -Y (mm).
STEP_POINTS: tuple[tuple[float, float, float], ...] = (
    (5.0, 0.0, 163.5), (10.0, 0.0, 163.5), (10.0, 5.0, 163.5), (10.0, 5.0, 158.5),
    (5.0, 5.0, 158.5), (5.0, 5.0, 163.5), (5.0, 0.0, 163.5))
#: How fast a step is (the target jumps within this time), s.
STEP_RISE_S = 1e-3


def steps(points: tuple[tuple[float, float, float], ...] = STEP_POINTS, hold_s: float = 6.0
          ) -> TipPath:
    """Point-to-point steps: the target holds each point for ``hold_s`` and jumps to the next
    (within :data:`STEP_RISE_S`); orientation 0. ``step_times`` of the path: the jumps."""
    pts = np.asarray(points, dtype=float)
    t = [0.0]
    pos = [pts[0]]
    for i in range(1, len(pts)):
        t += [i * hold_s, i * hold_s + STEP_RISE_S]
        pos += [pts[i - 1], pts[i]]
    t.append(len(pts) * hold_s)
    pos.append(pts[-1])
    zeros = np.zeros(len(t))
    size = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    desc = (f"{len(pts) - 1} steps of {size.min():g}-{size.max():g} mm (+X, +Y, -Z, -X, +Z, "
            f"-Y by default), each held {hold_s:g} s")
    return TipPath("steps", np.array(t), np.array(pos), zeros, zeros.copy(), desc)


def step_times(path: TipPath) -> np.ndarray:
    """Times of the jumps of a :func:`steps` path (where the target moves within
    :data:`STEP_RISE_S`)."""
    dt = np.diff(path.t_s)
    moved = np.linalg.norm(np.diff(path.position_mm, axis=0), axis=1) > 0
    return path.t_s[:-1][(dt <= STEP_RISE_S * 1.0001) & moved]


def min_jerk(waypoints: np.ndarray, max_speed_mm_s: float = 3.0, hold_s: float = 1.0,
             rate_hz: float = 100.0, name: str = "waypoints", description: str = "") -> TipPath:
    """Through ``waypoints (K, 3)``: a minimum-jerk segment from each to the next, timed so
    that its peak speed (1.875 x the mean) is ``max_speed_mm_s``, each point held
    ``hold_s``; orientation 0."""
    wp = np.asarray(waypoints, dtype=float)
    ts: list[np.ndarray] = []
    ps: list[np.ndarray] = []
    t0 = 0.0
    for a, b in zip(wp[:-1], wp[1:], strict=True):
        d = float(np.linalg.norm(b - a))
        dur = max(1.875 * d / max_speed_mm_s, 1.0 / rate_hz)
        n = max(2, int(round(dur * rate_hz)) + 1)
        s = np.linspace(0.0, 1.0, n)
        blend = s ** 3 * (10 - 15 * s + 6 * s * s)
        ts.append(t0 + s * dur)
        ps.append(a + blend[:, None] * (b - a))
        t0 += dur
        if hold_s > 0:
            ts.append(np.array([t0 + hold_s]))
            ps.append(b[None])
            t0 += hold_s
    t = np.concatenate(ts)
    pos = np.concatenate(ps)
    keep = np.concatenate([[True], np.diff(t) > 0])
    zeros = np.zeros(int(keep.sum()))
    return TipPath(name, t[keep], pos[keep], zeros, zeros.copy(), description)


def random_waypoints(robot: Any, seed: int = 0, n_waypoints: int = 6,
                     max_speed_mm_s: float = 3.0, margin_mm: float = 1.0,
                     workspace: Any = None, max_rho_mm: float | None = None) -> TipPath:
    """A seeded path of minimum-jerk segments between ``n_waypoints`` points drawn uniformly
    inside ``robot``'s reachable upright workspace (at least ``margin_mm`` inside it, within
    ``max_rho_mm`` of the axis when given; :mod:`fuzzydsl.experiments.workspace`), peak speed
    ``max_speed_mm_s``. Segments are
    straight lines; the workspace is not convex, so each segment is checked and a point
    whose segment would leave it is drawn again."""
    from fuzzydsl.experiments.workspace import upright_workspace

    ws = workspace if workspace is not None else upright_workspace(robot)
    rng = np.random.default_rng(seed)
    pts = [ws.sample_inside(rng, 1, margin_mm, max_rho_mm)[0]]
    tries = 0
    while len(pts) < n_waypoints:
        cand = ws.sample_inside(rng, 1, margin_mm, max_rho_mm)[0]
        seg = pts[-1] + np.linspace(0.0, 1.0, 50)[:, None] * (cand - pts[-1])
        tries += 1
        if ws.shortfall(seg).max() > 0.0 and tries < 1000:
            continue
        pts.append(cand)
    wp = np.array(pts)
    where = "" if max_rho_mm is None else f" within {max_rho_mm:g} mm of the axis"
    desc = (f"{n_waypoints} random waypoints in the upright workspace{where} (seed {seed}), "
            f"minimum-jerk segments, up to {max_speed_mm_s:g} mm/s; z {wp[:, 2].min():.1f}-"
            f"{wp[:, 2].max():.1f} mm")
    return min_jerk(wp, max_speed_mm_s, name=f"random-{seed}", description=desc)


def load_csv(filename: str | FsPath) -> TipPath:
    """Read a ``t,x,y,z,pitch,yaw`` CSV path; any problem is an FzError naming the place."""
    name = str(filename)
    try:
        text = FsPath(filename).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FzError(f"path file not found: {name}", Span(name)) from None
    rows = list(csv.reader(text.splitlines()))
    while rows and not any(cell.strip() for cell in rows[0]):
        rows.pop(0)
    if not rows:
        raise FzError("empty path file", Span(name, 1, 1),
                      hint=f"expected a header row {','.join(CSV_COLUMNS)}")
    header = [h.strip().lower() for h in rows[0]]
    missing = [c for c in CSV_COLUMNS if c not in header]
    if missing:
        raise FzError(f"missing column(s) {', '.join(missing)} in the header", Span(name, 1, 1),
                      hint=f"expected columns {','.join(CSV_COLUMNS)}")
    idx = [header.index(c) for c in CSV_COLUMNS]
    data: list[list[float]] = []
    for lineno, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        values = []
        for col, i in zip(CSV_COLUMNS, idx, strict=True):
            if i >= len(row):
                raise FzError(f"row has no '{col}' value", Span(name, lineno, 1))
            try:
                value = float(row[i])
            except ValueError:
                raise FzError(f"'{row[i].strip()}' is not a number (column '{col}')",
                              Span(name, lineno, i + 1)) from None
            if not math.isfinite(value):
                raise FzError(f"'{col}' must be finite", Span(name, lineno, i + 1))
            values.append(value)
        if data and values[0] <= data[-1][0]:
            raise FzError(f"t = {values[0]:g} s is not later than the previous row "
                          f"({data[-1][0]:g} s)", Span(name, lineno, idx[0] + 1),
                          hint="times must increase strictly")
        data.append(values)
    if len(data) < 2:
        raise FzError("a path needs at least two rows", Span(name, 1, 1))
    arr = np.array(data)
    return TipPath(FsPath(name).stem, arr[:, 0] - arr[0, 0], arr[:, 1:4], arr[:, 4], arr[:, 5],
                   f"CSV path {name} ({len(arr)} samples, {arr[-1, 0] - arr[0, 0]:g} s)")


def get_path(spec: str) -> TipPath:
    """A built-in path by name (``circle``, ``dual-loop``) or a CSV file."""
    if spec == "circle":
        return circle()
    if spec in ("dual-loop", "dual_loop", "figure-eight"):
        return dual_loop()
    if spec == "helix":
        return helix()
    if spec == "steps":
        return steps()
    if spec.lower().endswith(".csv") or FsPath(spec).exists():
        return load_csv(spec)
    raise FzError(f"unknown path '{spec}'", Span("--path"),
                  hint=f"use one of {', '.join(BUILTIN)} or a CSV file with columns "
                       f"{','.join(CSV_COLUMNS)}")
