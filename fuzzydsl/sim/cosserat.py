r"""Cosserat-rod statics of a tendon-driven continuum robot: the numeric rod and its solver.

:func:`rod_model` turns a robot file's ``rod:`` section into arrays (integration grid, stiffness,
tendon offsets, masses); :class:`RodSolver` finds the static shape under given tendon tensions
(:meth:`RodSolver.solve_tensions`) or given cable displacements with elastic cables
(:meth:`RodSolver.solve_displacements`, the actuation chain of the plant), warm-started from its
previous solution. The equations and the shooting method are in
:mod:`fuzzydsl.sim.cosserat_kernel`.

Conventions: base at the origin, backbone along +z when straight, tendon angles from +X about +Z,
mm / N / N mm / kg; gravity in m/s^2 (then a mass in kg weighs ``m g`` N).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzydsl.robot import kinematics
from fuzzydsl.robot.rod_config import RodConfig, RodRobotConfig
from fuzzydsl.sim import cosserat_kernel as ker

Array = NDArray[np.float64]

#: Shooting stops when every moment residual is below this times ``EI_max / L`` (a rotation
#: error of ~1e-8 rad, ~1e-6 mm at the tip) and every cable-stretch residual below
#: :data:`STRETCH_TOL_MM`.
MOMENT_TOL = 1e-8
STRETCH_TOL_MM = 1e-7
MAX_ITER = 40
#: A cable whose solved tension is below this is slack and reported as carrying exactly 0:
#: the rounded cable law (cosserat_kernel.SLACK_SMOOTHING_MM) leaves a slack cable about
#: ``0.69 k * 1e-5 mm`` (1e-4 N at 15 N/mm), far below this and far below any working tension.
SLACK_TOL_N = 1e-3
#: A failed solve is retried by walking from the last solved loads (or the unloaded rod) to
#: the new ones in adaptive steps (doubled after a success, halved after a failure), down to
#: this fraction of the way and at most CONTINUATION_TRIES solves.
CONTINUATION_MIN_STEP = 1.0 / 256.0
CONTINUATION_TRIES = 400
#: Branch following: a solve is accepted only if no section-end frame turned by more than
#: this from the previous solution (or the straight rod); otherwise the loads are walked to
#: in smaller steps. A large rod under large loads has several equilibria (e.g. cr3 bent
#: *against* a sideways tip load, an unstable one); Newton from far away lands on any of them,
#: small steps from the unloaded rod follow the one that quasi-static loading reaches. Only at
#: the smallest step is a larger turn accepted: a snap-through past a fold, as the real rod.
MAX_TURN_RAD = 0.2


@dataclass(frozen=True)
class RodModel:
    """One rod on its integration grid of ``S`` RK4 steps (``S + 1`` nodes) and ``nt`` tendons."""

    h: Array                    # (S,) step lengths, mm
    kse: Array                  # (S, 3) shear, shear, axial stiffness G A, G A, E A (N)
    kbt: Array                  # (S, 3) bending, bending, torsion E I, E I, G J (N mm^2)
    mass_per_length: Array      # (S,) kg/mm
    node_mass: Array            # (S + 1,) disk masses at the nodes, kg
    act: Array                  # (S, nt) 1 where the tendon runs through the step
    r: Array                    # (nt, 3) tendon offsets in the body frame, mm
    node_s: Array               # (S + 1,) arc length of each node, mm
    disk_nodes: NDArray[np.intp]    # node index of every disk (the base node 0 first)
    section_end_nodes: NDArray[np.intp]  # (n_sections,)
    tendon_end_section: NDArray[np.intp]  # (nt,)
    section_lengths: Array      # (n_sections,)
    tendon_names: tuple[str, ...]
    #: ``rod.tendon_termination: rod_jump``: (S+1,) index of the rod-jump termination at each
    #: node (-1: none) and the nodes themselves (empty for the continuous default)
    jump_at: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    jump_nodes: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    @property
    def n_jumps(self) -> int:
        """Number of rod-jump terminations (each adds 3 shooting unknowns)."""
        return int(self.jump_nodes.size)

    @property
    def n_tendons(self) -> int:
        """Number of tendons."""
        return self.r.shape[0]

    @property
    def length(self) -> float:
        """Undeformed length of the whole rod, mm."""
        return float(self.section_lengths.sum())

    @property
    def tendon_lengths0(self) -> Array:
        """Path length of each tendon in the straight, unloaded rod (= its anchor's arc
        length), mm."""
        return self.node_s[self.section_end_nodes[self.tendon_end_section]]


def _rod_section_lengths(rod: RodConfig, robot: Any) -> list[float]:
    lengths = []
    for i, s in enumerate(rod.sections):
        if s.length_mm > 0.0:
            lengths.append(s.length_mm)
        elif robot is not None and hasattr(robot, "geometry"):
            lengths.append(robot.geometry.sections[i].length_mm)
        else:
            raise ValueError(f"rod.sections.{i}.length_mm is not set")
    return lengths


def rod_of(robot: Any) -> RodConfig:
    """The ``rod:`` section of a full or rod-only robot config (``FzError`` if it has none)."""
    from fuzzydsl.errors import FzError, Span

    rod = getattr(robot, "rod", None)
    if rod is None:
        raise FzError(f"robot '{robot.name}' has no 'rod' section (backbone material, disks), "
                      "which the Cosserat plant needs", Span(robot.source),
                      hint="add one (see robots/cr3.yaml) or use --set plant.model=pcc")
    return rod


def tendon_layout(robot: Any, beta: ArrayLike | None = None) -> tuple[Array, Array, NDArray[
        np.intp], tuple[str, ...]]:
    """Tendon radius, angle (rad) and end section of a robot: its ``rod.tendons``, or for a
    full robot without them the cables of its hole pattern (``beta`` overrides the angles,
    e.g. the plant's misaligned holes)."""
    rod = rod_of(robot)
    if rod.tendons:
        radius = np.array([t.radius_mm for t in rod.tendons], dtype=float)
        angle = np.radians([t.angle_deg for t in rod.tendons])
        end = np.array([t.end_section for t in rod.tendons], dtype=np.intp)
        names = tuple(t.name for t in rod.tendons)
    else:
        from fuzzydsl.robot.kinematics import hole_angles

        n_sec = len(robot.geometry.sections)
        angle = np.asarray(hole_angles(robot), dtype=float)
        radius = np.full(angle.shape, robot.geometry.cable_hole_radius_mm)
        end = np.repeat(np.arange(n_sec), angle.size // n_sec).astype(np.intp)
        names = tuple(f"l{j + 1}" for j in range(angle.size))
    if beta is not None:
        angle = np.asarray(beta, dtype=float)
    return radius, angle, end, names


def rod_model(robot: RodRobotConfig | Any, beta: ArrayLike | None = None) -> RodModel:
    """The numeric rod of a robot config (rod-only or full with a ``rod:`` section)."""
    rod = rod_of(robot)
    lengths = _rod_section_lengths(rod, robot)
    bb = rod.backbone
    e = bb.youngs_modulus_gpa * 1e3          # GPa -> N/mm^2
    g = bb.shear_modulus * 1e3
    area, inertia = bb.area_mm2, bb.second_moment_mm4
    kse_row = np.array([g * area, g * area, e * area])
    kbt_row = np.array([e * inertia + bb.extra_bending_stiffness_nmm2,
                        e * inertia + bb.extra_bending_stiffness_nmm2,
                        2.0 * g * inertia + bb.extra_torsion_stiffness_nmm2])
    mpl = bb.density_kg_per_m3 * area * 1e-9 + bb.extra_mass_kg_per_m * 1e-3  # kg/mm
    radius, angle, end, names = tendon_layout(robot, beta)
    r = np.stack([radius * np.cos(angle), radius * np.sin(angle), np.zeros_like(angle)],
                 axis=1)
    h, sec_of_step, node_mass = [], [], [0.0]
    disk_nodes, sec_end = [0], []
    for si, (sec, length) in enumerate(zip(rod.sections, lengths, strict=True)):
        n = sec.disks * rod.steps_per_disk
        for k in range(n):
            h.append(length / n)
            sec_of_step.append(si)
            is_disk = (k + 1) % rod.steps_per_disk == 0
            node_mass.append(sec.disk_mass_kg if is_disk else 0.0)
            if is_disk:
                disk_nodes.append(len(h))
        sec_end.append(len(h))
    h_arr = np.array(h)
    sec_arr = np.array(sec_of_step)
    act = (sec_arr[:, None] <= end[None, :]).astype(float)
    s_nodes = np.concatenate([[0.0], np.cumsum(h_arr)])
    n_steps = h_arr.size
    jump_at = np.full(n_steps + 1, -1, dtype=np.int64)
    jumps = []
    if rod.tendon_termination == "rod_jump":
        for si, node in enumerate(sec_end[:-1]):
            if (end == si).any() and (end > si).any():   # tendons end here, others pass
                jump_at[node] = len(jumps)
                jumps.append(node)
    return RodModel(h_arr, np.tile(kse_row, (n_steps, 1)), np.tile(kbt_row, (n_steps, 1)),
                    np.full(n_steps, mpl), np.array(node_mass), act, r, s_nodes,
                    np.array(disk_nodes, dtype=np.intp), np.array(sec_end, dtype=np.intp),
                    end, np.array(lengths), names, jump_at, np.array(jumps, dtype=np.int64))


@dataclass(frozen=True)
class RodSolution:
    """A static shape. Node arrays have ``S + 1`` rows, base first."""

    converged: bool
    status: str                 # "converged", "not converged", "integration failed"
    positions: Array            # (S+1, 3) backbone points, mm
    rotations: Array            # (S+1, 3, 3) backbone frames (columns: body axes in base frame)
    moments: Array              # (S+1, 3) internal moment of rod + tendons, base frame, N mm
    path_lengths: Array         # (S+1, nt) tendon path length from the base, mm
    strains: Array              # (S+1, 6) v, u
    tensions: Array             # (nt,) motor-side tendon tensions, N
    evaluations: int            # rod integrations used
    residual: float             # scaled boundary residual (<= 1 when converged)
    wrap: Array                 # (S+1,) bending angle accumulated from the base, rad
    rod_tensions: Array         # (S+1, nt) tension in the rod at each node (friction), N

    @property
    def tip_position(self) -> Array:
        """Tip position, mm."""
        return self.positions[-1]

    @property
    def tip_rotation(self) -> Array:
        """Tip frame (3 x 3)."""
        return self.rotations[-1]


class RodSolver:
    """Shooting solver for one rod, keeping the warm start (unknowns, Jacobian, strains)."""

    def __init__(self, model: RodModel, consistent: bool = True) -> None:
        #: re-solve the strains exactly at every node of the solution (one more rod
        #: integration); the plant, which reads only shapes and tensions, turns it off
        self.consistent = consistent
        #: start from the linear extrapolation of the last two solutions (quasi-static runs)
        self.predict = not consistent
        self.model = model
        nt = model.n_tendons
        self._rec = np.zeros((model.h.size + 1, 15 + nt + 7))
        self._pretension_stretch: Array | None = None
        self.reset()
        ei = float(model.kbt[:, :2].max())
        self._mscale = ei / model.length
        self._tol_m = MOMENT_TOL * self._mscale
        nj3 = 3 * model.n_jumps
        # rod-jump force unknowns: a force that moves the tip's moment by the moment tolerance
        fscale, ftol = 1e-2 * self._mscale / model.length, self._tol_m / model.length
        self._scale_tol = {
            d: (np.concatenate([np.full(3, 1e-2 * self._mscale), np.ones(nx),
                                np.full(nj3, fscale)]),
                np.concatenate([np.full(3, self._tol_m), np.full(nx, STRETCH_TOL_MM),
                                np.full(nj3, ftol)]))
            for d, nx in ((False, 0), (True, nt))}

    def _nx(self, disp: bool) -> int:
        return 3 + (self.model.n_tendons if disp else 0) + 3 * self.model.n_jumps

    def reset(self) -> None:
        """Forget the warm start."""
        self._x = {d: np.zeros(self._nx(d)) for d in (False, True)}
        self._jac = {d: np.eye(self._nx(d)) for d in (False, True)}
        self._jac_ok = {False: False, True: False}
        # section-end frames of the last accepted solution (the straight rod after a reset)
        straight = np.tile(np.eye(3), (self.model.section_end_nodes.size, 1, 1))
        self._frames = {False: straight, True: straight.copy()}
        self._vu = {False: _straight_vu(), True: _straight_vu()}
        self._last: dict[bool, tuple[Array, ...]] = {}
        self._x_older: dict[bool, Array] = {}

    # ------------------------------------------------------------------ API
    def solve_tensions(self, tensions: ArrayLike, tip_force: ArrayLike = (0, 0, 0),
                       tip_moment: ArrayLike = (0, 0, 0), gravity: ArrayLike = (0, 0, 0),
                       friction: ArrayLike = 0.0, sliding: ArrayLike = 1.0,
                       routing_wrap_rad: ArrayLike = 0.0) -> RodSolution:
        """Shape under motor-side tendon ``tensions`` (N, ``(nt,)``), a tip force (N) and
        moment (N mm) in the base frame, and ``gravity`` (m/s^2, base frame).

        Capstan friction (coefficient ``friction``, scalar or per tendon): cable ``i`` carries
        ``T_i exp(-mu_i sigma_i psi)`` at wrap angle ``psi`` from the motor
        (``routing_wrap_rad`` before the rod, then the rod's own bending, of the shape being
        solved). ``sliding`` ``sigma_i`` in [-1, 1]: +1 while the cable is pulled in (the
        tension drops towards the anchor), -1 while it is paid out (it rises), between while
        it sticks."""
        tau = np.asarray(tensions, dtype=float).reshape(-1)
        if tau.size != self.model.n_tendons:
            raise ValueError(f"{tau.size} tensions for {self.model.n_tendons} tendons")
        zeros = np.zeros(self.model.n_tendons)
        return self._solve(False, tau, tip_force, tip_moment, gravity,
                           self._friction(friction, sliding, routing_wrap_rad), zeros, zeros,
                           zeros + 1.0)

    def solve_displacements(self, displacement: ArrayLike, stiffness: ArrayLike,
                            pretension: ArrayLike, tip_force: ArrayLike = (0, 0, 0),
                            tip_moment: ArrayLike = (0, 0, 0), gravity: ArrayLike = (0, 0, 0),
                            friction: ArrayLike = 0.0, sliding: ArrayLike = 1.0,
                            routing_wrap_rad: ArrayLike = 0.0) -> RodSolution:
        """Shape when the cable ends at the motors are displaced by ``displacement`` (mm,
        negative = pulled in) from the straight pretensioned robot: cable ``i`` carries
        ``k_i [Δpath_i - y_i + T_pre,i / k_i]_+`` at the motor (tension only), ``Δpath`` the
        change of its path length in the rod; friction as in :meth:`solve_tensions`. Solved
        together with the rod (coupled shooting)."""
        nt = self.model.n_tendons
        y, k, pre = (_vector(a, nt) for a in (displacement, stiffness, pretension))
        x = self._x[True]
        self._pretension_stretch = pre / k
        if not self._jac_ok[True]:
            x[3:3 + nt] = pre
        return self._solve(True, np.zeros(nt), tip_force, tip_moment, gravity,
                           self._friction(friction, sliding, routing_wrap_rad),
                           pre / k - y, self.model.tendon_lengths0, k)

    def _friction(self, friction: ArrayLike, sliding: ArrayLike,
                  routing_wrap_rad: ArrayLike) -> tuple[Array, Array]:
        """``(mu sigma, exp(-mu sigma psi_0))`` per tendon, the kernel's friction inputs."""
        nt = self.model.n_tendons
        mu, sig, psi0 = (_vector(a, nt) for a in (friction, sliding, routing_wrap_rad))
        if (mu < 0).any() or not np.isfinite(mu).all():
            raise ValueError(f"friction coefficients must be >= 0, got {mu}")
        if not (np.abs(sig) <= 1.0).all():
            raise ValueError(f"sliding states must lie in [-1, 1], got {sig}")
        if (psi0 < 0).any() or not np.isfinite(psi0).all():
            raise ValueError(f"routing wrap angles must be >= 0, got {psi0}")
        musig = mu * sig
        return musig, np.exp(-musig * psi0)

    # ------------------------------------------------------------------ core
    def _solve(self, disp: bool, tau: Array, tip_force: ArrayLike, tip_moment: ArrayLike,
               gravity: ArrayLike, friction: tuple[Array, Array], stretch0: Array, ell0: Array,
               k: Array) -> RodSolution:
        m = self.model
        nt = m.n_tendons
        musig, route = friction
        loads = (np.asarray(tau, dtype=float).copy(),
                 np.asarray(tip_force, dtype=float).reshape(3),
                 np.asarray(tip_moment, dtype=float).reshape(3),
                 np.asarray(gravity, dtype=float).reshape(3), musig, route,
                 np.asarray(stretch0, dtype=float).copy())
        prev = self._last.get(disp)
        status, evals, res = 1, 0, float("inf")
        if prev is not None:   # warm: straight to the new loads
            status, evals, res = self._attempt(disp, loads, ell0, k, True)
        if status != 0:
            # continuation: walk from the last solved loads (cold: from the unloaded straight
            # rod, cables at their pretension) to the new ones, steps doubled after a
            # success and halved after a failure or a jump to another branch
            dlam = 0.5
            if prev is None:
                s0 = self._pretension_stretch if disp else loads[6]
                prev = (np.zeros(nt), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(nt),
                        np.ones(nt), np.asarray(s0, dtype=float).copy())
                self.reset()
                dlam = 1.0
            lam, tries = 0.0, 0
            while lam < 1.0 and tries < CONTINUATION_TRIES:
                tries += 1
                target = min(1.0, lam + dlam)
                mid = tuple(a + target * (b - a) for a, b in zip(prev, loads, strict=True))
                # the secant predictor along the walk for every solver (the one-shot statics
                # too): without it heavy loads (cr3, 0.4 kg hung sideways) are not reached
                status, e2, res = self._attempt(disp, mid, ell0, k,
                                                dlam > CONTINUATION_MIN_STEP, predict=True)
                evals += e2
                if status == 0:
                    lam = target
                    dlam = min(2.0 * dlam, 1.0)
                elif dlam <= CONTINUATION_MIN_STEP:
                    break
                else:
                    dlam *= 0.5
            if lam < 1.0 and status == 0:
                status = 1   # stopped part-way: the loads asked for were not reached
            status = min(status, 2)
        rec = self._rec
        dim = 15 + nt
        x = self._x[disp]
        if disp:  # slack cables (solved to within the tolerance of zero) carry exactly 0
            xt = x[3:3 + nt]
            tensions = np.where(xt > SLACK_TOL_N, xt, 0.0)
        else:
            tensions = loads[0].copy()
        psi = rec[:, dim + 6].copy()
        # tension in the rod at each node: the step ending there (the base node: the first)
        act = np.concatenate([m.act[:1], m.act], axis=0)
        rod_t = tensions[None, :] * route[None, :] * np.exp(-musig[None, :] * psi[:, None]) * act
        return RodSolution(
            status == 0, ("converged", "not converged", "integration failed")[status],
            rec[:, 0:3].copy(), rec[:, 3:12].reshape(-1, 3, 3).copy(), rec[:, 12:15].copy(),
            rec[:, 15:dim].copy(), rec[:, dim:dim + 6].copy(), tensions, int(evals),
            float(res), psi, rod_t)

    def _attempt(self, disp: bool, loads: tuple[Array, ...], ell0: Array,
                 k: Array, check_turn: bool, predict: bool = False) -> tuple[int, int, float]:
        """One solve from the warm start; status 3 when it converged but turned a section
        end by more than :data:`MAX_TURN_RAD` (with ``check_turn``): not accepted."""
        m = self.model
        tau, ftip, ltip, gvec, musig, route, stretch0 = loads
        w = m.mass_per_length[:, None] * gvec[None, :]
        fpt = m.node_mass[:, None] * gvec[None, :]
        scale, tol = self._scale_tol[disp]
        x, jac, vu = self._x[disp], self._jac[disp], self._vu[disp]
        x_prev, jac_prev, vu_prev = x.copy(), jac.copy(), vu.copy()
        older = self._x_older.get(disp)
        if older is not None and (self.predict or predict):
            x += x - older   # linear extrapolation of a smoothly moving solution
        status, evals, res = ker.solve_one(
            x, jac, self._jac_ok[disp], disp, m.h, m.kse, m.kbt, w, fpt, ftip, ltip, tau, musig,
            route, m.act, m.r, k, stretch0, np.asarray(ell0, dtype=float), scale, tol, MAX_ITER, vu,
            self._rec, self.consistent, m.jump_at, m.jump_nodes)
        frames = self._rec[m.section_end_nodes, 3:12].reshape(-1, 3, 3)
        if status == 0 and check_turn:
            cos = (np.einsum("kij,kij->k", frames, self._frames[disp]) - 1.0) / 2.0
            if np.any(cos < np.cos(MAX_TURN_RAD)) or not np.isfinite(cos).all():
                status = 3
        if status == 0:
            self._frames[disp] = frames.copy()
            self._jac_ok[disp] = True
            self._last[disp] = loads
            self._x_older[disp] = x_prev
        else:  # keep the last good warm start
            x[:], jac[:], vu[:] = x_prev, jac_prev, vu_prev
            self._x_older.pop(disp, None)
        return status, evals, res


def _vector(a: ArrayLike, n: int) -> Array:
    v = np.asarray(a, dtype=float)
    return np.full(n, float(v)) if v.ndim == 0 else v.reshape(n)


def _straight_vu() -> Array:
    vu = np.zeros(6)
    vu[2] = 1.0
    return vu


def gravity_vector(magnitude: float, direction: ArrayLike) -> Array:
    """Gravity acceleration vector, m/s^2."""
    d = np.asarray(direction, dtype=float)
    norm = float(np.linalg.norm(d))
    return d / norm * magnitude if norm > 0 else np.zeros(3)


def section_bend(rotations: Array, section_end_nodes: NDArray[np.intp]) -> Array:
    """Equivalent PCC bend vector ``(..., n_sections, 2)`` of each section from the frames
    ``rotations`` ``(..., S+1, 3, 3)``: ``θ (cos φ, sin φ)`` of the bending part of the rotation
    from the section's start frame to its end frame."""
    ends = rotations[..., section_end_nodes, :, :]
    starts = np.concatenate([np.broadcast_to(np.eye(3), ends[..., :1, :, :].shape),
                             ends[..., :-1, :, :]], axis=-3)
    z = np.einsum("...ji,...j->...i", starts, ends[..., :, 2])   # end z-axis in start frame
    theta = kinematics.atan2(np.hypot(z[..., 0], z[..., 1]), z[..., 2])
    phi = kinematics.atan2(z[..., 1], z[..., 0])
    return np.stack([theta * np.cos(phi), theta * np.sin(phi)], axis=-1)
