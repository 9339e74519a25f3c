"""``fuzzydsl watch FILE... [--c OUT.h] [--test [--full]] [--plot [OUT.png]]``: rebuild on save.

Polls the files (every ``--interval`` seconds); on every save re-checks, lints and (with
``--c``) regenerates the C header, then (with ``--test``) runs the declared properties on a
small example budget (``--full``: the budget of ``fuzzydsl test``), and (with ``--plot``)
redraws the term plot. Only what changed is printed: an error appearing or fixed, new and
fixed warnings and lint findings, properties starting or stopping to fail, and the points of a
fixed probe set whose outputs moved. ``--once`` builds once and exits (status 1 on an error).
Stop with Ctrl-C.
"""

from __future__ import annotations

import argparse

from fuzzydsl import settings


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``watch`` sub-command."""
    p = subparsers.add_parser(
        "watch",
        help="re-check, lint, test and compile rule files on every save",
        description=(__doc__ or "").replace("``", ""),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("--c", dest="c_out", metavar="OUT.h",
                   help="regenerate this C header on every save (a directory for several files)")
    p.add_argument("--test", action="store_true", help="also run the declared properties")
    p.add_argument("--full", action="store_true",
                   help=f"properties with the full budget ({settings.DEFAULT_MAX_EXAMPLES} "
                        "examples) instead of the quick one")
    p.add_argument("--plot", nargs="?", const="", default=None, metavar="OUT.png",
                   help="redraw the terms' plot on every save (default: FILE.png)")
    p.add_argument("--interval", type=float, default=0.2, metavar="S",
                   help="seconds between looks at the files (default 0.2)")
    p.add_argument("--once", action="store_true", help="build once, print, exit")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from fuzzydsl.watch import QUICK_EXAMPLES, Watcher

    w = Watcher(args.files, c_out=args.c_out, test=args.test, plot=args.plot,
                max_examples=settings.DEFAULT_MAX_EXAMPLES if args.full else QUICK_EXAMPLES)
    if args.once:
        builds = w.poll()
        return 1 if any(b.error or b.failing for b in builds) else 0
    print(f"watching {', '.join(args.files)} (Ctrl-C to stop)", flush=True)
    try:
        w.run(interval=max(args.interval, 0.01))
    except KeyboardInterrupt:
        return 0
    return 0
