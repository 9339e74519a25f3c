r"""Per-robot numeric parameters of a batched plant, derived once from the robot configs.

Everything has the batch axis first. Effects that are switched off become neutral numbers
(zero backlash, zero friction, exact holes, no tip mass, zero noise); switching elasticity off
makes the cables rigid (``rigid[b]``), solved by the kinematic least squares instead.

Mechanics in bend coordinates ``w`` (``(B, 6)``, the three bend vectors flattened): the cable
geometry is linear, ``Δ = Gw w`` with ``Gw = -r G(β)`` (``G`` = :func:`routing_matrix` at the
*true*, possibly misaligned, hole angles); with all cables taut the stiffness is

.. math:: H = \mathrm{diag}(K_s) + G_w^\top \mathrm{diag}(k) G_w,\qquad
          M = H^{-1} G_w^\top \mathrm{diag}(k),

and the unloaded equilibrium is :math:`w = M(y - e_{pre})` (``y`` effective motor
displacements, :math:`e_{pre} = T_{pre}/k` the pretension stretch).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fuzzydsl.robot.config import RobotConfig
from fuzzydsl.robot.kinematics import hole_angles, routing_matrix

Array = NDArray[np.float64]

#: Misaligned holes are drawn from a normal distribution clipped at this many sigmas.
MISALIGNMENT_CLIP_SIGMAS = 3.0


@dataclass(frozen=True)
class PlantParams:
    """Numeric arrays of a batch of ``B`` robots (see the module docstring)."""

    lengths: Array            # (B, 3) section arc lengths, mm
    radius: Array             # (B,) cable-hole radius, mm
    beta_nominal: Array       # (B, 12) where the controller thinks the holes are, rad
    beta: Array               # (B, 12) where they are, rad
    backbone: Array           # (B, 6) bending stiffness per bend component, N mm / rad
    k_cable: Array            # (B, 12) cable stiffness, N/mm (unused where rigid)
    rigid: NDArray[np.bool_]  # (B,) elasticity off: kinematic least squares
    pretension: Array         # (B, 12) N
    e_pre: Array              # (B, 12) pretension stretch, mm (0 where rigid)
    backlash: Array           # (B,) play width per cable, mm
    friction: Array           # (B,) friction coefficient
    wrap0: Array              # (B,) wrap angle of the routing before the robot base, rad
    gravity: Array            # (B, 3) gravity acceleration vector in the base frame, m/s^2
    events: Array             # (B, E, 3) tip-load events (mass kg, t_on s, t_off s)
    sigma_pos: Array          # (B,) marker noise, mm
    sigma_ang: Array          # (B,) orientation noise, deg
    payload: Array            # (B,) mass at the tip all the time, kg (on top of the events)
    gw: Array                 # (B, 12, 6)
    m_full: Array             # (B, 6, 12) equilibrium map, all cables taut
    hinv_full: Array          # (B, 6, 6) compliance, all cables taut (0 where rigid)

    @property
    def batch(self) -> int:
        """Number of robots."""
        return self.lengths.shape[0]


def build_params(robots: Sequence[RobotConfig], rng: np.random.Generator | None,
                 hole_normals: Array | None = None) -> PlantParams:
    """Arrays for ``robots`` (one per batch row); hole errors are drawn from ``rng``, or
    scaled from the given standard normals ``(B, 12)`` (per-robot streams)."""
    b = len(robots)
    geo = [r.geometry for r in robots]
    pl = [r.plant for r in robots]
    lengths = np.array([g.lengths_mm for g in geo], dtype=float)
    radius = np.array([g.cable_hole_radius_mm for g in geo], dtype=float)
    beta_nom = np.stack([hole_angles(r) for r in robots])
    sigma = np.array([math.radians(p.hole_misalignment_deg) if p.effects.misalignment else 0.0
                      for p in pl])
    z = rng.standard_normal((b, 12)) if hole_normals is None else hole_normals
    noise = np.clip(z, -MISALIGNMENT_CLIP_SIGMAS, MISALIGNMENT_CLIP_SIGMAS)
    beta = beta_nom + sigma[:, None] * noise
    backbone = np.repeat(np.array([[s.bending_stiffness_nmm_per_rad for s in g.sections]
                                   for g in geo]), 2, axis=1)
    rigid = np.array([not p.effects.elasticity for p in pl])
    k = np.array([p.cable_stiffness_n_per_mm for p in pl])
    k_cable = k[:, None] * np.ones((b, 12))
    pretension = np.array([p.cable_pretension_n for p in pl])[:, None] * np.ones((b, 12))
    e_pre = np.where(rigid[:, None], 0.0, pretension / k[:, None])
    backlash = np.array([p.backlash_mm if p.effects.backlash else 0.0 for p in pl])
    friction = np.array([p.friction_coefficient if p.effects.friction else 0.0 for p in pl])
    wrap0 = np.array([math.radians(p.routing_wrap_deg) for p in pl])
    gdir = np.array([p.gravity_direction for p in pl], dtype=float)
    gravity = (gdir / np.linalg.norm(gdir, axis=1, keepdims=True)
               * np.array([p.gravity_m_per_s2 for p in pl])[:, None])
    n_ev = max([len(p.tip_load.events) for p in pl] + [1])
    events = np.zeros((b, n_ev, 3))
    events[:, :, 1:] = -1.0
    for i, p in enumerate(pl):
        if p.effects.tip_load:
            for e, ev in enumerate(p.tip_load.events):
                events[i, e] = (ev.mass_kg, ev.t_on_s, ev.t_off_s)
    sigma_pos = np.array([r.sensor.position_noise_mm if r.sensor.noise else 0.0 for r in robots])
    sigma_ang = np.array([r.sensor.orientation_noise_deg if r.sensor.noise else 0.0
                          for r in robots])
    payload = np.array([p.tip_load.payload_kg if p.effects.tip_load else 0.0 for p in pl])
    gw = -radius[:, None, None] * routing_matrix(beta)
    h = np.einsum("bj,bjk,bjl->bkl", k_cable, gw, gw) + backbone[:, :, None] * np.eye(6)
    hinv_full = np.where(rigid[:, None, None], 0.0, np.linalg.inv(h))
    m_full = np.where(rigid[:, None, None], np.linalg.pinv(gw),
                      hinv_full @ np.swapaxes(gw, 1, 2) * k_cable[:, None, :])
    return PlantParams(lengths, radius, beta_nom, beta, backbone, k_cable, rigid, pretension,
                       e_pre, backlash, friction, wrap0, gravity, events, sigma_pos, sigma_ang,
                       payload, gw, m_full, hinv_full)


def stiffness(params: PlantParams, rows: NDArray[np.intp], taut: NDArray[np.bool_]) -> Array:
    """Stiffness ``H`` ``(n, 6, 6)`` of the given (elastic) rows counting only the ``taut``
    cables ``(n, 12)``."""
    gw = params.gw[rows]
    kk = params.k_cable[rows] * taut
    return (np.einsum("nj,njk,njl->nkl", kk, gw, gw)
            + params.backbone[rows][:, :, None] * np.eye(6))
