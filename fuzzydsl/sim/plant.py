r"""The simulated 3-section cable-driven robot, batched over many robots (parameter sets).

``Plant(robot, batch=B, seed=s)``; ``reset()``; ``step(motor_mm, t) -> (Measurement, TrueState)``.
Input: the 12 actual motor-side cable displacements (mm, negative = pulled, numbering and
conventions in ``fuzzydsl/robot/README.md``). One step is quasi-static: the motors move, then the
robot settles. Between motor and shape, each effect can be switched in ``plant.effects``:

* **Backlash and friction (hysteresis)** — each cable end follows its motor through a play
  operator :math:`y \leftarrow \min(\max(y, u - h/2), u + h/2)` of width
  :math:`h = h_{backlash} + 2\mu\psi T/k`: the backlash of the drive plus the stretch that
  Coulomb/capstan friction along the routing (wrap angle :math:`\psi` = the routing's own
  ``routing_wrap_deg`` plus the bending angles of every section the cable runs through,
  tension :math:`T` of the previous step) absorbs before the cable slides, once per direction.
  Reversing the motor therefore moves nothing until the play is taken up: a hysteresis loop of
  width :math:`h` in motor displacement. The friction band uses the configured cable stiffness
  even with ``elasticity`` off, so that each switch controls one effect.
* **Cable elasticity** — cables are springs :math:`T = k[e]_+` (tension only) stretched by the
  pretension and by the tension the bending needs; the backbone resists bending with
  :math:`K_s`. The robot therefore bends less than the cable-length model says and goes slack
  on the outside of large bends. Off: rigid cables, shape = least-squares PCC of the lengths.
* **Hole misalignment** — the plant's holes are at the nominal angles plus a per-robot
  normal error (std ``hole_misalignment_deg``, clipped at 3 sigma), which the controller's
  ``kinematics.motor_from_ideal`` does not know.
* **Tip load** — a mass at the tip on the schedule ``plant.tip_load.events`` (or
  :meth:`Plant.schedule_tip_load`); the sections deflect through the cable and backbone
  compliance (:mod:`fuzzydsl.sim.mechanics`; no deflection with rigid cables).
* **Sensor** — every marker (base, end of each section; the tip marker is the tip position)
  gets Gaussian noise of ``position_noise_mm`` per axis, pitch and yaw get
  ``orientation_noise_deg``; one sample per ``step`` (the control rate).

``seed`` seeds one generator for the whole batch; with ``stream_keys`` (one int per row) row
``b`` instead draws its hole errors and noise from the streams keyed by ``(seed,
stream_keys[b])`` (:mod:`fuzzydsl.sim.streams`), the same numbers whatever the batch.
A constant payload (``plant.tip_load.payload_kg``) hangs at the tip on top of the events.

With ``batch == 1`` a pure-Python kernel (:mod:`fuzzydsl.sim.scalar`) does the same arithmetic
an order of magnitude faster than numpy on tiny arrays; ``fast=False`` forces the numpy path.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzydsl.errors import FzError
from fuzzydsl.robot.config import RobotConfig
from fuzzydsl.robot.kinematics import forward, pitch_yaw_roll, theta_phi_from_bend
from fuzzydsl.sim.mechanics import SolverState, equilibrium
from fuzzydsl.sim.params import PlantParams, build_params

Array = NDArray[np.float64]
#: Noise numbers per robot per step: 4 markers x 3 axes, then pitch, yaw.
NOISE_PER_STEP = 14


class _Lazy:
    """Built from plain Python numbers by the single-robot fast path: the arrays are created
    (by the subclass's ``_materialise``) only when a field is first read."""

    t: float

    @classmethod
    def _lazy(cls, t: float, raw: tuple[Any, ...]) -> Any:
        obj = cls.__new__(cls)
        obj.t = t
        obj._raw = raw  # type: ignore[attr-defined]
        return obj

    def _materialise(self, raw: tuple[Any, ...]) -> None:
        raise NotImplementedError

    def __getattr__(self, name: str) -> Any:
        raw = self.__dict__.pop("_raw", None)
        if raw is None or name.startswith("__"):
            raise AttributeError(name)
        self._materialise(raw)
        return getattr(self, name)


class Measurement(_Lazy):
    """What the motion-capture system reports at time ``t`` (batch axis first).

    ``tip_position_mm`` ``(B, 3)``, ``pitch_deg`` ``(B,)``, ``yaw_deg`` ``(B,)``, ``markers_mm``
    ``(B, 4, 3)`` (base, end of base, end of middle, tip; the tip marker is the tip position).
    The single-robot fast path creates the arrays only when a field is first read.
    """

    t: float
    tip_position_mm: Array
    pitch_deg: Array
    yaw_deg: Array
    markers_mm: Array

    def __init__(self, t: float, markers_mm: Array, pitch_deg: Array, yaw_deg: Array) -> None:
        self.t = t
        self.markers_mm = markers_mm
        self.tip_position_mm = markers_mm[:, 3]
        self.pitch_deg = pitch_deg
        self.yaw_deg = yaw_deg

    def _materialise(self, raw: tuple[Any, ...]) -> None:
        markers, pitch, yaw = raw
        self.__init__(self.t, np.array(markers).reshape(1, 4, 3),  # type: ignore[misc]
                      np.array([pitch]), np.array([yaw]))

    def __repr__(self) -> str:
        return (f"Measurement(t={self.t!r}, tip_position_mm={self.tip_position_mm!r}, "
                f"pitch_deg={self.pitch_deg!r}, yaw_deg={self.yaw_deg!r})")


class TrueState(_Lazy):
    """The simulated robot's true state at time ``t`` (batch axis first).

    ``bend`` ``(B, 3, 2)`` rad (``w_s = theta_s (cos phi_s, sin phi_s)``), ``section_ends_mm``
    ``(B, 3, 3)``, ``tip_rotation`` ``(B, 3, 3)``, ``pitch_deg``/``yaw_deg``/``roll_deg`` ``(B,)``,
    ``tension_n`` ``(B, 12)``, ``effective_displacement_mm`` ``(B, 12)`` (cable ends after the
    backlash/friction play), ``slack`` ``(B, 12)``, ``tip_mass_kg`` ``(B,)``.
    """

    t: float
    bend: Array
    section_ends_mm: Array
    tip_rotation: Array
    pitch_deg: Array
    yaw_deg: Array
    roll_deg: Array
    tension_n: Array
    effective_displacement_mm: Array
    slack: NDArray[np.bool_]
    tip_mass_kg: Array

    def __init__(self, t: float, bend: Array, section_ends_mm: Array, tip_rotation: Array,
                 pitch_deg: Array, yaw_deg: Array, roll_deg: Array, tension_n: Array,
                 effective_displacement_mm: Array, slack: NDArray[np.bool_],
                 tip_mass_kg: Array) -> None:
        self.t = t
        self.bend = bend
        self.section_ends_mm = section_ends_mm
        self.tip_rotation = tip_rotation
        self.pitch_deg = pitch_deg
        self.yaw_deg = yaw_deg
        self.roll_deg = roll_deg
        self.tension_n = tension_n
        self.effective_displacement_mm = effective_displacement_mm
        self.slack = slack
        self.tip_mass_kg = tip_mass_kg

    def _materialise(self, raw: tuple[Any, ...]) -> None:
        w, ends, rot, pitch, yaw, roll, tension, y, taut, mass = raw
        self.__init__(self.t, np.array(w).reshape(1, 3, 2),  # type: ignore[misc]
                      np.array([ends]), np.array(rot).reshape(1, 3, 3), np.array([pitch]),
                      np.array([yaw]), np.array([roll]), np.array([tension]), np.array([y]),
                      ~np.array([taut]), np.array([mass]))

    @property
    def tip_position_mm(self) -> Array:
        """True tip position ``(B, 3)``."""
        return self.section_ends_mm[:, -1, :]

    @property
    def theta(self) -> Array:
        """Bending angles ``(B, 3)``, rad."""
        return theta_phi_from_bend(self.bend)[0]

    @property
    def phi(self) -> Array:
        """Bending directions ``(B, 3)`` in ``[0, 2 pi)``, rad."""
        return theta_phi_from_bend(self.bend)[1]


def init_batch(plant: Any, robot: RobotConfig | Sequence[RobotConfig], batch: int | None,
               seed: int | None, stream_keys: Sequence[int] | None) -> None:
    """Set-up shared by :class:`Plant` and the Cosserat plant: the robot list (one config
    repeated ``batch`` times, or one per robot), ``batch``, ``period_s``, the random streams
    (one generator, or per-robot streams keyed by ``(seed, key)``) and ``params``."""
    if isinstance(robot, RobotConfig):
        robots = [robot] * (1 if batch is None else int(batch))
    else:
        robots = list(robot)
        if batch is not None and batch != len(robots):
            raise ValueError(f"batch={batch} but {len(robots)} robot configs given")
    if not robots:
        raise ValueError("a plant needs at least one robot")
    plant.robots = tuple(robots)
    plant.batch = len(robots)
    plant.period_s = robots[0].controller.period_s
    plant._noise = None
    if stream_keys is None:
        plant._rng = np.random.default_rng(seed)
        plant.params = build_params(robots, plant._rng)
    else:  # per-robot streams keyed by (seed, key): see fuzzydsl.sim.streams
        from fuzzydsl.sim import streams

        keys = [int(k) for k in stream_keys]
        if len(keys) != plant.batch:
            raise ValueError(f"{len(keys)} stream keys for a batch of {plant.batch}")
        plant._noise = streams.KeyedNormals(int(seed or 0), keys, NOISE_PER_STEP)
        plant._rng = plant._noise.gens[0]
        plant.params = build_params(robots, None, streams.hole_normals(int(seed or 0), keys))


class PlantBase:
    """What :class:`Plant` and the Cosserat plant share: the batch set up by
    :func:`init_batch`, the time, the hole angles and the tip-load schedule."""

    robots: tuple[RobotConfig, ...]
    params: PlantParams
    batch: int
    _t: float
    _scalar: Any

    def _motor_batch(self, motor_mm: ArrayLike) -> Array:
        """Motor displacements as ``(B, 12)``: one ``(12,)`` row is shared by the batch."""
        u = np.asarray(motor_mm, dtype=float)
        if u.shape == (12,):
            return np.broadcast_to(u, (self.batch, 12))
        if u.shape != (self.batch, 12):
            raise FzError(f"motor displacements must have shape (12,) or ({self.batch}, 12), "
                          f"got {u.shape}")
        return u

    # ----------------------------------------------------------------- state
    @property
    def time(self) -> float:
        """Time of the last step (0 after ``reset``)."""
        return self._t

    @property
    def hole_angles_rad(self) -> Array:
        """The true (possibly misaligned) hole angles ``(B, 12)``."""
        return self.params.beta

    def schedule_tip_load(
        self, events: Sequence[tuple[float, float, float]], rows: ArrayLike | None = None
    ) -> None:
        """Replace the tip-load schedule of ``rows`` (default all) by ``(mass_kg, t_on_s,
        t_off_s)`` events; the mass hangs at the tip for ``t_on_s <= t < t_off_s``."""
        ev = np.array(events, dtype=float).reshape(-1, 3)
        if (ev[:, 0] < 0).any() or (ev[:, 2] <= ev[:, 1]).any():
            raise ValueError("tip-load events need mass >= 0 and t_off_s > t_on_s")
        sel = np.arange(self.batch) if rows is None else np.atleast_1d(np.asarray(rows))
        n = max(ev.shape[0], self.params.events.shape[1], 1)
        table = np.zeros((self.batch, n, 3))
        table[:, :, 1:] = -1.0
        table[:, : self.params.events.shape[1]] = self.params.events
        table[sel] = 0.0
        table[sel, :, 1:] = -1.0
        table[sel, : ev.shape[0]] = ev
        self.params = replace(self.params, events=table)
        if self._scalar is not None:
            self._scalar.set_events(table[0])

    def tip_mass(self, t: float) -> Array:
        """Mass (kg) hanging at each robot's tip at time ``t``, ``(B,)``."""
        ev = self.params.events
        on = (ev[:, :, 1] <= t) & (t < ev[:, :, 2])
        return (ev[:, :, 0] * on).sum(axis=1) + self.params.payload


class Plant(PlantBase):
    """A batch of simulated robots; see the module docstring. A robot with
    ``plant.model: cosserat`` gets the Cosserat-rod plant (``sim/cosserat_plant.py``)."""

    def __new__(cls, robot: RobotConfig | Sequence[RobotConfig], *args: Any,
                **kwargs: Any) -> Any:
        first = robot if isinstance(robot, RobotConfig) else next(iter(robot), None)
        if cls is Plant and first is not None and first.plant.model == "cosserat":
            from fuzzydsl.sim.cosserat_plant import CosseratPlant

            return CosseratPlant(robot, *args, **kwargs)
        return super().__new__(cls)

    def __init__(
        self,
        robot: RobotConfig | Sequence[RobotConfig],
        batch: int | None = None,
        seed: int | None = 0,
        fast: bool | None = None,
        stream_keys: Sequence[int] | None = None,
    ) -> None:
        init_batch(self, robot, batch, seed, stream_keys)
        self._scalar = None
        if fast is not False and self.batch == 1:
            from fuzzydsl.sim.scalar import ScalarKernel

            self._scalar = ScalarKernel(self.params, self._rng)
        self.reset()

    def reset(self) -> tuple[Measurement, TrueState]:
        """Motors at 0 (the straight pretensioned robot), no play taken up, ``t = 0``."""
        b = self.batch
        self._t = 0.0
        self._y = np.zeros((b, 12))
        if self._scalar is not None:
            return self._scalar.reset()
        mass = self.tip_mass(0.0)
        self._solver = SolverState.empty(b)
        self._w, self._tension, self._taut = equilibrium(self.params, self._y, mass,
                                                         self._solver)
        return self._observe(mass)

    def step(self, motor_mm: ArrayLike, t: float | None = None) -> tuple[Measurement, TrueState]:
        """Move the motors to ``motor_mm`` (``(12,)`` or ``(B, 12)``) and settle at time ``t``
        (default: one control period after the last step)."""
        t = self._t + self.period_s if t is None else float(t)
        if self._scalar is not None:
            self._t = t
            return self._scalar.step(motor_mm, t)
        u = self._motor_batch(motor_mm)
        p = self.params
        w3 = self._w.reshape(-1, 3, 2)
        theta = np.hypot(w3[..., 0], w3[..., 1])
        wrap = p.wrap0[:, None] + np.repeat(np.cumsum(theta, axis=1), 4, axis=1)
        half = 0.5 * (p.backlash[:, None] + 2.0 * p.friction[:, None] * wrap * self._tension
                      / p.k_cable)
        self._y = np.clip(self._y, u - half, u + half)
        self._t = t
        mass = self.tip_mass(t)
        self._w, self._tension, self._taut = equilibrium(p, self._y, mass, self._solver)
        return self._observe(mass)

    def _observe(self, mass: Array) -> tuple[Measurement, TrueState]:
        p = self.params
        bend = self._w.reshape(-1, 3, 2)
        pose = forward(bend, p.lengths)
        pitch, yaw, roll = pitch_yaw_roll(pose.tip_rotation)
        pitch_d, yaw_d, roll_d = np.degrees(pitch), np.degrees(yaw), np.degrees(roll)
        z = (self._rng.standard_normal((self.batch, NOISE_PER_STEP)) if self._noise is None
             else self._noise.next())
        markers = np.concatenate([np.zeros((self.batch, 1, 3)), pose.section_ends], axis=1)
        markers = markers + p.sigma_pos[:, None, None] * z[:, :12].reshape(-1, 4, 3)
        meas = Measurement(self._t, markers, pitch_d + p.sigma_ang * z[:, 12],
                           yaw_d + p.sigma_ang * z[:, 13])
        state = TrueState(self._t, bend, pose.section_ends, pose.tip_rotation, pitch_d, yaw_d,
                          roll_d, self._tension, self._y.copy(), ~self._taut, mass)
        return meas, state
