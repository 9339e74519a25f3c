"""Table lines read whole (the ROWS terminal) and token by token give the same IR."""

from __future__ import annotations

import pytest

from fuzzydsl.errors import FzErrors, Span
from fuzzydsl.ir import nodes as ir
from fuzzydsl.lang.parser import parse

HEAD = """system s {
  input a [0, 1] { term lo = triangle(0, 0, 1)  term hi = triangle(0, 1, 1) }
  input b [0, 1] { term lo = triangle(0, 0, 1)  term hi = triangle(0, 1, 1) }
  output y [0, 1] { defuzzify centroid  aggregate maximum
    term lo = triangle(0, 0, 1)  term hi = triangle(0, 1, 1) }
  rules { and minimum  implication minimum
    table {
"""


def _table(body: str) -> ir.RuleTable:
    system = parse(HEAD + body + "    }\n  }\n}\n", "t.fz")
    table = system.blocks[0].items[0]
    assert isinstance(table, ir.RuleTable)
    return table


def _cells(table: ir.RuleTable) -> list[tuple]:
    return [tuple((c.term, c.hedges, c.variable, c.span) if c else None
                  for c in (*r.inputs, *r.outputs)) + (r.weight, r.span) for r in table.rows]


def test_well_formed_lines_locate_every_cell_and_weight_the_right_row() -> None:
    # lines 8-11: header, then rows; the third row has a weight, the fourth a hedge
    t = _table("      a | b => y\n      lo | hi => lo\n\thi |  / => very hi with 0.5\n"
               "      lo|lo=>hi   # a comment\n")
    assert t.inputs == ("a", "b") and t.outputs == ("y",)
    assert [r.weight for r in t.rows] == [1.0, 0.5, 1.0]
    assert t.rows[0].span == Span("t.fz", 9, 7)
    # (spans are not part of the IR's ==: compared apart)
    assert t.rows[0].inputs[1] == ir.Cell("hi", (), None)
    assert t.rows[0].inputs[1].span == Span("t.fz", 9, 12)
    assert t.rows[1].inputs[1] is None
    assert t.rows[1].outputs[0] == ir.Cell("hi", ("very",), None)
    assert t.rows[1].outputs[0].span == Span("t.fz", 10, 13)
    assert t.rows[1].span == Span("t.fz", 10, 2)
    assert t.rows[2].outputs[0].span == Span("t.fz", 11, 14)


def test_lines_read_whole_equal_lines_read_token_by_token() -> None:
    rows = ["lo | hi => lo", "hi | / => very hi", "lo | lo => hi"]
    whole = _table("      a | b => y\n" + "".join(f"      {r}\n" for r in rows))
    # a trailing bar before `with` is read token by token (not the ROWS shape)
    split = _table("      a | b => y\n" + "".join(f"      {r} | with 1\n" for r in rows))
    assert _cells(whole) == _cells(split)


def test_a_bad_line_among_good_ones_is_reported_at_its_place() -> None:
    with pytest.raises(FzErrors) as err:
        _table("      a | b => y\n      lo | hi => lo\n      lo | | hi => lo\n"
               "      hi | hi => hi\n")
    assert "t.fz:10:" in str(err.value) and "empty table cell" in str(err.value)
    with pytest.raises(FzErrors) as err:
        _table("      a | b => y\n      lo | hi => lo\n      hi | mid => lo\n")
    assert "t.fz:10:12" in str(err.value) and "unknown term 'mid'" in str(err.value)


def test_syntax_errors_in_a_table_name_cells_not_the_whole_line_terminal() -> None:
    from fuzzydsl.errors import FzError

    with pytest.raises(FzError) as err:
        _table("      a | b => y\n      lo | hi => lo\n      = lo\n")
    assert "t.fz:10:7" in str(err.value)
    assert err.value.hint == "expected '/', '=>', '|', '}', cell"
