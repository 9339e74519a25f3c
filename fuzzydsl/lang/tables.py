"""Rule tables between parsing and the IR: cells resolved against the declared variables.

The grammar (``fz.lark``) reads a table's header and rows; the Transformer builds them as the
raw types below. Once the whole system is known, :func:`resolve` reads each cell: under a
column headed by a variable a cell is ``[HEDGE ...] TERM``; under a label (a header that is not
a variable) a cell is ``VARIABLE [HEDGE ...] TERM``::

    e     | dl5 | x_a => ddl1 | ddl5
    e_x N | N   | P   => P    | N     with 0.5
"""

from __future__ import annotations

from dataclasses import dataclass

from fuzzydsl.errors import Span
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import HEDGES

CELL_HINT = "a cell is [VARIABLE] [HEDGE ...] TERM, or '/' for don't care"


@dataclass(frozen=True)
class RawCell:
    """The words of one cell as written (``None`` stands for ``/``)."""

    words: tuple[str, ...]
    span: Span


Cell = RawCell | ir.Cell
"""A cell of a raw row: as written, or already read (a one-word cell means its term under
any column)."""


@dataclass(frozen=True)
class RawRow:
    inputs: tuple[Cell | None, ...]
    outputs: tuple[Cell | None, ...]
    weight: float
    span: Span


@dataclass(frozen=True)
class RawTable:
    """A table before its cells are matched with the declared variables."""

    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    rows: tuple[RawRow | ir.TableRow, ...]  # a row of one-word cells is read already
    span: Span


def _resolve_cell(cell: Cell | None, header: str, variables: frozenset[str]) -> ir.Cell | None:
    if cell is None or isinstance(cell, ir.Cell):
        return cell
    words = cell.words
    first = words[0]
    names_variable = len(words) >= 2 and first not in HEDGES and (
        header not in variables or first in variables
    )
    if names_variable:
        return ir.Cell(words[-1], words[1:-1], first, cell.span)
    return ir.Cell(words[-1], words[:-1], None, cell.span)


def resolve(table: RawTable, variables: frozenset[str]) -> ir.RuleTable:
    """The IR table, with each cell's leading word read as a variable where it names one.

    Under a label column (header not a variable) a cell's first word is its variable unless the
    cell is a single word or starts with a hedge; under a variable column only a declared
    variable name is read that way (so ``very N`` stays a hedge).
    """
    def cells(raw: tuple[Cell | None, ...], headers: tuple[str, ...]
              ) -> tuple[ir.Cell | None, ...]:
        padded = _pad(headers, raw)
        return tuple(_resolve_cell(c, h, variables) for c, h in zip(raw, padded, strict=False))

    rows = tuple(
        r if isinstance(r, ir.TableRow) else
        ir.TableRow(cells(r.inputs, table.inputs), cells(r.outputs, table.outputs), r.weight,
                    r.span)
        for r in table.rows
    )
    return ir.RuleTable(table.inputs, table.outputs, rows, table.span)


def _pad(headers: tuple[str, ...], cells: tuple[object, ...]) -> tuple[str, ...]:
    # Rows longer than the header keep their extra cells (validate reports the count), read
    # as if under a label column.
    return headers + ("",) * max(0, len(cells) - len(headers))
