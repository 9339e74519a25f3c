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
from fuzzydsl.ir import nodes as ir
from fuzzydsl.passes.validate import validate
from fuzzydsl.testing import input_points, systems

ROOT = Path(__file__).resolve().parents[3]
TOL = 1e-12
# compact support (triangle ... spike) and infinite support (gaussian, bell, sigmoid ...)
KINDS = ("triangle", "trapezoid", "rectangle", "cosine", "gaussian", "bell", "sigmoid",
         "z_shape", "s_shape", "ramp")
ZERO_HEDGES = ((), (), (), ("very",), ("somewhat",), ("extremely",), ("very", "very"))
TNORMS = ("minimum", "algebraic_product", "bounded_difference", "drastic_product",
          "einstein_product", "hamacher_product", "nilpotent_minimum")


def _term(draw: st.DrawFn, name: str) -> ir.Term:
    kind = draw(st.sampled_from(KINDS))
    c = draw(st.floats(-1.2, 1.2))
    w = draw(st.floats(0.05, 1.0))
    params = {
        "triangle": (c - w, c, c + w),
        "trapezoid": (c - w, c - w / 3, c + w / 4, c + w),
        "rectangle": (c - w, c + w),
        "cosine": (c, w),
        "gaussian": (c, w / 3),
        "bell": (c, w, 2.0),
        "sigmoid": (c, 8.0 / w),
        "z_shape": (c - w, c + w),
        "s_shape": (c - w, c + w),
        "ramp": (c - w, c + w),
    }[kind]
    height = draw(st.sampled_from((1.0, 1.0, 0.8)))
    return ir.Term(name, kind, params, height)


@st.composite
def conjunctive_systems(draw: st.DrawFn) -> ir.System:
    """Random systems the sparse path applies to: and-only rules over 1..4 inputs (some
    don't care), zero-preserving hedges, weights, disabled rules, several blocks/outputs."""
    n_in = draw(st.integers(1, 4))
    inputs = tuple(
        ir.InputVariable(f"x{i}", -1.0, 1.0,
                         tuple(_term(draw, f"t{j}") for j in range(draw(st.integers(1, 5)))),
                         lock_range=draw(st.booleans()))
        for i in range(n_in))
    outputs = []
    for k in range(draw(st.integers(1, 2))):
        terms = tuple(ir.Term(f"o{j}", "triangle", (-1 + j * 0.5 - 0.5, -1 + j * 0.5,
                                                     -1 + j * 0.5 + 0.5)) for j in range(5))
        outputs.append(ir.OutputVariable(
            f"y{k}", -1.0, 1.0, terms,
            ir.Defuzzifier(draw(st.sampled_from(("centroid", "bisector", "mean_of_maximum"))),
                           draw(st.sampled_from((51, 101)))),
            "maximum", default=draw(st.sampled_from((np.nan, 0.0)))))
    blocks = []
    for _ in range(draw(st.integers(1, 2))):
        rules = []
        for _ in range(draw(st.integers(1, 40))):
            chosen = [v for v in inputs if draw(st.integers(0, 3))] or [inputs[0]]
            props = [ir.Proposition(v.name, draw(st.sampled_from(v.terms)).name,
                                    draw(st.sampled_from(ZERO_HEDGES))) for v in chosen]
            ante: ir.Antecedent = props[0]
            for p in props[1:]:
                ante = ir.And(ante, p)
            cons = tuple(ir.Proposition(o.name, draw(st.sampled_from(o.terms)).name)
                         for o in draw(st.permutations(outputs))[:draw(st.integers(1, 2))])
            rules.append(ir.Rule(ante, cons, draw(st.sampled_from((1.0, 1.0, 0.5, 0.0))),
                                 draw(st.integers(0, 9)) > 0))
        blocks.append(ir.RuleBlock(
            f"b{len(blocks)}", tuple(rules), draw(st.sampled_from(TNORMS)), None,
            draw(st.sampled_from(("minimum", "algebraic_product")))))
    s = ir.System("random", inputs, tuple(outputs), tuple(blocks))
    validate(s)
    return s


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


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.data())
def test_sparse_equals_dense_on_random_systems(data: st.DataObject) -> None:
    s = data.draw(conjunctive_systems())
    sparse, dense = NumpyEvaluator(s, sparse=True), NumpyEvaluator(s, sparse=False)
    assert sparse.sparse and not dense.sparse, sparse.dense_reason
    X = _rows(data.draw, len(s.inputs))
    _same(sparse(X), dense(X))
    _same(np.vstack([sparse(x) for x in X[:3]]), dense(X[:3]))  # the one-row path


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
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
