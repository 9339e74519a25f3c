"""Benchmark: the NumPy evaluator against pyfuzzylite 8 on pyfuzzylite's Mamdani examples.

Each example runs at its own resolution, one row per call (a control loop) and in batches of
10,000 rows, on the same random inputs (within range) for both; the two must agree (the largest
difference is printed). Timings are the best of several repeats, measured alternately for the
two engines so that machine load affects both alike. Prints per-example times, ratios and the
median speed-ups; asserts nothing.

    python benchmarks/bench_numpy.py [--calls 200] [--batch 10000] [--repeats 3] [--filter NAME]
"""

from __future__ import annotations

import argparse
import statistics
import warnings
from pathlib import Path

import fuzzylite as fl
import numpy as np
from _timing import best_time

import fuzzydsl


def _diff(a: np.ndarray, b: np.ndarray) -> float:
    same = (np.isnan(a) & np.isnan(b)) | (a == b)
    d = np.where(same, 0.0, np.abs(a - b))
    return float(np.max(np.where(np.isnan(d), np.inf, d))) if d.size else 0.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=200, help="single-row calls per repeat")
    ap.add_argument("--batch", type=int, default=10_000, help="rows per batch")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--filter", default="", help="only examples whose path contains this")
    args = ap.parse_args()
    warnings.simplefilter("ignore")  # pyfuzzylite warns on 0/0 inside its own kernels

    root = Path(fl.__file__).parent / "examples" / "mamdani"
    files = [f for f in sorted(root.rglob("*.fll")) if args.filter in str(f)]
    rng = np.random.default_rng(0)
    print(f"{'example':42s} {'res':>5s} | {'1 row: fl us':>12s} {'ours us':>8s} {'x':>6s} | "
          f"{'batch: fl ms':>12s} {'ours ms':>8s} {'x':>6s} | {'max diff':>8s}")
    single, batch = [], []
    for f in files:
        engine = fl.FllImporter().from_file(f)
        system = fuzzydsl.load(str(f))
        ev = fuzzydsl.compile(system, target="numpy")
        lo = np.array([v.minimum for v in system.inputs])
        hi = np.array([v.maximum for v in system.inputs])
        rows = lo + (hi - lo) * rng.random((args.calls, len(lo)))
        X = lo + (hi - lo) * rng.random((args.batch, len(lo)))
        res = max((o.defuzzifier.resolution or 1000) for o in system.outputs
                  if o.defuzzifier is not None)

        def fl_rows(engine: fl.Engine = engine, rows: np.ndarray = rows) -> list:
            out = []
            for r in rows:
                engine.input_values = r[None, :]
                engine.process()
                out.append(engine.output_values)
            return out

        def our_rows(ev: object = ev, rows: np.ndarray = rows) -> list:
            return [ev.evaluate(r) for r in rows]  # type: ignore[attr-defined]

        def fl_batch(engine: fl.Engine = engine, X: np.ndarray = X) -> np.ndarray:
            engine.restart()
            engine.input_values = X
            engine.process()
            return engine.output_values

        def our_batch(ev: object = ev, X: np.ndarray = X) -> np.ndarray:
            return ev.evaluate(X)  # type: ignore[attr-defined]

        t_fl1 = t_us1 = t_flb = t_usb = np.inf
        for _ in range(args.repeats):  # alternate, so load hits both alike
            t_fl1 = min(t_fl1, best_time(fl_rows, 1))
            t_us1 = min(t_us1, best_time(our_rows, 1))
            t_flb = min(t_flb, best_time(fl_batch, 1))
            t_usb = min(t_usb, best_time(our_batch, 1))
        engine.restart()
        d1 = _diff(np.vstack([np.atleast_2d(y) for y in fl_rows()]), np.vstack(our_rows()))
        db = _diff(np.atleast_2d(fl_batch()).reshape(args.batch, -1), our_batch())
        a, b = t_fl1 / args.calls * 1e6, t_us1 / args.calls * 1e6
        c, d = t_flb * 1e3, t_usb * 1e3
        single.append(a / b)
        batch.append(c / d)
        name = str(f.relative_to(root.parent))
        print(f"{name:42s} {res:5d} | {a:12.1f} {b:8.1f} {a / b:6.1f} | "
              f"{c:12.1f} {d:8.2f} {c / d:6.1f} | {max(d1, db):8.1e}")
    if single:
        print(f"median speed-up: one row per call {statistics.median(single):.1f}x, "
              f"batch of {args.batch} {statistics.median(batch):.1f}x "
              f"({len(single)} examples)")


if __name__ == "__main__":
    main()
