"""Speed of the C backend next to the NumPy backend and pyfuzzylite, on the same engines.

For each engine: ``C native`` is the generated ``PREFIX_eval`` called in a C loop (median
over repeats of ns per call; ``cpu`` is the same measured in thread CPU time, which shared
machines disturb less), ``C ctypes`` one ``evaluate`` of N rows from Python per row, ``NumPy``
and ``pyfuzzylite`` their vectorised evaluation of the same N rows per row. pyfuzzylite uses
fuzzylite's own grid (midpoint), so for MATLAB's ``linspace`` tipper it runs at the same
resolution on the midpoint grid.

Run: ``python benchmarks/bench_c.py [--rows N]``.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

import fuzzydsl
from fuzzydsl.backends.c import render_header
from fuzzydsl.backends.c.build import CEvaluator, find_cc
from fuzzydsl.ir import nodes as ir

REPO = Path(__file__).resolve().parents[1]

HARNESS = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "h.h"
static double now(clockid_t c) { struct timespec t; clock_gettime(c, &t);
                                 return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec; }
static int cmp(const void *a, const void *b) { double x = *(const double *)a,
                                               y = *(const double *)b; return (x > y) - (x < y); }
#include <stdlib.h>
int main(void) {
    enum { ROWS = 1024, REPS = 31 };
    static REAL in[ROWS][NIN];
    REAL out[NOUT];
    double wall[REPS], cpu[REPS], sink = 0.0;
    int r, i, k, inner = INNER;
    unsigned long s = 1u;
    for (i = 0; i < ROWS; ++i) for (k = 0; k < NIN; ++k) {
        s = s * 1103515245u + 12345u;
        in[i][k] = (REAL)(LO[k] + (HI[k] - LO[k]) * (double)((s >> 8) & 0xFFFF) / 65535.0);
    }
    STATE_DECL
    for (r = 0; r < REPS; ++r) {
        double w0 = now(CLOCK_MONOTONIC), c0 = now(CLOCK_THREAD_CPUTIME_ID);
        /* every output goes into the sink: with out[0] alone an inlined PREFIX_eval loses the
           other outputs' code as dead (the 201-point controller timed one output of ten) */
        for (k = 0; k < inner; ++k) for (i = 0; i < ROWS; ++i) {
            int j; CALL; for (j = 0; j < NOUT; ++j) sink += (double)out[j]; }
        wall[r] = (now(CLOCK_MONOTONIC) - w0) / (inner * (double)ROWS) * 1e9;
        cpu[r] = (now(CLOCK_THREAD_CPUTIME_ID) - c0) / (inner * (double)ROWS) * 1e9;
    }
    qsort(wall, REPS, sizeof wall[0], cmp);
    qsort(cpu, REPS, sizeof cpu[0], cmp);
    printf("%.1f %.1f %.1f %g\n", wall[REPS / 2], cpu[REPS / 2], wall[0], sink);
    return 0;
}
"""


def c_native(system: ir.System, real: str = "double") -> tuple[float, float, float]:
    """(median wall ns, median CPU ns, best wall ns) per evaluation of the generated C."""
    header = render_header(system, real=real, prefix="bench")
    lo = ", ".join(repr(float(v.minimum)) for v in system.inputs)
    hi = ", ".join(repr(float(v.maximum)) for v in system.inputs)
    stateful = "bench_state" in header
    defs = {
        "REAL": real, "NIN": str(len(system.inputs)), "NOUT": str(len(system.outputs)),
        "INNER": "8",
        "STATE_DECL": "bench_state st; bench_init(&st);" if stateful else "",
        "CALL": "bench_eval(&st, in[i], out)" if stateful else "bench_eval(in[i], out)",
    }
    src = HARNESS
    for key, val in defs.items():
        src = src.replace(key, val)
    src = src.replace("LO[k]", f"((const double[]){{{lo}}})[k]").replace(
        "HI[k]", f"((const double[]){{{hi}}})[k]")
    with tempfile.TemporaryDirectory() as tmp:
        Path(tmp, "h.h").write_text(header)
        Path(tmp, "b.c").write_text(src)
        subprocess.run([find_cc(), "-std=c99", "-O2", "-fno-math-errno", "b.c", "-o", "b", "-lm"],
                       cwd=tmp, check=True)
        out = subprocess.run(["./b"], cwd=tmp, capture_output=True, text=True, check=True)
    wall, cpu, best, _ = out.stdout.split()
    return float(wall), float(cpu), float(best)


def per_row(fn, rows: int, repeats: int = 7) -> float:
    """Median ns per row of ``fn()`` (which evaluates ``rows`` rows)."""
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) / rows * 1e9


def pyfuzzylite_engine(system: ir.System, resolution: int | None):
    import fuzzylite as fl

    from fuzzydsl.interop import fll, with_integration

    if resolution is not None:  # fuzzylite integrates on the midpoint grid only
        system = with_integration(system, resolution, "midpoint")
        system = replace(system, outputs=tuple(
            replace(o, defuzzifier=replace(o.defuzzifier, grid=None))
            if o.defuzzifier is not None and o.defuzzifier.grid == "exact" else o
            for o in system.outputs))
    engine = fl.FllImporter().from_string(fll.dumps(system))
    for block in engine.rule_blocks:  # fuzzydsl's default activation is fuzzylite's General
        if block.activation is None:
            block.activation = fl.General()
    return engine


def engines() -> list[tuple[str, ir.System, int | None]]:
    ex = Path(__import__("fuzzylite").__file__).resolve().parent / "examples"
    out: list[tuple[str, ir.System, int | None]] = [
        ("tipper.fz (MATLAB, 101 linspace)", fuzzydsl.load(str(REPO / "rules/examples/tipper.fz")),
         101),
    ]
    from fuzzydsl.interop import with_integration

    flc = fuzzydsl.load(str(REPO / "rules/cr3/flc.fz"))
    # the paper's controller as written (201-point centroids) and its exact variant; the
    # pyfuzzylite column runs both at 201 points (fuzzylite has no exact integral)
    out.append(("cr3 flc.fz (201 points)", flc, None))
    out.append(("cr3 flc.fz exact", with_integration(flc, "exact"), 201))
    for rel in ("mamdani/matlab/tipper.fll", "mamdani/matlab/mam22.fll",
                "mamdani/obstacle_avoidance.fll", "mamdani/all_terms.fll",
                "takagi_sugeno/matlab/tippersg.fll", "takagi_sugeno/matlab/sugeno1.fll",
                "tsukamoto/tsukamoto.fll"):
        out.append((rel, fuzzydsl.load(str(ex / rel)), None))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rows", type=int, default=10000)
    parser.add_argument("--only", default="", help="engines whose name contains this")
    args = parser.parse_args(argv)
    n = args.rows
    print(f"{'engine':36s} {'C wall':>8s} {'C cpu':>8s} {'C float':>8s} {'ctypes':>8s} "
          f"{'NumPy':>9s} {'pyfuzzylite':>11s}   (ns per evaluation, median)")
    for name, system, res in engines():
        if args.only not in name:
            continue
        rng = np.random.default_rng(0)
        X = np.column_stack([rng.uniform(v.minimum, v.maximum, n) for v in system.inputs])
        wall, cpu, _ = c_native(system)
        fwall, _, _ = c_native(system, "float")
        cev = CEvaluator(system)
        t_ctypes = per_row(lambda cev=cev, X=X: cev.evaluate(X), n)
        nev = fuzzydsl.compile(system)
        t_numpy = per_row(lambda nev=nev, X=X: nev.evaluate(X), n, repeats=3)
        engine = pyfuzzylite_engine(system, res)

        def fl_run(engine=engine, X=X) -> None:
            engine.input_values = X
            engine.process()

        t_fl = per_row(fl_run, n, repeats=3)
        print(f"{name:36s} {wall:8.0f} {cpu:8.0f} {fwall:8.0f} {t_ctypes:8.0f} {t_numpy:9.0f} "
              f"{t_fl:11.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
