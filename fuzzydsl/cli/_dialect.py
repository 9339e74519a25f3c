"""``--dialect``: whose semantics a ``.fis`` file is read with (shared by check, eval, convert,
compile)."""

from __future__ import annotations

import argparse

DIALECTS = ("matlab", "octave", "fuzzylite")  # = fuzzydsl.interop.fis.DIALECTS (kept light)


def add_dialect_option(p: argparse.ArgumentParser) -> None:
    """Add ``--dialect matlab|octave|fuzzylite``."""
    p.add_argument(
        "--dialect", choices=DIALECTS, default=None,
        help=".fis semantics: matlab (default: MATLAB's evalfis), octave (GNU Octave's "
             "fuzzy-logic-toolkit 0.4.6), fuzzylite",
    )
