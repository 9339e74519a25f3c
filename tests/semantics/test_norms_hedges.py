"""Norms and hedges against pyfuzzylite's own objects."""

from __future__ import annotations

import sys
from pathlib import Path

import fuzzylite as fl
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from fl_compare import assert_same, nowarn  # noqa: E402

from fuzzydsl.semantics import hedges as H  # noqa: E402
from fuzzydsl.semantics import norms as N  # noqa: E402

FL_NORMS = {
    "minimum": fl.Minimum, "algebraic_product": fl.AlgebraicProduct,
    "bounded_difference": fl.BoundedDifference, "drastic_product": fl.DrasticProduct,
    "einstein_product": fl.EinsteinProduct, "hamacher_product": fl.HamacherProduct,
    "nilpotent_minimum": fl.NilpotentMinimum, "maximum": fl.Maximum,
    "algebraic_sum": fl.AlgebraicSum, "bounded_sum": fl.BoundedSum,
    "drastic_sum": fl.DrasticSum, "einstein_sum": fl.EinsteinSum,
    "hamacher_sum": fl.HamacherSum, "nilpotent_maximum": fl.NilpotentMaximum,
    "normalized_sum": fl.NormalizedSum, "unbounded_sum": fl.UnboundedSum,
}
FL_HEDGES = {"not": fl.Not, "very": fl.Very, "somewhat": fl.Somewhat,
             "extremely": fl.Extremely, "seldom": fl.Seldom, "any": fl.Any}


def _pairs() -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(7)
    edge = np.array([0.0, 1.0, 0.5, np.nan, 1e-300, 1.0 - 1e-16, 2.0, -0.5])
    a, b = np.meshgrid(edge, edge)
    return (np.concatenate([rng.random(500), a.ravel()]),
            np.concatenate([rng.random(500), b.ravel()]))


def test_every_norm_is_covered() -> None:
    assert set(FL_NORMS) == set(N.TNORMS) | set(N.SNORMS)


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("name", sorted(FL_NORMS))
def test_norm_matches_pyfuzzylite(name: str) -> None:
    a, b = _pairs()
    ours = (N.TNORMS | N.SNORMS)[name](a, b)
    with nowarn(), np.errstate(all="ignore"):
        theirs = FL_NORMS[name]().compute(a, b)
    assert_same(ours, theirs, atol=0)


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("name", sorted(FL_HEDGES))
def test_hedge_matches_pyfuzzylite(name: str) -> None:
    y = np.concatenate([np.linspace(0, 1, 101), [np.nan, -0.1, 1.2]])
    with nowarn(), np.errstate(all="ignore"):
        theirs = FL_HEDGES[name]().hedge(y)
    assert_same(H.HEDGES[name](y), theirs, atol=0)


def test_apply_hedges_innermost_first() -> None:
    # "not very" is not(very(y)) = 1 - y^2
    assert H.apply_hedges(("not", "very"), 0.5) == pytest.approx(0.75)
    assert H.apply_hedges(("very", "not"), 0.5) == pytest.approx(0.25)
    assert H.apply_hedges(("not", "any"), np.nan) == 0.0


@pytest.mark.parametrize(("hedges", "folded"), [
    (("not", "not"), ()),
    (("not", "not", "not"), ("not",)),
    (("very", "not", "not", "somewhat"), ("very", "somewhat")),
    (("not", "very", "not"), ("not", "very", "not")),
    (("not", "very", "very", "not"), ("not", "very", "very", "not")),
    (("not", "not", "not", "not", "any"), ("any",)),
])
def test_without_double_negations_is_the_same_function(hedges, folded) -> None:
    assert H.without_double_negations(hedges) == folded
    y = np.array([0.0, 0.3, 1.0, 1.7, -0.2, np.nan, np.inf, -np.inf])
    assert_same(H.apply_hedges(folded, y), H.apply_hedges(hedges, y), atol=1e-15)
