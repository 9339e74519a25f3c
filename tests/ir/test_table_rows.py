"""Rule tables stored by column (fuzzydsl.ir.table_rows): the same rows, equality, positions
and findings as a tuple of rows, for big tables read from text and tables built in code."""

from __future__ import annotations

import pickle
from dataclasses import replace

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzydsl import testing
from fuzzydsl.errors import FzErrors, Span
from fuzzydsl.full_tables import full_table_fz
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir import serialize
from fuzzydsl.ir.table_rows import TableRows, cell_offsets
from fuzzydsl.lang.parser import parse
from fuzzydsl.lang.printer import to_text
from fuzzydsl.passes import validate as validate_mod
from fuzzydsl.passes.tables import block_rules

SIZES = (3, 3, 2)  # 18 rules


def _table(system: ir.System) -> ir.RuleTable:
    table = system.blocks[0].items[0]
    assert isinstance(table, ir.RuleTable)
    return table


def test_cell_offsets_find_each_cell_of_a_row_as_written() -> None:
    assert cell_offsets("a | very b=>  c|d") == [0, 4, 14, 16]
    assert cell_offsets("/ => x") == [0, 5]


def test_rows_built_in_code_equal_and_hash_as_their_tuple() -> None:
    rows = (ir.TableRow((ir.Cell("lo"), None), (ir.Cell("hi", ("very",)),), 0.5),
            ir.TableRow((ir.Cell("hi", (), "x"), ir.Cell("lo")), (ir.Cell("lo"),)))
    table = ir.RuleTable(("x", "z"), ("y",), rows)
    assert isinstance(table.rows, TableRows)
    assert table.rows == rows and rows == table.rows and tuple(table.rows) == rows
    assert table.rows[-1] == rows[-1] and table.rows[:1] == rows[:1]
    assert table == ir.RuleTable(("x", "z"), ("y",), list(rows))
    assert hash(table) == hash(ir.RuleTable(("x", "z"), ("y",), rows))
    assert table != ir.RuleTable(("x", "z"), ("y",), rows[:1])
    assert table.rows != (replace(rows[0], weight=0.25), rows[1])
    with pytest.raises(IndexError):
        table.rows[2]


def test_a_full_table_read_from_text_keeps_rows_cells_and_their_places() -> None:
    text = full_table_fz(SIZES)
    system = parse(text, "big.fz")
    table = _table(system)
    assert len(table.rows) == 18
    # one distinct cell per term and column, not one per row
    assert [len(v) for v in table.rows.vocab] == [3, 3, 2, len({r.outputs for r in table.rows})]
    lines = text.splitlines()
    for row in table.rows:
        line = lines[row.span.line - 1]
        assert row.span.file == "big.fz" and line[row.span.column - 1:].startswith("t")
        for c in (*row.inputs, *row.outputs):
            assert c is not None and c.span is not None and c.span.line == row.span.line
            assert line[c.span.column - 1:].startswith(c.term)
    # JSON keeps the places, equality ignores them, pickling keeps both
    again = serialize.loads(serialize.dumps(system))
    assert again == system and _table(again).rows[7].inputs[2].span == table.rows[7].inputs[2].span
    assert pickle.loads(pickle.dumps(system)) == system
    assert parse(to_text(system)) == system
    rules = list(block_rules(system.blocks[0]))
    assert len(rules) == 18 and rules[5].span == table.rows[5].span


def test_a_bad_cell_deep_in_a_big_table_is_reported_at_its_place() -> None:
    lines = full_table_fz(SIZES).splitlines()
    k = next(i for i, s in enumerate(lines) if "=>" in s and "|" in s) + 12  # the 12th row
    row = lines[k]
    start = row.index("|", row.index("|") + 1) + 2  # the third cell (0-based), a 2-letter term
    lines[k] = row[:start] + "t7" + row[start + 2:]
    col = start + 1
    with pytest.raises(FzErrors) as err:
        parse("\n".join(lines), "big.fz")
    assert str(Span("big.fz", k + 1, col)) in str(err.value)
    assert "unknown term 't7' in variable 'x2'" in str(err.value)


@pytest.mark.parametrize("body, found", [
    ("      a | b => y\n      lo | hi => lo\n      lo => hi\n", "table row 2 has 1 => 1 cells"),
    ("      a | b => y\n      lo | hi => lo\n      / | / => hi\n", "at least one input"),
    ("      a | b => y\n      lo | hi => lo with 2\n", "weight must be in [0, 1]"),
    ("      a | q => y\n      lo | hi => lo\n", "column 'q'"),
    ("      a | b => y\n      lo | any => lo\n", "write '/' for don't care"),
])
def test_rows_that_break_a_rule_are_found_as_row_by_row(body: str, found: str) -> None:
    head = """system s {
  input a [0, 1] { term lo = triangle(0, 0, 1)  term hi = triangle(0, 1, 1) }
  input b [0, 1] { term lo = triangle(0, 0, 1)  term hi = triangle(0, 1, 1) }
  output y [0, 1] { defuzzify centroid  aggregate maximum
    term lo = triangle(0, 0, 1)  term hi = triangle(0, 1, 1) }
  rules { and minimum  implication minimum
    table {
"""
    with pytest.raises(FzErrors) as err:
        parse(head + body + "    }\n  }\n}\n", "t.fz")
    assert found in str(err.value)


def _errors(system: ir.System) -> list[str]:
    try:
        validate_mod.validate(system)
    except FzErrors as errors:
        return [str(e) for e in errors.errors]
    return []


@st.composite
def _mutated(draw: st.DrawFn) -> ir.System:
    """A valid system with tables, and perhaps one table cell, weight or setting spoilt."""
    system = draw(testing.systems(tables=True))
    what = draw(st.sampled_from(("none", "term", "weight", "hedge", "conjunction", "any")))
    blocks = list(system.blocks)
    for b, block in enumerate(blocks):
        for i, item in enumerate(block.items):
            if not isinstance(item, ir.RuleTable) or not item.rows or what == "none":
                continue
            rows = list(item.rows)
            k = draw(st.integers(0, len(rows) - 1))
            r = rows[k]
            cells = [c for c in r.inputs if c is not None]
            if what == "weight":
                rows[k] = replace(r, weight=1.5)
            elif what == "conjunction":
                blocks[b] = replace(block, conjunction=None)
                break
            elif cells:
                j = r.inputs.index(cells[0])
                bad = {"term": replace(cells[0], term="zz_nope"),
                       "hedge": replace(cells[0], hedges=("nope",)),
                       "any": replace(cells[0], term="any")}[what]
                rows[k] = replace(r, inputs=(*r.inputs[:j], bad, *r.inputs[j + 1:]))
            items = list(blocks[b].items)
            items[i] = replace(item, rows=tuple(rows))
            blocks[b] = replace(blocks[b], items=tuple(items))
            break
    return replace(system, blocks=tuple(blocks))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_mutated())
def test_checking_by_column_finds_what_checking_row_by_row_finds(system: ir.System) -> None:
    by_column = _errors(system)
    original = validate_mod._Checker.table_sound
    try:
        validate_mod._Checker.table_sound = lambda self, t, b: False  # type: ignore[method-assign]
        by_row = _errors(system)
    finally:
        validate_mod._Checker.table_sound = original  # type: ignore[method-assign]
    assert by_column == by_row


def test_rules_read_from_the_columns_are_the_rules_of_the_rows() -> None:
    from fuzzydsl.passes.rule_index import conjunctive_rules
    from fuzzydsl.passes.tables import row_rule

    text = full_table_fz(SIZES).replace("t1 | t0 | t1 =>", "t1 | / | very t1 =>")
    block = parse(text, "big.fz").blocks[0]
    ragged = ir.RuleTable(("x0", "x1"), ("y",), (
        ir.TableRow((ir.Cell("t0"),), (ir.Cell("o1"),), 0.5, Span("f", 3, 1)),
        ir.TableRow((ir.Cell("t0"), ir.Cell("t1"), ir.Cell("t2")), (ir.Cell("o1"), None)),
        ir.TableRow((None, None), (ir.Cell("o1"),))))
    for b in (block, replace(block, items=(ragged,))):
        (table,) = b.items
        expected = [r for r in (row_rule(table, row) for row in table.rows) if r is not None]
        got = list(block_rules(b))
        assert got == expected
        assert [r.span for r in got] == [r.span for r in expected]
        assert [[c.span for c in r.consequents] for r in got] == [
            [c.span for c in r.consequents] for r in expected]
        assert [r.antecedent.right.span if isinstance(r.antecedent, ir.And) else None
                for r in got] == [r.antecedent.right.span if isinstance(r.antecedent, ir.And)
                                  else None for r in expected]
        from fuzzydsl.passes.rule_index import _conjuncts

        assert conjunctive_rules(b) == [
            (_conjuncts(r.antecedent), [(c.variable, c.term, c.hedges) for c in r.consequents],
             r.weight, True) for r in expected]


def _index_data(index: object) -> tuple:
    import numpy as np

    def arr(a: object) -> object:
        return (a.dtype.kind, a.shape, a.tolist()) if isinstance(a, np.ndarray) else a
    return (index.leaves, index.slots, [  # type: ignore[attr-defined]
        (g.variables, g.conjunction, [arr(x) for x in g.leaves], arr(g.strides), arr(g.keys),
         arr(g.indptr), arr(g.entry_slot), arr(g.entry_weight), arr(g.entry_locals), g.n_rules)
        for g in index.groups])  # type: ignore[attr-defined]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(testing.conjunctive_systems(), st.data())
def test_tables_lowered_from_their_columns_equal_the_rule_by_rule_lowering(
        system: ir.System, data: st.DataObject) -> None:
    from fuzzydsl.passes import rule_index

    # some of the system's rules as a table (its '/', disabled inputs and outputs included)
    ins, outs = system.inputs, system.outputs
    n_rows = data.draw(st.integers(1, 12))
    rows = []
    for _ in range(n_rows):
        cells_in = tuple(data.draw(st.sampled_from([None, *(ir.Cell(t.name) for t in v.terms)]))
                         for v in ins)
        cells_out = tuple(data.draw(st.sampled_from([None, *(ir.Cell(t.name) for t in o.terms)]))
                          for o in outs)
        rows.append(ir.TableRow(cells_in, cells_out, data.draw(st.sampled_from([1.0, 0.5]))))
    table = ir.RuleTable(tuple(v.name for v in ins), tuple(o.name for o in outs), rows)
    block = system.blocks[0]
    where = data.draw(st.integers(0, len(block.items)))
    items = (*block.items[:where], table, *block.items[where:], table)
    system = replace(system, blocks=(replace(block, items=items), *system.blocks[1:]))
    if data.draw(st.booleans()):
        system = replace(system, inputs=(replace(ins[0], enabled=False), *ins[1:]))
    if data.draw(st.booleans()):
        system = replace(system, outputs=(replace(outs[0], enabled=False), *outs[1:]))
    blocks = [(b, rule_index.conjunctive_rules(b)) for b in system.blocks if b.enabled]
    assert any(r.tables for _, r in blocks)
    by_column = rule_index.lower(system, blocks)
    by_rule = rule_index.lower(system, [(b, list(r)) for b, r in blocks])  # no table runs
    assert _index_data(by_column) == _index_data(by_rule)
