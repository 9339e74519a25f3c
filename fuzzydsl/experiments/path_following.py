"""Closed-loop path following on the simulated robot (the paper's Section IV.A-B).

A run has three phases, all driven by the controller at the control period of the robot YAML:

* **lead-in** (``lead_in_s``, default 10 s): the target moves smoothly (smoothstep) from the
  straight robot's tip ``(0, 0, L)`` to the first point of the path;
* **settle** (``settle_s``, default 5 s): the target holds the first point;
* **path**: the target follows the path; time ``t = 0`` is its start. Only this phase is
  scored, and a disturbance's onset is given in this time.

Metrics (JSON): ``rmse_mm`` and ``max_error_mm`` of the *true* tip position against the desired
one (not the noisy measurement), ``orientation_rmse_deg`` = RMS of the pitch and yaw errors
(``sqrt(mean(e_pitch² + e_yaw²))``), ``diverged`` (a non-finite pose, or the tip more than
:data:`DIVERGED_MM` from the path; a non-finite pose, e.g. a Cosserat rod solve that did not
converge, stops the run, and ``stopped_at_s`` says when; the error metrics are then null).
With a disturbance: ``peak_error_mm`` (from the onset on), ``recovery_s`` (from the onset
until the error stays below :data:`RECOVERED_MM` for the rest of the run; None if it never
does), and the same split into the time the load hangs
(``recovery_loaded_s``) and after it is removed (``recovery_unloaded_s``). ``wall_time_s`` is
the time of the control loop (controller + plant), without loading and compiling the rules.

The FLC gets the tip pose only; the PCC baseline also the markers at the section ends.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fuzzydsl.control.flc import DEFAULT_RULES, Feedback, FuzzyController, Target
from fuzzydsl.control.pcc import PccController
from fuzzydsl.errors import FzError, Span
from fuzzydsl.experiments.paths import TipPath
from fuzzydsl.robot.config import RobotConfig

DIVERGED_MM = 20.0
RECOVERED_MM = 1.0
CONTROLLERS: tuple[str, ...] = ("flc", "pcc")


@dataclass(frozen=True)
class Disturbance:
    """A mass hung at the tip from ``onset_s`` (path time) for ``duration_s``."""

    mass_kg: float
    onset_s: float
    duration_s: float

    @property
    def label(self) -> str:
        """``100g@20:10`` style."""
        return f"{self.mass_kg * 1000:g}g@{self.onset_s:g}:{self.duration_s:g}"


_DIST = re.compile(r"^\s*([0-9.eE+-]+)\s*(g|kg)\s*@\s*([0-9.eE+-]+)\s*:\s*([0-9.eE+-]+)\s*$")


def parse_disturbance(text: str) -> Disturbance:
    """Parse ``MASS@T:D``: ``100g@20:10`` = 100 g from path time 20 s for 10 s (``kg`` too)."""
    m = _DIST.match(text)
    bad = FzError(f"bad disturbance '{text}'", Span("--disturbance"),
                  hint="write MASS@ONSET:DURATION, e.g. 100g@20:10 (grams or kg, seconds)")
    if not m:
        raise bad
    try:
        mass = float(m.group(1)) * (1e-3 if m.group(2) == "g" else 1.0)
        onset, duration = float(m.group(3)), float(m.group(4))
    except ValueError:
        raise bad from None
    if not (mass >= 0 and onset >= 0 and duration > 0) or not all(
            math.isfinite(x) for x in (mass, onset, duration)):
        raise FzError(f"bad disturbance '{text}': the mass and onset must be >= 0 and the "
                      "duration > 0", Span("--disturbance"))
    return Disturbance(mass, onset, duration)


@dataclass
class RunResult:
    """Time series (path time ``t_s``, negative before the path) and metrics of one run."""

    controller: str
    path: str
    t_s: np.ndarray
    desired_mm: np.ndarray
    actual_mm: np.ndarray
    measured_mm: np.ndarray
    error_mm: np.ndarray
    pitch_deg: np.ndarray
    yaw_deg: np.ndarray
    desired_pitch_deg: np.ndarray
    desired_yaw_deg: np.ndarray
    categories: list[str]
    disturbance: Disturbance | None
    wall_s: float
    metrics: dict[str, Any] = field(default_factory=dict)
    #: path time at which the run stopped because the plant diverged (None: it ran to the end)
    stopped_s: float | None = None


def make_controller(name: str, robot: RobotConfig, backend: str = "numpy",
                    rules: str = str(DEFAULT_RULES)) -> FuzzyController | PccController:
    """``flc`` (the fuzzy controller with ``backend``) or ``pcc`` (the model-based baseline)."""
    if name == "flc":
        return FuzzyController(robot, backend=backend, rules=rules)
    if name == "pcc":
        return PccController(robot)
    raise FzError(f"unknown controller '{name}'", Span("--controller"),
                  hint=f"use one of {', '.join(CONTROLLERS)}")


def _smoothstep(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def targets(robot: RobotConfig, path: TipPath, lead_in_s: float, settle_s: float
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Path time ``(N,)`` and the desired position ``(N, 3)``, pitch, yaw of every period."""
    dt = robot.controller.period_s
    n_pre = int(round((lead_in_s + settle_s) / dt))
    n_path = int(round(path.duration_s / dt)) + 1
    t = (np.arange(n_pre + n_path) - n_pre) * dt
    pos, pitch, yaw = path.sample(np.maximum(t, 0.0) + path.t_s[0])
    home = np.array([0.0, 0.0, robot.geometry.total_length_mm])
    s = _smoothstep((t + lead_in_s + settle_s) / lead_in_s) if lead_in_s > 0 else np.ones_like(t)
    pre = t < 0
    pos[pre] = home + s[pre, None] * (pos[pre] - home)
    pitch = np.where(pre, s * pitch, pitch)
    yaw = np.where(pre, s * yaw, yaw)
    return t, pos, pitch, yaw


def start_toward(ctrl: FuzzyController, t: np.ndarray, pos_d: np.ndarray
                 ) -> np.ndarray | None:
    """The point the FLC's start shape bends towards (``FuzzyController.reset``): the scored
    target farthest from the axis, or None when ``shape_towards_path`` is off. Single runs and
    batches (``batch_run``) start the same way."""
    if not ctrl.settings.shape_towards_path:
        return None
    scored = pos_d[t >= 0.0]
    return scored[int(np.argmax(np.hypot(scored[:, 0], scored[:, 1])))]


def run_steps(robot: RobotConfig, path: TipPath, lead_in_s: float = 10.0,
               settle_s: float = 5.0) -> int:
    """Plant steps of one run (what a progress bar counts)."""
    dt = robot.controller.period_s
    return int(round((lead_in_s + settle_s) / dt)) + int(round(path.duration_s / dt))


def run_path_following(
    robot: RobotConfig, path: TipPath, controller: str = "flc", seed: int = 0,
    disturbance: Disturbance | None = None, backend: str = "numpy",
    lead_in_s: float = 10.0, settle_s: float = 5.0, rules: str = str(DEFAULT_RULES),
    ctrl: FuzzyController | PccController | None = None,
    progress: Callable[[int], Any] | None = None,
) -> RunResult:
    """Run one controller along ``path`` on the simulated plant; see the module docstring.
    ``progress(n)`` is told every few dozen periods how many were simulated (a progress bar)."""
    from fuzzydsl.control.shape import category
    from fuzzydsl.experiments.progress import STEP_PACKET
    from fuzzydsl.sim import Plant

    ctrl = ctrl if ctrl is not None else make_controller(controller, robot, backend, rules)
    t, pos_d, pitch_d, yaw_d = targets(robot, path, lead_in_s, settle_s)
    t0 = float(t[0])  # plant time = path time - t0
    plant = Plant(robot, batch=1, seed=seed)
    if disturbance is not None:
        on = disturbance.onset_s - t0  # plant time starts at the lead-in
        plant.schedule_tip_load([(disturbance.mass_kg, on, on + disturbance.duration_s)])
    meas, state = plant.reset()
    if isinstance(ctrl, PccController):
        first = int(np.searchsorted(t, 0.0))
        cstate, motor = ctrl.reset(1, Target(pos_d[first], pitch_d[first], yaw_d[first]))
        ctrl.plan(cstate.q_pref[0], pos_d, pitch_d, yaw_d)  # the model-based IK, beforehand
    else:
        cstate, motor = ctrl.reset(1, start_toward(ctrl, t, pos_d))
    n = len(t)
    # NaN where the run stopped early (a diverged plant)
    actual = np.full((n, 3), np.nan)
    measured = np.full((n, 3), np.nan)
    pitch = np.full(n, np.nan)
    yaw = np.full(n, np.nan)
    cats: list[str] = []
    stopped: float | None = None

    def record(j: int) -> None:
        actual[j] = state.tip_position_mm[0]
        measured[j] = meas.tip_position_mm[0]
        pitch[j] = state.pitch_deg[0]
        yaw[j] = state.yaw_deg[0]
        if isinstance(ctrl, FuzzyController):
            v = cstate.ideal_mm[0, 1]
            try:
                cats.append(category(float(v[0]), float(v[1])))
            except ValueError:
                cats.append("-")

    record(0)
    start = time.perf_counter()
    # period i: the controller reads the pose at t[i] and the target of t[i]; the plant
    # settles at t[i + 1], where the pose is compared with the target of t[i + 1]
    pcc = isinstance(ctrl, PccController)  # only the PCC baseline sees the section markers
    for i in range(n - 1):
        fb = Feedback(meas.tip_position_mm, meas.pitch_deg, meas.yaw_deg,
                      meas.markers_mm if pcc else None)
        cstate, motor = ctrl.step(cstate, fb, Target(pos_d[i], pitch_d[i], yaw_d[i]))
        meas, state = plant.step(motor[0], float(t[i + 1] - t0))
        record(i + 1)
        if progress is not None and (i + 1) % STEP_PACKET == 0:
            progress(STEP_PACKET)
        if not np.all(np.isfinite(actual[i + 1])):
            # the plant diverged (e.g. a rod solve that did not converge): nothing more to
            # simulate; the rest of the run stays NaN and the metrics say diverged
            stopped = float(t[i + 1])
            if cats:
                cats.extend(["-"] * (n - len(cats)))
            if progress is not None:
                progress(n - 2 - i + (i + 1) % STEP_PACKET)
            break
    else:
        if progress is not None and (n - 1) % STEP_PACKET:
            progress((n - 1) % STEP_PACKET)
    wall = time.perf_counter() - start
    err = np.linalg.norm(actual - pos_d, axis=-1)
    res = RunResult(ctrl.name, path.name, t, pos_d, actual, measured, err, pitch, yaw,
                    pitch_d, yaw_d, cats, disturbance, wall, stopped_s=stopped)
    res.metrics = metrics(res)
    return res


def metrics(res: RunResult) -> dict[str, Any]:
    """The JSON metrics of a run (see the module docstring)."""
    on = res.t_s >= 0.0
    err = res.error_mm[on]
    finite = bool(np.all(np.isfinite(res.actual_mm)))
    ep = res.pitch_deg[on] - res.desired_pitch_deg[on]
    ey = res.yaw_deg[on] - res.desired_yaw_deg[on]
    out: dict[str, Any] = {
        "rmse_mm": float(np.sqrt(np.mean(err ** 2))) if finite else None,
        "max_error_mm": float(err.max()) if finite else None,
        "orientation_rmse_deg": float(np.sqrt(np.mean(ep ** 2 + ey ** 2))) if finite else None,
        "pitch_rmse_deg": float(np.sqrt(np.mean(ep ** 2))) if finite else None,
        "yaw_rmse_deg": float(np.sqrt(np.mean(ey ** 2))) if finite else None,
        "diverged": (not finite) or bool(err.max() > DIVERGED_MM),
        "steps": int(len(res.t_s)),
        "stopped_at_s": res.stopped_s,
        "scored_steps": int(on.sum()),
        "wall_time_s": res.wall_s,
    }
    if res.categories:
        seen = list(dict.fromkeys(c for c, o in zip(res.categories, on, strict=True) if o))
        out["shape_categories"] = seen
    d = res.disturbance
    if d is not None and finite:
        after = res.t_s >= d.onset_s
        off = d.onset_s + d.duration_s
        out["peak_error_mm"] = float(res.error_mm[after & on].max())
        out["recovery_s"] = _recovery(res.t_s, res.error_mm, d.onset_s, math.inf)
        out["recovery_loaded_s"] = _recovery(res.t_s, res.error_mm, d.onset_s, off)
        out["recovery_unloaded_s"] = _recovery(res.t_s, res.error_mm, off, math.inf)
        out["disturbance"] = d.label
    return out


def _recovery(t: np.ndarray, err: np.ndarray, start: float, end: float) -> float | None:
    """Time from ``start`` until ``err`` stays below RECOVERED_MM within ``[start, end)``
    (None: it is still above at the window's last sample)."""
    win = (t >= start) & (t < end)
    if not win.any():
        return None
    tw, ew = t[win], err[win]
    bad = np.nonzero(ew >= RECOVERED_MM)[0]
    if len(bad) == 0:
        return 0.0
    last = bad[-1]
    if last == len(ew) - 1:
        return None
    return float(tw[last + 1] - start)


def result_json(res: RunResult, robot: RobotConfig, overrides: list[str], seed: int,
                backend: str) -> dict[str, Any]:
    """A JSON-able summary of a run."""
    return {
        "robot": robot.name,
        "robot_file": robot.source,
        "overrides": list(overrides),
        "path": res.path,
        "controller": res.controller,
        "backend": backend if res.controller == "flc" else None,
        "seed": seed,
        "period_s": robot.controller.period_s,
        **res.metrics,
    }


# ----------------------------------------------------------------- command line
HELP = "follow a path with the FLC or the PCC baseline (Section IV.A-B, Figs. 11-12)"


def add_run_arguments(parser: Any) -> None:
    """Options of how the controller runs (``--backend``, ``--rules``, ``--lead-in``,
    ``--settle``), shared by the experiments that follow a path."""
    parser.add_argument("--backend", default="numpy", choices=("numpy", "c"),
                        help="how the FLC's fuzzy system runs (default numpy)")
    parser.add_argument("--rules", default=str(DEFAULT_RULES), metavar="FILE.fz",
                        help="the controller's rules (default rules/cr3/flc.fz)")
    parser.add_argument("--lead-in", type=float, default=10.0, metavar="S",
                        help="seconds to move from the straight pose to the path (default 10)")
    parser.add_argument("--settle", type=float, default=5.0, metavar="S",
                        help="seconds to hold the path's first point (default 5)")


def add_arguments(parser: Any) -> None:
    """Options of ``fuzzydsl experiment path-following`` (the common ones are added already)."""
    parser.add_argument("--path", default="circle", metavar="circle|dual-loop|FILE.csv",
                        help="built-in path or a CSV with columns t,x,y,z,pitch,yaw "
                             "(default circle)")
    parser.add_argument("--controller", default="flc", choices=CONTROLLERS,
                        help="the fuzzy controller or the PCC baseline (default flc)")
    parser.add_argument("--disturbance", metavar="MASS@T:D",
                        help="hang a mass at the tip from path time T for D seconds, "
                             "e.g. 100g@20:10")
    add_run_arguments(parser)


def run(args: Any) -> int:
    """``fuzzydsl experiment path-following``: run, print the metrics, write JSON / PNG."""
    from fuzzydsl.cli.experiment import robot_from_args, write_json
    from fuzzydsl.experiments.paths import get_path

    robot = robot_from_args(args)
    path = get_path(args.path)
    dist = parse_disturbance(args.disturbance) if args.disturbance else None
    if args.lead_in < 0 or args.settle < 0:
        raise FzError("--lead-in and --settle must be >= 0", Span("--lead-in"))
    res = run_path_following(robot, path, args.controller, args.seed, dist, args.backend,
                             args.lead_in, args.settle, args.rules)
    data = result_json(res, robot, args.overrides, args.seed, args.backend)
    data["path_description"] = path.description
    print(format_summary(data))
    write_json(args.json, data)
    if args.plot:
        from fuzzydsl.experiments.figures import run_figure

        run_figure(res, args.plot)
    return 0


def format_summary(data: dict[str, Any]) -> str:
    """A few lines for the terminal."""
    lines = [f"{data['controller'].upper()} on {data['path']}: "
             f"RMSE {data['rmse_mm']:.3f} mm, max {data['max_error_mm']:.3f} mm, "
             f"orientation RMSE {data['orientation_rmse_deg']:.3f} deg"
             if data["rmse_mm"] is not None else
             f"{data['controller'].upper()} on {data['path']}: diverged (non-finite pose"
             + (f" at t = {data['stopped_at_s']:.2f} s: the plant's solve failed, the run "
                "stopped there)" if data.get("stopped_at_s") is not None else ")")]
    if "disturbance" in data:
        rec = data["recovery_s"]
        lines.append(f"  disturbance {data['disturbance']}: peak {data['peak_error_mm']:.3f} mm, "
                     f"recovery {'never' if rec is None else f'{rec:.2f} s'}")
    lines.append(f"  diverged: {str(data['diverged']).lower()}, {data['steps']} steps in "
                 f"{data['wall_time_s']:.2f} s")
    return "\n".join(lines)
