"""The rows of a rule table, stored by column.

A full table of thousands of rules holds few distinct cells (a column's terms) but one cell per
row and column; an object (and a source position) per cell made a 15,552-rule table 108,864
objects to build, check and compile. :class:`TableRows` keeps, per column, the distinct cells
once and each row's choice as an index, the weights as one tuple, and where each row was
written; a row (:class:`~fuzzydsl.ir.nodes.TableRow`, with its cells' positions) is built only
when asked for. Passes that only need the cells read the columns (:attr:`TableRows.vocab`,
:attr:`TableRows.columns`); everything else sees a sequence of rows, equal to the tuple of
those rows.

Where a row was written is either ``(text, line, column)``, the row as written (cells between
``|`` with one ``=>``, perhaps blanks around; ``column`` is where the text begins) from which
each cell's column is found again on demand, or
``(row span, cell spans)`` (the row's own cells, inputs then outputs); or nothing.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Sequence
from typing import overload

from fuzzydsl.errors import Span
from fuzzydsl.ir.nodes import Cell, TableRow

RowPlace = tuple[str, int, int] | tuple["Span | None", "tuple[Span | None, ...]"]
"""Where a row was written (see the module docstring)."""

_GAP = " \t\f\r"


def cell_offsets(text: str) -> list[int]:
    """The offset in ``text`` (a row as written: cells between ``|``, one ``=>``) at which
    each cell begins, inputs then outputs."""
    out: list[int] = []
    left, _, right = text.partition("=>")
    for base, side in ((0, left), (len(left) + 2, right)):
        pos = base
        for seg in side.split("|"):
            out.append(pos + len(seg) - len(seg.lstrip(_GAP)))
            pos += len(seg) + 1
    return out


class TableRows(Sequence[TableRow]):
    """A table's rows by column: ``columns[j][i]`` indexes ``vocab[j]`` (-1 for ``/``).

    Columns ``0 .. n_inputs-1`` are the input cells, the rest the output cells. ``shapes``
    (None when every row has ``n_inputs`` and ``len(columns) - n_inputs`` cells) gives each
    row's cell counts, for rows longer or shorter than the header (validation reports them);
    padded places hold -1 and are not part of the row.
    """

    __slots__ = ("vocab", "columns", "n_inputs", "weights", "shapes", "file", "places",
                 "_key")

    def __init__(self, n_inputs: int, vocab: Sequence[Sequence[Cell]],
                 columns: Sequence[Sequence[int]], weights: Sequence[float],
                 shapes: Sequence[tuple[int, int]] | None = None, file: str = "<string>",
                 places: Sequence[RowPlace | None] | None = None) -> None:
        self.n_inputs = n_inputs
        self.vocab = tuple(tuple(v) for v in vocab)
        self.columns = tuple(c if isinstance(c, tuple) else tuple(c) for c in columns)
        ws = tuple(map(float, weights))
        if not all(map(float.__eq__, ws, ws)):  # NaN: the one canonical object
            ws = tuple(math.nan if w != w else w for w in ws)
        self.weights = ws
        self.shapes = None if shapes is None else tuple(shapes)
        self.file = file
        self.places = None if places is None else tuple(places)
        self._key: tuple | None = None

    @classmethod
    def from_rows(cls, rows: Iterable[TableRow]) -> TableRows:
        """The column form of ``rows`` (their cells' and rows' spans kept)."""
        rows = tuple(rows)
        n_in = max((len(r.inputs) for r in rows), default=0)
        n_out = max((len(r.outputs) for r in rows), default=0)
        ragged = any(len(r.inputs) != n_in or len(r.outputs) != n_out for r in rows)
        maps: list[dict[Cell, int]] = [{} for _ in range(n_in + n_out)]
        columns: list[list[int]] = [[] for _ in range(n_in + n_out)]
        places: list[RowPlace | None] = []
        for r in rows:
            cells = (*r.inputs, *((None,) * (n_in - len(r.inputs))), *r.outputs,
                     *((None,) * (n_out - len(r.outputs))))
            for j, c in enumerate(cells):
                if c is None:
                    columns[j].append(-1)
                    continue
                key = Cell(c.term, c.hedges, c.variable) if c.span is not None else c
                columns[j].append(maps[j].setdefault(key, len(maps[j])))
            spans = [None if c is None else c.span for c in (*r.inputs, *r.outputs)]
            has_place = r.span is not None or any(s is not None for s in spans)
            places.append((r.span, tuple(spans)) if has_place else None)
        return cls(n_in, [tuple(m) for m in maps], columns, [r.weight for r in rows],
                   [(len(r.inputs), len(r.outputs)) for r in rows] if ragged else None,
                   places=places if any(p is not None for p in places) else None)

    # ------------------------------------------------------------ the sequence of rows
    def __len__(self) -> int:
        return len(self.weights)

    @overload
    def __getitem__(self, i: int) -> TableRow: ...
    @overload
    def __getitem__(self, i: slice) -> tuple[TableRow, ...]: ...

    def __getitem__(self, i: int | slice) -> TableRow | tuple[TableRow, ...]:
        if isinstance(i, slice):
            return tuple(self.row(k) for k in range(*i.indices(len(self))))
        n = len(self)
        if not -n <= i < n:
            raise IndexError("table row index out of range")
        return self.row(i % n)

    def __iter__(self) -> Iterator[TableRow]:
        return (self.row(i) for i in range(len(self)))

    def row_span(self, i: int) -> Span | None:
        """Where row ``i`` begins, if known."""
        place = self.places[i] if self.places is not None else None
        if place is None:
            return None
        if isinstance(place[0], str):  # where its first cell begins
            text = place[0]
            lead = len(text) - len(text.lstrip(_GAP))
            return Span(self.file, place[1], place[2] + lead)  # type: ignore[arg-type, operator]
        return place[0]  # type: ignore[return-value]

    def cell_spans(self, i: int) -> tuple[Span | None, ...]:
        """Where each cell of row ``i`` begins (inputs padded to ``n_inputs``, then outputs,
        as the columns hold them), if known."""
        width = len(self.columns)
        place = self.places[i] if self.places is not None else None
        if place is None:
            return (None,) * width
        if isinstance(place[0], str):
            line, column = place[1], place[2]
            spans: tuple[Span | None, ...] = tuple(
                Span(self.file, line, column + k)  # type: ignore[arg-type, operator]
                for k in cell_offsets(place[0]))
        else:
            spans = place[1]  # type: ignore[assignment]
        n_in = self.shapes[i][0] if self.shapes is not None else self.n_inputs
        ins, outs = spans[:n_in], spans[n_in:]
        return (*ins, *((None,) * (self.n_inputs - len(ins))), *outs,
                *((None,) * (width - self.n_inputs - len(outs))))

    def row(self, i: int) -> TableRow:
        """Row ``i`` as a :class:`TableRow` (cells and row located where known)."""
        spans = self.cell_spans(i)
        cells: list[Cell | None] = []
        for j, col in enumerate(self.columns):
            k = col[i]
            if k < 0:
                cells.append(None)
                continue
            c = self.vocab[j][k]
            span = spans[j] if j < len(spans) else None
            cells.append(c if span is None else Cell(c.term, c.hedges, c.variable, span))
        n_in, n_out = (self.shapes[i] if self.shapes is not None
                       else (self.n_inputs, len(self.columns) - self.n_inputs))
        return TableRow(tuple(cells[:n_in]),
                        tuple(cells[self.n_inputs:self.n_inputs + n_out]),
                        self.weights[i], self.row_span(i))

    # ------------------------------------------------------------ equality (spans excluded)
    def key(self) -> tuple:
        """The rows' content without positions: what equality and hashing compare."""
        if self._key is None:
            cols = tuple(tuple(None if k < 0 else self.vocab[j][k] for k in col)
                         for j, col in enumerate(self.columns))
            shapes = self.shapes or ((self.n_inputs, len(self.columns) - self.n_inputs),) * len(
                self)
            rows = tuple(
                (tuple(c[i] for c in cols[:n_in]),
                 tuple(c[i] for c in cols[self.n_inputs:self.n_inputs + n_out]),
                 self.weights[i])
                for i, (n_in, n_out) in enumerate(shapes))
            self._key = rows
        return self._key

    def __eq__(self, other: object) -> bool:
        if isinstance(other, TableRows):
            return self is other or self.key() == other.key()
        if isinstance(other, (tuple, list)):
            return len(other) == len(self) and all(
                isinstance(o, TableRow) and (o.inputs, o.outputs, o.weight) == k
                for o, k in zip(other, self.key(), strict=True))
        return NotImplemented

    def __hash__(self) -> int:
        return hash(self.key())

    def __repr__(self) -> str:
        return f"TableRows({list(self)!r})"
