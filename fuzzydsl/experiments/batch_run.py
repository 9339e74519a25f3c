"""One chunk of a Monte-Carlo study: robots ``start .. stop - 1`` through the closed loop in one
batch, metrics streamed per step (no trace is kept, except of one robot on request).

Robot ``i`` is the nominal robot with the values it draws from its stream ``(seed, i)``
(:func:`robot_values`), its own hole errors and sensor noise (``Plant(stream_keys=...)``); the
controller is the nominal one (it does not know the sampled values). The phases and metrics
are those of :mod:`fuzzydsl.experiments.path_following` (lead-in, settle, scored path; RMSE of
the true tip against the target, ``diverged`` for a non-finite pose or an error above
``DIVERGED_MM``), computed for every robot of the batch at once.

**Chunk independence.** A robot's numbers are the same whatever chunk it runs in: its streams
are its own, and every row of the batched arithmetic is computed alone, except where a BLAS
matrix product or the evaluator picks a kernel by the number of rows. Each chunk is therefore
padded (repeating its last robot) to a multiple of :data:`PAD_ROWS` rows: the same kernels then
handle every row in every chunk (the tests check it for chunks of 1 to 64 robots and on Dask).
The single-robot pure-Python plant is not used for the same reason.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from fuzzydsl.experiments.paths import TipPath
from fuzzydsl.robot.config import RobotConfig
from fuzzydsl.robot.sampling import SampledParameter, draw, with_values
from fuzzydsl.sim import streams

#: Every chunk is padded to a multiple of this many rows (see the module docstring); 16 is
#: the NumPy evaluator's smallest row count for its batch path and a multiple of every BLAS
#: micro-kernel height.
PAD_ROWS = 16
#: Progress is reported every this many control periods.
PROGRESS_EVERY = 100


@dataclass(frozen=True)
class Study:
    """What every chunk of a study shares (small, picklable: sent once to each worker)."""

    robot: RobotConfig
    parameters: tuple[SampledParameter, ...]
    path: TipPath
    controller: str = "flc"
    seed: int = 0
    rules_text: str | None = None
    backend: str = "numpy"
    lead_in_s: float = 10.0
    settle_s: float = 5.0


@dataclass
class ChunkResult:
    """Per-robot metrics of robots ``start .. start + len(rmse_mm) - 1``."""

    start: int
    rmse_mm: np.ndarray              # (n,) NaN where the pose went non-finite
    max_error_mm: np.ndarray         # (n,)
    orientation_rmse_deg: np.ndarray  # (n,)
    diverged: np.ndarray             # (n,) bool
    values: np.ndarray               # (n, P) sampled values, in the order of the parameters
    hole_error_rms_deg: np.ndarray   # (n,) realised RMS of the 12 hole-angle errors
    steps: int                       # control periods per robot
    wall_s: float
    cpu_s: float                     # CPU time of the process that ran the chunk
    trace: dict[str, np.ndarray] | None = None


def robot_values(study: Study, index: int) -> np.ndarray:
    """The sampled values ``(P,)`` of robot ``index`` (its own stream)."""
    rng = streams.generator(study.seed, index, streams.PARAMETERS)
    return draw(study.parameters, study.robot, rng)


def robot_config(study: Study, values: np.ndarray) -> RobotConfig:
    """The nominal robot with ``values`` set at the parameters' keys."""
    return with_values(study.robot, {p.key: v for p, v in
                                     zip(study.parameters, values, strict=True)})


_EVALUATORS: dict[tuple[str, str], Any] = {}


def _evaluator(text: str, backend: str) -> Any:
    """The compiled rules, once per process (a worker runs many chunks)."""
    key = (text, backend)
    if key not in _EVALUATORS:
        import fuzzydsl

        _EVALUATORS.clear()
        _EVALUATORS[key] = fuzzydsl.compile(fuzzydsl.parse(text, "<rules>"), target=backend)
    return _EVALUATORS[key]


def _controller(study: Study) -> Any:
    from fuzzydsl.control.flc import FuzzyController
    from fuzzydsl.control.pcc import PccController

    if study.controller == "pcc":
        return PccController(study.robot)
    if study.rules_text is None:
        return FuzzyController(study.robot, backend=study.backend)
    return FuzzyController(study.robot, evaluator=_evaluator(study.rules_text, study.backend))


def make_plant(robots: list[RobotConfig], seed: int, keys: list[int]) -> Any:
    """The batched plant of ``robots`` with per-robot streams (the model of ``plant.model``)."""
    if getattr(robots[0].plant, "model", "pcc") == "cosserat":
        from fuzzydsl.sim.cosserat_plant import CosseratPlant

        return CosseratPlant(robots, seed=seed, stream_keys=keys)
    from fuzzydsl.sim import Plant

    return Plant(robots, seed=seed, fast=False, stream_keys=keys)


def run_chunk(study: Study, start: int, stop: int, trace: int | None = None,
              progress: Callable[[int], None] | None = None) -> ChunkResult:
    """Run robots ``start .. stop - 1``; ``trace``: also return that robot's time series
    (``t_s``, ``desired_mm``, ``actual_mm``); ``progress(k)``: called with the number of
    robot-periods done since the last call.

    BLAS runs on one thread here, wherever the chunk runs: a multi-threaded BLAS splits a
    product differently with the thread count, which changes the last bits, and a chunk must
    give the same numbers in this process as on a one-thread Dask worker (measured: the
    dual-loop RMSEs differed in the 14th digit with OpenBLAS on two threads).
    """
    with threadpool_limits(limits=1, user_api="blas"):
        return _run_chunk(study, start, stop, trace, progress)


def _run_chunk(study: Study, start: int, stop: int, trace: int | None,
               progress: Callable[[int], None] | None) -> ChunkResult:
    from fuzzydsl.control.flc import Feedback, Target
    from fuzzydsl.control.pcc import PccController
    from fuzzydsl.experiments.path_following import DIVERGED_MM, start_toward, targets

    t_wall, t_cpu = time.perf_counter(), time.process_time()
    n = stop - start
    if n <= 0:
        raise ValueError("an empty chunk")
    m = -(-n // PAD_ROWS) * PAD_ROWS
    keys = list(range(start, stop)) + [stop - 1] * (m - n)
    values = np.array([robot_values(study, i) for i in range(start, stop)]).reshape(n, -1)
    configs = [robot_config(study, v) for v in values]
    configs += [configs[-1]] * (m - n)
    robot = study.robot
    t, pos_d, pitch_d, yaw_d = targets(robot, study.path, study.lead_in_s, study.settle_s)
    t0 = float(t[0])
    plant = make_plant(configs, study.seed, keys)
    beta_err = np.degrees(plant.params.beta - plant.params.beta_nominal)[:n]
    ctrl = _controller(study)
    pcc = isinstance(ctrl, PccController)
    meas, state = plant.reset()
    if pcc:
        first = int(np.searchsorted(t, 0.0))
        cstate, motor = ctrl.reset(m, Target(pos_d[first], pitch_d[first], yaw_d[first]))
        ctrl.plan(cstate.q_pref[0], pos_d, pitch_d, yaw_d)
    else:
        cstate, motor = ctrl.reset(m, start_toward(ctrl, t, pos_d))
    steps = len(t)
    scored = t >= 0.0
    sumsq = np.zeros(m)
    sumsq_ang = np.zeros(m)
    worst = np.zeros(m)
    finite = np.ones(m, dtype=bool)
    row = None if trace is None else trace - start
    if row is not None and not 0 <= row < n:
        raise ValueError(f"robot {trace} is not in the chunk {start}..{stop - 1}")
    actual = np.empty((steps, 3)) if row is not None else None

    def record(j: int) -> None:
        tip = state.tip_position_mm
        if actual is not None:
            actual[j] = tip[row]
        ok = np.isfinite(tip).all(axis=1)
        finite[:] &= ok
        if scored[j]:
            err = np.sqrt(((tip - pos_d[j]) ** 2).sum(axis=1))
            sumsq[:] += np.where(ok, err * err, 0.0)
            np.fmax(worst, err, out=worst)
            ep = state.pitch_deg - pitch_d[j]
            ey = state.yaw_deg - yaw_d[j]
            sumsq_ang[:] += np.where(ok, ep * ep + ey * ey, 0.0)

    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        record(0)
        done = 0
        for i in range(steps - 1):
            fb = Feedback(meas.tip_position_mm, meas.pitch_deg, meas.yaw_deg,
                          meas.markers_mm if pcc else None)
            cstate, motor = ctrl.step(cstate, fb, Target(pos_d[i], pitch_d[i], yaw_d[i]))
            meas, state = plant.step(motor, float(t[i + 1] - t0))
            record(i + 1)
            if progress is not None and (i + 1) % PROGRESS_EVERY == 0:
                progress((i + 1 - done) * n)
                done = i + 1
        if progress is not None:
            progress((steps - done) * n)
    count = int(scored.sum())
    rmse = np.where(finite, np.sqrt(sumsq / count), np.nan)[:n]
    diverged = (~finite | (worst > DIVERGED_MM))[:n]
    tr = None
    if actual is not None:
        tr = {"t_s": t, "desired_mm": pos_d, "actual_mm": actual}
    return ChunkResult(
        start=start, rmse_mm=rmse, max_error_mm=np.where(finite, worst, np.nan)[:n],
        orientation_rmse_deg=np.where(finite, np.sqrt(sumsq_ang / count), np.nan)[:n],
        diverged=diverged, values=values,
        hole_error_rms_deg=np.sqrt((beta_err ** 2).mean(axis=1)),
        steps=steps, wall_s=time.perf_counter() - t_wall,
        cpu_s=time.process_time() - t_cpu, trace=tr)
