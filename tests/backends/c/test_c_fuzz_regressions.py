"""C regressions found by the slow strict fuzzer (test_c_strict_fuzz), kept as fixed cases:
strict-flag builds (gcc and clang) and float values against NumPy's evaluation of the
binary32-rounded system within 1e-5 of the output range, on the rows where they once failed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from c_support import STRICT, binary32, compile_headers, float_exempt, near_jump, tool

import fuzzydsl
from fuzzydsl import ir
from fuzzydsl.backends.c.build import DEFAULT_FLAGS, compile_many
from fuzzydsl.backends.c.render import render_header

pytestmark = pytest.mark.skipif(tool("gcc") is None, reason="no C compiler (install gcc)")


def _assert_builds_strict_and_matches(s: ir.System, X: np.ndarray, tmp_path: Path,
                                      atol: float = 1e-9) -> None:
    """``s``'s header builds with the strict flags in double and float with every compiler
    here, and the native double build equals NumPy on ``X`` within ``atol``."""
    for real in ("double", "float"):
        flags = STRICT + (("-Wdouble-promotion",) if real == "float" else ())
        header = [("fz_", render_header(s, real=real, prefix="fz"))]
        for cc in [cc for cc in ("gcc", "clang") if tool(cc)]:
            proc = compile_headers(header, flags, tmp_path, cc=cc)
            assert proc.returncode == 0, f"{cc} {real}:\n{proc.stderr[:2000]}"
    want = np.asarray(fuzzydsl.compile(s, target="numpy").evaluate(X), dtype=float)
    got = compile_many([s], real="double", flags=DEFAULT_FLAGS)[0].evaluate(X)
    assert np.allclose(got, want, rtol=0, atol=atol, equal_nan=True), (got, want)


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
    _assert_builds_strict_and_matches(s, np.array([[0.0], [0.3], [1.0]]), tmp_path)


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


#: an einstein sum of a plateau at 0.9998 with a small falling term: its derivative in the
#: small one is 1 - 0.9998^2 ~ 4e-4, so the double values along the plateau fall by ~4e-8 per
#: grid point, under binary32's unit (6e-8): float holds several of them equal (or in the
#: other order) and a maximum method picks another point. degree_sensitivity once missed it
#: (it moved the degrees and memberships, not the rounded joined values): the fuzzer's case
#: was a largest_of_maximum 0.06 of the range off (nilpotent_minimum implication)
FLAT_SUM = """
system s {
  input a [0, 1] {
    term hi = ramp(0, 1)
  }
  input b [0, 1] {
    term on = ramp(0, 1)
  }
  output y [0, 10] {
    defuzzify %s resolution 21 grid linspace
    aggregate einstein_sum
    term flat = trapezoid(-1, 2, 8, 11)
    term fall = ramp(10, 0)
  }
  rules plateau {
    implication %s
    if a is hi then y is flat
  }
  rules tail {
    implication algebraic_product
    if b is on then y is fall
  }
}
"""
#: rows near the tie (a plateau at 0.9998 beside a small second term), then rows away from it
FLAT_ROWS = [[0.9998, 0.002], [0.9998, 0.001], [0.9998, 0.0005], [0.9998, 0.0002],
             [0.6, 0.2], [0.9, 0.001], [0.9998, 0.3]]


@pytest.mark.parametrize("imp", ["algebraic_product", "nilpotent_minimum"])
@pytest.mark.parametrize("dfz", ["largest_of_maximum", "smallest_of_maximum",
                                 "mean_of_maximum"])
def test_maximum_of_a_flat_sum_in_float_is_exempt_only_near_the_tie(dfz: str, imp: str) -> None:
    from fuzzydsl.semantics.conditioning import degree_sensitivity, float_ill_conditioned

    s = fuzzydsl.parse(FLAT_SUM % (dfz, imp))
    assert dfz in float_ill_conditioned(s)["y"]
    X = np.array(FLAT_ROWS).astype(np.float32).astype(float)
    ref = binary32(s)
    want = np.asarray(fuzzydsl.compile(ref, target="numpy").evaluate(X), dtype=float)[:, 0]
    got = compile_many([s], real="float", flags=DEFAULT_FLAGS)[0].evaluate(X)[:, 0]
    sens = degree_sensitivity(ref, X)[:, 0]
    off = np.abs(got - want) > 1e-5 * 10.0
    # every float disagreement is on a row the probe finds near the tie (the fuzzer's
    # exemption); the rows away from the tie are held to 1e-5 and are not exempt
    assert np.all(sens[off] > 1e-5), (got, want, sens)
    assert np.all(sens[4:] <= 1e-5) and not off[4:].any(), (got, want, sens)
    assert np.all(sens[:4] > 1e-5), sens


#: the fuzzer's system (test_c_strict_fuzz, slow): C float's largest_of_maximum of e2_1h1y
#: at -70.365 where NumPy gives -74.875, on a row degree_sensitivity found 0 for
OPEN_LOM_CASE = Path(__file__).parent / "data" / "float_lom_flat_sum.fz"


def test_fuzzer_largest_of_maximum_case_is_near_its_tie() -> None:
    from fuzzydsl.semantics.conditioning import degree_sensitivity

    s = fuzzydsl.parse(OPEN_LOM_CASE.read_text())
    X = np.array([[-99.68724060058594, 1e30, 69.6019058227539, -30.999643325805664]])
    X = X.astype(np.float32).astype(float)
    ref = binary32(s)
    want = np.asarray(fuzzydsl.compile(ref, target="numpy").evaluate(X), dtype=float)
    got = compile_many([s], real="float", flags=DEFAULT_FLAGS)[0].evaluate(X)
    j = s.output_names.index("e2_1h1y")
    # binary32 ties the plateau's points 39..46 (double falls by 4e-9 per point there): C
    # float's -70.365 is the largest of those; the probe now sees the row as near the tie
    assert abs(want[0, j] - (-74.875)) < 1e-9 and abs(got[0, j] - (-70.365385)) < 1e-4
    assert degree_sensitivity(ref, X)[0, j] > 1e-5


#: a discrete term with two breakpoints 0.027 apart at 60 (the fuzzer's case: a Takagi-Sugeno
#: weighted average 2.6e-5 of the range off at x = 60.5): the float header held the points
#: rounded to binary32 but the slopes folded from the doubles, which differ by 1e-4 relative
#: (60.50234 - 60.475 is 0.02734 in double, 0.027344 between the rounded points)
CLOSE_BREAKPOINTS = """
system s {
  input x [60, 60.5] {
    term w = discrete(60.2875, 0.45, 60.475, 0.85, 60.502340918529455, 0, 60.5875, 0.55)
  }
  output y [0, 10] {
    defuzzify weighted_sum weighting takagi_sugeno
    term c = constant(100)
  }
  rules {
    if x is w then y is c
  }
}
"""


def test_discrete_slopes_from_the_rounded_points_in_float() -> None:
    s = fuzzydsl.parse(CLOSE_BREAKPOINTS)
    X = np.array([[60.5], [60.49], [60.48], [60.3], [60.0]]).astype(np.float32).astype(float)
    want = np.asarray(fuzzydsl.compile(binary32(s), target="numpy").evaluate(X), dtype=float)
    got = compile_many([s], real="float", flags=DEFAULT_FLAGS)[0].evaluate(X)
    assert np.all(np.abs(got - want) <= 1e-5 * 10.0), (got, want)


#: a spike 24 units from its centre: exp(-118) ~ 8e-52 is 0 in binary32, though "somewhat"
#: of it (9e-26) is a normal number: float has no activation (NaN) where double has a weight
#: of 9e-26 (the fuzzer's case: C float NaN, NumPy 48.96 after lock_range). The stated
#: exception (memberships below binary32's normal range, before their hedges) covers it
TINY_SPIKE = """
system s {
  kind takagi_sugeno
  input a [-100, -82.9] {
    term z = spike(-104.27759666456888, 2.0190256256765076)
  }
  output w [48.96, 89.26] {
    defuzzify weighted_sum
    lock_range true
    term k = constant(60)
  }
  rules {
    if a is somewhat z then w is k
  }
}
"""


def test_membership_below_binary32_normal_range_is_the_stated_exception() -> None:
    s = fuzzydsl.parse(TINY_SPIKE)
    X = np.array([[-80.51513671875], [-100.0], [-103.0]])
    want = np.asarray(fuzzydsl.compile(binary32(s), target="numpy").evaluate(X), dtype=float)
    got = compile_many([s], real="float", flags=DEFAULT_FLAGS)[0].evaluate(X)
    exempt = float_exempt(binary32(s), X)[:, 0]
    assert exempt.tolist() == [True, False, False]
    assert np.isnan(got[0, 0]) and want[0, 0] == float(np.float32(48.96))
    assert np.allclose(got[1:], want[1:], rtol=0, atol=1e-5 * 40.3)


#: a Gaussian degree of 5e-4 clips a triangle into a plateau of 13 grid points: the
#: bisector's 6/13 and 7/13 of the area straddle half equally, and the last bit of C's and
#: NumPy's exp decides between them (test_c_rule_tables drew it: one grid step off in double)
BISECTOR_TIE = """
system s {
  input x [-1, 1] {
    term g = gaussian(0, 0.3333333333333333)
  }
  output y [-1, 1] {
    defuzzify bisector resolution 51
    aggregate maximum
    term o = triangle(-1.5, -1, -0.5)
  }
  rules {
    implication minimum
    if x is g then y is o
  }
}
"""


def test_bisector_straddling_tie_is_named_and_found() -> None:
    from fuzzydsl.semantics.conditioning import float_ill_conditioned

    s = fuzzydsl.parse(BISECTOR_TIE)
    assert "bisector" in float_ill_conditioned(s)["y"]
    # a plateau of 13 points (tie), then degrees that clip fewer points or a single point
    X = np.array([[-1.2928799], [-1.2126775], [0.0], [0.3]])
    jump = near_jump(s, X, "double")[:, 0]
    assert jump[:2].all() and not jump[2:].any(), jump
    want = np.asarray(fuzzydsl.compile(s, target="numpy").evaluate(X), dtype=float)
    got = compile_many([s], real="double", flags=DEFAULT_FLAGS)[0].evaluate(X)
    assert np.allclose(got[2:], want[2:], rtol=0, atol=1e-12 * 2)
    # off by at most the grid step on the tied rows
    assert np.all(np.abs(got[:2] - want[:2]) <= 2.0 / 51 + 1e-12)


#: both sigmoids of the difference round to 1 in double far right of it (u = 90, v = 1808):
#: the reference's membership is 0, the complements' difference 5e-40, which "seldom" raises
#: to 1.6e-20 and a proportional activation to a full degree (the fuzzer's case: C double
#: -80.06, NumPy NaN, at an input of 1e-41; in float at -25.2, 4e-18). Double C computes
#: it as the reference does; float C uses the complements but keeps 0 below 2^-53
FAR_SIGMOID_DIFFERENCE = """
system s {
  input x [-45.5, -45] {
    term t = sigmoid_difference(-45.1968937559802, 2, 40.17180057005239, -45.0093937559802)
  }
  output y [-87, -72] {
    defuzzify mean_of_maximum
    aggregate maximum
    term k = ramp(-72.7, -80.8)
  }
  rules {
    implication minimum
    activation proportional
    if x is seldom t then y is k
  }
}
"""


@pytest.mark.parametrize("real", ["double", "float"])
def test_sigmoid_difference_far_right_is_zero_as_in_the_reference(real: str) -> None:
    s = fuzzydsl.parse(FAR_SIGMOID_DIFFERENCE)
    X = np.array([[1e-41], [0.0], [-25.2], [-44.0], [-45.1], [-45.3]])
    X = X.astype(np.float32).astype(float)
    ref = binary32(s) if real == "float" else s
    want = np.asarray(fuzzydsl.compile(ref, target="numpy").evaluate(X), dtype=float)
    assert np.isnan(want[:3]).all() and np.isfinite(want[4:]).all()
    got = compile_many([s], real=real, flags=DEFAULT_FLAGS)[0].evaluate(X)
    tol = (1e-12 if real == "double" else 1e-5) * 15
    assert np.array_equal(np.isnan(got), np.isnan(want)), (got, want)
    ok = np.isnan(want) | (np.abs(got - want) <= tol)
    assert ok.all(), (got, want)


#: "extremely not" of a sigmoid difference 6e-8 below 1: 1 - w is all rounding (binary32
#: holds w as 1, so the degree is 0 in float and 6.9e-15 in double), and "lowest" picks
#: another rule (the fuzzer's case: 0.17 of the range off). degree_sensitivity once nudged
#: the hedged degrees only, not the memberships under the hedges
LOWEST_OF_A_CANCELLED_NOT = """
system s {
  kind takagi_sugeno
  input x [75.14533694325789, 75.64533694325789] {
    term t = sigmoid_difference(75.02033694325789, 95.1, 36.32712851880092, 75.69533694325789)
  }
  output y [0, 10] {
    defuzzify weighted_average
    term a = constant(0)
    term b = constant(10)
  }
  rules {
    activation lowest
    if x is extremely not t then y is a
    if x is t then y is b with 0.5
  }
}
"""


def test_lowest_of_a_cancelled_not_is_found_near_its_tie() -> None:
    s = fuzzydsl.parse(LOWEST_OF_A_CANCELLED_NOT)
    X = np.array([[75.19844055175781], [75.6], [75.15]]).astype(np.float32).astype(float)
    ref = binary32(s)
    want = np.asarray(fuzzydsl.compile(ref, target="numpy").evaluate(X), dtype=float)
    got = compile_many([s], real="float", flags=DEFAULT_FLAGS)[0].evaluate(X)
    jump = near_jump(ref, X)[:, 0]
    off = np.abs(got - want)[:, 0] > 1e-5 * 10
    assert off[0] and jump[0], (got, want)
    assert not off[1:].any() and not jump[1:].any(), (got, want, jump)


#: an exact maximum of two product activations under a sum: the helper finds no cut points
#: at run time, but gcc cannot bound that through the implication codes in the table and
#: read the sort past a one-slot buffer (-Werror=array-bounds; the fuzzer's case)
EXACT_PRODUCT_SUM = """
system s {
  input a [0, 1] {
    term lo = ramp(1, 0)
    term hi = ramp(0, 1)
  }
  output y [-10, 0.45] {
    defuzzify %s exact
    aggregate unbounded_sum
    term cn = rectangle(-12.6125, -1.64)
  }
  rules {
    implication algebraic_product
    if a is lo then y is cn
    if a is hi then y is cn
  }
}
"""


@pytest.mark.parametrize("dfz", ["mean_of_maximum", "largest_of_maximum", "centroid",
                                 "bisector"])
def test_exact_products_under_a_sum_build_strict(dfz: str, tmp_path) -> None:
    s = fuzzydsl.parse(EXACT_PRODUCT_SUM % dfz)
    _assert_builds_strict_and_matches(s, np.array([[0.0], [0.3], [1.0]]), tmp_path,
                                      atol=1e-9 * 10.45)


def test_fuzzer_exact_products_case_builds_with_warnings_as_errors() -> None:
    # the native evaluator, built as the strict fuzzer builds it (gcc -O2 inlines the
    # helpers into the evaluation and then sees the out-of-bounds path)
    s = fuzzydsl.parse((Path(__file__).parent / "data" / "exact_products_sum.fz").read_text())
    flags = (*DEFAULT_FLAGS, *STRICT[1:-1])
    ev = compile_many([s], real="double", flags=flags)[0]
    X = np.array([[26.9, 88.2], [27.0, 88.0]])
    want = np.asarray(fuzzydsl.compile(s, target="numpy").evaluate(X), dtype=float)
    got = ev.evaluate(X)
    assert np.allclose(got, want, rtol=0, atol=1e-9 * 100, equal_nan=True), (got, want)


#: the output's only term is 0 on every grid point (a degenerate triangle left of the
#: range): no loop over the grid is left, and its index was declared unused
#: (-Werror=unused-variable; the fuzzer's case)
ONLY_TERM_OUTSIDE = """
system s {
  input b [-100, -64.7] {
    term a = triangle(-108.83125, -106.181875, -106.181875) height 0.197
  }
  output d [-90, -79.55] {
    defuzzify %s
    aggregate maximum
    default -86.37
    term a = triangle(-92.6125, -92.6125, -92.6125) height 0.685
  }
  rules {
    implication minimum
    if b is not a then d is a with 0.1
  }
}
"""


@pytest.mark.parametrize("dfz", ["centroid resolution 11", "bisector", "largest_of_maximum",
                                 "mean_of_maximum", "smallest_of_maximum"])
def test_only_term_outside_the_range_builds_strict(dfz: str, tmp_path) -> None:
    s = fuzzydsl.parse(ONLY_TERM_OUTSIDE % dfz)
    _assert_builds_strict_and_matches(s, np.array([[-90.0], [-70.0]]), tmp_path)


#: exact defuzzification of an output whose only term lies outside its range: no piece is
#: left, and the triggered degree and flag of a "last" activation were set and never read
#: (-Werror=unused-but-set-variable; the fuzzer's case)
EXACT_TERM_OUTSIDE = """
system s {
  input v [0, 1] {
    term t = ramp(0, 1)
  }
  output y [-100, -90] {
    defuzzify %s exact
    aggregate maximum
    default -91.9
    term n = triangle(-80, -75, -70)
  }
  rules {
    implication minimum
    activation %s
    if v is t then y is n with 0.5
  }
}
"""


@pytest.mark.parametrize("act", ["last", "general", "highest"])
@pytest.mark.parametrize("dfz", ["centroid", "mean_of_maximum"])
def test_exact_output_with_no_piece_builds_strict(dfz: str, act: str, tmp_path) -> None:
    s = fuzzydsl.parse(EXACT_TERM_OUTSIDE % (dfz, act))
    _assert_builds_strict_and_matches(s, np.array([[0.0], [0.7]]), tmp_path)


#: a hamacher_sum of 1 and a degree 2e-4 below 1 is exactly 1, but the quotient form
#: (a + b - 2ab) / (1 - ab) divides two differences of ~2e-4 that binary32 rounds by ~1e-7:
#: the degree came out 1 + 2.7e-4 (the fuzzer's case: a weighted average 2.6e-5 of the
#: range off, under 'highest' / 'first', but on no tie: the probe rightly found none).
#: 'general' here: nothing is exempt, every row is held to float's tolerance
HAMACHER_SUM_NEAR_ONE = """
system s {
  kind takagi_sugeno
  input x [0, 10] {
    term hi = ramp(0, 0.1)
    term lo = ramp(0, 10)
  }
  output y [0, 10] {
    defuzzify weighted_average
    term c = constant(10)
    term d = constant(0)
  }
  rules {
    or hamacher_sum
    if x is hi or x is not very lo then y is c
    if x is hi then y is d
  }
}
"""


def test_hamacher_sum_near_one_in_float() -> None:
    s = fuzzydsl.parse(HAMACHER_SUM_NEAR_ONE)
    X = np.linspace(0.1, 0.5, 41)[:, None].astype(np.float32).astype(float)
    want = np.asarray(fuzzydsl.compile(binary32(s), target="numpy").evaluate(X), dtype=float)
    # the 'or' is 1 (both weights 1); double's quotient keeps it to ~1e-12
    assert np.all(np.abs(want - 5.0) <= 1e-9), want
    got = compile_many([s], real="float", flags=DEFAULT_FLAGS)[0].evaluate(X)
    assert np.all(np.abs(got - want) <= 1e-5 * 10), np.max(np.abs(got - want))


#: the fuzzer's system (issue 15, slow run 9) on the row where C float was off
FUZZ_RUN9_ROW = [2.007479429244995, 15.933598518371582, 14.039871215820312]


def test_fuzzer_hamacher_sum_case_in_float() -> None:
    s = fuzzydsl.parse((Path(__file__).parent / "data" / "hamacher_sum_run9.fz").read_text())
    X = np.array([FUZZ_RUN9_ROW])
    ref = binary32(s)
    want = np.asarray(fuzzydsl.compile(ref, target="numpy").evaluate(X), dtype=float)
    got = compile_many([s], real="float", flags=DEFAULT_FLAGS)[0].evaluate(X)
    width = s.outputs[0].maximum - s.outputs[0].minimum
    assert not near_jump(ref, X).any() and not float_exempt(s, X).any()
    assert np.all(np.abs(got - want) <= 1e-5 * width), (got, want)


#: "not not" of a spike 2.4 widths out (m = 4e-11): 1 - m is 1 in binary32, so the degree
#: 1 - (1 - m) was 0 and the weighted average of its only weight NaN in float C, where NumPy
#: gives -76.38 (the fuzzer's case, issue 15). Float C drops "not not" (the identity); double
#: C computes it as the reference does, whose 1 - (1 - m) is 0 below 1.1e-16 (x = 5: NaN)
NOT_NOT_SPIKE = """
system s {
  kind takagi_sugeno
  input x [0, 10] {
    term p = spike(0, 1)
  }
  output y [-100, 0] {
    defuzzify %s
    term c = constant(-76.38)
  }
  rules {
    if x is %s p then y is c
  }
}
"""
#: memberships 4e-11, 2e-9, 9e-14, 3e-7, 1.9e-22 (double cancels it), 0.37
NOT_NOT_ROWS = [[2.394], [2.0], [3.0], [1.5], [5.0], [0.1]]


@pytest.mark.parametrize("dfz", ["weighted_average", "weighted_sum"])
def test_not_not_of_a_small_degree_in_float(dfz: str, tmp_path) -> None:
    s = fuzzydsl.parse(NOT_NOT_SPIKE % (dfz, "not not"))
    X = np.array(NOT_NOT_ROWS).astype(np.float32).astype(float)
    ref = binary32(s)
    want = np.asarray(fuzzydsl.compile(ref, target="numpy").evaluate(X), dtype=float)[:, 0]
    got = compile_many([s], real="float", flags=DEFAULT_FLAGS)[0].evaluate(X)[:, 0]
    assert np.isnan(want[4]) and np.isfinite(want[[0, 1, 2, 3, 5]]).all(), want
    keep = [0, 1, 2, 3, 5]
    assert np.all(np.abs(got[keep] - want[keep]) <= 1e-5 * 100), (got, want)
    # where double's own 1 - (1 - m) is 0, float's exact m differs: named, and the probe
    # finds the row (moving 1 - m by a few binary32 units changes the outcome)
    assert near_jump(ref, X)[4, 0]
    _assert_builds_strict_and_matches(s, X, tmp_path)


def test_cancelling_not_float_cannot_hold_is_named_and_found() -> None:
    # "not very not m" = 2m - m^2: (1 - m)^2 is 1 in binary32, the degree 0 and the only
    # weight's average NaN; nothing exact removes it. The header names the output and the
    # probe finds the rows; at m = 0.37 (x = 0.1) the output is held to float's tolerance
    from fuzzydsl.semantics.conditioning import float_ill_conditioned

    s = fuzzydsl.parse(NOT_NOT_SPIKE % ("weighted_average", "not very not"))
    assert "not of a degree near 1" in float_ill_conditioned(s)["y"]
    X = np.array(NOT_NOT_ROWS).astype(np.float32).astype(float)
    ref = binary32(s)
    want = np.asarray(fuzzydsl.compile(ref, target="numpy").evaluate(X), dtype=float)[:, 0]
    got = compile_many([s], real="float", flags=DEFAULT_FLAGS)[0].evaluate(X)[:, 0]
    off = ~((np.abs(got - want) <= 1e-5 * 100) | (np.isnan(got) & np.isnan(want)))
    jump = near_jump(ref, X)[:, 0]
    assert off[[0, 1, 2]].all(), (got, want)
    assert np.all(jump[off]), (got, want, jump)
    assert not off[5] and not jump[5], (got, want, jump)


def test_fuzzer_exact_cut_points_build_with_warnings_as_errors() -> None:
    # one activation, two cut points: gcc -O2 inlines the exact helpers into the evaluation
    # and cannot follow the count of cut points written into the scratch (the fuzzer's
    # case: -Werror=maybe-uninitialized); the helper now zeroes all of the scratch
    s = fuzzydsl.parse((Path(__file__).parent / "data" / "exact_cut_scratch.fz").read_text())
    X = np.array([[-88.0, -99.9], [-85.0, -100.0], [-89.9, -99.6], [np.nan, 1e30]])
    want = np.asarray(fuzzydsl.compile(s, target="numpy").evaluate(X), dtype=float)
    for real in ("double", "float"):
        flags = (*DEFAULT_FLAGS, *STRICT[1:-1]) + (("-Wdouble-promotion",) if real == "float"
                                                   else ())
        got = compile_many([s], real=real, flags=flags)[0].evaluate(X)
        tol = 1e-9 if real == "double" else 1e-5
        assert np.allclose(got, want, rtol=0, atol=tol * 0.5, equal_nan=True), (real, got, want)


#: a hamacher_sum of 0 and a sigmoid's tail of 2.6e-12 is 2.6e-12; the complement form
#: 1 - (1-a)(1-b)/((1-a) + a(1-b)) that float C took against the cancellation near 1 is 0
#: there, and a weighted average whose only weight it is NaN (the fuzzer's case, run 2:
#: 'last(3)' triggered another rule instead, a bisector 0.028 of the range off)
HAMACHER_SUM_NEAR_ZERO = """
system s {
  kind takagi_sugeno
  input x [50, 115] {
    term far = sigmoid(131.46875, 0.6168009205983891)
    term off = rectangle(102, 128)
  }
  output y [0, 10] {
    defuzzify weighted_average
    term c = constant(7)
  }
  rules {
    or hamacher_sum
    if x is off or x is far then y is c
  }
}
"""


def test_hamacher_sum_near_zero_in_float() -> None:
    s = fuzzydsl.parse(HAMACHER_SUM_NEAR_ZERO)
    # sigmoid 2.6e-12, 1e-20, 1e-7, 0.5 (x = 131.47 is outside the range: no lock)
    X = np.array([[88.2273], [56.8], [105.3], [131.46875]]).astype(np.float32).astype(float)
    want = np.asarray(fuzzydsl.compile(binary32(s), target="numpy").evaluate(X), dtype=float)
    assert np.all(np.abs(want - 7.0) <= 1e-9), want
    got = compile_many([s], real="float", flags=DEFAULT_FLAGS)[0].evaluate(X)
    assert np.all(np.abs(got - want) <= 1e-5 * 10), (got, want)


#: the fuzzer's system (issue 15, slow run 2 of session i15g) on the row where C float was off
FUZZ_RUN2_ROW = [1e8, 88.22732543945312]


def test_fuzzer_hamacher_sum_near_zero_case_in_float() -> None:
    s = fuzzydsl.parse(
        (Path(__file__).parent / "data" / "hamacher_sum_small_run2.fz").read_text())
    X = np.array([FUZZ_RUN2_ROW]).astype(np.float32).astype(float)
    ref = binary32(s)
    want = np.asarray(fuzzydsl.compile(ref, target="numpy").evaluate(X), dtype=float)
    got = compile_many([s], real="float", flags=DEFAULT_FLAGS)[0].evaluate(X)
    width = s.outputs[0].maximum - s.outputs[0].minimum
    # no tie the probe could see: the rule the reference triggers has a degree of 2.6e-12
    assert not near_jump(ref, X).any() and not float_exempt(s, X).any()
    assert np.all(np.abs(got - want) <= 1e-5 * width), (got, want)
