"""``fuzzydsl build [--check] [--rules DIR] [--generated DIR]``: regenerate the C headers.

Every system file ``RULES/DIR/NAME.EXT`` becomes ``GENERATED/DIR/NAME.h`` (double) and
``GENERATED/DIR/NAME_float.h`` (float), with the default prefix; headers without a rule file
are removed. ``--check`` writes nothing and exits 1 listing the headers that are missing, out of
date or orphaned (for CI). Defaults: ``rules`` and ``generated`` in the current directory.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from fuzzydsl.errors import FzError, Span


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``build`` sub-command."""
    p = subparsers.add_parser(
        "build",
        help="regenerate generated/ (C headers) from rules/; --check for CI",
        description=(__doc__ or "").replace("``", ""),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--check", action="store_true",
                   help="write nothing; exit 1 if a header is missing or out of date")
    p.add_argument("--rules", default="rules", metavar="DIR", help="rule files (default rules)")
    p.add_argument("--generated", default="generated", metavar="DIR",
                   help="where the headers go (default generated)")
    p.set_defaults(func=run)


def _show(p: Path) -> str:
    try:
        return str(p.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(p)


def run(args: argparse.Namespace) -> int:
    from fuzzydsl.backends.c.regenerate import expected, stale

    rules, generated = Path(args.rules), Path(args.generated)
    if not rules.is_dir():
        raise FzError(f"no rules directory {rules}", Span(str(rules)),
                      hint="run from the project root or pass --rules DIR")
    if args.check:
        bad = stale(rules, generated)
        for p in bad:
            print(f"out of date: {_show(p)}")
        if bad:
            print("run 'fuzzydsl build' to regenerate")
        return 1 if bad else 0
    want = expected(rules, generated)
    for p in sorted(generated.rglob("*.h")) if generated.exists() else []:
        if p not in want:
            p.unlink()
            print(f"removed {_show(p)}")
    wrote = 0
    for path, text in want.items():
        if not path.exists() or path.read_text() != text:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
            print(f"wrote {_show(path)}")
            wrote += 1
    print(f"{len(want)} header(s), {wrote} written")
    return 0
