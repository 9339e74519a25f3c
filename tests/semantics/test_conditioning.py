"""semantics.conditioning: the outputs float cannot hold to 1e-5 of the range by construction
(the float C header lists them; the strict fuzzer exempts them only on the rows where
degree_sensitivity finds the row near their jump or singular slope)."""

from __future__ import annotations

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.semantics.conditioning import degree_sensitivity, float_ill_conditioned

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
    ({"act": "first(1, 0.3)"}, "activation first"),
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


def sensitivity(rows: list[list[float]], **changes: str) -> np.ndarray:
    return degree_sensitivity(fuzzydsl.parse(BASE % {**SMOOTH, **changes}), np.array(rows))


def test_sensitivity_small_away_from_jumps() -> None:
    # a continuous system: degrees moved by 2^-20 relative move y by about as much
    got = sensitivity([[1.0, 3.0], [5.0, 2.0], [7.0, 0.5]])
    assert got.shape == (3, 1) and np.all(got < 1e-5)


def test_sensitivity_large_at_a_jump_small_beside_it() -> None:
    # drastic product of a is lo (0.5 at a = 1) and b is lo: 1 at b = 0 exactly, so the
    # first rule fires only there and a degree nudged below 1 switches it off
    got = sensitivity([[1.0, 0.0], [1.0, 3.0]], join="and")
    assert got[0, 0] > 1e-2 and got[1, 0] < 1e-5


def test_double_probe_finds_the_same_jump() -> None:
    # double's probe (a few hundred ulps, flush below double's normal range) still sees the
    # degree at exactly 1, and nothing beside it
    s = fuzzydsl.parse(BASE % {**SMOOTH, "join": "and"})
    got = degree_sensitivity(s, np.array([[1.0, 0.0], [1.0, 3.0]]), rel=2.0 ** -44,
                             tiny=float(np.finfo(np.float64).tiny))
    assert got[0, 0] > 1e-2 and got[1, 0] < 1e-12


def test_cancelling_not_is_named_for_the_rules_outputs() -> None:
    # "not" of a degree within 2^-25 of 1 is 0 in binary32; "not any" is the constant 0
    got = ill(join="or b is not lo or")
    assert list(got) == ["y"] and "not of a degree near 1" in got["y"]
    assert ill(join="or b is not any or") == {}


def test_sensitivity_sees_not_not_of_a_small_degree() -> None:
    # "not not" of 4e-11: 1 - m moved up by a few binary32 units is 1, the degree 0 and the
    # only weight's average NaN (binary32's rounding); a degree of 0.37 stays put
    s = fuzzydsl.parse("""
system s {
  kind takagi_sugeno
  input x [0, 10] {
    term p = spike(0, 1)
  }
  output y [-100, 0] {
    defuzzify weighted_average
    term c = constant(-76.38)
  }
  rules {
    if x is not not p then y is c
  }
}
""")
    got = degree_sensitivity(s, np.array([[2.394], [0.1]]))
    assert got[0, 0] > 1e-2 and got[1, 0] < 1e-5
