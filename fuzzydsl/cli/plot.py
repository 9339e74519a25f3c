"""``fuzzydsl plot FILE [--terms [VAR ...]] [--surface IN1 IN2 OUT] [--rules NAME=VALUE ...]
[--hold NAME=VALUE ...] -o OUT.png|svg``: draw what the rules do.

``--terms`` (the default): every variable's terms over its range, or only the named ones.
``--surface IN1 IN2 OUT``: OUT over the grid of IN1 and IN2, the other inputs held at
``--hold`` values (default: the centre of their range). ``--rules NAME=VALUE ...``: the rule
view of one input row: each rule's firing degree and clipped consequent, each output's
aggregated set and its defuzzified value (marked in red). The format follows the extension.
"""

from __future__ import annotations

import argparse

from fuzzydsl.errors import FzError, Span


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``plot`` sub-command."""
    p = subparsers.add_parser(
        "plot",
        help="draw terms, a control surface or the rule view (PNG/SVG)",
        description=(__doc__ or "").replace("``", ""),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", metavar="FILE", help="system (.fz, .fll, .fis, .fcl, .json)")
    what = p.add_mutually_exclusive_group()
    what.add_argument("--terms", nargs="*", metavar="VAR",
                      help="plot the terms of these variables (default: all)")
    what.add_argument("--surface", nargs=3, metavar=("IN1", "IN2", "OUT"),
                      help="control surface of OUT over IN1 and IN2")
    what.add_argument("--rules", nargs="+", metavar="NAME=VALUE",
                      help="rule view at this input row (a value for every input)")
    p.add_argument("--hold", nargs="+", default=[], metavar="NAME=VALUE",
                   help="values of the inputs a surface does not vary (default: range centre)")
    p.add_argument("--points", type=int, default=None, metavar="N",
                   help="grid points per surface axis (default 31)")
    p.add_argument("-o", "--output", required=True, metavar="OUT.png|svg",
                   help="image to write (.png or .svg)")
    p.set_defaults(func=run)


def _values(pairs: list[str]) -> dict[str, float]:
    out: dict[str, float] = {}
    for pair in pairs:
        name, sep, text = pair.partition("=")
        if not sep:
            raise FzError(f"expected NAME=VALUE, got '{pair}'", Span("<command line>"))
        try:
            out[name.strip()] = float(text)
        except ValueError:
            raise FzError(f"'{text}' is not a number (in '{pair}')",
                          Span("<command line>")) from None
    return out


def run(args: argparse.Namespace) -> int:
    import fuzzydsl
    from fuzzydsl import plot

    if not args.output.lower().endswith((".png", ".svg")):
        raise FzError(f"cannot write a plot as '{args.output}'", Span("<command line>"),
                      hint="give an output file ending in .png or .svg")
    system = fuzzydsl.load(args.file)
    if args.surface:
        a, b, out = args.surface
        points = max(args.points or plot.SURFACE_POINTS, 2)
        fig = plot.surface_figure(system, a, b, out, _values(args.hold), points)
    elif args.rules:
        fig = plot.rules_figure(system, _values(args.rules))
    else:
        fig = plot.terms_figure(system, args.terms or None)
    plot.save_figure(fig, args.output)
    print(f"wrote {args.output}")
    return 0
