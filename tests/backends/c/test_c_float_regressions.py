"""Float C regressions found by the strict fuzzer (test_c_strict_fuzz), kept as fixed cases.

Each holds the float build to NumPy's evaluation of the binary32-rounded system within 1e-5
of the output range, on the row where it once failed."""

from __future__ import annotations

import numpy as np
import pytest
from c_support import binary32, tool

import fuzzydsl
from fuzzydsl.backends.c.build import DEFAULT_FLAGS, compile_many

pytestmark = pytest.mark.skipif(tool("gcc") is None, reason="no C compiler (install gcc)")

#: both sigmoids of the difference are within 1e-9 of 1 at x = 8 (u = 26, v = 22): the
#: membership ~2.8e-10 is a binary32 normal number, but 1 - (1 - 2.8e-10) is 0 in binary32,
#: and a weighted average whose only weight is 0 is NaN (the fuzzer's case: a Tsukamoto
#: weighted sum, NaN in float where double gave 5.9e-9)
SIGMOID_TAIL = """
system s {
  kind takagi_sugeno
  input x [0, 10] {
    term t = sigmoid_difference(-5, 2, 2, -3)
  }
  output y [0, 10] {
    defuzzify %s weighting takagi_sugeno
    term c = constant(7)
  }
  rules {
    activation threshold(<, 0.7)
    if x is t then y is c
  }
}
"""


@pytest.mark.parametrize("dfz", ["weighted_average", "weighted_sum"])
def test_sigmoid_difference_tail_in_float(dfz: str) -> None:
    s = fuzzydsl.parse(SIGMOID_TAIL % dfz)
    X = np.array([[8.0], [9.5], [10.0], [2.0]])
    want = np.asarray(fuzzydsl.compile(binary32(s), target="numpy").evaluate(X), dtype=float)
    assert np.all(np.isfinite(want))
    got = compile_many([s], real="float", flags=DEFAULT_FLAGS)[0].evaluate(X)
    assert np.all(np.abs(got - want) <= 1e-5 * 10.0), (got, want)
