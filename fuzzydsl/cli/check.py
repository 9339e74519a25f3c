"""``fuzzydsl check FILE...``: parse and validate systems in any supported format.

Prints every error found (``FILE:LINE:COL: error: ...``) and exits 1 if any file has one,
0 when all files are valid.
"""

from __future__ import annotations

import argparse
import sys

from fuzzydsl.cli._dialect import add_dialect_option
from fuzzydsl.errors import FzError


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``check`` sub-command."""
    p = subparsers.add_parser(
        "check",
        help="parse and validate systems (.fz, .fll, .fis, .fcl, .json)",
        description=__doc__,
    )
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("-q", "--quiet", action="store_true", help="print errors only")
    add_dialect_option(p)
    p.set_defaults(func=run)


def check_file(path: str, dialect: str | None = None) -> FzError | None:
    """The error of one file, or None when it reads and validates."""
    import fuzzydsl

    try:
        fuzzydsl.load(path, dialect=dialect)
    except FzError as err:
        return err
    return None


def run(args: argparse.Namespace) -> int:
    """Check every file; keep going after a bad one so all errors are shown."""
    status = 0
    for path in args.files:
        err = check_file(path, getattr(args, "dialect", None))
        if err is not None:
            print(err.render(), file=sys.stderr)
            status = 1
        elif not args.quiet:
            print(f"{path}: ok")
    return status
