"""``fuzzydsl experiment path-suite``: the controllers across the workspace.

Runs the FLC and the PCC baseline on the plant the robot YAML (and ``--set``) describes, over

* ``circle`` and ``dual-loop`` (the paper's Fig. 11 paths, constant height),
* ``helix`` (z moving: 10 mm radius, 4 mm down in two turns),
* ``steps`` (point-to-point 5 mm steps along X, Y and Z: settling time to < 0.3 mm,
  steady-state error, overshoot along the step: JSON ``step_response``),
* ``random-S`` for ``--random N`` seeds: minimum-jerk paths between waypoints drawn inside the
  reachable upright workspace (:mod:`fuzzydsl.experiments.workspace`; within ``--max-rho`` of
  the axis, default 25 mm) at up to ``--max-speed`` (default 3 mm/s),
* any ``--path FILE.csv`` (repeatable); a CSV path is checked against the workspace before the
  run and the samples outside it are reported (index, time, by how much), never clipped.

The plant is built by the same path as every experiment (``run_path_following``), so a
``--set plant.model=...`` the robot schema accepts applies here too. Output: one table, one
figure (``--plot``: top view, height and error over time per path), JSON (``--json``) with one
entry per path holding the metrics of each controller (and the step metrics / workspace check).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzydsl.errors import FzError, Span
from fuzzydsl.experiments import progress as prog
from fuzzydsl.experiments.path_following import (
    DEFAULT_RULES,
    RunResult,
    result_json,
    run_path_following,
    run_steps,
)
from fuzzydsl.experiments.paths import TipPath
from fuzzydsl.robot.config import RobotConfig

HELP = "FLC and PCC on circle, dual loop, helix, steps and random in-workspace paths"
#: The step metrics' threshold: settled once the error stays below this (mm).
SETTLED_MM = 0.3
#: The steady-state error is the mean error over the last part of each hold (s).
STEADY_WINDOW_S = 1.0
SUITE: tuple[str, ...] = ("circle", "dual-loop", "helix", "steps")


def step_metrics(res: RunResult, jumps: np.ndarray) -> list[dict[str, Any]]:
    """Per step of a :func:`~fuzzydsl.experiments.paths.steps` run: size, settling time (until
    the true tip error stays < :data:`SETTLED_MM`; None if it never does within the hold),
    steady-state error (mean over the last :data:`STEADY_WINDOW_S` of the hold) and overshoot
    (how far the tip goes beyond the new target along the step direction, >= 0)."""
    t = res.t_s
    out = []
    ends = np.append(jumps[1:], t[-1] + 1e-9)
    for ts, te in zip(jumps, ends, strict=True):
        win = (t > ts + 1e-6) & (t < te)
        if not win.any():
            continue
        target = res.desired_mm[win][-1]
        before = res.desired_mm[np.searchsorted(t, ts) - 1]
        size = float(np.linalg.norm(target - before))
        direction = (target - before) / size if size > 0 else np.zeros(3)
        tw = t[win]
        err = np.linalg.norm(res.actual_mm[win] - target, axis=1)
        bad = np.flatnonzero(err >= SETTLED_MM)
        if len(bad) == 0:
            settle: float | None = 0.0
        elif bad[-1] == len(err) - 1:
            settle = None
        else:
            settle = float(tw[bad[-1] + 1] - ts)
        steady = err[tw >= tw[-1] - STEADY_WINDOW_S]
        over = float(max(0.0, ((res.actual_mm[win] - target) @ direction).max()))
        out.append({"t_s": float(ts), "size_mm": size,
                    "direction": [float(x) for x in direction],
                    "settling_time_s": settle, "steady_state_error_mm": float(steady.mean()),
                    "overshoot_mm": over})
    return out


def build_paths(robot: RobotConfig, n_random: int, seed: int, max_rho: float | None,
                max_speed: float, csv: list[str], say: Any,
                builtin: tuple[str, ...] = SUITE) -> list[tuple[TipPath, Any]]:
    """The suite's paths, each with its workspace check (None for the built-in ones)."""
    from fuzzydsl.experiments import paths as P
    from fuzzydsl.experiments.workspace import check_path, format_check, upright_workspace

    ws = upright_workspace(robot)
    out: list[tuple[TipPath, Any]] = []
    for name in builtin:
        p = P.get_path(name)
        out.append((p, check_path(ws, p.position_mm, p.t_s, p.pitch_deg, p.yaw_deg)))
    for k in range(n_random):
        p = P.random_waypoints(robot, seed + k, max_speed_mm_s=max_speed, workspace=ws,
                               max_rho_mm=max_rho)
        out.append((p, check_path(ws, p.position_mm, p.t_s)))
    for f in csv:
        p = P.load_csv(f)
        rep = check_path(ws, p.position_mm, p.t_s, p.pitch_deg, p.yaw_deg)
        out.append((p, rep))
    for p, rep in out:
        say(format_check(p.name, rep))
    return out


def run_suite(robot: RobotConfig, overrides: list[str], seed: int = 0, n_random: int = 2,
              max_rho: float | None = 25.0, max_speed: float = 3.0, csv: list[str] = (),
              controllers: tuple[str, ...] = ("flc", "pcc"), backend: str = "numpy",
              rules: str = str(DEFAULT_RULES), say: Any = None,
              builtin: tuple[str, ...] = SUITE, progress: prog.Progress | None = None,
              ) -> tuple[dict[str, Any], list[list[RunResult]]]:
    """Every path with every controller; returns the JSON data and the runs (per path).
    ``progress``: a bar over every plant step (it then takes ``say``'s messages too)."""
    from fuzzydsl.control.flc import FuzzyController, load_evaluator
    from fuzzydsl.experiments.paths import step_times

    say = progress.note if progress is not None else (say or (lambda _m: None))
    evaluator = load_evaluator(rules, backend)
    entries: list[dict[str, Any]] = []
    runs: list[list[RunResult]] = []
    planned = build_paths(robot, n_random, seed, max_rho, max_speed, list(csv), say, builtin)
    if progress is not None:
        progress.set_total(len(controllers) * sum(run_steps(robot, p) for p, _ in planned))
    for path, check in planned:
        entry: dict[str, Any] = {"path": path.name, "description": path.description,
                                 "duration_s": path.duration_s, "workspace": check,
                                 "controllers": {}}
        per: list[RunResult] = []
        for name in controllers:
            if progress is not None:
                progress.run(f"{path.name} / {name}")
            else:
                say(f"  running {path.name} / {name} ...")
            ctrl = FuzzyController(robot, evaluator=evaluator) if name == "flc" else None
            res = run_path_following(robot, path, name, seed, None, backend, ctrl=ctrl,
                                     progress=progress.steps if progress else None)
            data = result_json(res, robot, overrides, seed, backend)
            if path.name == "steps":
                data["step_response"] = step_metrics(res, step_times(path))
            entry["controllers"][name] = data
            per.append(res)
        entries.append(entry)
        runs.append(per)
    return {"robot": robot.name, "robot_file": robot.source, "overrides": list(overrides),
            "seed": seed, "paths": entries}, runs


def _mm(x: float | None) -> str:
    return "  diverged" if x is None else f"{x:10.3f}"


def format_table(data: dict[str, Any]) -> str:
    """The suite's table: RMSE / max error per path and controller, then the step metrics."""
    ctrls = list(data["paths"][0]["controllers"]) if data["paths"] else []
    head = f"{'path':<14}" + "".join(f"{c.upper() + ' RMSE':>11}{c.upper() + ' max':>10}"
                                      for c in ctrls) + "  (mm, true tip vs desired)"
    lines = [head]
    for e in data["paths"]:
        row = f"{e['path']:<14}"
        for c in ctrls:
            m = e["controllers"][c]
            row += f"{_mm(m['rmse_mm']):>11}{_mm(m['max_error_mm']):>10}"
        if e["workspace"]["outside"]:
            row += f"   ({e['workspace']['outside']} samples outside the workspace)"
        lines.append(row)
    for e in data["paths"]:
        for c in ctrls:
            for s in e["controllers"][c].get("step_response", []):
                st = s["settling_time_s"]
                lines.append(f"  step {c.upper()} t={s['t_s']:5.1f} s {s['size_mm']:.1f} mm: "
                             f"settled (<{SETTLED_MM:g} mm) "
                             f"{'never' if st is None else f'{st:.2f} s'}, steady-state "
                             f"{s['steady_state_error_mm']:.3f} mm, overshoot "
                             f"{s['overshoot_mm']:.3f} mm")
    return "\n".join(lines)


def figure(data: dict[str, Any], runs: list[list[RunResult]], out: str) -> None:
    """Per path (rows): top view, height over time, error over time; desired, FLC, PCC."""
    from fuzzydsl.experiments.figures import COLOURS, _plt, _save

    plt = _plt()
    n = len(runs)
    fig, axes = plt.subplots(n, 3, figsize=(13, 2.9 * n), squeeze=False)
    for row, per in zip(axes, runs, strict=True):
        on = per[0].t_s >= 0
        d = per[0].desired_mm[on]
        t = per[0].t_s[on]
        row[0].plot(d[:, 0], d[:, 1], "--", color=COLOURS["desired"], lw=1.0, label="desired")
        row[1].plot(t, d[:, 2], "--", color=COLOURS["desired"], lw=1.0)
        for res in per:
            a = res.actual_mm[on]
            c = COLOURS.get(res.controller)
            rm = res.metrics["rmse_mm"]
            label = f"{res.controller.upper()} {rm:.3f} mm" if rm is not None else "diverged"
            row[0].plot(a[:, 0], a[:, 1], color=c, lw=0.7, label=label)
            row[1].plot(t, a[:, 2], color=c, lw=0.7)
            row[2].plot(t, res.error_mm[on], color=c, lw=0.7,
                        zorder=3 if res.controller == "flc" else 2)
        row[0].set_aspect("equal", adjustable="datalim")
        row[0].set_title(per[0].path, fontsize=9)
        row[0].legend(fontsize=7)
        row[0].set_xlabel("x (mm)", fontsize=8)
        row[0].set_ylabel("y (mm)", fontsize=8)
        row[1].set_ylabel("z (mm)", fontsize=8)
        row[2].set_ylabel("error (mm)", fontsize=8)
        row[2].set_yscale("log")
        for ax in row[1:]:
            ax.set_xlabel("path time (s)", fontsize=8)
        for ax in row:
            ax.grid(True, lw=0.3)
            ax.tick_params(labelsize=7)
    fig.tight_layout()
    _save(fig, out)


def add_arguments(parser: Any) -> None:
    """Options of ``fuzzydsl experiment path-suite``."""
    parser.add_argument("--paths", default=",".join(SUITE), metavar="LIST",
                        help="built-in paths to run (default %(default)s; '' for none)")
    parser.add_argument("--random", type=int, default=2, metavar="N",
                        help="random in-workspace waypoint paths, seeds SEED..SEED+N-1 "
                             "(default 2)")
    parser.add_argument("--max-rho", type=float, default=25.0, metavar="MM",
                        help="random waypoints within this distance of the axis (default 25; "
                             "0 = the whole upright workspace)")
    parser.add_argument("--max-speed", type=float, default=3.0, metavar="MM/S",
                        help="peak tip speed of the random paths (default 3)")
    parser.add_argument("--path", dest="csv", action="append", default=[], metavar="FILE.csv",
                        help="also run this CSV path (t,x,y,z,pitch,yaw; repeatable)")
    parser.add_argument("--controllers", default="flc,pcc", metavar="LIST",
                        help="comma-separated controllers (default flc,pcc)")
    parser.add_argument("--backend", default="numpy", choices=("numpy", "c"),
                        help="how the FLC's fuzzy system runs (default numpy)")
    parser.add_argument("--rules", default=str(DEFAULT_RULES), metavar="FILE.fz",
                        help="the controller's rules (default rules/cr3/flc.fz)")
    prog.add_argument(parser)


def run(args: Any) -> int:
    """``fuzzydsl experiment path-suite``."""
    from fuzzydsl.cli.experiment import robot_from_args, write_json
    from fuzzydsl.experiments.path_following import CONTROLLERS

    if args.random < 0:
        raise FzError("--random must be >= 0", Span("--random"))
    if not args.max_speed > 0:
        raise FzError("--max-speed must be > 0", Span("--max-speed"))
    if not args.max_rho >= 0:
        raise FzError("--max-rho must be >= 0", Span("--max-rho"))
    ctrls = tuple(c.strip() for c in args.controllers.split(",") if c.strip())
    bad = [c for c in ctrls if c not in CONTROLLERS]
    if bad or not ctrls:
        raise FzError(f"unknown controller(s) {', '.join(bad) or '(none)'}",
                      Span("--controllers"), hint=f"use {','.join(CONTROLLERS)}")
    builtin = tuple(p.strip() for p in args.paths.split(",") if p.strip())
    unknown = [p for p in builtin if p not in SUITE]
    if unknown:
        raise FzError(f"unknown suite path(s) {', '.join(unknown)}", Span("--paths"),
                      hint=f"use some of {','.join(SUITE)}")
    if not builtin and not args.random and not args.csv:
        raise FzError("nothing to run", Span("--paths"),
                      hint="give suite paths, --random N or --path FILE.csv")
    robot = robot_from_args(args)
    with prog.Progress(0, f"path-suite ({robot.plant.model} plant)",
                       not args.no_progress) as bar:
        data, runs = run_suite(
            robot, list(args.overrides), args.seed, args.random, args.max_rho or None,
            args.max_speed, args.csv, ctrls, args.backend, args.rules, builtin=builtin,
            progress=bar)
    print(format_table(data))
    write_json(args.json, data)
    if args.plot:
        figure(data, runs, args.plot)
    return 0
