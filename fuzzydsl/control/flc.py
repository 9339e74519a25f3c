r"""The paper's fuzzy logic controller around ``rules/cr3/flc.fz`` (Section III, Fig. 3, Fig. 9).

Each control period (incremental loop, feedback = tip pose only):

1. errors ``e = desired − measured`` of the tip position (mm) and orientation (deg), with the
   yaw error sign-reversed to the paper's convention (see :data:`YAW_SIGN` and the header of
   ``rules/cr3/flc.fz``); the measured position is filtered first and the errors are scaled
   down at a settled hold (a deviation, issue 11: :meth:`FuzzyController.filter_feedback`,
   :class:`~fuzzydsl.control.measure.HoldGate`, :class:`FlcSettings`);
2. the Mamdani system maps ``(e_x, e_y, e_z, e_yaw, e_pitch, x_a, y_a, Δl1, Δl2, Δl5, Δl6)`` to
   ten normalised outputs, where ``Δl1 .. Δl6`` are the controller's own accumulated ideal
   cable displacements (their signs are the shape of Algorithm 1 / Table I);
3. Eq. (8) combines the X/Y and Z outputs with the k gains of the robot YAML

   .. math:: \Delta L_1 = k_1\Delta l_1 + k_2\Delta l_{z1},\;
             \Delta L_2 = k_3\Delta l_2 + k_4\Delta l_{z2},\;
             \Delta L_5 = k_5\Delta l_5 + k_6\Delta l_{z5},\;
             \Delta L_6 = k_7\Delta l_6 + k_8\Delta l_{z6},

   and the tip section's orientation outputs are scaled by ``k9 = k10`` (the paper gives none;
   :attr:`FlcSettings.orientation_gain`); the Z terms yield to the X/Y error and speed up on
   a persistent Z error (:meth:`FuzzyController.z_boost`; deviations, issue 11);
4. the increments are added to the ideal displacements (antagonists ``Δl3 = −Δl1`` ... follow
   from the ideal-to-actual mapping, Eq. 5), each section's *actual* bend is kept within its
   physical limit (the commanded bend within the limit divided by the ratio of actual to
   commanded bending, estimated each period from the measured tip:
   :meth:`FuzzyController.estimate_efficiency`), and
   the ideal displacements become the 12 motor displacements by the ideal-to-actual mapping of
   each section (Eqs. 1-5) with the paper's routing compensation: the middle section follows
   the base, the tip section does not (III.C), ``kinematics.motor_from_ideal``.

At start the middle section is offset by ``(δ5, δ6)`` from the singular straight pose
(III.D-3; the YAML's ``controller.delta5_mm`` / ``delta6_mm``), and the loop keeps it at
least that far from it (:meth:`FuzzyController.keep_shape`; a deviation, issue 15).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fuzzydsl.control.measure import (
    AlphaBetaFilter,
    FilterState,
    HoldGate,
    HoldState,
    RegressionFilter,
)
from fuzzydsl.robot import kinematics
from fuzzydsl.robot.config import RobotConfig

#: ``rules/cr3/flc.fz`` beside the package (the repository layout).
DEFAULT_RULES = Path(__file__).resolve().parents[2] / "rules" / "cr3" / "flc.fz"

#: The plant's yaw is a right-handed rotation about +Y, increased by pulling l9 in; Table IV as
#: printed (e_yaw P -> Δl9 P, i.e. let l9 out) needs the yaw measured about −Y. The controller
#: therefore feeds ``e_yaw = YAW_SIGN * (yaw_d − yaw_a)``. Pitch needs no change.
YAW_SIGN = -1.0

INPUTS: tuple[str, ...] = (
    "e_x", "e_y", "e_z", "e_yaw", "e_pitch", "x_a", "y_a", "dl1", "dl2", "dl5", "dl6",
)
OUTPUTS: tuple[str, ...] = (
    "ddl1", "ddl2", "ddl5", "ddl6", "ddlz1", "ddlz2", "ddlz5", "ddlz6", "ddl9", "ddl10",
)


@dataclass(frozen=True)
class FlcSettings:
    """What the loop needs beyond the rules and the robot YAML.

    ``orientation_gain``: k9 = k10 for the tip section's Δl9/Δl10 (mm per period at output 1);
    the paper lists no such gain, 0.01 matches the largest gain of Eq. (8).
    ``bend_margin``: fraction of each section's ``max_bending_deg`` the *actual* section may
    reach. The elastic cables make the robot bend less than commanded (by ~15-20 % on the cr3
    plant near the limits), so a cap on the commanded bend at the physical limit would keep
    the low part of the workspace out of reach; the cap is instead the physical limit divided
    by the estimated ratio of actual to commanded bending (``efficiency``, below).
    ``efficiency_gain``: per period, the fraction of the error of that ratio the estimator
    corrects (a first-order filter of ~``period / gain`` = 2 s at 100 Hz: it averages out
    the sensor noise and the backlash lag of a moving robot). ``efficiency_range``: the
    estimate is kept in this interval (elastic cables never bend a section more than the
    cable-length model says: 1 = rigid cables).
    ``efficiency_scale_mm``: how far (mm) the tip must move per unit of the ratio before the
    estimator trusts the measurement (near the straight pose the tip barely depends on it).
    ``motor_resolution_mm``: the motor commands are whole multiples of this (a drive counts
    encoder steps; 0 = exact). 1 nm is far below anything that matters for control, and it
    makes a run reproducible across evaluators: the NumPy and C backends differ in the last
    bits (~1e-15), which the plant's backlash/friction play would otherwise amplify into
    visibly different trajectories.
    ``shape_towards_path``: the path runner (``experiments.path_following``) lets the δ5/δ6
    of the start choose the shape for the path (III.D-3: δ picks the shape at the singular
    straight start): their signs make the middle section bend towards the side of the
    path's point farthest from the axis (:meth:`FuzzyController.shape_offsets`; a coordinate
    within ``shape_axis_mm`` of the axis keeps the YAML's sign). False: the YAML's δ as given.
    ``z_yield_mm``: the Z terms of Eq. (8) yield to the X/Y error ``e_xy`` (the horizontal
    distance to the target): scaled by ``1 / (1 + (e_xy / z_yield_mm)^2)``. Moving Z bends
    base and middle, which moves the tip sideways ~4x as far as up or down; near the axis,
    where Z needs large bends, a 5 mm Z step at full Z speed swung the tip 1.6 mm off its line
    while the X/Y cables took up their backlash. Yielding, the swing stays below ~0.5 mm and
    the step settles in ~2.3 s instead of ~2.1 s (0 = Eq. (8) as printed).
    ``z_boost``: a *persistent* Z error speeds Eq. (8)'s Z terms up by this factor (1 = as
    printed); where the bend ``b = |(Δl1, Δl2, Δl5, Δl6)|`` (the controller's own cable state)
    is below ``z_boost_bend_mm`` by up to twice as much again (``x min(2, bend_mm / b)``).
    Near the straight pose the tip's height changes only with the square of the bends, so a z
    rate needs a bend rate ∝ 1/bend, which Eq. (8)'s cap (k x 0.71 per period) does not give:
    a vertical zig-zag near the axis lagged 1-2.4 mm. "Persistent": the boost ramps in as the
    Z error *filtered* over ``z_boost_filter_s`` (the 0.15 mm sensor noise averaged down to
    ~0.03 mm) grows from ``z_boost_error_mm[0]`` to ``[1]``; a hold's noise stays below it, so
    the loop's noise gain at a hold is Eq. (8)'s (a larger k6 = k8 amplified the noise where
    the bends are large and cost the circle). The boost also yields to the X/Y error like the
    Z terms, more sharply (``z_boost_yield_mm``): a faster Z bends base and middle faster and
    swung the tip sideways at the start of a descent from near straight. Within
    ``z_boost_headroom`` (a fraction) of base's or middle's bending limit the boost fades out:
    there a Z error is the workspace's edge, not lag.
    ``keep_shape_offset``: the middle section's cable state never comes closer to the singular
    straight pose than the δ5/δ6 of the YAML (``|Δl5| >= |δ5|``, ``|Δl6| >= |δ6|``, each
    keeping its sign: :meth:`FuzzyController.keep_shape`). Without it the straightening rules
    (Table III, to rise: back towards zero) drive the state to ~1e-19 mm, where every middle
    rule fires symmetrically and the section never bends again except by rounding noise of
    the defuzzifier (the exact centroid gives exactly 0: stuck at ~1.95 mm RMSE on the
    Cosserat plant, whose straight robot sags below the home height). False: δ only at start.
    ``singularity_mm``: the floor is ``min(|δ|, singularity_mm)``: a large δ (Fig. 8's sweep
    picks shapes with δ5 up to 3 mm) sets the start, not a lower bound on the bend. 0.02 mm is
    twice the half-width of the cable-state terms of ``rules/cr3/flc.fz`` (±0.01 mm): there
    the sign is fully N or P, and it is 0.23° of middle-section bend, below the sensor noise.

    The measurement side (issue 11; a deviation: the paper feeds the raw pose; figures in
    ``fuzzydsl/control/README.md``, "The measured pose"). Sensor-side only, no robot model:
    ``tip_filter``: the measured tip position (with ``filter_orientation`` pitch and yaw too;
    off: it cost the Cosserat helix 0.129 -> 0.132 mm over noise seeds 0-2) goes through
    ``alpha-beta`` (:class:`~fuzzydsl.control.measure.AlphaBetaFilter` with
    ``tip_filter_alpha``/``tip_filter_beta``; beta = 0, the default, is the exponential
    average ``y += alpha (z - y)``: a time constant of one period at alpha = 0.5, white-noise
    variance x alpha / (2 - alpha) = 1/3), ``regression`` (the line through the last
    ``tip_filter_samples``, no lag on a ramp) or ``none`` (the raw pose, as in the paper).
    At small errors the loop corrects about half an error per period, so without a filter
    nearly all of the noise reaches the cables; with beta > 0 or the regression filter (both
    lag-free on ramps, but they amplify the noise near the loop's crossover) the circle got
    worse (0.123 -> 0.13-0.15 mm), the exponential average improved every path.
    ``hold_enter_mm`` (> 0 turns it on) .. ``hold_gain``: the hold gate
    (:class:`~fuzzydsl.control.measure.HoldGate`): once the target has not moved for
    ``hold_after_s`` and the error averaged with weight ``hold_smoothing`` per period (~0.2 s)
    is within ``hold_enter_mm`` and ``hold_enter_deg``, the errors fed to the rules are scaled
    by ``hold_gain`` until that average leaves ``hold_leave_mm`` / ``hold_leave_deg`` or the
    target moves. At a hold the noise otherwise keeps the cables dithering in the plant's
    friction dead band, which on the Cosserat plant builds up and releases: the tip slipped
    past 0.3 mm seconds after settling. A gain of 0 (cables frozen) cost the next motion the
    whole dead band (a circle started from the hold: 0.41 mm RMS over its first second, 0.21
    without the gate; PCC plant, seed 0); 0.5 keeps some dither for the start: the PCC-plant
    circle from its 5 s hold, seed 0, was 0.131 mm with 0.3 and is 0.123 with 0.5 (Cosserat
    steps still settle within 1.26 s over noise seeds 0-2).
    """

    orientation_gain: float = 0.01
    bend_margin: float = 1.0
    motor_resolution_mm: float = 1e-6
    efficiency_gain: float = 0.005
    efficiency_range: tuple[float, float] = (0.5, 1.0)

    efficiency_scale_mm: float = 5.0
    shape_towards_path: bool = True
    shape_axis_mm: float = 1.0
    z_yield_mm: float = 0.8
    z_boost: float = 4.0
    z_boost_bend_mm: float = 3.0
    z_boost_error_mm: tuple[float, float] = (0.1, 0.3)
    z_boost_filter_s: float = 0.1
    z_boost_yield_mm: float = 0.4
    z_boost_headroom: float = 0.2
    keep_shape_offset: bool = True
    singularity_mm: float = 0.02
    tip_filter: str = "alpha-beta"
    tip_filter_samples: int = 8
    tip_filter_alpha: float = 0.5
    tip_filter_beta: float = 0.0
    filter_orientation: bool = False
    hold_enter_mm: float = 0.1
    hold_leave_mm: float = 0.2
    hold_enter_deg: float = 0.3
    hold_leave_deg: float = 0.6
    hold_after_s: float = 0.5
    hold_smoothing: float = 0.05
    hold_gain: float = 0.5


@dataclass(frozen=True)
class FlcState:
    """The controller's memory: ideal displacements ``(B, 3, 2)`` (mm) of base, middle, tip,
    the estimated ratio of actual to commanded bending ``(B,)`` (None: not estimated yet,
    taken as 1) and the filtered Z error ``(B,)`` mm of the Z boost (None: none yet)."""

    ideal_mm: np.ndarray
    efficiency: np.ndarray | None = None
    z_error_mm: np.ndarray | None = None
    measure: FilterState | None = None
    hold: HoldState | None = None


@dataclass(frozen=True)
class Target:
    """Desired tip pose: position ``(B, 3)`` or ``(3,)`` mm, pitch and yaw in degrees."""

    position_mm: np.ndarray
    pitch_deg: np.ndarray | float = 0.0
    yaw_deg: np.ndarray | float = 0.0


@dataclass(frozen=True)
class Feedback:
    """What the controllers may read: tip pose (both) and section-end markers (PCC only).

    ``markers_mm`` is ``(B, 4, 3)``: base, end of base, end of middle, tip.
    """

    tip_position_mm: np.ndarray
    pitch_deg: np.ndarray
    yaw_deg: np.ndarray
    markers_mm: np.ndarray | None = None


def load_evaluator(rules: str | Path = DEFAULT_RULES, backend: str = "numpy") -> Any:
    """Load ``rules`` (``.fz``) and compile it with ``backend`` (``numpy`` or ``c``)."""
    import fuzzydsl

    system = fuzzydsl.load(str(rules))
    return fuzzydsl.compile(system, target=backend)


class FuzzyController:
    """The FLC loop for a batch of ``B`` robots sharing one nominal robot description."""

    name = "flc"

    def __init__(
        self, robot: RobotConfig, evaluator: Any | None = None, settings: FlcSettings | None = None,
        backend: str = "numpy", rules: str | Path = DEFAULT_RULES,
    ) -> None:
        self.robot = robot
        self.settings = settings or FlcSettings()
        self.evaluator = evaluator if evaluator is not None else load_evaluator(rules, backend)
        names = tuple(self.evaluator.input_names)
        outs = tuple(self.evaluator.output_names)
        if sorted(names) != sorted(INPUTS) or sorted(outs) != sorted(OUTPUTS):
            from fuzzydsl.errors import FzError

            raise FzError(f"the controller needs inputs {', '.join(INPUTS)} and outputs "
                          f"{', '.join(OUTPUTS)}; the rules have {', '.join(names)} -> "
                          f"{', '.join(outs)}")
        self._in_order = [INPUTS.index(n) for n in names]
        self._out_index = np.array([outs.index(n) for n in OUTPUTS])
        g = robot.controller.gains
        ko = self.settings.orientation_gain
        # rows: ideal cables (l1, l2, l5, l6, l9, l10); columns: OUTPUTS -- Eq. (8)
        k = np.zeros((6, 10))
        k[0, 0], k[0, 4] = g.k1, g.k2
        k[1, 1], k[1, 5] = g.k3, g.k4
        k[2, 2], k[2, 6] = g.k5, g.k6
        k[3, 3], k[3, 7] = g.k7, g.k8
        k[4, 8] = ko
        k[5, 9] = ko
        self._gain = k
        r = robot.geometry.cable_hole_radius_mm
        self._limit_mm = np.array([r * math.radians(s.max_bending_deg) * self.settings.bend_margin
                                   for s in robot.geometry.sections])
        # motor_from_ideal is linear in v: tabulate it once as a (12, 6) matrix (a control
        # period then costs one small product instead of the per-section mapping)
        basis = np.eye(6).reshape(6, 3, 2)
        self._motor_matrix = kinematics.motor_from_ideal(basis, robot).T.copy()
        st = self.settings
        self._filter: RegressionFilter | AlphaBetaFilter | None
        if st.tip_filter == "none":
            self._filter = None
        elif st.tip_filter == "regression":
            self._filter = RegressionFilter(st.tip_filter_samples)
        elif st.tip_filter == "alpha-beta":
            self._filter = AlphaBetaFilter(st.tip_filter_alpha, st.tip_filter_beta)
        else:
            from fuzzydsl.errors import FzError

            raise FzError(f"unknown tip filter '{st.tip_filter}'",
                          hint="use none, regression or alpha-beta")
        self._gate = (HoldGate(st.hold_enter_mm, st.hold_leave_mm, st.hold_enter_deg,
                               st.hold_leave_deg,
                               int(round(st.hold_after_s / robot.controller.period_s)),
                               st.hold_smoothing, st.hold_gain)
                      if st.hold_enter_mm > 0 else None)

    # ----------------------------------------------------------------- loop
    def shape_offsets(self, toward_mm: np.ndarray | None = None) -> tuple[float, float]:
        """The start's ``(δ5, δ6)``: the YAML's, or with ``toward_mm`` (a tip position) their
        signs chosen so that the middle section bends towards that point's side of the axis
        (a negative Δl5 bends it towards +X, Table I). Where the middle bends away from the
        tip's side, bending it further *raises* the tip, against Table III's middle rows (to
        sink, bend more): the outer, low part of the workspace is then out of reach (the
        robot crouches in an S shape with its middle at the limit while the tip is far out)."""
        c = self.robot.controller
        d = [c.delta5_mm, c.delta6_mm]
        if toward_mm is not None:
            p = np.asarray(toward_mm, dtype=float).reshape(-1)
            for i in (0, 1):
                if abs(p[i]) >= self.settings.shape_axis_mm:
                    d[i] = -math.copysign(abs(d[i]), p[i])
        return d[0], d[1]

    def reset(self, batch: int = 1, toward_mm: np.ndarray | None = None
              ) -> tuple[FlcState, np.ndarray]:
        """Initial state (middle section offset by δ5, δ6; see :meth:`shape_offsets` for
        ``toward_mm``) and its motor command ``(B, 12)``."""
        v = np.zeros((batch, 3, 2))
        v[:, 1, 0], v[:, 1, 1] = self.shape_offsets(toward_mm)
        return FlcState(v), self.motor(v)

    def inputs(self, state: FlcState, fb: Feedback, target: Target) -> np.ndarray:
        """The eleven inputs ``(B, 11)`` in the order of :data:`INPUTS`."""
        v = state.ideal_mm
        pos = np.asarray(fb.tip_position_mm, dtype=float).reshape(-1, 3)
        x = np.empty((pos.shape[0], 11))
        x[:, 0:3] = np.asarray(target.position_mm, dtype=float) - pos
        x[:, 3] = YAW_SIGN * (np.asarray(target.yaw_deg) - np.asarray(fb.yaw_deg))
        x[:, 4] = np.asarray(target.pitch_deg) - np.asarray(fb.pitch_deg)
        x[:, 5:7] = pos[:, 0:2]
        x[:, 7:11] = v[:, 0:2].reshape(-1, 4)
        return x

    def evaluate(self, x: np.ndarray) -> np.ndarray:
        """The ten fuzzy outputs ``(B, 10)`` (order of :data:`OUTPUTS`) for inputs ``(B, 11)``."""
        y = np.asarray(self.evaluator.evaluate(np.ascontiguousarray(x[:, self._in_order])),
                       dtype=float).reshape(x.shape[0], -1)[:, self._out_index]
        # a Mamdani output with no rule firing is NaN unless it has a default; the rules always
        # fire, but never let a NaN reach a motor
        if np.isnan(y).any():
            y = np.where(np.isnan(y), 0.0, y)
        return y

    def increments(self, outputs: np.ndarray, xy_error_mm: np.ndarray | None = None,
                   z_factor: np.ndarray | None = None) -> np.ndarray:
        """Eq. (8): ideal-displacement increments ``(B, 3, 2)`` mm from outputs ``(B, 10)``;
        with ``xy_error_mm`` ``(B,)`` and ``z_yield_mm`` > 0 the Z outputs are scaled by
        ``1 / (1 + (e_xy / z_yield)^2)`` (see :class:`FlcSettings`), and by ``z_factor``
        ``(B,)`` (the Z boost, :meth:`z_boost`) when given."""
        y0 = self.settings.z_yield_mm
        scale = None
        if xy_error_mm is not None and y0 > 0:
            scale = 1.0 / (1.0 + (np.asarray(xy_error_mm) / y0) ** 2)
        if z_factor is not None:
            scale = np.asarray(z_factor) if scale is None else scale * np.asarray(z_factor)
        if scale is not None:
            outputs = outputs.copy()
            outputs[:, 4:8] *= np.reshape(scale, (-1, 1))
        return (outputs @ self._gain.T).reshape(-1, 3, 2)

    def z_boost(self, state: FlcState, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The Z boost's factor ``(B,)`` (>= 1) on Eq. (8)'s Z terms and the new filtered Z
        error ``(B,)`` mm, from the state and the inputs ``x`` (:meth:`inputs`).

        The factor is ``1 + (g - 1) r``: ``g = z_boost x min(2, max(1, z_boost_bend_mm / b))``
        with ``b`` the bend as the controller knows it (its cable state), ``r`` the ramp from
        0 to 1 as the filtered ``|e_z|`` crosses ``z_boost_error_mm``, divided by
        ``1 + (e_xy / z_boost_yield_mm)^2`` (see :class:`FlcSettings`)."""
        s = self.settings
        ez = x[:, 2]
        prev = state.z_error_mm
        if prev is None or s.z_boost_filter_s <= 0:
            filt = ez.copy()
        else:
            dt = self.robot.controller.period_s
            filt = prev + dt / (s.z_boost_filter_s + dt) * (ez - prev)
        if s.z_boost <= 1.0:
            return np.ones_like(ez), filt
        bend = np.sqrt((state.ideal_mm[:, :2] ** 2).sum((1, 2)))
        near = np.clip(s.z_boost_bend_mm / np.maximum(bend, 1e-9), 1.0, 2.0)
        lo, hi = s.z_boost_error_mm
        ramp = np.clip((np.abs(filt) - lo) / (hi - lo), 0.0, 1.0)
        if s.z_boost_yield_mm > 0:
            ramp = ramp / (1.0 + (np.hypot(x[:, 0], x[:, 1]) / s.z_boost_yield_mm) ** 2)
        # at a bending limit the Z error is the workspace's edge, not lag: boosting it only
        # drives the other section harder and swings the tip sideways (a limit cycle at the
        # low edge); the boost fades out over the last z_boost_headroom of base's or middle's
        if s.z_boost_headroom > 0:
            eta = 1.0 if state.efficiency is None else state.efficiency
            lim = self._limit_mm[None, :2] / np.reshape(eta, (-1, 1))
            used = np.sqrt((state.ideal_mm[:, :2] ** 2).sum(-1)) / lim        # (B, 2)
            ramp = ramp * np.clip((1.0 - used.max(-1)) / s.z_boost_headroom, 0.0, 1.0)
        return 1.0 + (s.z_boost * near - 1.0) * ramp, filt

    def own_bends(self, v: np.ndarray) -> np.ndarray:
        """Each section's own commanded bend ``(B, 3, 2)`` rad from ideal displacements: the
        tip's cables are not compensated, so it bends by ``v_tip − v_base − v_mid``."""
        own = v.copy()
        own[:, 2] = v[:, 2] - v[:, 0] - v[:, 1]
        return kinematics.bend_from_ideal(own, self.robot.geometry.cable_hole_radius_mm)

    def estimate_efficiency(self, state: FlcState, fb: Feedback) -> np.ndarray:
        """Update the ratio ``eta`` of actual to commanded bending ``(B,)`` from the tip.

        The tip was measured with the robot at the current command; the PCC tip of the
        commanded bends scaled by ``eta`` should be there. One filtered Gauss-Newton step on
        the scalar ``eta`` per period (weighted down where the tip hardly depends on it,
        i.e. near the straight pose). Only the limit below reads it: the rules stay
        model-less; this is the physical bending limit seen through what the controller can
        observe (the tip position and its own command)."""
        s = self.settings
        b = state.ideal_mm.shape[0]
        eta = np.ones(b) if state.efficiency is None else state.efficiency
        w = self.own_bends(state.ideal_mm)
        h = 1e-3
        probe = np.stack([eta, eta + h], axis=1)[..., None, None] * w[:, None]
        tips = kinematics.forward(probe, self.robot.geometry.lengths_mm).tip_position
        jac = (tips[:, 1] - tips[:, 0]) / h                                  # (B, 3)
        res = np.asarray(fb.tip_position_mm, dtype=float).reshape(-1, 3) - tips[:, 0]
        step = (jac * res).sum(-1) / ((jac * jac).sum(-1) + s.efficiency_scale_mm ** 2)
        # backlash makes a retreating section bend *more* than the scaled command (its cables
        # lag on the other side of the play): rises of the estimate are such transients
        # more often than not, so it rises ten times slower than it falls
        gain = np.where(step > 0, 0.1 * s.efficiency_gain, s.efficiency_gain)
        lo, hi = s.efficiency_range
        return np.clip(eta + gain * step, lo, hi)

    def limit(self, v: np.ndarray, efficiency: np.ndarray | None = None) -> np.ndarray:
        """Keep each section's own *actual* bend within its limit: the commanded bend within
        ``limit / efficiency`` (the tip's own bend is ``v_tip − v_base − v_mid`` since its
        cables are not compensated)."""
        lim = self._limit_mm[None, :]
        if efficiency is not None:
            lim = lim / np.asarray(efficiency, dtype=float).reshape(-1, 1)
        lim = np.broadcast_to(lim, (v.shape[0], 3))
        n01 = np.sqrt((v[:, :2] * v[:, :2]).sum(-1))               # (B, 2)
        if (n01 > lim[:, :2]).any():
            scale = np.where(n01 > lim[:, :2], lim[:, :2] / np.where(n01 > 0, n01, 1.0), 1.0)
            v = v.copy()
            v[:, :2] *= scale[..., None]
        below = v[:, 0] + v[:, 1]
        own = v[:, 2] - below
        n2 = np.sqrt((own * own).sum(-1))                          # (B,)
        if (n2 > lim[:, 2]).any():
            scale2 = np.where(n2 > lim[:, 2], lim[:, 2] / np.where(n2 > 0, n2, 1.0), 1.0)
            v = v.copy()
            v[:, 2] = own * scale2[:, None] + below
        return v

    def motor(self, v: np.ndarray) -> np.ndarray:
        """12 motor displacements from ideal ones (Eqs. 1-5 per section, paper's routing)."""
        motor = v.reshape(v.shape[0], 6) @ self._motor_matrix.T
        q = self.settings.motor_resolution_mm
        return np.round(motor / q) * q if q > 0 else motor

    def step(self, state: FlcState, fb: Feedback, target: Target) -> tuple[FlcState, np.ndarray]:
        """One control period: new state and motor displacements ``(B, 12)`` mm."""
        mstate, fb_f = self.filter_feedback(state.measure, fb)
        x = self.inputs(state, fb_f, target)
        hstate = state.hold
        if self._gate is not None:
            b = x.shape[0]
            tgt = np.column_stack([
                np.broadcast_to(np.asarray(target.position_mm, dtype=float), (b, 3)),
                np.broadcast_to(np.asarray(target.pitch_deg, dtype=float), (b,)),
                np.broadcast_to(np.asarray(target.yaw_deg, dtype=float), (b,))])
            hstate, x[:, 0:5] = self._gate.update(hstate, tgt, x[:, 0:5])
        out = self.evaluate(x)
        eta = self.estimate_efficiency(state, fb)
        boost, ez = self.z_boost(state, x)
        v = self.limit(state.ideal_mm + self.increments(out, np.hypot(x[:, 0], x[:, 1]), boost),
                       eta)
        if self.settings.keep_shape_offset:
            v = self.keep_shape(state.ideal_mm, v)
        return FlcState(v, eta, z_error_mm=ez, measure=mstate, hold=hstate), self.motor(v)

    def filter_feedback(self, mstate: FilterState | None, fb: Feedback
                        ) -> tuple[FilterState | None, Feedback]:
        """The measured tip pose through :attr:`FlcSettings.tip_filter` (unchanged with
        ``none``): the new filter state and the feedback the errors are formed from."""
        if self._filter is None:
            return mstate, fb
        pos = np.asarray(fb.tip_position_mm, dtype=float).reshape(-1, 3)
        b = pos.shape[0]
        pitch = np.broadcast_to(np.asarray(fb.pitch_deg, dtype=float), (b,))
        yaw = np.broadcast_to(np.asarray(fb.yaw_deg, dtype=float), (b,))
        z = np.column_stack([pos, pitch, yaw]) if self.settings.filter_orientation else pos
        mstate, f = self._filter.update(mstate, z)
        if self.settings.filter_orientation:
            return mstate, Feedback(f[:, :3], f[:, 3], f[:, 4], fb.markers_mm)
        return mstate, Feedback(f, fb.pitch_deg, fb.yaw_deg, fb.markers_mm)

    def keep_shape(self, before: np.ndarray, after: np.ndarray) -> np.ndarray:
        """Keep the middle section's ``(Δl5, Δl6)`` at least ``(|δ5|, |δ6|)`` from zero (each
        at most :attr:`FlcSettings.singularity_mm`).

        The paper's δ "chooses the shape at the initial state or a singularity" (III.D-3,
        Fig. 8); the straight middle section is that singularity: there N and P of ``dl5``
        and ``dl6`` fire equally, every middle row of Tables II and III cancels its mirror
        row and the outputs are 0, so a state that decays into it stays there (the loop
        leaves only by rounding noise). A component that would come closer to zero than δ is
        put back at δ with the sign it had before the step (the shape so far; a state that
        was exactly 0 takes the YAML's sign); a step
        that carries it past zero by more than δ keeps its new sign (the rules changed the
        shape). With δ = 0 nothing changes."""
        c = self.robot.controller
        v = after.copy()
        cap = self.settings.singularity_mm
        for j, d in ((0, min(abs(c.delta5_mm), cap)), (1, min(abs(c.delta6_mm), cap))):
            if d == 0.0:
                continue
            cur = v[:, 1, j]
            near = np.abs(cur) < d
            if near.any():
                prev = before[:, 1, j]
                sign = np.where(prev != 0.0, np.sign(prev),
                                np.where(cur != 0.0, np.sign(cur),
                                         math.copysign(1.0, (c.delta5_mm, c.delta6_mm)[j])))
                v[:, 1, j] = np.where(near, sign * d, cur)
        return v
