"""``fuzzydsl run-on-target FILE --board mps2-an386 [--real float|double] --input CSV|-
[--stats]``: evaluate a system on an emulated microcontroller.

The C header is cross-compiled for the board (arm-none-eabi-gcc, Cortex-M4F for mps2-an386),
linked with a minimal start-up and semihosting, and run under qemu-system-arm. The output is
CSV exactly like ``fuzzydsl eval``: a header of output names, one row per input row (rows in
sequence, state carried). ``--stats`` adds, on standard error, the instructions per
evaluation (QEMU's instruction counter: mean, min, max) and the image's .text/.data/.bss.
"""

from __future__ import annotations

import argparse
import sys

from fuzzydsl.errors import FzError


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``run-on-target`` sub-command."""
    from fuzzydsl.backends.c.target import BOARDS
    from fuzzydsl.cli.eval import add_integration_options

    p = subparsers.add_parser(
        "run-on-target",
        help="evaluate a system's generated C on an emulated microcontroller (QEMU)",
        description=(__doc__ or "").replace("``", ""),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", metavar="FILE", help="system (.fz, .fll, .fis, .fcl, .json)")
    p.add_argument("--board", default="mps2-an386", choices=sorted(BOARDS))
    p.add_argument("--real", default="float", choices=("float", "double"))
    p.add_argument("--input", "-i", metavar="CSV", required=True,
                   help="CSV file of inputs with a header row ('-': stdin)")
    p.add_argument("--opt", default="-Os", choices=("-Os", "-O2", "-O3"),
                   help="optimisation level of the firmware build")
    p.add_argument("--stats", action="store_true",
                   help="print instructions per evaluation and section sizes to stderr")
    add_integration_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import numpy as np

    import fuzzydsl
    from fuzzydsl.backends.c import target
    from fuzzydsl.cli.eval import format_number, read_csv_inputs

    system = fuzzydsl.load(args.file, resolution=args.resolution, grid=args.grid)
    rows = read_csv_inputs(args.input, system.input_names)
    X = np.asarray(rows, dtype=float).reshape(len(rows), len(system.input_names))
    if not len(X):
        raise FzError("the input CSV has no rows")
    res = target.run(system, X, board=args.board, real=args.real, opt=args.opt)
    out = sys.stdout
    out.write(",".join(system.output_names) + "\n")
    for values in res.outputs:
        out.write(",".join(format_number(float(v)) for v in values) + "\n")
    out.flush()
    if args.stats:
        n = res.instructions
        sys.stderr.write(
            f"{args.board} ({args.real}, {args.opt}): instructions per evaluation "
            f"mean {n.mean():.0f} min {n.min():.0f} max {n.max():.0f} over {len(n)} rows; "
            f".text {res.text} .data {res.data} .bss {res.bss} bytes\n")
    return 0
