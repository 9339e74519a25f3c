"""Table V of the paper in simulation, with the disturbance test and the robustness check.

``fuzzydsl experiment table-v --robot robots/cr3.yaml --json OUT.json [--plot FIG11.png]
[--fig12 FIG12.png]`` runs, on the plant of the robot YAML (with any ``--set``):

1. circle and dual loop with the FLC and the PCC baseline (Table V, Fig. 11);
2. the dual loop with a tip mass (default ``100g@20:10``) for both controllers (Fig. 12), with
   gravity as the YAML says (the upright robot: the mass mostly compresses it) and again with
   the mass pulling sideways (``plant.gravity_direction=[1, 0, 0]``, e.g. a robot mounted
   horizontally; the plant has no self-weight, so only the tip load feels it);
3. the FLC again on both paths with the plant's cable elasticity (compliance: stiffness
   halved), backlash and hole misalignment doubled, without retuning (the paper's claim of
   robustness to model mismatch; target: RMSE within 2x of nominal).

and prints the results beside the paper's hardware numbers.
"""

from __future__ import annotations

from typing import Any

from fuzzydsl.control.flc import FuzzyController
from fuzzydsl.errors import FzError, Span
from fuzzydsl.experiments import progress as prog
from fuzzydsl.experiments.path_following import (
    DEFAULT_RULES,
    RunResult,
    parse_disturbance,
    result_json,
    run_path_following,
    run_steps,
)
from fuzzydsl.robot.config import RobotConfig

#: Table V of the paper (RMSE, mm, on the hardware).
PAPER_RMSE_MM: dict[tuple[str, str], float] = {
    ("circle", "pcc"): 7.37, ("circle", "flc"): 0.28,
    ("dual-loop", "pcc"): 7.86, ("dual-loop", "flc"): 0.54,
}
PATH_LABELS = {"circle": "Circle", "dual-loop": "Dual loop-shaped path"}
ROBUSTNESS_FACTOR = 2.0
#: The disturbance repeated with the tip mass pulling along +X.
LATERAL = ["plant.gravity_direction=[1.0, 0.0, 0.0]"]
HELP = "Table V (FLC vs PCC RMSE) beside the paper, disturbance and robustness checks"


def mismatch_overrides(robot: RobotConfig, factor: float = ROBUSTNESS_FACTOR) -> list[str]:
    """``--set`` overrides multiplying the plant's elasticity (1 / cable stiffness), backlash
    and hole misalignment by ``factor``."""
    p = robot.plant
    return [f"plant.cable_stiffness_n_per_mm={p.cable_stiffness_n_per_mm / factor!r}",
            f"plant.backlash_mm={p.backlash_mm * factor!r}",
            f"plant.hole_misalignment_deg={p.hole_misalignment_deg * factor!r}"]


def run_table_v(
    robot_file: str, overrides: list[str], seed: int = 0, backend: str = "numpy",
    disturbance: str = "100g@20:10", rules: str = str(DEFAULT_RULES),
    progress: prog.Progress | None = None, seeds: int = 1,
) -> tuple[dict[str, Any], dict[str, list[RunResult]], dict[str, list[RunResult]]]:
    """All runs; returns (JSON data, nominal runs per path, disturbance runs per load case).
    ``progress`` (:class:`~fuzzydsl.experiments.progress.Progress`) is told each run and its
    steps (:func:`total_steps` in all).

    With ``seeds > 1`` the Table V rows are repeated with seeds ``seed .. seed + seeds - 1``
    (sensor noise and hole errors) and their RMSE mean and standard deviation reported; the
    figures, disturbance and robustness runs use ``seed``."""
    import numpy as np

    from fuzzydsl.control.flc import load_evaluator
    from fuzzydsl.experiments.paths import get_path
    from fuzzydsl.robot.config import load_robot

    robot = load_robot(robot_file, overrides)
    dist = parse_disturbance(disturbance)
    say = progress.run if progress is not None else (lambda _msg: None)
    steps = progress.steps if progress is not None else None
    evaluator = load_evaluator(rules, backend)  # compiled once, shared by every FLC run

    def run(rob: RobotConfig, path: Any, ctrl: str, s: int, d: Any = None) -> RunResult:
        c = FuzzyController(rob, evaluator=evaluator) if ctrl == "flc" else None
        return run_path_following(rob, path, ctrl, s, d, backend, ctrl=c, progress=steps)

    data: dict[str, Any] = {"robot_file": robot_file, "overrides": overrides,
                            "plant_model": robot.plant.model, "seed": seed, "seeds": seeds,
                            "backend": backend, "table_v": []}
    nominal: dict[str, list[RunResult]] = {}
    for name in ("circle", "dual-loop"):
        path = get_path(name)
        nominal[name] = []
        for ctrl in ("pcc", "flc"):  # the paper's row order
            say(f"{name} / {ctrl}")
            res = run(robot, path, ctrl, seed)
            nominal[name].append(res)
            row = result_json(res, robot, overrides, seed, backend)
            row["paper_rmse_mm"] = PAPER_RMSE_MM[(name, ctrl)]
            row["path_description"] = path.description
            if seeds > 1:
                values = [res.metrics["rmse_mm"]]
                for extra in range(seed + 1, seed + seeds):
                    say(f"{name} / {ctrl} / seed {extra}")
                    values.append(run(robot, path, ctrl, extra).metrics["rmse_mm"])
                finite = [v for v in values if v is not None]
                row["rmse_mm_seeds"] = values
                row["rmse_mm_mean"] = float(np.mean(finite)) if finite else None
                row["rmse_mm_sd"] = float(np.std(finite, ddof=1)) if len(finite) > 1 else None
            data["table_v"].append(row)
    dual = get_path("dual-loop")
    disturbed: dict[str, list[RunResult]] = {}
    data["disturbance"] = []
    sideways = [*overrides, *LATERAL]
    robot_lat = load_robot(robot_file, sideways)
    for label, rob, over in (("", robot, overrides), (" sideways", robot_lat, sideways)):
        for ctrl in ("pcc", "flc"):
            say(f"dual-loop / {ctrl} / {dist.label}{label}")
            res = run(rob, dual, ctrl, seed, dist)
            entry = result_json(res, rob, over, seed, backend)
            entry["load_direction"] = "sideways" if label else "gravity of the YAML"
            data["disturbance"].append(entry)
            disturbed.setdefault("mass hanging as the YAML's gravity" if not label
                                 else "mass pulling sideways (+X)", []).append(res)
    mism = mismatch_overrides(robot)
    robot_x2 = load_robot(robot_file, [*overrides, *mism])
    data["robustness"] = {"overrides": mism, "runs": []}
    for name, runs in nominal.items():
        say(f"{name} / flc / mismatch x{ROBUSTNESS_FACTOR:g}")
        res = run(robot_x2, get_path(name), "flc", seed)
        nom = next(r for r in runs if r.controller == "flc").metrics["rmse_mm"]
        x2 = res.metrics["rmse_mm"]
        entry = result_json(res, robot_x2, [*overrides, *mism], seed, backend)
        entry["nominal_rmse_mm"] = nom
        entry["ratio"] = (x2 / nom) if (nom and x2 is not None) else None
        entry["within_2x"] = entry["ratio"] is not None and entry["ratio"] <= 2.0
        data["robustness"]["runs"].append(entry)
    return data, nominal, disturbed


def total_steps(robot: RobotConfig, seeds: int = 1) -> int:
    """Plant steps of the whole table-v (for the progress bar): both controllers on both paths
    (``seeds`` times), four disturbance runs and two mismatch runs."""
    from fuzzydsl.experiments.paths import get_path

    circle, dual = (run_steps(robot, get_path(n)) for n in ("circle", "dual-loop"))
    return 2 * seeds * (circle + dual) + 4 * dual + circle + dual


def _s(x: float | None) -> str:
    return "never" if x is None else f"{x:.2f} s"


def _mm(x: float | None) -> str:
    return "diverged" if x is None else f"{x:.3f}"


def format_report(data: dict[str, Any]) -> str:
    """Table V beside the paper, then the disturbance and robustness results."""
    multi = data.get("seeds", 1) > 1
    model = f", {data['plant_model']} plant" if data.get("plant_model") else ""
    lines = [f"Table V: RMS of the path tracking (mm{model})",
             f"  {'Path':<34}{'paper (hardware)':>18}{'this (simulation)':>20}"
             + (f"{'mean +- sd over ' + str(data['seeds']) + ' seeds':>30}" if multi else "")]
    for row in data["table_v"]:
        label = f"{PATH_LABELS[row['path']]} ({row['controller'].upper()})"
        extra = ""
        if multi and row.get("rmse_mm_mean") is not None:
            sd = row.get("rmse_mm_sd")
            extra = f"{row['rmse_mm_mean']:>22.3f} +- {sd:.3f}" if sd is not None else ""
        lines.append(f"  {label:<34}{row['paper_rmse_mm']:>18.2f}{_mm(row['rmse_mm']):>20}"
                     + extra)
    lines.append("  orientation RMSE (deg): " + ", ".join(
        f"{r['path']}/{r['controller']} {_mm(r['orientation_rmse_deg'])}"
        for r in data["table_v"]))
    lines.append("  max error (mm): " + ", ".join(
        f"{r['path']}/{r['controller']} {_mm(r['max_error_mm'])}" for r in data["table_v"]))
    if data.get("disturbance"):
        lines.append(f"Disturbance {data['disturbance'][0].get('disturbance', '')} during the "
                     "dual loop (paper: FLC recovers, PCC diverges); recovery = until the "
                     "error stays < 1 mm:")
        for r in data["disturbance"]:
            lines.append(f"  {r['controller'].upper()}, load {r.get('load_direction', '')}: "
                         f"RMSE {_mm(r['rmse_mm'])} mm, peak {_mm(r.get('peak_error_mm'))} mm, "
                         f"recovery {_s(r.get('recovery_s'))} (under the load "
                         f"{_s(r.get('recovery_loaded_s'))}, after its removal "
                         f"{_s(r.get('recovery_unloaded_s'))}), "
                         f"diverged {str(r['diverged']).lower()}")
    rob = data.get("robustness")
    if rob:
        lines.append("Robustness, elasticity/backlash/misalignment x2, FLC not retuned "
                     "(target: within 2x):")
        for r in rob["runs"]:
            ratio = r["ratio"]
            lines.append(f"  {r['path']}: nominal {_mm(r['nominal_rmse_mm'])} mm -> "
                         f"{_mm(r['rmse_mm'])} mm "
                         f"(x{ratio:.2f}, {'within' if r['within_2x'] else 'NOT within'} 2x)"
                         if ratio is not None else f"  {r['path']}: diverged")
    walls = [r["wall_time_s"] for r in data["table_v"]]
    lines.append(f"Wall time per run: {min(walls):.2f}-{max(walls):.2f} s "
                 f"(backend {data['backend']})")
    return "\n".join(lines)


def add_arguments(parser: Any) -> None:
    """Options of ``fuzzydsl experiment table-v``."""
    parser.add_argument("--backend", default="numpy", choices=("numpy", "c"),
                        help="how the FLC's fuzzy system runs (default numpy)")
    parser.add_argument("--disturbance", default="100g@20:10", metavar="MASS@T:D",
                        help="tip mass during the dual loop (default 100g@20:10)")
    parser.add_argument("--rules", default=str(DEFAULT_RULES), metavar="FILE.fz",
                        help="the controller's rules (default rules/cr3/flc.fz)")
    parser.add_argument("--fig12", metavar="OUT.png",
                        help="write the Fig. 12-like disturbance figure")
    parser.add_argument("--seeds", type=int, default=1, metavar="N",
                        help="repeat the Table V rows with N seeds and report mean +- sd "
                             "(default 1)")
    prog.add_argument(parser)


def run(args: Any) -> int:
    """``fuzzydsl experiment table-v``."""
    from fuzzydsl.cli.experiment import robot_from_args, write_json

    if args.seeds < 1:
        raise FzError("--seeds must be at least 1", Span("--seeds"))
    robot = robot_from_args(args)  # bad input is reported before the bar starts
    bar = prog.Progress(total_steps(robot, args.seeds),
                            f"table-v ({robot.plant.model} plant)", not args.no_progress)
    with bar:
        data, nominal, disturbed = run_table_v(
            args.robot, list(args.overrides), args.seed, args.backend, args.disturbance,
            args.rules, progress=bar, seeds=args.seeds)
    print(format_report(data))
    write_json(args.json, data)
    if args.plot or args.fig12:
        from fuzzydsl.experiments import figures

        if args.plot:
            figures.fig11({PATH_LABELS[k]: v for k, v in nominal.items()}, args.plot)
        if args.fig12:
            figures.fig12(disturbed, args.fig12)
    return 0
