"""Expand rule tables into plain rules: the one definition of what a table row means."""

from __future__ import annotations

from collections.abc import Iterator

from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.table_rows import TableRows


def row_rule(table: ir.RuleTable, row: ir.TableRow) -> ir.Rule | None:
    """The rule a table row stands for: its non-``/`` input cells joined with ``and`` (left to
    right), its non-``/`` output cells as consequents. A row with no input or no output cell
    is meaningless and yields None (validation reports it)."""
    props_in = [
        ir.Proposition(cell.variable or header, cell.term, cell.hedges, cell.span)
        for header, cell in zip(table.inputs, row.inputs, strict=False)
        if cell is not None
    ]
    props_out = tuple(
        ir.Proposition(cell.variable or header, cell.term, cell.hedges, cell.span)
        for header, cell in zip(table.outputs, row.outputs, strict=False)
        if cell is not None
    )
    if not props_in or not props_out:
        return None
    antecedent: ir.Antecedent = props_in[0]
    for p in props_in[1:]:
        antecedent = ir.And(antecedent, p, row.span)
    return ir.Rule(antecedent, props_out, row.weight, True, row.span)


def table_rules(table: ir.RuleTable) -> Iterator[ir.Rule]:
    """``row_rule`` of each row, read from the table's columns (no row or cell objects)."""
    rows = table.rows
    if not isinstance(rows, TableRows):  # pragma: no cover - RuleTable converts its rows
        yield from (r for r in (row_rule(table, row) for row in rows) if r is not None)
        return
    n_in, cols = rows.n_inputs, rows.columns
    heads = (*table.inputs, *("",) * max(0, n_in - len(table.inputs)), *table.outputs,
             *("",) * len(rows.columns))  # (cells past the header: as under labels)
    # per column and distinct cell: its proposition's (variable, term, hedges)
    props = [[(c.variable or h, c.term, c.hedges) for c in cells]
             for h, cells in zip(heads, rows.vocab, strict=False)]
    shown_in = min(n_in, len(table.inputs))  # cells past the header are not part of the rule
    prop, and_, rule = ir.Proposition, ir.And, ir.Rule
    for i, weight in enumerate(rows.weights):
        shape = rows.shapes[i] if rows.shapes is not None else (n_in, len(cols) - n_in)
        spans = rows.cell_spans(i) if rows.places is not None else None
        span = rows.row_span(i)
        ante: ir.Antecedent | None = None
        for j in range(min(shape[0], shown_in)):
            k = cols[j][i]
            if k >= 0:
                v, t, h = props[j][k]
                p = prop(v, t, h, spans[j] if spans else None)
                ante = p if ante is None else and_(ante, p, span)
        cons = []
        for j in range(n_in, n_in + min(shape[1], len(table.outputs))):
            k = cols[j][i]
            if k >= 0:
                v, t, h = props[j][k]
                cons.append(prop(v, t, h, spans[j] if spans else None))
        if ante is not None and cons:
            yield rule(ante, tuple(cons), weight, True, span)


def block_rules(block: ir.RuleBlock) -> Iterator[ir.Rule]:
    """The rules of a block in order, tables expanded row by row."""
    for item in block.items:
        if isinstance(item, ir.Rule):
            yield item
        else:
            yield from table_rules(item)


def expand_tables(system: ir.System) -> ir.System:
    """The same system with every table replaced by its rules."""
    from dataclasses import replace

    blocks = tuple(replace(b, items=tuple(block_rules(b))) for b in system.blocks)
    return replace(system, blocks=blocks)
