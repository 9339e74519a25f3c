"""Benchmark: how fast ``fuzzydsl watch`` reacts to a save (issue 16's targets: check + lint +
C header within 1 s for the paper's controller, declared properties within 10 s).

Runs the real command (``fuzzydsl watch COPY.fz --c OUT.h --test``) as a subprocess on a
copy of the file, waits for the first build, then saves ``--saves`` edits (a term parameter
nudged back and forth) and measures, for each, the wall time from the write to the line that
reports check+lint+C, and to the line that reports the properties. The reaction includes the
polling delay (``--interval``). Prints every save and the worst and median; asserts nothing.

    python benchmarks/bench_watch.py [FILE] [--saves 5] [--interval 0.2]
"""

from __future__ import annotations

import argparse
import os
import queue
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("file", nargs="?", default=str(ROOT / "rules" / "cr3" / "flc.fz"))
    ap.add_argument("--saves", type=int, default=5)
    ap.add_argument("--interval", type=float, default=0.2)
    args = ap.parse_args()
    src = Path(args.file).read_text()
    edits: list = []
    lines_of: list[str] = []
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / Path(args.file).name
        copy.write_text(src)
        header = Path(tmp) / "out.h"
        cmd = [sys.executable, "-m", "fuzzydsl.cli.main", "watch", str(copy), "--c", str(header),
               "--test", "--interval", str(args.interval)]
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True, cwd=ROOT, bufsize=1)
        lines: queue.Queue[tuple[float, str]] = queue.Queue()

        def reader() -> None:
            assert proc.stdout is not None
            for ln in proc.stdout:
                lines.put((time.perf_counter(), ln.rstrip("\n")))

        threading.Thread(target=reader, daemon=True).start()

        def wait_for(marker: str, timeout: float = 120.0) -> float:
            end = time.perf_counter() + timeout
            while True:
                t, ln = lines.get(timeout=max(end - time.perf_counter(), 0.01))
                if marker in ln:
                    return t

        try:
            t0 = time.perf_counter()
            wait_for("check+lint+C")
            wait_for(" properties, ")
            print(f"first build (cold start, all properties): {time.perf_counter() - t0:.2f} s")
            fast: list[float] = []
            props: list[float] = []
            # edits that change outputs: the first number on the line of the first term of an
            # output (rules and inputs unchanged: the lint cache applies) and of an input
            # (every incompleteness search is redone: the worst case)
            import re

            import fuzzydsl

            system = fuzzydsl.parse(src, str(copy))
            lines_of = src.split("\n")
            edits = []
            targets = (("output term", system.outputs[0]), ("input term", system.inputs[0]))
            for label, var in targets:
                line = var.terms[0].span.line - 1
                m = re.search(r"\((-?[0-9.]+)", lines_of[line])
                assert m is not None, f"no number to edit on line {line + 1}"
                edits.append((label, line, m))
            fast: dict[str, list[float]] = {label: [] for label, _, _ in edits}
            props: list[float] = []
            for k in range(args.saves):
                for label, line, m in edits:
                    time.sleep(0.5)
                    new = repr(float(m.group(1)) + 0.001 * (k + 1))  # a new value each save
                    edited = list(lines_of)
                    edited[line] = lines_of[line][: m.start(1)] + new + lines_of[line][m.end(1):]
                    t_save = time.perf_counter()
                    copy.write_text("\n".join(edited))
                    os.utime(copy, None)
                    t_fast = wait_for("check+lint+C") - t_save
                    t_prop = wait_for(" properties, ") - t_save
                    fast[label].append(t_fast)
                    props.append(t_prop)
                    print(f"save {k + 1} ({label}): check+lint+C reported after {t_fast:.3f} s, "
                          f"properties after {t_prop:.3f} s")
            for label, ts in fast.items():
                print(f"check+lint+C after an {label} edit: median {statistics.median(ts):.3f} s, "
                      f"worst {max(ts):.3f} s (target 1 s)")
            print(f"properties:   median {statistics.median(props):.3f} s, worst "
                  f"{max(props):.3f} s (target 10 s)")
        finally:
            proc.terminate()
            proc.wait(timeout=10)
        cpu_times(copy, edits, lines_of, args.saves)
    return 0


def cpu_times(copy: Path, edits: list, lines_of: list[str], saves: int) -> None:
    """The same edits rebuilt in this process, timed in CPU seconds of this process: what a
    save costs on an idle core, independent of the machine's load."""
    import io

    from fuzzydsl.watch import Watcher

    copy.write_text("\n".join(lines_of))
    w = Watcher([str(copy)], test=True, out=io.StringIO(), clock=time.process_time)
    w.poll()
    for label, line, m in edits:
        fast, props = [], []
        for k in range(saves):
            edited = list(lines_of)
            new = repr(float(m.group(1)) + 0.01 * (k + 1))
            edited[line] = lines_of[line][: m.start(1)] + new + lines_of[line][m.end(1):]
            copy.write_text("\n".join(edited))
            b = w.rebuild(str(copy))
            fast.append(b.times["fast"])
            props.append(b.times["properties"])
        print(f"CPU time per save ({label} edit): check+lint+C median "
              f"{statistics.median(fast):.3f} s, properties median "
              f"{statistics.median(props):.3f} s")


if __name__ == "__main__":
    sys.exit(main())
