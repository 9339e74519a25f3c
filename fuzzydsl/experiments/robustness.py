"""Robustness at scale: one controller on N plants sampled from the robot file's documented
ranges (its ``robustness:`` section), batched, in chunks, in this process or on Dask.

``fuzzydsl experiment robustness --robot R --robots N --path P [--controller flc|pcc]
[--seed S] [--chunk K] [--dask local|ADDRESS] [--json O] [--plot O.png]``

Robot ``i`` draws its parameters, hole errors and sensor noise from streams keyed by
``(seed, i)``, so the numbers are the same whatever ``--chunk`` and engine (tests assert it).
Results stream in per chunk: only per-robot scalars are kept; the worst robot (highest RMSE, a
diverged one first) is run once more alone for its time series (the figure).

Reported (JSON): ``rmse_mm`` / ``max_error_mm`` / ``orientation_rmse_deg`` as ``median``,
``p95`` (numpy's linear percentile), ``max`` and ``mean`` over the robots (null when a diverged
robot reaches that rank); ``failure_rate``: the share of robots that diverged or whose RMSE is
above ``failure_rmse_mm`` (the YAML's ``robustness.failure_rmse_mm``, or ``--fail-rmse``);
``per_robot_rmse_mm`` (null = non-finite pose), ``per_robot_max_error_mm``,
``per_robot_diverged`` and ``sampled_parameters`` (name -> values), all in sample order;
``hole_error_rms_deg``: each robot's realised RMS hole error; ``wall_time_s`` of the study
and ``chunk_cpu_time_s``, the CPU time of its chunks summed over the processes that ran them;
``sensitivity``: per parameter the Spearman rank correlation with the RMSE (a diverged robot
ranks highest) and its p-value, and a linear regression of the RMSE on the standardised
parameters (coefficient = mm of RMSE per standard deviation of the parameter; ``r2``), finite
robots only.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from fuzzydsl.errors import FzError, Span
from fuzzydsl.experiments.batch_run import ChunkResult, Study
from fuzzydsl.experiments.paths import TipPath
from fuzzydsl.robot.config import RobotConfig
from fuzzydsl.robot.sampling import current_value

HELP = "Monte-Carlo over plants sampled from the robot's robustness ranges (batched, Dask)"
#: Robots per chunk when ``--chunk`` is not given (in process); on Dask the robots are split
#: into one chunk per worker, at most this many each.
DEFAULT_CHUNK = 1000
#: The realised hole error, a derived column of the sensitivity table.
HOLE_COLUMN = "hole_error_rms_deg"


def plant_model(robot: RobotConfig) -> str:
    """``plant.model`` of the robot (the PCC plant where the schema has no such key)."""
    return str(getattr(robot.plant, "model", "pcc"))


def chunks_for(n: int, chunk: int) -> list[tuple[int, int]]:
    """``[start, stop)`` ranges of at most ``chunk`` robots covering ``0 .. n - 1``."""
    return [(a, min(n, a + chunk)) for a in range(0, n, chunk)]


def default_chunk(n: int, workers: int, distributed: bool) -> int:
    """In process: everything in one batch up to :data:`DEFAULT_CHUNK`; on Dask: one chunk
    per worker up to that size (a step of a batch costs nearly the same for 16 robots as for
    64, so fewer, larger chunks are faster as long as every worker has one)."""
    if not distributed:
        return min(n, DEFAULT_CHUNK)
    return max(1, min(DEFAULT_CHUNK, math.ceil(n / workers)))


def run_robustness(
    robot: RobotConfig, path: TipPath, controller: str = "flc", robots: int = 64,
    seed: int = 0, chunk: int | None = None, engine: Any = None, backend: str = "numpy",
    rules: str | None = None, lead_in_s: float = 10.0, settle_s: float = 5.0,
    failure_rmse_mm: float | None = None, progress: bool = False, worst_trace: bool = True,
) -> tuple[dict[str, Any], ChunkResult | None]:
    """Run the study; returns (JSON data, the worst robot's rerun with its time series)."""
    from fuzzydsl.control.flc import DEFAULT_RULES
    from fuzzydsl.experiments.engines import InProcess

    if robots < 1:
        raise FzError(f"--robots must be at least 1, got {robots}", Span("--robots"))
    if seed < 0:
        raise FzError(f"--seed must be >= 0 for a robustness study, got {seed}", Span("--seed"))
    if chunk is not None and chunk < 1:
        raise FzError(f"--chunk must be at least 1, got {chunk}", Span("--chunk"))
    model = plant_model(robot)
    params = robot.robustness.for_model(model)
    if not params:
        raise FzError(f"the robot file samples no parameter for plant model '{model}'",
                      Span(robot.source), hint="add entries to robustness.parameters")
    rules_text = None
    if controller == "flc":
        rules_path = Path(rules or DEFAULT_RULES)
        import fuzzydsl

        fuzzydsl.load(str(rules_path))  # errors name the file here, not on a worker
        rules_text = rules_path.read_text(encoding="utf-8")
    study = Study(robot, params, path, controller, seed, rules_text, backend, lead_in_s,
                  settle_s)
    engine = engine or InProcess()
    k = chunk or default_chunk(robots, engine.workers, not isinstance(engine, InProcess))
    chunks = chunks_for(robots, k)
    rmse = np.full(robots, np.nan)
    max_err = np.full(robots, np.nan)
    orient = np.full(robots, np.nan)
    diverged = np.zeros(robots, dtype=bool)
    values = np.zeros((robots, len(params)))
    holes = np.zeros(robots)
    steps = 0
    cpu = 0.0
    bar = _bar(robots, path, robot, lead_in_s, settle_s, progress)
    start = time.perf_counter()
    try:
        for res in engine.map(study, chunks, bar.update if bar is not None else None):
            sl = slice(res.start, res.start + len(res.rmse_mm))
            rmse[sl], max_err[sl], orient[sl] = res.rmse_mm, res.max_error_mm, \
                res.orientation_rmse_deg
            diverged[sl], values[sl], holes[sl] = res.diverged, res.values, \
                res.hole_error_rms_deg
            steps = res.steps
            cpu += res.cpu_s
        wall = time.perf_counter() - start
        if bar is not None:
            bar.close()
        bound = robot.robustness.failure_rmse_mm if failure_rmse_mm is None else failure_rmse_mm
        ranked = np.where(diverged | ~np.isfinite(rmse), np.inf, rmse)
        worst = int(np.argmax(ranked))
        again = engine.run_one(study, worst, worst + 1, worst) if worst_trace else None
    finally:
        engine.close()
    failed = diverged | ~(ranked <= bound)
    data: dict[str, Any] = {
        "robot": robot.name,
        "robot_file": robot.source,
        "plant_model": model,
        "path": path.name,
        "path_description": path.description,
        "controller": controller,
        "backend": backend if controller == "flc" else None,
        "seed": seed,
        "robots": robots,
        "chunk": k,
        "chunks": len(chunks),
        "engine": engine.name,
        "failure_rmse_mm": bound,
        "parameters": [_describe(p, robot) for p in params],
        "rmse_mm": distribution(ranked),
        "max_error_mm": distribution(np.where(diverged, np.inf, max_err)),
        "orientation_rmse_deg": distribution(np.where(np.isfinite(orient), orient, np.inf)),
        "failures": int(failed.sum()),
        "failure_rate": float(failed.mean()),
        "diverged": int(diverged.sum()),
        "worst": {"index": worst, "rmse_mm": _num(rmse[worst]),
                  "diverged": bool(diverged[worst]),
                  "parameters": {p.name: float(values[worst, j]) for j, p in enumerate(params)}},
        "sensitivity": sensitivity([p.name for p in params] + [HOLE_COLUMN],
                                   np.column_stack([values, holes]), ranked),
        "steps_per_robot": steps,
        "plant_steps": steps * robots,
        "wall_time_s": wall,
        "chunk_cpu_time_s": cpu,
        "plant_steps_per_s": steps * robots / wall if wall > 0 else None,
        "per_robot_rmse_mm": [_num(x) for x in rmse],
        "per_robot_max_error_mm": [_num(x) for x in max_err],
        "per_robot_diverged": diverged.tolist(),
        "sampled_parameters": {p.name: values[:, j].tolist() for j, p in enumerate(params)},
        HOLE_COLUMN: holes.tolist(),
    }
    if again is not None and not np.array_equal(again.rmse_mm[:1], rmse[worst:worst + 1],
                                                 equal_nan=True):
        raise RuntimeError("the worst robot's rerun differs from its first run")  # pragma: no cover
    return data, again


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _describe(p: Any, robot: RobotConfig) -> dict[str, Any]:
    out = {"name": p.name, "key": p.key, "distribution": p.distribution,
           "range": list(p.range), "nominal": current_value(robot, p.key)}
    if p.distribution == "normal":
        out["sd"] = p.sd
        out["mean"] = out["nominal"] if math.isnan(p.mean) else p.mean
    return out


def distribution(x: np.ndarray) -> dict[str, float | None]:
    """``median``, ``p95``, ``max``, ``mean`` of ``x`` (inf = diverged; a statistic that
    reaches a diverged robot is null)."""
    with np.errstate(invalid="ignore"):
        stats = {"median": np.percentile(x, 50), "p95": np.percentile(x, 95),
                 "max": np.max(x), "mean": np.mean(x)}
    return {k: _num(float(v)) for k, v in stats.items()}


def sensitivity(names: list[str], x: np.ndarray, y: np.ndarray) -> dict[str, Any]:
    """Spearman rank correlation of each column of ``x (n, P)`` with ``y (n,)`` (inf ranks
    highest) and a regression of finite ``y`` on the standardised columns."""
    from scipy import stats

    rows = []
    for j, name in enumerate(names):
        col = x[:, j]
        rho = p_value = None
        if len(y) >= 3 and np.ptp(col) > 0 and np.ptp(stats.rankdata(y)) > 0:
            r = stats.spearmanr(col, y)
            rho, p_value = _num(float(r.statistic)), _num(float(r.pvalue))
        rows.append({"parameter": name, "spearman_rho": rho, "p_value": p_value})
    ok = np.isfinite(y)
    varying = [j for j in range(x.shape[1]) if np.ptp(x[ok, j]) > 0] if ok.any() else []
    reg: dict[str, Any] = {"r2": None, "coefficients_mm_per_sd": {}, "robots": int(ok.sum())}
    if ok.sum() > len(varying) + 1 and varying:
        z = x[np.ix_(ok, varying)]
        z = (z - z.mean(axis=0)) / z.std(axis=0)
        a = np.column_stack([np.ones(len(z)), z])
        coef, *_ = np.linalg.lstsq(a, y[ok], rcond=None)
        resid = y[ok] - a @ coef
        total = ((y[ok] - y[ok].mean()) ** 2).sum()
        reg["r2"] = _num(float(1.0 - (resid ** 2).sum() / total)) if total > 0 else None
        reg["coefficients_mm_per_sd"] = {names[j]: float(c)
                                         for j, c in zip(varying, coef[1:], strict=True)}
    coefs = reg["coefficients_mm_per_sd"]
    for row in rows:
        row["regression_mm_per_sd"] = coefs.get(row["parameter"])
    rows.sort(key=lambda r: -abs(r["spearman_rho"] or 0.0))
    return {"table": rows, "regression": reg}


def _bar(robots: int, path: TipPath, robot: RobotConfig, lead_in_s: float, settle_s: float,
         on: bool) -> Any:
    if not on:
        return None
    from tqdm import tqdm

    from fuzzydsl.experiments.path_following import targets

    steps = len(targets(robot, path, lead_in_s, settle_s)[0])
    # disable=None: no bar when stderr is not a terminal (a log file, a pipe, CI)
    return tqdm(total=robots * steps, unit="plant-step", unit_scale=True, file=sys.stderr,
                mininterval=1.0, desc="robustness", dynamic_ncols=True, disable=None)


# ----------------------------------------------------------------- command line
def add_arguments(parser: Any) -> None:
    """Options of ``fuzzydsl experiment robustness`` (the common ones are added already)."""
    from fuzzydsl.experiments.path_following import CONTROLLERS, add_run_arguments

    parser.add_argument("--robots", type=int, default=64, metavar="N",
                        help="number of sampled plants (default 64)")
    parser.add_argument("--path", default="dual-loop", metavar="circle|dual-loop|FILE.csv",
                        help="built-in path or a CSV t,x,y,z,pitch,yaw (default dual-loop)")
    parser.add_argument("--controller", default="flc", choices=CONTROLLERS,
                        help="the fuzzy controller or the PCC baseline (default flc)")
    parser.add_argument("--chunk", type=int, metavar="K",
                        help="robots per batch (default: all, up to 1000; on Dask one chunk "
                             "per worker); the results do not depend on it")
    parser.add_argument("--dask", metavar="local|ADDRESS",
                        help="run the chunks on Dask: 'local' starts a LocalCluster here, "
                             "tcp://host:8786 uses a running scheduler")
    parser.add_argument("--workers", type=int, metavar="W",
                        help="workers of --dask local (default: one per core)")
    parser.add_argument("--fail-rmse", type=float, metavar="MM",
                        help="RMSE above which a robot fails (default: the YAML's "
                             "robustness.failure_rmse_mm)")
    add_run_arguments(parser)
    parser.add_argument("--no-progress", action="store_true",
                        help="no progress bar on stderr")


def run(args: Any) -> int:
    """``fuzzydsl experiment robustness``: run, print the summary, write JSON / PNG."""
    from fuzzydsl.cli.experiment import robot_from_args, write_json
    from fuzzydsl.experiments.engines import make_engine
    from fuzzydsl.experiments.paths import get_path

    robot = robot_from_args(args)
    path = get_path(args.path)
    if args.lead_in < 0 or args.settle < 0:
        raise FzError("--lead-in and --settle must be >= 0", Span("--lead-in"))
    if args.fail_rmse is not None and not args.fail_rmse > 0:
        raise FzError("--fail-rmse must be positive", Span("--fail-rmse"))
    if args.workers is not None and args.workers < 1:
        raise FzError("--workers must be at least 1", Span("--workers"))
    if args.robots < 1:
        raise FzError(f"--robots must be at least 1, got {args.robots}", Span("--robots"))
    if args.chunk is not None and args.chunk < 1:
        raise FzError(f"--chunk must be at least 1, got {args.chunk}", Span("--chunk"))
    engine = make_engine(args.dask, args.workers)
    data, worst = run_robustness(
        robot, path, args.controller, args.robots, args.seed, args.chunk, engine, args.backend,
        args.rules, args.lead_in, args.settle, args.fail_rmse, not args.no_progress,
        worst_trace=bool(args.plot))
    data["overrides"] = list(args.overrides)
    print(format_summary(data))
    write_json(args.json, data)
    if args.plot and worst is not None:
        from fuzzydsl.experiments.robustness_figure import robustness_figure

        robustness_figure(data, worst, args.plot)
    return 0


def _fmt(x: float | None, unit: str = " mm") -> str:
    return "diverged" if x is None else f"{x:.3f}{unit}"


def format_summary(data: dict[str, Any]) -> str:
    """A few lines for the terminal: the distribution, failures and the sensitivity table."""
    r = data["rmse_mm"]
    lines = [
        f"{data['controller'].upper()} on {data['path']}, {data['robots']} plants "
        f"({data['plant_model']} model, seed {data['seed']}, {data['engine']}, "
        f"chunks of {data['chunk']}):",
        f"  RMSE median {_fmt(r['median'])}, p95 {_fmt(r['p95'])}, max {_fmt(r['max'])}",
        f"  failures {data['failures']}/{data['robots']} ({100 * data['failure_rate']:.1f} %: "
        f"diverged {data['diverged']}, or RMSE > {data['failure_rmse_mm']:g} mm)",
        f"  worst robot #{data['worst']['index']}: RMSE {_fmt(data['worst']['rmse_mm'])}",
        "  sensitivity of the RMSE    Spearman rho   p-value   regression (mm per sd)",
    ]
    for row in data["sensitivity"]["table"]:
        rho, pv, co = row["spearman_rho"], row["p_value"], row["regression_mm_per_sd"]
        lines.append(f"    {row['parameter']:24s} {'-' if rho is None else f'{rho:+.3f}':>10s}"
                     f"   {'-' if pv is None else f'{pv:.2g}':>7s}"
                     f"   {'-' if co is None else f'{co:+.4f}':>10s}")
    r2 = data["sensitivity"]["regression"]["r2"]
    lines.append(f"  regression R^2 {'-' if r2 is None else f'{r2:.3f}'}; "
                 f"{data['plant_steps']:,} plant-steps in {data['wall_time_s']:.1f} s "
                 f"({data['plant_steps_per_s']:,.0f} per s)")
    return "\n".join(lines)
