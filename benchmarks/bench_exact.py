"""The paper's controller with exact defuzzification next to the sampled one (201 points).

Derived, not copied: ``rules/cr3/flc.fz`` with ``resolution="exact"`` on every output
(``fuzzydsl.interop.with_integration``). Prints, for both variants: the largest difference of
the ten outputs on random inputs (fraction of the range), the NumPy backend's CPU time per row
for 1, 100 and 10,000 rows per call, the closed-loop RMSE of the circle and dual-loop paths on
the simulated robot (same noise seeds for both), and their ratio; with several ``--seeds`` the
per-seed ratios and their mean and standard deviation (a difference smaller than the spread
over seeds is noise, not a property of the defuzzification).

Run: ``python benchmarks/bench_exact.py [--paths circle,dual-loop] [--seeds 0,1,2,3,4]
[--plant pcc|cosserat] [--control] [--no-timing]``.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

import fuzzydsl
from fuzzydsl.control.flc import DEFAULT_RULES, FuzzyController
from fuzzydsl.experiments.path_following import metrics, run_path_following
from fuzzydsl.experiments.paths import get_path
from fuzzydsl.interop import with_integration
from fuzzydsl.robot.config import load_robot

REPO_ROBOT = DEFAULT_RULES.parents[2] / "robots" / "cr3.yaml"


def variants(control: bool = False) -> dict[str, fuzzydsl.System]:
    """The sampled and exact controllers; with ``control`` also a 401-point one, whose
    difference from the 201-point one is a change of the same size in the outputs (both
    ~1e-5 of the range) that nobody would call a different controller: the noise floor."""
    sampled = fuzzydsl.load(str(DEFAULT_RULES))
    out = {"sampled (201)": sampled, "exact": with_integration(sampled, "exact")}
    if control:
        out["sampled (401)"] = with_integration(sampled, 401)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--paths", default="circle,dual-loop")
    parser.add_argument("--backend", default="c", choices=("c", "numpy"))
    parser.add_argument("--seeds", default="0", help="plant noise seeds, comma-separated")
    parser.add_argument("--no-timing", action="store_true", help="closed loop only")
    parser.add_argument("--plant", default="pcc", choices=("pcc", "cosserat"))
    parser.add_argument("--control", action="store_true",
                        help="also a 401-point controller against the 201-point one")
    args = parser.parse_args(argv)
    systems = variants(args.control)
    base = systems["sampled (201)"]
    rng = np.random.default_rng(0)
    lo = np.array([v.minimum for v in base.inputs])
    hi = np.array([v.maximum for v in base.inputs])
    X = lo * 0.2 + (hi - lo) * 0.2 * rng.uniform(0, 1, (2000, len(lo)))
    outs = {k: np.asarray(fuzzydsl.compile(s).evaluate(X)) for k, s in systems.items()}
    width = np.array([o.maximum - o.minimum for o in base.outputs])
    for name in systems:
        if name != "sampled (201)":
            diff = np.max(np.abs(outs[name] - outs["sampled (201)"]) / width)
            print(f"outputs: {name} vs sampled (201) differ by at most {diff:.3g} of the range")
    # NumPy backend: one row per call and batches (CPU time per row; a shared machine
    # inflates wall time)
    for name, system in systems.items():
        if args.no_timing:
            break
        ev = fuzzydsl.compile(system, target="numpy")
        cells = []
        for n in (1, 100, 10_000):
            rows = X[:n] if n <= len(X) else np.resize(X, (n, X.shape[1]))
            ev.evaluate(rows)
            reps = max(3, 300 // n)
            t0 = time.process_time()
            for _ in range(reps):
                ev.evaluate(rows)
            cells.append(f"N={n}: {(time.process_time() - t0) / reps / n * 1e6:.1f}")
        print(f"NumPy {name:14s} us/row (CPU) " + ", ".join(cells))
    # the fast PCC plant by default: the comparison is of two defuzzifications, not of plants
    robot = load_robot(str(REPO_ROBOT), [f"plant.model={args.plant}"])
    print(f"plant {args.plant}, backend {args.backend}")
    seeds = [int(x) for x in args.seeds.split(",")]
    evaluators = {k: fuzzydsl.compile(s, target=args.backend) for k, s in systems.items()}
    for spec in args.paths.split(","):
        path = get_path(spec)
        ratios: dict[str, list[float]] = {k: [] for k in systems if k != "sampled (201)"}
        base_rmse = []
        for seed in seeds:
            rmse = {}
            for name in systems:
                ctrl = FuzzyController(robot, evaluator=evaluators[name])
                res = run_path_following(robot, path, seed=seed, ctrl=ctrl)
                rmse[name] = metrics(res)["rmse_mm"]
            b = rmse["sampled (201)"]
            base_rmse.append(b)
            cells = []
            for name, got in ratios.items():
                got.append(rmse[name] / b - 1)
                cells.append(f"{name} {rmse[name]:.4f} mm ({100 * got[-1]:+.2f} %)")
            print(f"{spec:10s} seed {seed}: sampled (201) {b:.4f} mm, " + ", ".join(cells),
                  flush=True)
        if len(seeds) > 1:
            sd = 100 * np.std(base_rmse, ddof=1) / np.mean(base_rmse)
            print(f"{spec:10s} sampled (201) RMSE over seeds: mean {np.mean(base_rmse):.4f} mm,"
                  f" sd {sd:.2f} % of it")
        for name, got in ratios.items():
            r = 100 * np.array(got)
            sd = r.std(ddof=1) if len(r) > 1 else 0.0
            spread = (f" +- {sd:.2f} (sd; standard error of the mean {sd / np.sqrt(len(r)):.2f})"
                      f", range {r.min():+.2f}..{r.max():+.2f}" if len(r) > 1 else "")
            print(f"{spec:10s} {name} vs sampled (201) over {len(r)} seeds: "
                  f"mean {r.mean():+.2f} %{spread}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
