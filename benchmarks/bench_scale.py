"""Benchmark: full rule tables from 36 to 46,656 rules, fuzzydsl against pyfuzzylite 8.

Each size is a full table over inputs of six triangles (the issue's 15,552-rule system has five
such inputs and one of two), one output of seven triangles, centroid at resolution 101
(:mod:`fuzzydsl.full_tables`). Measured per size, in one run:

* fuzzydsl: load the ``.fz``, compile for NumPy (wall and CPU time: the machine may be
  shared), one row per call (median), 1,000 rows per call;
* C (``--no-c`` to skip): generate the header, ``gcc -O2`` build time of one object with the
  strict flags, time per evaluation on this machine, and ``.text + .data`` of a Cortex-M4F
  object (``arm-none-eabi-gcc -Os``, float) when that compiler is installed;
* pyfuzzylite: load the same system as ``.fll`` (wall and CPU time), and the time per row
  of one batch of ``--fl-rows`` rows (its vectorised path, its fastest per row), only up to
  ``--fl-max-rules`` rules (it is slow for big tables: the bound keeps the run to a few
  minutes); the largest difference from our outputs is printed.

Prints the figures, the ratios to pyfuzzylite, and draws the curves (``--plot PATH``). Asserts
nothing. ``python benchmarks/bench_scale.py [--max-rules N] [--fl-max-rules N] [--fl-rows N]``
"""

from __future__ import annotations

import argparse
import math
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
from _timing import best_time

import fuzzydsl
from fuzzydsl.backends.c.render import render_header
from fuzzydsl.full_tables import full_table_fll, full_table_fz

SIZES: tuple[tuple[int, ...], ...] = (
    (6, 6), (6, 6, 6), (6, 6, 6, 6), (6, 6, 6, 6, 6), (6, 6, 6, 6, 6, 2), (6,) * 6)
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion"]
ARM = ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-Os",
       "-ffunction-sections", "-fdata-sections"]

_DRIVER = r"""
#define FULL_TABLE_API
#include "h.h"
#include <stdio.h>
#include <time.h>
int main(void) {
    enum { N = 2048, NIN = FULL_TABLE_N_INPUTS };
    static full_table_real in[N][NIN]; static full_table_real out[N];
    unsigned s = 12345u; int i, k, r; double acc = 0.0, best = 1e30;
    struct timespec a, b;
    for (i = 0; i < N; ++i) for (k = 0; k < NIN; ++k) {
        s = s * 1103515245u + 12345u;
        in[i][k] = (full_table_real)((double)(s >> 8) / 16777216.0 * 2.2 - 1.1);
    }
    for (r = 0; r < 5; ++r) {
        clock_gettime(CLOCK_MONOTONIC, &a);
        for (i = 0; i < N; ++i) { full_table_eval(in[i], &out[i]); acc += (double)out[i]; }
        clock_gettime(CLOCK_MONOTONIC, &b);
        double t = (double)(b.tv_sec - a.tv_sec) * 1e9 + (double)(b.tv_nsec - a.tv_nsec);
        if (t < best) best = t;
    }
    printf("%.6f %g\n", best / 1e3 / N, acc);
    return 0;
}
"""


def _c_figures(system: fuzzydsl.ir.System, tmp: Path) -> dict[str, float]:
    out: dict[str, float] = {}
    t = time.perf_counter()
    header = render_header(system, prefix="full_table")
    out["c_gen"] = time.perf_counter() - t
    (tmp / "h.h").write_text(header)
    (tmp / "obj.c").write_text('#define FULL_TABLE_API\n#include "h.h"\n')
    t = time.perf_counter()
    subprocess.run(["gcc", *STRICT, "-O2", "-c", "obj.c", "-o", "obj.o"], cwd=tmp, check=True)
    out["c_build"] = time.perf_counter() - t
    (tmp / "drv.c").write_text(_DRIVER)
    subprocess.run(["gcc", "-O2", "drv.c", "-o", "drv", "-lm"], cwd=tmp, check=True)
    run = subprocess.run(["./drv"], cwd=tmp, check=True, capture_output=True, text=True)
    out["c_eval_us"] = float(run.stdout.split()[0])
    if shutil.which("arm-none-eabi-gcc") and shutil.which("arm-none-eabi-size"):
        (tmp / "hf.h").write_text(render_header(system, real="float", prefix="full_table"))
        (tmp / "objf.c").write_text('#define FULL_TABLE_API\n#include "hf.h"\n')
        subprocess.run(["arm-none-eabi-gcc", *STRICT, "-Wdouble-promotion", *ARM, "-c",
                        "objf.c", "-o", "objf.o"], cwd=tmp, check=True)
        size = subprocess.run(["arm-none-eabi-size", "objf.o"], cwd=tmp, check=True,
                              capture_output=True, text=True).stdout.splitlines()[1].split()
        out["m4_bytes"] = float(int(size[0]) + int(size[1]))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-rules", type=int, default=46_656)
    ap.add_argument("--fl-max-rules", type=int, default=15_552,
                    help="measure pyfuzzylite up to this many rules")
    ap.add_argument("--fl-rows", type=int, default=100,
                    help="rows of the pyfuzzylite measurement (one batch)")
    ap.add_argument("--no-c", action="store_true", help="skip the C figures")
    ap.add_argument("--plot", default="out/bench_scale.png", help="where to draw the curves")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    try:
        import fuzzylite as fl
    except ImportError:  # pragma: no cover - pyfuzzylite is a dev dependency
        fl = None
        print("pyfuzzylite not installed: its columns are left empty", file=sys.stderr)
    c_ok = not args.no_c and shutil.which("gcc") is not None
    fuzzydsl.parse(full_table_fz((2,)))  # the grammar is built once, on first use
    rng = np.random.default_rng(0)
    rows = []
    print(f"{'rules':>6s} | {'load s':>7s} {'compile s':>9s} {'cpu s':>6s} {'1 row ms':>8s} "
          f"{'1k rows ms':>10s} | {'fl load s':>9s} {'fl cpu s':>8s} {'fl row ms':>9s} "
          f"{'x load':>7s} {'x cpu':>6s} {'x row':>7s} {'diff':>7s}"
          f" | {'C gen s':>7s} {'gcc s':>6s} {'C us':>6s} {'M4 KB':>6s}")
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        for sizes in SIZES:
            n_rules = math.prod(sizes)
            if n_rules > args.max_rules:
                continue
            fz, fll_path = tmp / "t.fz", tmp / "t.fll"
            fz.write_text(full_table_fz(sizes))
            fll_path.write_text(full_table_fll(sizes))
            r: dict[str, float] = {"rules": n_rules}
            t, c = time.perf_counter(), time.process_time()
            system = fuzzydsl.load(str(fz))
            r["load"] = time.perf_counter() - t
            t = time.perf_counter()
            ev = fuzzydsl.compile(system)
            r["compile"] = time.perf_counter() - t
            r["cpu"] = time.process_time() - c  # load + compile, CPU time
            X = rng.uniform(-1.0, 1.0, (1000, len(sizes)))
            ev(X[:1])
            singles = []
            for k in range(200):
                t = time.perf_counter()
                ev(X[k % 1000])
                singles.append(time.perf_counter() - t)
            r["row_ms"] = statistics.median(singles) * 1e3
            r["k_ms"] = best_time(lambda ev=ev, X=X: ev(X), 3) * 1e3
            if fl is not None and n_rules <= args.fl_max_rules:
                t, c = time.perf_counter(), time.process_time()
                engine = fl.FllImporter().from_file(str(fll_path))
                r["fl_load"] = time.perf_counter() - t
                r["fl_cpu"] = time.process_time() - c
                m = max(1, args.fl_rows)
                t = time.perf_counter()
                engine.input_values = X[:m]  # its vectorised batch: its fastest per row
                engine.process()
                r["fl_row_ms"] = (time.perf_counter() - t) / m * 1e3
                got = np.asarray(engine.output_values, dtype=float).reshape(m, -1)[:, 0]
                r["diff"] = float(np.nanmax(np.abs(got - ev(X[:m])[:, 0])))
            if c_ok:
                r.update(_c_figures(system, tmp))
            rows.append(r)

            def f(key: str, fmt: str, scale: float = 1.0, r: dict = r) -> str:
                return format(r[key] * scale, fmt) if key in r else format("-", fmt[:-3] + "s")
            x_load = (f"{r['fl_load'] / (r['load'] + r['compile']):7.1f}" if "fl_load" in r
                      else f"{'-':>7s}")
            x_cpu = (f"{r['fl_cpu'] / r['cpu']:6.1f}" if "fl_cpu" in r else f"{'-':>6s}")
            x_row = (f"{r['fl_row_ms'] / (r['k_ms'] / 1000):7.0f}" if "fl_row_ms" in r
                     else f"{'-':>7s}")
            print(f"{n_rules:6d} | {f('load', '7.3f')} {f('compile', '9.3f')} {f('cpu', '6.3f')} "
                  f"{f('row_ms', '8.3f')} {f('k_ms', '10.1f')} | {f('fl_load', '9.2f')} "
                  f"{f('fl_cpu', '8.2f')} {f('fl_row_ms', '9.2f')} {x_load} {x_cpu} {x_row} "
                  f"{f('diff', '7.1e')} | "
                  f"{f('c_gen', '7.2f')} {f('c_build', '6.2f')} {f('c_eval_us', '6.2f')} "
                  f"{f('m4_bytes', '6.1f', 1 / 1024)}", flush=True)
    print("x load: pyfuzzylite's load / our load + compile (wall; x cpu: the same in CPU time, "
          "cpu s being our load + compile); x row: its time per row / ours in batches of 1,000")
    if args.plot and rows:
        _plot(rows, Path(args.plot))
    return 0


def _plot(rows: list[dict[str, float]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for key, label in (("load", "fuzzydsl load .fz"), ("compile", "fuzzydsl compile"),
                       ("fl_load", "pyfuzzylite load .fll"), ("c_gen", "C header generation"),
                       ("c_build", "gcc -O2 build")):
        pts = [(r["rules"], r[key]) for r in rows if key in r]
        if pts:
            ax1.loglog(*zip(*pts, strict=True), marker="o", label=label)
    ax1.set(xlabel="rules", ylabel="seconds", title="load and build")
    for key, label, scale in (("row_ms", "fuzzydsl, 1 row per call", 1e3),
                              ("k_ms", "fuzzydsl, per row in 1,000-row calls", 1.0),
                              ("fl_row_ms", "pyfuzzylite, per row", 1e3),
                              ("c_eval_us", "C (x86), per evaluation", 1.0)):
        pts = [(r["rules"], r[key] * scale) for r in rows if key in r]
        if pts:
            ax2.loglog(*zip(*pts, strict=True), marker="o", label=label)
    ax2.set(xlabel="rules", ylabel="microseconds per row", title="evaluation")
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    print(f"curves: {path}")


if __name__ == "__main__":
    sys.exit(main())
