"""semantics.conditioning: the outputs float cannot hold to 1e-5 of the range by construction
(the float C header lists them; the strict fuzzer exempts exactly them)."""

from __future__ import annotations

import pytest

import fuzzydsl
from fuzzydsl.semantics.conditioning import float_ill_conditioned

BASE = """
system s {
  input a [0, 10] {
    term lo = triangle(0, 2, 6)
    term hi = triangle(4, 8, 10)
  }
  input b [0, 10] {
    term lo = ramp(10, 0)
  }
  output y [0, 1] {
    defuzzify %(dfz)s
    %(agg)s
    term p = %(term)s
    term q = %(q)s
  }
  rules {
    and %(and)s
    or %(or)s
    activation %(act)s
    %(imp)s
    if a is lo %(join)s b is lo then y is p
    if a is hi then y is q
  }
}
"""
SMOOTH = {"dfz": "centroid", "term": "triangle(0, 0.2, 0.5)", "and": "drastic_product",
          "or": "maximum", "act": "general", "join": "or", "q": "triangle(0.5, 0.8, 1)",
          "agg": "aggregate maximum", "imp": "implication minimum"}
WEIGHTED = {"agg": "", "imp": ""}


def ill(**changes: str) -> dict[str, str]:
    return float_ill_conditioned(fuzzydsl.parse(BASE % {**SMOOTH, **changes}))


def test_continuous_system_has_no_exception() -> None:
    # drastic_product is the conjunction, but no rule conjoins: nothing jumps
    assert ill() == {}


@pytest.mark.parametrize(("changes", "word"), [
    ({"join": "and"}, "conjunction drastic_product"),
    ({"or": "nilpotent_maximum"}, "disjunction nilpotent_maximum"),
    ({"act": "highest"}, "activation highest"),
    ({"act": "threshold(>=, 0.3)"}, "activation threshold"),
    ({"dfz": "largest_of_maximum"}, "largest_of_maximum"),
    ({"imp": "implication nilpotent_minimum"}, "implication nilpotent_minimum"),
    ({"agg": "aggregate drastic_sum"}, "aggregation drastic_sum"),
    ({"dfz": "weighted_average", "term": "s_shape(0, 1)", **WEIGHTED}, "inverse of s_shape"),
    ({"dfz": "weighted_sum", "term": "sigmoid(0.5, 10)", **WEIGHTED}, "inverse of sigmoid"),
])
def test_each_class_is_named(changes: dict[str, str], word: str) -> None:
    got = ill(**changes)
    assert list(got) == ["y"] and word in got["y"]


def test_well_conditioned_inverse_is_not_excepted() -> None:
    # a ramp's inverse is linear in the degree: float holds it
    assert ill(dfz="weighted_average", term="ramp(0, 1)", q="ramp(1, 0)",
               **WEIGHTED) == {}
