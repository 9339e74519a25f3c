"""``fuzzydsl check FILE...``: parse and validate systems in any supported format.

Prints every error found (``FILE:LINE:COL: error: ...``) and exits 1 if any file has one,
0 when all files are valid. Warnings (``FILE:LINE:COL: warning: ...``: a term that is 0 over
its whole range, a property interval reaching past its input's range, a rule block without
rules) are printed too but do not change the exit status.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fuzzydsl.cli._dialect import add_dialect_option
from fuzzydsl.errors import FzError, FzWarning
from fuzzydsl.ir.nodes import System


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
    return diagnose(path, dialect)[0]


def diagnose(path: str, dialect: str | None = None
             ) -> tuple[FzError | None, list[FzWarning], System | None]:
    """(the error of one file or None, its warnings with their source line, the system)."""
    import fuzzydsl
    from fuzzydsl.passes.validate import warnings

    try:
        system = fuzzydsl.load(path, dialect=dialect)
    except FzError as err:
        return err, [], None
    found = warnings(system)
    if found and path.lower().endswith(".fz"):
        from fuzzydsl.lang.syntax_errors import source_context

        try:
            lines = Path(path).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError):
            lines = ""
        for w in found:
            if w.span is not None and w.span.line > 0 and lines:
                w.context = source_context(lines, w.span.line, w.span.column)
    return None, found, system


def run(args: argparse.Namespace) -> int:
    """Check every file; keep going after a bad one so all errors are shown."""
    status = 0
    for path in args.files:
        err, found, _ = diagnose(path, getattr(args, "dialect", None))
        for w in found:
            print(w.render(), file=sys.stderr)
        if err is not None:
            print(err.render(), file=sys.stderr)
            status = 1
        elif not args.quiet:
            print(f"{path}: ok")
    return status
