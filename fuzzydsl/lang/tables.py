"""Rule tables between parsing and the IR: cells resolved against the declared variables.

The grammar (``fz.lark``) reads a table's header and rows; the Transformer builds them by
column as the raw types below (one entry per distinct cell of a column, not per cell). Once
the whole system is known, :func:`resolve` reads each cell: under a column headed by a
variable a cell is ``[HEDGE ...] TERM``; under a label (a header that is not a variable) a
cell is ``VARIABLE [HEDGE ...] TERM``::

    e     | dl5 | x_a => ddl1 | ddl5
    e_x N | N   | P   => P    | N     with 0.5
"""

from __future__ import annotations

from dataclasses import dataclass

from fuzzydsl.errors import Span
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import HEDGES
from fuzzydsl.ir.table_rows import TableRows

CELL_HINT = "a cell is [VARIABLE] [HEDGE ...] TERM, or '/' for don't care"


@dataclass(frozen=True)
class RawCell:
    """The words of one cell as written (``None`` stands for ``/``)."""

    words: tuple[str, ...]
    span: Span


@dataclass(frozen=True)
class RawRow:
    """A table line read token by token (its cells checked and located one by one)."""

    inputs: tuple[RawCell | None, ...]
    outputs: tuple[RawCell | None, ...]
    weight: float
    span: Span


@dataclass(frozen=True)
class RawRows:
    """A table's rows by column, each cell as written: ``columns[j][i]`` indexes
    ``written[j]``, the distinct texts of column ``j`` (``"/"`` for don't care, padding of a
    row shorter than the others). Layout as :class:`fuzzydsl.ir.table_rows.TableRows`."""

    n_inputs: int = 0
    written: tuple[tuple[str, ...], ...] = ()
    columns: tuple[tuple[int, ...], ...] = ()
    weights: tuple[float, ...] = ()
    shapes: tuple[tuple[int, int], ...] | None = None
    file: str = "<string>"
    places: tuple[object, ...] | None = None

    @classmethod
    def build(cls, ins: list[list[str]], outs: list[list[str]], weights: list[float],
              file: str, places: list[object]) -> RawRows:
        """From each row's input and output cells as written (no work per cell in Python)."""
        n_in = max(map(len, ins), default=0)
        n_out = max(map(len, outs), default=0)
        ragged = bool(ins) and (min(map(len, ins)) != n_in or min(map(len, outs)) != n_out)
        shapes = tuple(zip(map(len, ins), map(len, outs), strict=True)) if ragged else None
        if ragged:  # pad with '/' (the shapes say where a row ends)
            ins = [a + ["/"] * (n_in - len(a)) for a in ins]
            outs = [b + ["/"] * (n_out - len(b)) for b in outs]
        written: list[tuple[str, ...]] = []
        columns: list[tuple[int, ...]] = []
        for col in (*zip(*ins, strict=True), *zip(*outs, strict=True)) if ins else ():
            texts = tuple(dict.fromkeys(col))  # distinct, in first-use order
            index = {t: i for i, t in enumerate(texts)}
            columns.append(tuple(map(index.__getitem__, col)))
            written.append(texts)
        return cls(n_in, tuple(written), tuple(columns), tuple(weights), shapes, file,
                   tuple(places))


@dataclass(frozen=True)
class RawTable:
    """A table before its cells are matched with the declared variables."""

    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    rows: RawRows
    span: Span


def _resolve_cell(words: tuple[str, ...], header: str, variables: frozenset[str]) -> ir.Cell:
    first = words[0]
    names_variable = len(words) >= 2 and first not in HEDGES and (
        header not in variables or first in variables
    )
    if names_variable:
        return ir.Cell(words[-1], words[1:-1], first)
    return ir.Cell(words[-1], words[:-1], None)


def resolve(table: RawTable, variables: frozenset[str]) -> ir.RuleTable:
    """The IR table, with each cell's leading word read as a variable where it names one.

    Under a label column (header not a variable) a cell's first word is its variable unless the
    cell is a single word or starts with a hedge; under a variable column only a declared
    variable name is read that way (so ``very N`` stays a hedge). Each distinct cell of a
    column is read once.
    """
    raw = table.rows
    headers = ((*table.inputs, *("",) * max(0, raw.n_inputs - len(table.inputs))),
               table.outputs)
    vocab: list[tuple[ir.Cell, ...]] = []
    columns: list[tuple[int, ...]] = []
    for j, (texts, col) in enumerate(zip(raw.written, raw.columns, strict=True)):
        side, k = (0, j) if j < raw.n_inputs else (1, j - raw.n_inputs)
        header = headers[side][k] if k < len(headers[side]) else ""  # extra cells: as labels
        cells: dict[ir.Cell, int] = {}
        index = [-1 if t.strip() == "/" else
                 cells.setdefault(_resolve_cell(tuple(t.split()), header, variables), len(cells))
                 for t in texts]
        if index != list(range(len(texts))):  # a '/', or one cell written two ways
            col = tuple(map(index.__getitem__, col))
        vocab.append(tuple(cells))
        columns.append(col)
    rows = TableRows(raw.n_inputs, vocab, columns, raw.weights, raw.shapes, raw.file,
                     raw.places)  # type: ignore[arg-type]
    return ir.RuleTable(table.inputs, table.outputs, rows, table.span)
