r"""The PCC model-based baseline the paper compares against (Section IV.A).

Lacking a shape reconstructor, it needs a marker at every section end. Each period:

1. **Model-based inverse kinematics.** The desired tip pose is solved for a PCC configuration:
   base and middle bends ``q = (w_1, w_2) ∈ R^4``, the tip section bent so the tip axis has the
   desired pitch/yaw. The one redundant degree of freedom is resolved by damped least squares
   warm-started from the previous solution, with a null-space pull towards the shape solved at
   the path start (so the robot does not drift between the solutions of Fig. 4):

   .. math:: \Delta q = J^T (J J^T + \lambda^2 I)^{-1} (p_d - f(q))
                        + \eta\,(I - J^+ J)(q_{pref} - q).

2. **Feedforward.** Each section's ideal displacements ``v_s = −r w_s`` become motor
   displacements with every section compensated for the sections below it (the PCC model
   treats the sections independently).
3. **Per-section X/Y feedback.** For section ``s`` the horizontal chord between the markers at
   its two ends is compared with the model's, and an integral correction bends the section
   towards the missing chord: :math:`c_s \leftarrow c_s - \gamma\,\tfrac{2r}{L_s}\,
   (\Delta^{des}_{xy} - \Delta^{meas}_{xy})` (a chord grows by about ``L/2`` per radian of
   bend). Z and the orientation are not fed back: they are as right as the PCC model is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fuzzydsl.control.flc import Feedback, Target
from fuzzydsl.robot import kinematics
from fuzzydsl.robot.config import RobotConfig

FULL_COMPENSATION: tuple[bool, bool, bool] = (True, True, True)


@dataclass(frozen=True)
class PccSettings:
    """Gains of the baseline: ``feedback_gain`` γ per period, IK damping λ (rad-scaled) and
    null-space pull η, IK iterations per period, and the seed of the path-start solve."""

    feedback_gain: float = 0.05
    damping: float = 0.5
    nullspace_gain: float = 0.05
    iterations: int = 2
    seed_bend_rad: tuple[float, float, float, float] = (-0.3, -0.3, 0.6, 0.6)


@dataclass(frozen=True)
class PccState:
    """Current IK solution ``q (B, 4)``, preferred shape ``(B, 4)``, corrections ``(B, 3, 2)``,
    and the index of the next period (for a planned path, :meth:`PccController.plan`)."""

    q: np.ndarray
    q_pref: np.ndarray
    correction_mm: np.ndarray
    k: int = 0


def tip_axis(pitch_deg: np.ndarray | float, yaw_deg: np.ndarray | float) -> np.ndarray:
    """Unit tip axis ``(..., 3)`` of ``R = Ry(yaw) Rx(pitch)``:
    ``(cos p sin y, −sin p, cos p cos y)``."""
    p = np.radians(np.asarray(pitch_deg, dtype=float))
    y = np.radians(np.asarray(yaw_deg, dtype=float))
    return np.stack(np.broadcast_arrays(np.cos(p) * np.sin(y), -np.sin(p), np.cos(p) * np.cos(y)),
                    axis=-1)


def full_bend(q: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Bends ``(..., 3, 2)``: base and middle from ``q (..., 4)``, the tip section pointing the
    tip along ``axis (..., 3)``."""
    w01 = q.reshape(q.shape[:-1] + (2, 2))
    r1, _ = kinematics.section_transform(w01[..., 0, :], 1.0)
    r2, _ = kinematics.section_transform(w01[..., 1, :], 1.0)
    m = np.einsum("...ji,...j->...i", r1 @ r2, axis)
    theta = np.arccos(np.clip(m[..., 2], -1.0, 1.0))
    w2 = kinematics.bend_from_theta_phi(theta, kinematics.atan2(m[..., 1], m[..., 0]))
    return np.concatenate([w01, w2[..., None, :]], axis=-2)


class PccController:
    """Model-based PCC baseline for a batch of ``B`` robots (one nominal description)."""

    name = "pcc"

    def __init__(self, robot: RobotConfig, settings: PccSettings | None = None) -> None:
        self.robot = robot
        self.settings = settings or PccSettings()
        self.lengths = np.array(robot.geometry.lengths_mm)
        self.radius = robot.geometry.cable_hole_radius_mm
        self._limit = np.array([math.radians(s.max_bending_deg) for s in robot.geometry.sections])
        self._plan: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._gain = self.settings.feedback_gain * 2.0 * self.radius / self.lengths
        # the feedforward is linear in the ideal displacements: tabulate it once, (12, 6)
        basis = np.eye(6).reshape(6, 3, 2)
        self._motor_matrix = kinematics.motor_from_ideal(
            basis, robot, compensate=FULL_COMPENSATION).T.copy()

    def tip(self, q: np.ndarray, axis: np.ndarray) -> np.ndarray:
        """PCC tip position ``(..., 3)`` of ``q (..., 4)`` with the tip along ``axis``."""
        return kinematics.forward(full_bend(q, axis), self.lengths).tip_position

    def solve(self, q: np.ndarray, q_pref: np.ndarray, target: np.ndarray, axis: np.ndarray,
              iterations: int) -> np.ndarray:
        """Damped least-squares IK steps from ``q (B, 4)`` towards ``target (B, 3)``."""
        s = self.settings
        h = 1e-6
        eye = np.eye(4)
        for _ in range(iterations):
            probes = q[:, None, :] + np.concatenate([np.zeros((1, 4)), h * eye])[None]
            f = self.tip(probes, axis[:, None, :])                       # (B, 5, 3)
            jac = np.swapaxes((f[:, 1:] - f[:, :1]) / h, 1, 2)           # (B, 3, 4)
            err = target - f[:, 0]
            jjt = jac @ np.swapaxes(jac, 1, 2) + (s.damping ** 2) * np.eye(3)
            dq = np.einsum("bji,bj->bi", jac, np.linalg.solve(jjt, err[..., None])[..., 0])
            pinv = np.swapaxes(jac, 1, 2) @ np.linalg.inv(jac @ np.swapaxes(jac, 1, 2)
                                                          + 1e-9 * np.eye(3))
            null = eye - pinv @ jac
            dq = dq + s.nullspace_gain * np.einsum("bij,bj->bi", null, q_pref - q)
            q = q + dq
        return q

    def reset(self, batch: int = 1, path_start: Target | None = None
              ) -> tuple[PccState, np.ndarray]:
        """Solve the path start from the seed (the preferred shape); start straight."""
        seed = np.broadcast_to(np.array(self.settings.seed_bend_rad), (batch, 4)).copy()
        q_pref = seed
        if path_start is not None:
            target = np.broadcast_to(np.asarray(path_start.position_mm, float), (batch, 3))
            axis = np.broadcast_to(tip_axis(path_start.pitch_deg, path_start.yaw_deg), (batch, 3))
            q_pref = self.solve(seed, seed, target, axis, 60)
        state = PccState(np.zeros((batch, 4)), q_pref, np.zeros((batch, 3, 2)))
        return state, np.zeros((batch, 12))

    def model(self, q: np.ndarray, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The PCC model's bends ``(..., 3, 2)`` (within the limits) and the horizontal chords
        of the sections ``(..., 3, 2)`` (section-end minus section-start, X/Y) for ``q``."""
        w = _clip_norm(full_bend(q, axis), self._limit)
        ends = kinematics.forward(w, self.lengths).section_ends
        start = np.concatenate([np.zeros(ends.shape[:-2] + (1, 3)), ends[..., :-1, :]], axis=-2)
        return w, (ends - start)[..., :2]

    def plan(self, q_pref: np.ndarray, position_mm: np.ndarray, pitch_deg: np.ndarray,
             yaw_deg: np.ndarray, stride: int = 25) -> np.ndarray:
        """Solve the IK for a whole target sequence ``(N, 3)`` beforehand, ``(N, 4)``.

        The same damped least squares as :meth:`step`, vectorised: a continuation every
        ``stride`` periods (warm-started from the previous knot, from ``q_pref (4,)`` at the
        start), then every period refined from the interpolated knots. :meth:`step` then looks
        the solution (and its model bends and chords) up by period: the targets it is given
        must be these, one per period."""
        n = len(position_mm)
        axis = tip_axis(pitch_deg, yaw_deg)
        knots = np.arange(0, n, stride)
        if knots[-1] != n - 1:
            knots = np.append(knots, n - 1)
        pref = q_pref.reshape(1, 4)
        q = pref.copy()
        sol = np.empty((len(knots), 4))
        for i, k in enumerate(knots):
            q = self.solve(q, pref, position_mm[k:k + 1], axis[k:k + 1], 6)
            sol[i] = q[0]
        seeds = np.stack([np.interp(np.arange(n), knots, sol[:, j]) for j in range(4)], -1)
        full = self.solve(seeds, np.broadcast_to(pref, (n, 4)), position_mm, axis, 3)
        w, chords = self.model(full, axis)
        self._plan = (full, w, chords)
        return full

    def step(self, state: PccState, fb: Feedback, target: Target) -> tuple[PccState, np.ndarray]:
        """IK, feedforward and per-section X/Y marker feedback; motor displacements ``(B, 12)``."""
        if fb.markers_mm is None:
            raise ValueError("the PCC baseline needs the section-end markers")
        b = state.q.shape[0]
        if self._plan is not None and state.k < len(self._plan[0]):
            q, w, des = (np.broadcast_to(a[state.k], (b, *a.shape[1:])) for a in self._plan)
        else:
            pos = np.broadcast_to(np.asarray(target.position_mm, float), (b, 3))
            axis = np.broadcast_to(tip_axis(target.pitch_deg, target.yaw_deg), (b, 3))
            # a start from the straight (singular) pose: seed the solve with the preferred shape
            q0 = np.where(np.abs(state.q).sum(-1, keepdims=True) == 0.0, state.q_pref, state.q)
            q = self.solve(q0, state.q_pref, pos, axis, self.settings.iterations)
            w, des = self.model(q, axis)
        meas = np.diff(np.asarray(fb.markers_mm, float), axis=1)[..., :2]
        corr = state.correction_mm - self._gain[:, None] * (des - meas)
        v = -self.radius * w + corr
        motor = v.reshape(b, 6) @ self._motor_matrix.T
        return PccState(q, state.q_pref, corr, state.k + 1), motor


def _clip_norm(w: np.ndarray, limit: np.ndarray) -> np.ndarray:
    n = np.hypot(w[..., 0], w[..., 1])
    scale = np.where(n > limit, limit / np.where(n > 0, n, 1.0), 1.0)
    return w * scale[..., None]
