"""Issue 16: rules from tables go through the same checks as rules written out, and what is
legal but most likely a mistake is a located warning."""

from __future__ import annotations

import pytest

from fuzzydsl.lang.parser import parse
from fuzzydsl.passes.validate import warnings
from tests.passes.test_validate import GOOD, messages, table


@pytest.mark.parametrize("weight", ["2", "-0.5", "nan", "inf"])
def test_table_row_weight_is_checked_like_a_rule_weight(weight: str) -> None:
    table_msgs = messages(table(f"x | y => z\nlo | hi => a with {weight}"))
    rule = GOOD.replace("then z is a", f"then z is a with {weight}")
    assert [m for m in table_msgs if "weight" in m] == [
        f"table row weight must be in [0, 1], got {float(weight)!r}"]
    assert [m for m in messages(rule) if "weight" in m] == [
        f"rule weight must be in [0, 1], got {float(weight)!r}"]


@pytest.mark.parametrize("cell, message", [
    ("very lo", None),
    ("vary lo", "unknown hedge 'vary'"),
    ("any lo", "'any' cannot be used except as the last word"),
])
def test_table_hedges_are_checked_like_rule_hedges(cell: str, message: str | None) -> None:
    found = messages(table(f"x | y => z\n{cell} | hi => a"))
    assert (message in found) if message else found == []


def test_consequent_on_an_input_is_refused_in_a_table() -> None:
    assert "'x' is an input: a consequent must be an output variable" in messages(
        table("x | y => z | x\nlo | hi => a | lo"))


def test_unknown_label_column_does_not_invent_a_variable() -> None:
    [msg] = [e for e in messages(table("qq | y => z\nlo | hi => a"))]
    assert msg == "column 'qq' is not a declared input variable, and its cell does not name one"
    assert "qq_x" not in msg


def _warnings(text: str) -> list[str]:
    return [w.render().splitlines()[0] for w in warnings(parse(text, "w.fz"))]


def test_good_system_has_no_warnings() -> None:
    assert _warnings(GOOD) == []


def test_term_outside_its_range_is_a_located_warning() -> None:
    text = GOOD.replace("term hi = triangle(5, 10, 10)", "term hi = triangle(20, 30, 40)")
    assert _warnings(text) == [
        "w.fz:2:49: warning: term 'x.hi' is 0 over the whole range [0, 10] of input 'x'"]


def test_shoulder_terms_reaching_past_the_range_are_not_warned() -> None:
    text = GOOD.replace("term hi = triangle(5, 10, 10)", "term hi = trapezoid(5, 10, 20, 30)")
    assert _warnings(text) == []


def test_takagi_sugeno_constant_outside_the_range_is_warned() -> None:
    text = GOOD.replace("defuzzify centroid\n    aggregate maximum", "defuzzify weighted_average")
    text = text.replace("term a = triangle(0, 0.25, 0.5)", "term a = constant(3)").replace(
        "term b = triangle(0.5, 0.75, 1)", "term b = constant(1)").replace(
        "    implication minimum\n", "")
    [w] = _warnings(text)
    assert "constant 3 lies outside the range [0, 1] of output 'z'" in w


def test_property_interval_past_the_range_is_warned() -> None:
    text = GOOD.replace("  rules {", "  property monotone increasing z in x over [5, 200]\n"
                        "  rules {")
    [w] = _warnings(text)
    assert "'over [5, 200]' reaches outside the range [0, 10] of input 'x'" in w


def test_empty_rule_block_is_warned_and_empty_table_refused() -> None:
    empty = GOOD.split("  rules {")[0] + "  rules { }\n}\n"
    assert _warnings(empty) == ["w.fz:10:3: warning: rule block has no rules"]
    assert "a rule table needs input and output columns" in messages(table(""))
    assert _warnings(table("x | y => z")) == ["w.fz:12:1: warning: rule table without rows"]
