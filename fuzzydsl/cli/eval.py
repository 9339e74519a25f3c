"""``fuzzydsl eval FILE [NAME=VALUE ...] [--input CSV|-]``: evaluate a system on given inputs.

Inputs come either as ``NAME=VALUE`` pairs (one evaluation) or as a CSV file (``-`` for
standard input) whose header names the input variables, in any order. The result is CSV on
standard output: a header of output names, then one row per input row, each number printed
with Python's shortest round-trip ``repr`` (``nan`` where no rule fired and the default is
NaN). Rows are evaluated in order, so state such as ``lock_previous`` carries from row to row.
A CSV with a header and no rows gives a header-only result. ``--ignore-extra-columns`` lets the
CSV carry columns that are not inputs (an id, a timestamp); ``--with-inputs`` prints the input
columns (as read, every column of the CSV) before the outputs.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from fuzzydsl.cli._dialect import add_dialect_option
from fuzzydsl.errors import FzError, Span
from fuzzydsl.ir.names import GRIDS


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``eval`` sub-command."""
    p = subparsers.add_parser(
        "eval",
        help="evaluate a system on inputs given as NAME=VALUE or as a CSV file",
        description=(__doc__ or "").replace("``", ""),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", metavar="FILE", help="system (.fz, .fll, .fis, .fcl, .json)")
    p.add_argument("pairs", nargs="*", metavar="NAME=VALUE", help="one value per input")
    p.add_argument(
        "--input", "-i", metavar="CSV", help="CSV file of inputs with a header row ('-': stdin)"
    )
    p.add_argument("--ignore-extra-columns", action="store_true",
                   help="skip CSV columns that are not input variables instead of refusing them")
    p.add_argument("--with-inputs", action="store_true",
                   help="print the input columns (every CSV column, as read) before the outputs")
    add_integration_options(p)
    add_dialect_option(p)  # issue 14
    p.set_defaults(func=run)


def _resolution(text: str) -> int | str:
    if text == "exact":
        return text
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a whole number or 'exact', got {text!r}") from None


def add_integration_options(p: argparse.ArgumentParser) -> None:
    """``--resolution N --grid G``: override the integration of integral defuzzifiers."""
    p.add_argument(
        "--resolution", type=_resolution, metavar="N|exact",
        help="points used by integral defuzzifiers (overrides the file's); 'exact': the "
             "closed-form integral",
    )
    p.add_argument(
        "--grid", choices=GRIDS,
        help="integration grid: midpoint (fuzzylite) or linspace (MATLAB)",
    )


def run(args: argparse.Namespace) -> int:
    """Load, compile with the NumPy backend, evaluate every row, print CSV."""
    import numpy as np

    import fuzzydsl

    system = fuzzydsl.load(args.file, resolution=args.resolution, grid=args.grid,
                           dialect=args.dialect)
    names = system.input_names
    if args.input is not None and args.pairs:
        raise FzError("give inputs either as NAME=VALUE pairs or with --input, not both")
    if args.input is not None:
        table = read_csv_table(args.input, names, args.ignore_extra_columns)
        rows = table.rows
        in_header, in_cells = table.header, table.cells
    else:
        rows = [parse_pairs(args.pairs, names)]
        in_header, in_cells = list(names), [[format_number(v) for v in rows[0]]]
    evaluator = fuzzydsl.compile(system, target="numpy")
    order = [names.index(n) for n in evaluator.input_names]
    out = sys.stdout
    header = list(evaluator.output_names)
    if args.with_inputs:
        clash = set(in_header) & set(header)
        header = list(in_header) + [f"{n}_out" if n in clash else n for n in header]
    out.write(",".join(_csv_field(h) for h in header) + "\n")
    if not rows:
        out.flush()
        return 0
    x = np.asarray([[row[i] for i in order] for row in rows], dtype=float).reshape(
        len(rows), len(order)
    )
    y = np.asarray(evaluator.evaluate(x), dtype=float).reshape(len(rows), -1)
    for k, values in enumerate(y):
        fields = [format_number(float(v)) for v in values]
        if args.with_inputs:
            fields = [_csv_field(c) for c in in_cells[k]] + fields
        out.write(",".join(fields) + "\n")
    out.flush()
    return 0


def format_number(value: float) -> str:
    """Full precision (``repr``), with ``nan``, ``inf``, ``-inf`` as words."""
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return repr(value)


def _number(text: str, where: Span, what: str) -> float:
    try:
        return float(text.strip())
    except ValueError:
        raise FzError(f"{what}: '{text.strip()}' is not a number", where) from None


def parse_pairs(pairs: Sequence[str], names: Sequence[str]) -> list[float]:
    """Values for ``names`` (in that order) from ``NAME=VALUE`` arguments."""
    values: dict[str, float] = {}
    for pair in pairs:
        name, sep, text = pair.partition("=")
        name = name.strip()
        where = Span("<command line>")
        if not sep:
            raise FzError(f"expected NAME=VALUE, got '{pair}'", where)
        if name not in names:
            raise FzError(
                f"'{name}' is not an input variable", where,
                hint="inputs: " + ", ".join(names) if names else "the system has no inputs",
            )
        if name in values:
            raise FzError(f"input '{name}' given twice", where)
        values[name] = _number(text, where, f"input '{name}'")
    missing = [n for n in names if n not in values]
    if missing:
        raise FzError(
            "missing value for input(s): " + ", ".join(missing), Span("<command line>"),
            hint="give NAME=VALUE for every input, or a CSV file with --input",
        )
    return [values[n] for n in names]


def _split_csv_line(line: str) -> list[tuple[str, int]]:
    """Fields of one CSV line with their 1-based columns (double quotes group, ``""`` escapes)."""
    fields: list[tuple[str, int]] = []
    i, n = 0, len(line)
    while True:
        start = i
        buf: list[str] = []
        if i < n and line[i] == '"':
            i += 1
            while i < n:
                if line[i] == '"':
                    if i + 1 < n and line[i + 1] == '"':
                        buf.append('"')
                        i += 2
                        continue
                    i += 1
                    break
                buf.append(line[i])
                i += 1
        while i < n and line[i] != ",":
            buf.append(line[i])
            i += 1
        fields.append(("".join(buf), start + 1))
        if i >= n:
            return fields
        i += 1  # skip the comma


def _csv_field(text: str) -> str:
    """A CSV field, quoted where it holds a comma, a quote or surrounding spaces."""
    if any(c in text for c in ',"\n') or text != text.strip():
        return '"' + text.replace('"', '""') + '"'
    return text


@dataclass(frozen=True)
class CsvInputs:
    """A CSV of inputs: the values of ``names`` per row, and every column as written."""

    rows: list[list[float]]
    header: list[str]
    cells: list[list[str]]


def read_csv_inputs(source: str, names: Sequence[str],
                    ignore_extra: bool = False) -> list[list[float]]:
    """Rows of input values (ordered as ``names``) from a CSV file or ``-`` (stdin)."""
    return read_csv_table(source, names, ignore_extra).rows


def read_csv_table(source: str, names: Sequence[str], ignore_extra: bool = False) -> CsvInputs:
    """The CSV file or ``-`` (stdin) of inputs.

    The header must name every input exactly once (any order); other columns are refused
    unless ``ignore_extra``. Blank lines are skipped; a header without rows gives no rows.
    Errors point at ``FILE:LINE:COL``.
    """
    if source == "-":
        text, where = sys.stdin.read(), "<stdin>"
    else:
        try:
            text = Path(source).read_text(encoding="utf-8-sig")
        except OSError as err:
            raise FzError(f"cannot read file: {err.strerror or err}", Span(source)) from None
        where = source
    lines = [(i, line) for i, line in enumerate(text.splitlines(), start=1) if line.strip()]
    if not lines:
        raise FzError("empty CSV: expected a header of input names", Span(where))
    header_line, header = lines[0]
    columns = [(f.strip(), col) for f, col in _split_csv_line(header)]
    seen: dict[str, int] = {}
    for pos, (name, col) in enumerate(columns):
        span = Span(where, header_line, col)
        if name in seen:
            raise FzError(f"column '{name}' appears twice", span)
        if name not in names:
            if ignore_extra:
                continue
            raise FzError(
                f"column '{name}' is not an input variable", span,
                hint="inputs: " + ", ".join(names) + "; pass --ignore-extra-columns to skip "
                "other columns",
            )
        seen[name] = pos
    missing = [n for n in names if n not in seen]
    if missing:
        raise FzError(
            "missing column(s) for input(s): " + ", ".join(missing),
            Span(where, header_line, 1),
        )
    rows: list[list[float]] = []
    cells: list[list[str]] = []
    for number, line in lines[1:]:
        fields = _split_csv_line(line)
        if len(fields) != len(columns):
            raise FzError(
                f"expected {len(columns)} value(s), found {len(fields)}",
                Span(where, number, 1),
            )
        row = [
            _number(fields[seen[n]][0], Span(where, number, fields[seen[n]][1]), f"column '{n}'")
            for n in names
        ]
        rows.append(row)
        cells.append([f for f, _ in fields])
    return CsvInputs(rows, [n for n, _ in columns], cells)
