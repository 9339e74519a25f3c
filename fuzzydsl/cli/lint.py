"""``fuzzydsl lint FILE...``: check rule bases for holes, contradictions, redundancy, dead terms.

Exit status 0 when no (unsuppressed) finding is left, 1 otherwise. ``--list`` prints the
checks with a one-line description each.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from fuzzydsl import settings
from fuzzydsl.errors import FzError, Span
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import LINT_CHECKS, LINT_DESCRIPTIONS


def load_system(path: str) -> ir.System:
    """Read a system: ``.fz`` through the parser (spans point into the file), other formats
    through :func:`fuzzydsl.load`."""
    import fuzzydsl

    p = Path(path)
    if not p.is_file():
        raise FzError(f"no such file: {path}", Span(path))
    if p.suffix.lower() == ".fz":
        try:
            text = p.read_text(encoding="utf-8")
        except UnicodeDecodeError as err:
            raise FzError(f"not UTF-8 text: {err.reason}", Span(path)) from None
        return fuzzydsl.parse(text, path)
    return fuzzydsl.load(path)


def _epsilon(text: str) -> float:
    v = float(text)
    if not 0.0 <= v <= 1.0:
        raise argparse.ArgumentTypeError("epsilon must be in [0, 1]")
    return v


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``lint`` sub-command."""
    p = subparsers.add_parser(
        "lint",
        help="check rule bases (incompleteness, contradictions, redundancy, unused terms)",
        description=__doc__,
    )
    p.add_argument("files", nargs="*", metavar="FILE")
    p.add_argument("--list", action="store_true",
                   help="list the checks with a one-line description and exit")
    p.add_argument(
        "--epsilon",
        type=_epsilon,
        default=None,
        help="activation/membership below which a point counts as uncovered (default: the "
        f"file's 'lint epsilon E' if it has one, else {settings.DEFAULT_EPSILON})",
    )
    p.add_argument(
        "--budget",
        type=int,
        default=settings.DEFAULT_BUDGET,
        help=f"seed evaluations of the incompleteness search (default {settings.DEFAULT_BUDGET})",
    )
    p.add_argument("--seed", type=int, default=settings.DEFAULT_SEED, help="search seed")
    p.add_argument(
        "--check",
        action="append",
        choices=LINT_CHECKS,
        help="run only this check (repeatable; default: all)",
    )
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument(
        "--show-suppressed", action="store_true", help="also list findings silenced by `allow`"
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Lint every file; print findings; 1 if any file has an unsuppressed finding."""
    from fuzzydsl.verify.findings import suggest_check
    from fuzzydsl.verify.lint import lint

    if args.list:
        width = max(len(c) for c in LINT_CHECKS)
        for c in LINT_CHECKS:
            print(f"{c:<{width}}  {LINT_DESCRIPTIONS[c]}")
        return 0
    if not args.files:
        raise FzError("no file to lint", hint="give one or more FILEs, or --list for the checks")
    checks = tuple(args.check) if args.check else LINT_CHECKS
    results = []
    status = 0
    for path in args.files:
        try:
            system = load_system(path)
            report = lint(system, args.epsilon, max(args.budget, 1), args.seed, checks)
        except FzError as err:
            print(err.render(), file=sys.stderr)
            status = 1
            results.append({"file": path, "error": err.render()})
            continue
        if report.active:
            status = 1
        shown = report.findings if args.show_suppressed else report.active
        if args.format == "json":
            results.append(
                {
                    "file": path,
                    "findings": [f.to_json() for f in report.active],
                    "suppressed": [f.to_json() for f in report.suppressed],
                    "notes": list(report.notes),
                    "unused_suppressions": [
                        {"check": s.check, "target": s.target, "where": str(s.span)}
                        for s in report.unused_suppressions
                    ],
                }
            )
            continue
        for f in shown:
            print(f.render())
        for note in report.notes:
            print(f"{path}: note: {note}")
        for s in report.unused_suppressions:
            where = s.span if s.span is not None else path
            text = f"{where}: note: `allow {s.check} {s.target or ''}` matches no finding"
            other = suggest_check(s, report.findings)
            if other is not None:
                text += f"; did you mean `allow {other} {s.target}`?"
            print(text)
        if report.suppressed and not args.show_suppressed:
            print(f"{path}: {len(report.suppressed)} finding(s) suppressed (--show-suppressed)")
    if args.format == "json":
        json.dump({"files": results}, sys.stdout, indent=2, allow_nan=False, default=str)
        print()
    return status
