"""Exact integral defuzzification (fuzzydsl.semantics.exact): the closed form equals the
sampled defuzzifiers at resolution 200,000 within 1e-6 of the range (centroid), for every
supported implication and aggregation; the syntax, the load option and the refusals."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.errors import FzError
from fuzzydsl.interop import with_integration
from fuzzydsl.semantics.exact import (
    EXACT_AGGREGATIONS,
    EXACT_IMPLICATIONS,
    QUADRATURE_TOL,
    cells,
    centroid_bound,
    lower,
)
from fuzzydsl.semantics.reference import evaluate

SYSTEM = """system s {
  input a [0, 1] { term lo = triangle(0, 0, 0.6) term hi = triangle(0.4, 1, 1) }
  input b [0, 1] { term lo = ramp(1, 0) term hi = ramp(0, 1) }
  output y [-3, 10] {
    defuzzify centroid exact
    aggregate maximum
    term lo  = triangle(-3, 2, 6)
    term mid = trapezoid(2, 4, 5, 8) height 0.8
    term hi  = s_shape(5, 10)
    term z   = z_shape(-3, 1)
    term pi  = pi_shape(0, 2, 3, 9)
    term r   = rectangle(6.5, 7.25)
  }
  rules {
    and minimum
    or maximum
    implication minimum
    if a is lo then y is lo
    if a is hi then y is hi
    if a is very hi and b is lo then y is mid
    if b is hi then y is z
    if b is lo or a is lo then y is pi
    if a is hi and b is hi then y is r
    if b is somewhat hi then y is lo
  }
}
"""


def _variant(system, implication: str, aggregation: str, kind: str = "centroid",
             resolution: int | None = None):
    o = system.outputs[0]
    d = dataclasses.replace(o.defuzzifier, kind=kind)
    if resolution is not None:
        d = dataclasses.replace(d, grid=None, resolution=resolution)
    o = dataclasses.replace(o, aggregation=aggregation, defuzzifier=d)
    blocks = tuple(dataclasses.replace(b, implication=implication) for b in system.blocks)
    return dataclasses.replace(system, outputs=(o,), blocks=blocks)


def _rows() -> np.ndarray:
    rng = np.random.default_rng(5)
    return np.vstack([rng.uniform(-0.1, 1.1, (40, 2)), [[0.0, 0.0], [1.0, 1.0], [0.5, 0.5]]])


@pytest.mark.parametrize("implication", EXACT_IMPLICATIONS)
@pytest.mark.parametrize("aggregation", EXACT_AGGREGATIONS)
def test_exact_centroid_equals_fine_sampling(implication: str, aggregation: str) -> None:
    base = fuzzydsl.parse(SYSTEM, "s.fz")
    X = _rows()
    exact = evaluate(_variant(base, implication, aggregation), X)
    fine = np.asarray(fuzzydsl.compile(
        _variant(base, implication, aggregation, resolution=200_000), target="numpy").evaluate(X))
    assert np.array_equal(np.isnan(exact), np.isnan(fine))
    assert np.nanmax(np.abs(exact - fine)) / 13.0 <= 1e-6
    numpy = fuzzydsl.compile(_variant(base, implication, aggregation), target="numpy")
    np.testing.assert_allclose(np.asarray(numpy.evaluate(X)), exact, rtol=0, atol=1e-12)


@pytest.mark.parametrize("kind", ["bisector"])
def test_exact_bisector_close_to_fine_sampling(kind: str) -> None:
    base = fuzzydsl.parse(SYSTEM, "s.fz")
    X = _rows()
    exact = evaluate(_variant(base, "minimum", "maximum", kind), X)
    fine = np.asarray(fuzzydsl.compile(
        _variant(base, "minimum", "maximum", kind, resolution=200_000), target="numpy").evaluate(X))
    # the sampled one is off by up to a grid step (13 / 200000)
    assert np.nanmax(np.abs(exact - fine)) <= 2 * 13.0 / 200_000


def test_syntax_prints_back_and_load_option(tmp_path) -> None:
    s = fuzzydsl.parse(SYSTEM, "s.fz")
    assert s.outputs[0].defuzzifier.grid == "exact"
    text = fuzzydsl.to_text(s)
    assert "defuzzify centroid exact" in text
    assert fuzzydsl.parse(text, "again.fz").outputs[0].defuzzifier.grid == "exact"
    path = tmp_path / "t.fz"
    path.write_text(SYSTEM.replace("centroid exact", "centroid resolution 101"))
    loaded = fuzzydsl.load(str(path), resolution="exact")
    d = loaded.outputs[0].defuzzifier
    assert (d.grid, d.resolution) == ("exact", None)


#: SYSTEM with terms that have no closed form (integrated through their interpolant)
SMOOTH = (SYSTEM.replace("term r   = rectangle(6.5, 7.25)", "term r   = gaussian(7, 0.8)")
          .replace("term z   = z_shape(-3, 1)", "term z   = sigmoid(0, -3)")
          .replace("term pi  = pi_shape(0, 2, 3, 9)", "term pi  = bell(3, 1.5, 2)")
          .replace("term mid = trapezoid(2, 4, 5, 8) height 0.8",
                   "term mid = cosine(5, 4) height 0.8"))


#: Mamdani and Larsen-with-sum in the default run, the other pairs under ``slow`` (each
#: samples 200,000 points)
_SMOOTH_PAIRS = [pytest.param(i, a, marks=() if (i, a) in (
    ("minimum", "maximum"), ("algebraic_product", "unbounded_sum")) else pytest.mark.slow)
    for i in EXACT_IMPLICATIONS for a in EXACT_AGGREGATIONS]


@pytest.mark.parametrize(("implication", "aggregation"), _SMOOTH_PAIRS)
def test_no_closed_form_within_its_stated_bound(implication: str, aggregation: str) -> None:
    """Gaussian, sigmoid, bell and cosine terms: the centroid of the interpolated set within
    1e-6 of the range of resolution 200,000, and within the bound centroid_bound states
    (plus the sampled one's own error, a grid step squared)."""
    base = fuzzydsl.parse(SMOOTH, "s.fz")
    X = _rows()
    system = _variant(base, implication, aggregation)
    exact = evaluate(system, X)
    fine = np.asarray(fuzzydsl.compile(
        _variant(base, implication, aggregation, resolution=200_000), target="numpy").evaluate(X))
    assert np.array_equal(np.isnan(exact), np.isnan(fine))
    err = np.abs(exact - fine)[:, 0]
    assert np.nanmax(err) / 13.0 <= 1e-6
    imps = [implication] * 7
    form = lower(system.outputs[0], imps)
    assert form.tolerance == QUADRATURE_TOL
    area = cells(form, RULE_TERMS, imps, aggregation, _degrees(X)).area.sum(axis=1)
    k = 1 if aggregation == "maximum" else 7
    bound = centroid_bound(form, area, k) + (13.0 / 200_000) ** 2
    ok = ~np.isnan(err)
    assert np.all(err[ok] <= bound[ok])


#: output term index of each of SYSTEM's rules (lo, mid, hi, z, pi, r = 0..5)
RULE_TERMS = [0, 2, 1, 3, 4, 5, 0]


def _degrees(X: np.ndarray) -> np.ndarray:
    """SYSTEM's seven rule degrees, written out by hand (``very``: squared, ``somewhat``:
    square root; and minimum, or maximum), untriggered (NaN) as 0."""
    from fuzzydsl.semantics.terms import term_membership

    s = fuzzydsl.parse(SYSTEM, "s.fz")
    with np.errstate(all="ignore"):
        mu = {(v.name, t.name): np.asarray(term_membership(t, X[:, i]), dtype=float)
              for i, v in enumerate(s.inputs) for t in v.terms}
        a_lo, a_hi = mu[("a", "lo")], mu[("a", "hi")]
        b_lo, b_hi = mu[("b", "lo")], mu[("b", "hi")]
        cols = [a_lo, a_hi, np.minimum(a_hi ** 2, b_lo), b_hi, np.maximum(b_lo, a_lo),
                np.minimum(a_hi, b_hi), np.sqrt(b_hi)]
    return np.nan_to_num(np.clip(np.stack(cols, axis=1), 0.0, 1.0))


def test_refusals_are_clear_errors() -> None:
    # a jump the interpolant cannot follow (a sigmoid steeper than the spacing of doubles)
    text = SYSTEM.replace("term r   = rectangle(6.5, 7.25)", "term r   = sigmoid(7, 1e20)")
    with pytest.raises(FzError, match="no piecewise-quadratic interpolant"):
        fuzzydsl.compile(fuzzydsl.parse(text, "s.fz"), target="numpy")
    with pytest.raises(FzError, match="aggregation 'algebraic_sum'"):
        fuzzydsl.compile(_variant(fuzzydsl.parse(SYSTEM, "s.fz"), "minimum", "algebraic_sum"),
                         target="numpy")


def test_paper_controller_exact_within_1e_6_of_fine_sampling() -> None:
    system = fuzzydsl.load("rules/cr3/flc.fz")
    rng = np.random.default_rng(2)
    lo = np.array([v.minimum for v in system.inputs])
    hi = np.array([v.maximum for v in system.inputs])
    X = lo * 0.1 + (hi - lo) * 0.1 * rng.uniform(0, 1, (30, len(lo)))
    exact = fuzzydsl.compile(with_integration(system, "exact"), target="numpy").evaluate(X)
    fine = fuzzydsl.compile(with_integration(system, 200_000), target="numpy").evaluate(X)
    width = np.array([o.maximum - o.minimum for o in system.outputs])
    assert np.max(np.abs(np.asarray(exact) - np.asarray(fine)) / width) <= 1e-6
