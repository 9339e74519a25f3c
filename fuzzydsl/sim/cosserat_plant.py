r"""The Cosserat-rod plant (``plant.model: cosserat``): same interface as :class:`~fuzzydsl.sim.
plant.Plant` (``reset``, ``step(motor_mm, t)``, ``schedule_tip_load``, ``tip_mass``), but the
shape comes from the rod mechanics (:mod:`fuzzydsl.sim.cosserat`), not from PCC formulas.

The actuation chain per control period:

1. **Backlash** — each cable end follows its motor through a play operator of width
   ``plant.backlash_mm`` (as the PCC plant).
2. **Cable elasticity, slack** — cable ``i`` carries :math:`T_i = k[\Delta\ell_i - y_i +
   T_{pre}/k]_+`: the motor position ``y`` (after the play), the change of the cable's path
   length :math:`\Delta\ell_i` in the *bent* rod (integrated along the rod, not the arc
   formula), the pretension. Solved together with the rod (coupled shooting,
   :meth:`RodSolver.solve_displacements`).
3. **Capstan friction at the disks, direction dependent** — along the robot the tension is
   :math:`T_i(s) = T_i\,e^{-\mu\sigma_i\psi(s)}`, :math:`\psi(s)` the wrap angle from the
   motor to ``s`` (``plant.routing_wrap_deg`` plus the backbone's bending up to ``s``,
   integrated with the rod in the same solve, so it is the wrap of the shape it produces),
   :math:`\sigma_i\in[-1, 1]` the sliding state: +1 while the cable is being pulled in
   (tension drops towards the anchor), -1 while it is paid out (it rises), in between while
   it sticks; :math:`\sigma` moves by :math:`-\Delta y/w`, :math:`w = 2\mu\psi_{tot}T/k`
   (the stretch that reverses the friction, with the tension and total wrap of the solved
   shape: a robot is re-solved until its sliding state is consistent with them,
   :data:`SIGMA_TOL`). That is the hysteresis of a real tendon robot.
4. **Loads** — the rod's and disks' weights (``rod:``) and the tip mass of the schedule, under
   ``plant.gravity_*``.
5. **Hole misalignment, sensor** — as the PCC plant (the rod's tendons sit at the misaligned
   hole angles; the same marker/orientation noise).

``plant.effects.elasticity: false`` has no meaning here (the rod needs elastic cables to be
position controlled); ``friction``, ``backlash``, ``misalignment``, ``tip_load`` and the sensor
noise switch as in the PCC plant. A robot whose rod solve does not converge (even by load
continuation) is *diverged*: ``plant.diverged[b]`` / ``state.diverged`` is set and its pose is
NaN from then on (the experiments report ``diverged: true``); the other robots of the batch go
on. Where that happens (measured on cr3 with gravity sideways): a tip mass of 0.4-0.5 kg hung
on the straight rod at once is reached, 0.6 kg and more at once is reported diverged (cables
going slack and taut along the load walk stall Newton on the rounded cable law), while the same
rod loaded gradually, step by step, is followed to 0.775 kg at least.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzydsl.robot.config import RobotConfig
from fuzzydsl.robot.kinematics import pitch_yaw_roll
from fuzzydsl.sim.cosserat import RodSolver, rod_model, section_bend
from fuzzydsl.sim.plant import NOISE_PER_STEP, Measurement, PlantBase, TrueState, init_batch

Array = NDArray[np.float64]

#: Sliding-state fixed point: a robot is re-solved while its sliding state, recomputed from
#: the tension and wrap of the shape just solved, moves by more than this (at most
#: FRICTION_PASSES solves per step; outside the stick/slip transition one solve suffices).
SIGMA_TOL = 1e-3
FRICTION_PASSES = 4


class CosseratPlant(PlantBase):
    """A batch of Cosserat-rod robots; see the module docstring."""

    def __init__(self, robot: RobotConfig | Sequence[RobotConfig], batch: int | None = None,
                 seed: int | None = 0, fast: bool | None = None,
                 stream_keys: Sequence[int] | None = None) -> None:
        del fast  # one kernel serves every batch size
        init_batch(self, robot, batch, seed, stream_keys)
        self._scalar = None   # read by PlantBase.schedule_tip_load
        self.models = [rod_model(r, beta=self.params.beta[b]) for b, r in enumerate(self.robots)]
        self.solvers = [RodSolver(m, consistent=False) for m in self.models]
        shapes = {(m.h.size, m.n_tendons) for m in self.models}
        # rod-jump terminations add unknowns the batch kernel does not carry: per robot
        self._batched = len(shapes) == 1 and not any(m.n_jumps for m in self.models)
        if self._batched:
            self._stack()
        self.reset()

    def _stack(self) -> None:
        """Stacked arrays of the batch kernel (all robots on the same grid)."""
        ms = self.models
        self._bh = np.stack([m.h for m in ms])
        self._bkse = np.stack([m.kse for m in ms])
        self._bkbt = np.stack([m.kbt for m in ms])
        self._bmpl = np.stack([m.mass_per_length for m in ms])
        self._bnode = np.stack([m.node_mass for m in ms])
        self._bact = np.stack([m.act for m in ms])
        self._br = np.stack([m.r for m in ms])
        self._bell0 = np.stack([m.tendon_lengths0 for m in ms])
        self._bscale = np.stack([s._scale_tol[True][0] for s in self.solvers])
        self._btol = np.stack([s._scale_tol[True][1] for s in self.solvers])
        b, nt = len(ms), ms[0].n_tendons
        nx = 3 + nt
        self._brec = np.zeros((b, ms[0].h.size + 1, 15 + nt + 7))
        self._bx = np.zeros((b, nx))
        self._bjac = np.zeros((b, nx, nx))
        self._bjac_ok = np.zeros(b, dtype=np.bool_)
        self._bx_older = np.zeros((b, nx))
        self._bhas_older = np.zeros(b, dtype=np.bool_)
        self._bvu = np.zeros((b, 6))
        self._bvu[:, 2] = 1.0
        self._bx[:, 3:] = self.params.pretension
        self._last_loads: tuple[Array, Array, Array, Array] | None = None

    def reset(self) -> tuple[Measurement, TrueState]:
        """Motors at 0 (the straight pretensioned robot), no play taken up, ``t = 0``."""
        self._t = 0.0
        self._y = np.zeros((self.batch, 12))
        #: robots whose rod solve did not converge: their state is NaN from then on
        self.diverged = np.zeros(self.batch, dtype=bool)
        self._sigma = np.zeros((self.batch, 12))
        self._sigma_prev = np.zeros((self.batch, 12))
        self._dy = np.zeros((self.batch, 12))
        for s in self.solvers:
            s.reset()
        if self._batched:
            self._stack()
        self._tension = self.params.pretension.copy()
        self._psi_end = np.zeros((self.batch, 12))
        return self._settle(self.tip_mass(0.0))

    def step(self, motor_mm: ArrayLike, t: float | None = None) -> tuple[Measurement, TrueState]:
        """Move the motors to ``motor_mm`` (``(12,)`` or ``(B, 12)``) and settle at ``t``."""
        t = self._t + self.period_s if t is None else float(t)
        u = self._motor_batch(motor_mm)
        half = 0.5 * self.params.backlash[:, None]
        y_new = np.clip(self._y, u - half, u + half)
        self._dy = y_new - self._y
        self._sigma_prev = self._sigma.copy()
        self._y = y_new
        self._t = t
        return self._settle(self.tip_mass(t))

    # ------------------------------------------------------------------ friction
    def _sliding(self, tension: Array, psi_end: Array) -> Array:
        """Sliding state after this step's motor move ``dy``, for a cable at ``tension`` with
        total wrap ``psi_end`` (routing + rod up to its anchor): pulling in (dy < 0) drives
        sigma to +1 over the stretch ``w = 2 mu psi T / k`` that reverses the friction."""
        p = self.params
        width = 2.0 * p.friction[:, None] * (p.wrap0[:, None] + psi_end) * tension / p.k_cable
        dy = self._dy
        with np.errstate(divide="ignore", invalid="ignore"):
            ds = np.where(width > 1e-12, -dy / np.maximum(width, 1e-12), -np.sign(dy) * 2.0)
        return np.clip(self._sigma_prev + np.nan_to_num(ds), -1.0, 1.0)

    def _anchor_nodes(self, b: int) -> NDArray[np.intp]:
        m = self.models[b]
        return m.section_end_nodes[m.tendon_end_section]

    # ------------------------------------------------------------------ solves
    def _solve_one(self, b: int, mass: float) -> object | None:
        """One robot's rod solve (with continuation); ``None`` when it did not converge,
        which marks the robot diverged from then on."""
        p = self.params
        g = p.gravity[b]
        if self.diverged[b] or not np.all(np.isfinite(self._y[b])):
            self.diverged[b] = True
            return None
        sol = self.solvers[b].solve_displacements(
            self._y[b], p.k_cable[b], p.pretension[b], tip_force=mass * g, gravity=g,
            friction=p.friction[b], sliding=self._sigma[b], routing_wrap_rad=p.wrap0[b])
        if not sol.converged:
            self.diverged[b] = True
            return None
        return sol

    def _friction_inputs(self) -> tuple[Array, Array]:
        p = self.params
        musig = p.friction[:, None] * self._sigma
        return musig, np.exp(-musig * p.wrap0[:, None])

    def _solve_batched(self, mass: Array, rows: NDArray[np.bool_]) -> None:
        """Solve the robots ``rows`` in the batch kernel (failures by continuation)."""
        from fuzzydsl.sim import cosserat_kernel as ker
        from fuzzydsl.sim.cosserat import MAX_ITER

        p = self.params
        b_n = self.batch
        musig, route = self._friction_inputs()
        stretch0 = p.pretension / p.k_cable - self._y
        status = np.zeros(b_n, dtype=np.int64)
        evals = np.zeros(b_n, dtype=np.int64)
        self.diverged |= ~np.isfinite(self._y).all(axis=1)
        ker.solve_batch(self._bx, self._bjac, self._bjac_ok, self._bx_older, self._bhas_older,
                        self._bh, self._bkse, self._bkbt, self._bmpl, self._bnode, p.gravity,
                        mass[:, None] * p.gravity, musig, route, self._bact, self._br,
                        p.k_cable, np.nan_to_num(stretch0), self._bell0, self._bscale,
                        self._btol, MAX_ITER, self._bvu, self._brec, self.diverged | ~rows,
                        status, evals)
        for b in np.flatnonzero((status == 1) | (status == 2)):  # continuation on failures
            solver = self.solvers[b]
            solver._x[True][:] = self._bx[b]
            solver._jac[True][:] = self._bjac[b]
            solver._jac_ok[True] = bool(self._bjac_ok[b])
            solver._vu[True][:] = self._bvu[b]
            # the branch check compares with the last accepted shape: the batch kernel's
            solver._frames[True] = self._brec[b][self.models[b].section_end_nodes,
                                                 3:12].reshape(-1, 3, 3).copy()
            if self._last_loads is None:
                solver._last.pop(True, None)
            else:  # the loads the warm start belongs to, for the continuation
                lm, lmusig, lroute, ls0 = self._last_loads
                solver._last[True] = (np.zeros(12), lm[b] * p.gravity[b], np.zeros(3),
                                      p.gravity[b], lmusig[b], lroute[b], ls0[b])
            if self._solve_one(b, mass[b]) is None:
                continue
            self._bx[b], self._bjac[b] = solver._x[True], solver._jac[True]
            self._bjac_ok[b], self._bvu[b] = True, solver._vu[True]
            self._bhas_older[b] = False
            self._brec[b] = solver._rec
        self._last_loads = (mass.copy(), musig, route, stretch0)

    def _batched_state(self) -> tuple[Array, Array, Array, Array, Array]:
        from fuzzydsl.sim.cosserat import SLACK_TOL_N

        rec = self._brec
        b_n = self.batch
        nodes = self.models[0].section_end_nodes
        ends = rec[:, nodes, 0:3]
        frames = rec[:, :, 3:12].reshape(b_n, -1, 3, 3)
        rots = frames[:, -1]
        sec_rots = frames[:, nodes]
        x_t = self._bx[:, 3:]
        tension = np.where(x_t > SLACK_TOL_N, x_t, 0.0)
        psi_end = rec[:, self._anchor_nodes(0), 15 + 12 + 6]
        if self.diverged.any():
            ends, rots, sec_rots = ends.copy(), rots.copy(), sec_rots.copy()
            for arr in (ends, rots, sec_rots, tension):
                arr[self.diverged] = np.nan
        return ends, rots, sec_rots, tension, psi_end

    def _solve_rows(self, mass: Array, rows: NDArray[np.bool_], ends: Array, rots: Array,
                    sec_rots: Array, tension: Array, psi_end: Array, again: bool) -> None:
        """Per-robot path (robots on different grids): solve ``rows``, fill the outputs;
        ``again``: a friction correction of this step's solve (no second extrapolation)."""
        for b in np.flatnonzero(rows):
            older = self.solvers[b]._x_older.pop(True, None) if again else None
            sol = self._solve_one(b, mass[b])
            if older is not None and sol is not None:
                self.solvers[b]._x_older[True] = older
            if sol is None:
                ends[b] = rots[b] = sec_rots[b] = tension[b] = np.nan
                continue
            model = self.models[b]
            ends[b] = sol.positions[model.section_end_nodes]
            rots[b] = sol.tip_rotation
            sec_rots[b] = sol.rotations[model.section_end_nodes]
            tension[b] = sol.tensions
            psi_end[b] = sol.wrap[self._anchor_nodes(b)]

    def _settle(self, mass: Array) -> tuple[Measurement, TrueState]:
        p = self.params
        b_n = self.batch
        # friction: the sliding state needs the tension and wrap of the shape it produces;
        # start from the last step's and re-solve the robots whose state moved (fixed point)
        self._sigma = self._sliding(self._tension, self._psi_end)
        rows = np.ones(b_n, dtype=bool)
        rubs = p.friction > 0.0
        ends = np.zeros((b_n, 3, 3))
        rots = np.zeros((b_n, 3, 3))
        sec_rots = np.zeros((b_n, 3, 3, 3))
        tension = np.zeros((b_n, 12))
        psi_end = np.zeros((b_n, 12))
        for it in range(FRICTION_PASSES):
            if self._batched:
                if it > 0:   # a correction, not a new step: no extrapolation again
                    older, has = self._bx_older.copy(), self._bhas_older.copy()
                    self._bhas_older[rows] = False
                self._solve_batched(mass, rows)
                if it > 0:
                    self._bx_older[rows], self._bhas_older[rows] = older[rows], has[rows]
                ends, rots, sec_rots, tension, psi_end = self._batched_state()
            else:
                self._solve_rows(mass, rows, ends, rots, sec_rots, tension, psi_end, it > 0)
            if it == FRICTION_PASSES - 1:
                break
            with np.errstate(invalid="ignore"):
                new = self._sliding(np.nan_to_num(tension), np.nan_to_num(psi_end))
                rows = (rubs & ~self.diverged
                        & (np.abs(new - self._sigma) > SIGMA_TOL).any(axis=1))
            if not rows.any():
                break
            self._sigma[rows] = new[rows]
        self._tension = np.nan_to_num(tension)
        self._psi_end = np.nan_to_num(psi_end)
        bend = section_bend(sec_rots, np.arange(3))
        pitch, yaw, roll = pitch_yaw_roll(rots)
        pitch_d, yaw_d, roll_d = np.degrees(pitch), np.degrees(yaw), np.degrees(roll)
        z = (self._rng.standard_normal((b_n, NOISE_PER_STEP)) if self._noise is None
             else self._noise.next())
        markers = np.concatenate([np.zeros((b_n, 1, 3)), ends], axis=1)
        markers = markers + p.sigma_pos[:, None, None] * z[:, :12].reshape(-1, 4, 3)
        meas = Measurement(self._t, markers, pitch_d + p.sigma_ang * z[:, 12],
                           yaw_d + p.sigma_ang * z[:, 13])
        state = TrueState(self._t, bend, ends, rots, pitch_d, yaw_d, roll_d, tension,
                          self._y.copy(), tension <= 0.0, mass)
        state.diverged = self.diverged.copy()  # type: ignore[attr-defined]
        return meas, state
