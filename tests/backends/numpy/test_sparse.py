"""Sparse rule evaluation (``backends/numpy/sparse.py``) gives the dense path's values."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fuzzydsl
from fuzzydsl.backends.numpy import NumpyEvaluator
from fuzzydsl.full_tables import full_table_fz
from fuzzydsl.testing import conjunctive_systems, input_points, systems

ROOT = Path(__file__).resolve().parents[3]
TOL = 1e-12
def _rows(draw: st.DrawFn, n_in: int) -> np.ndarray:
    n = draw(st.integers(1, 40))
    x = np.asarray(draw(st.lists(st.floats(-1.3, 1.3), min_size=n * n_in,
                                 max_size=n * n_in)))
    return x.reshape(n, n_in)


def _same(a: np.ndarray, b: np.ndarray) -> None:
    assert a.shape == b.shape
    assert np.array_equal(np.isnan(a), np.isnan(b))
    ok = ~np.isnan(a)
    assert np.all(np.abs(a[ok] - b[ok]) <= TOL), np.abs(a[ok] - b[ok]).max()


@settings(max_examples=80, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.data())
def test_sparse_equals_dense_on_random_systems(data: st.DataObject) -> None:
    s = data.draw(conjunctive_systems())
    sparse, dense = NumpyEvaluator(s, sparse=True), NumpyEvaluator(s, sparse=False)
    assert sparse.sparse and not dense.sparse, sparse.dense_reason
    X = _rows(data.draw, len(s.inputs))
    _same(sparse(X), dense(X))
    _same(np.vstack([sparse(x) for x in X[:3]]), dense(X[:3]))  # the one-row path


@settings(max_examples=30, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.data())
def test_sparse_equals_dense_wherever_the_library_strategies_allow(data: st.DataObject) -> None:
    s = data.draw(systems(kind="mamdani", max_rules=8))
    sparse = NumpyEvaluator(s, sparse=True)
    if not sparse.sparse:
        assert sparse.dense_reason
        return
    X = data.draw(input_points(s, 12))
    _same(sparse(X), NumpyEvaluator(s, sparse=False)(X))


def test_full_table_activates_two_terms_per_input_and_matches_dense() -> None:
    s = fuzzydsl.parse(full_table_fz((6, 6, 2)))
    sparse, dense = fuzzydsl.compile(s, sparse=True), fuzzydsl.compile(s, sparse=False)
    X = np.random.default_rng(3).uniform(-1.1, 1.1, (300, 3))
    _same(sparse(X), dense(X))


@pytest.mark.parametrize("rule, reason", [
    ("if a is lo or b is lo then y is p", "'or'"),
    ("if a is not lo and b is lo then y is p", "map 0 to non-zero"),
    ("if a is any and b is lo then y is p", "map 0 to non-zero"),
    ("if a is lo and b is lo then y is very p", "consequent with hedges"),
])
def test_where_sparse_does_not_apply(rule: str, reason: str) -> None:
    text = ("system s { input a [0, 1] { term lo = triangle(0, 0, 1) }"
            " input b [0, 1] { term lo = triangle(0, 0, 1) }"
            " output y [0, 1] { defuzzify centroid aggregate maximum"
            " term p = triangle(0, 1, 1) }"
            f" rules {{ and minimum or maximum implication minimum {rule} }} }}")
    ev = NumpyEvaluator(fuzzydsl.parse(text), sparse=True)
    assert not ev.sparse and reason in (ev.dense_reason or "")


@pytest.mark.parametrize("name", ["rules/examples/pd_table.fz", "rules/cr3/flc.fz"])
def test_small_systems_stay_dense_by_default(name: str) -> None:
    s = fuzzydsl.load(str(ROOT / name))
    assert not fuzzydsl.compile(s).sparse
    sparse = fuzzydsl.compile(s, sparse=True)
    assert sparse.sparse
    X = np.random.default_rng(5).uniform(-1, 1, (64, len(s.inputs))) * np.asarray(
        [v.maximum for v in s.inputs])
    _same(sparse(X), fuzzydsl.compile(s)(X))
