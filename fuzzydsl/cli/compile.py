"""``fuzzydsl compile FILE --target c [--real double|float] [--prefix NAME] [--tables MODE]
[-o OUT.h]``.

Writes a self-contained C99 header (no allocation, no I/O, only ``<math.h>``/``<stddef.h>``)
that evaluates the system: ``PREFIX_eval(in, out)`` and ``PREFIX_eval_batch(in, out, n)``.
A system with a ``lock_previous`` output keeps its previous outputs in a state the caller owns:
``PREFIX_state st; PREFIX_init(&st);`` then ``PREFIX_eval(&st, in, out)`` and
``PREFIX_eval_batch(&st, in, out, n)``. The prefix defaults to the system name in snake case
(made safe where it would be a reserved C name); an explicit ``--prefix`` is used exactly as
given, or refused with the safe spelling when it would be reserved. Without ``-o`` the header
goes to standard output.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fuzzydsl.cli._dialect import add_dialect_option
from fuzzydsl.errors import FzError


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``compile`` sub-command."""
    p = subparsers.add_parser(
        "compile",
        help="compile a system to a C99 header",
        description=(__doc__ or "").replace("``", ""),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", metavar="FILE", help="system file (.fz, .fll, .fis, .fcl, .json)")
    p.add_argument("--target", default="c", choices=("c",), help="code to generate (c)")
    p.add_argument("--real", default="double", choices=("double", "float"),
                   help="C floating-point type (default double)")
    p.add_argument("--prefix", default=None, metavar="NAME",
                   help="name prefix of everything the header defines (default: system name)")
    p.add_argument("--tables", default="auto", choices=("auto", "always", "never"),
                   help="precompute integral outputs' terms on their grid into flash tables: "
                        "auto (every shape except the piecewise-linear triangle, trapezoid and "
                        "rectangle; linear, constant and function terms never), always, never "
                        "(smallest flash)")
    p.add_argument("--rule-tables", default="auto", choices=("auto", "always", "never"),
                   help="rule blocks as static const index tables and a loop: auto (blocks "
                        "of 64 rules or more), always, never (one statement per rule)")
    p.add_argument("-o", "--output", default=None, metavar="OUT.h",
                   help="where to write the header (default: standard output)")
    add_dialect_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Load, compile, write."""
    import fuzzydsl
    from fuzzydsl.backends.c import render_header

    system = fuzzydsl.load(args.file, dialect=args.dialect)
    text = render_header(system, real=args.real, prefix=args.prefix, tables=args.tables,
                         rule_tables=args.rule_tables)
    if args.output is None or args.output == "-":
        sys.stdout.write(text)
        return 0
    out = Path(args.output)
    if out.is_dir():
        raise FzError(f"{out} is a directory", hint="give the header's file name with -o")
    out.write_text(text)
    return 0
