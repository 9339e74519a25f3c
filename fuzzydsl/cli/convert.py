"""``fuzzydsl convert IN OUT``: translate a system between formats, chosen by extension.

Formats: ``.fz`` (fuzzydsl), ``.fll`` (fuzzylite), ``.json`` (the IR), and ``.fis`` / ``.fcl``
(see ``fuzzydsl.interop.FORMATS``). ``--resolution``/``--grid`` set the
integration of integral defuzzifiers on the way (needed e.g. from ``.fis``, which uses
MATLAB's ``linspace`` grid, to ``.fll``, which only has the midpoint rule). What the output
format cannot express is refused with an error, never silently changed.
"""

from __future__ import annotations

import argparse

from fuzzydsl.cli._dialect import add_dialect_option
from fuzzydsl.cli.eval import add_integration_options


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``convert`` sub-command."""
    p = subparsers.add_parser(
        "convert",
        help="convert a system between .fz, .fll, .json, .fis and .fcl",
        description=(__doc__ or "").replace("``", ""),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("source", metavar="IN", help="system to read")
    p.add_argument("target", metavar="OUT", help="file to write (format from its extension)")
    add_integration_options(p)
    add_dialect_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Load ``IN`` (with the integration override), save as ``OUT``."""
    import fuzzydsl
    from fuzzydsl.interop import format_for

    format_for(args.target)  # unknown output extension: fail before reading anything
    system = fuzzydsl.load(args.source, resolution=args.resolution, grid=args.grid,
                           dialect=args.dialect)
    fuzzydsl.save(system, args.target)
    return 0
