"""C regressions found by the slow strict fuzzer (test_c_strict_fuzz), kept as fixed cases:
strict-flag builds (gcc and clang) and float values against NumPy's evaluation of the
binary32-rounded system within 1e-5 of the output range, on the rows where they once failed."""

from __future__ import annotations

import numpy as np
import pytest
from c_support import STRICT, binary32, compile_headers, tool

import fuzzydsl
from fuzzydsl.backends.c.build import DEFAULT_FLAGS, compile_many
from fuzzydsl.backends.c.render import render_header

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


#: an output term wholly outside the output's range (r) is 0 on every grid point: its
#: triggered degrees were set and never read, an error under -Werror (gcc's
#: -Wunused-but-set-variable); also through a minimum implication's join of two slots
OUTSIDE_TERM = """
system s {
  input a [0, 1] {
    term lo = ramp(1, 0)
    term hi = ramp(0, 1)
  }
  output y [0, 10] {
    defuzzify %(dfz)s
    aggregate maximum
    term p = triangle(0, 5, 10)
    term r = cosine(15, 2)
  }
  rules {
    implication %(imp)s
    activation %(act)s
    if a is lo then y is p
    if a is hi then y is r
    if a is lo then y is r with 0.5
  }
}
"""


@pytest.mark.parametrize("imp", ["minimum", "algebraic_product"])
@pytest.mark.parametrize("act", ["general", "highest(2)"])
@pytest.mark.parametrize("dfz", ["centroid", "bisector", "largest_of_maximum",
                                 "centroid exact"])
def test_output_term_outside_its_range_builds_strict(dfz: str, act: str, imp: str,
                                                     tmp_path) -> None:
    s = fuzzydsl.parse(OUTSIDE_TERM % {"dfz": dfz, "act": act, "imp": imp})
    ccs = [cc for cc in ("gcc", "clang") if tool(cc)]
    for real in ("double", "float"):
        flags = STRICT + (("-Wdouble-promotion",) if real == "float" else ())
        headers = [("fz_", render_header(s, real=real, prefix="fz"))]
        for cc in ccs:
            proc = compile_headers(headers, flags, tmp_path, cc=cc)
            assert proc.returncode == 0, f"{cc} {real}:\n{proc.stderr[:2000]}"
    X = np.array([[0.0], [0.3], [1.0]])
    want = np.asarray(fuzzydsl.compile(s, target="numpy").evaluate(X), dtype=float)
    got = compile_many([s], real="double", flags=DEFAULT_FLAGS)[0].evaluate(X)
    assert np.allclose(got, want, rtol=0, atol=1e-9, equal_nan=True), (got, want)


#: a semi-ellipse 1.5e-4 inside its end (r = 0.21): r^2 - (x - c)^2 cancelled in binary32 to
#: an error of 1.9e-5 of the range after a hedge and a weighted sum; (x - s)(e - x) does not
SEMI_ELLIPSE_END = """
system s {
  kind takagi_sugeno
  input bg [-100, -99.5] {
    term vud = semi_ellipse(-100.06201123951159, -99.6374998)
  }
  output i [-71.2, -45.9] {
    defuzzify weighted_sum weighting takagi_sugeno
    term c = constant(-50)
  }
  rules {
    if bg is extremely vud then i is c with 0.6774033369633355
  }
}
"""


def test_semi_ellipse_near_its_end_in_float(tmp_path) -> None:
    s = fuzzydsl.parse(SEMI_ELLIPSE_END)
    X = np.array([[-99.63764953613281], [-99.6375], [-99.64], [-100.0], [-99.85]])
    X = X.astype(np.float32).astype(float)
    want = np.asarray(fuzzydsl.compile(binary32(s), target="numpy").evaluate(X), dtype=float)
    got = compile_many([s], real="float", flags=DEFAULT_FLAGS)[0].evaluate(X)
    width = 71.2 - 45.9
    assert np.array_equal(np.isnan(got), np.isnan(want))
    ok = np.isnan(want) | (np.abs(got - want) <= 1e-5 * width)
    assert np.all(ok), (got, want)
    ccs = [cc for cc in ("gcc", "clang") if tool(cc)]
    for cc in ccs:
        proc = compile_headers([("fz_", render_header(s, real="float", prefix="fz"))],
                               (*STRICT, "-Wdouble-promotion"), tmp_path, cc=cc)
        assert proc.returncode == 0, proc.stderr[:2000]
