"""The compiled batch kernel (``backends/numpy/jit.py``) gives the NumPy path's values."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_fused import assert_close  # the same tolerance: BACKEND_RTOL of each output's range

import fuzzydsl
from fuzzydsl.backends.numpy import NumpyEvaluator, jit, outputs
from fuzzydsl.ir import nodes as ir
from fuzzydsl.semantics import norms
from fuzzydsl.semantics.reference import evaluate as reference
from fuzzydsl.testing import input_points, systems

numba = pytest.importorskip("numba")

ROOT = Path(__file__).resolve().parents[3]
# a lattice of [0, 1] with its edges, values just inside them, and what must propagate
LATTICE = np.concatenate([np.linspace(0.0, 1.0, 33), [5e-324, 1e-300, 1 - 2**-53, 2.0, -0.5,
                                                      np.inf, -np.inf, np.nan]])


@pytest.mark.parametrize("name", jit.TNORMS + jit.SNORMS)
def test_compiled_norms_are_numpys_bit_for_bit(name: str) -> None:
    norm = (norms.TNORMS.get(name) or norms.SNORMS[name]).raw  # type: ignore[attr-defined]
    scalar = numba.njit(error_model="numpy")(norm)
    a, b = np.meshgrid(LATTICE, LATTICE)
    with np.errstate(all="ignore"):
        want = norm(a, b)
        got = np.vectorize(scalar, otypes=[float])(a, b)
    assert np.array_equal(got, want, equal_nan=True)


def numpy_only(system: ir.System) -> NumpyEvaluator:
    ev = NumpyEvaluator(system)
    for op in ev._outs:
        op.sampled = None
    return ev


def tile(X: np.ndarray, n: int) -> np.ndarray:
    return np.resize(X, (max(n, X.shape[0]), X.shape[1]))


@pytest.mark.parametrize("name", ["all_terms.fll", "laundry.fll", "investment_portfolio.fll",
                                  "mamdani_tip_calculator.fll"])
def test_pyfuzzylite_examples_take_the_kernel_and_agree(name: str) -> None:
    import fuzzylite as fl

    path = next((Path(fl.__file__).parent / "examples" / "mamdani").rglob(name))
    system = fuzzydsl.load(str(path))
    ev = fuzzydsl.compile(system)
    assert any(op.sampled is not None for op in ev._outs)
    lo = np.array([v.minimum for v in system.inputs])
    hi = np.array([v.maximum for v in system.inputs])
    X = lo + (hi - lo) * np.random.default_rng(4).random((outputs.JIT_MIN_ROWS + 6, len(lo)))
    X[:3] = lo  # on the range's ends
    X[3:6] = hi
    assert_close(system, ev.evaluate(X), numpy_only(system).evaluate(X))
    assert_close(system, ev.evaluate(X), reference(system, X))


@pytest.mark.parametrize("agg,impl,defz", [
    ("einstein_sum", "einstein_product", "centroid"),
    ("algebraic_sum", "minimum", "mean_of_maximum"),
    ("bounded_sum", "bounded_difference", "bisector"),  # sets returned, defuzzified by NumPy
    ("maximum", "algebraic_product", "largest_of_maximum"),
])
def test_norm_combinations_agree_with_numpy_and_reference(agg: str, impl: str,
                                                          defz: str) -> None:
    s = fuzzydsl.load(str(ROOT / "rules" / "examples" / "tipper.fz"))
    d = replace(s.outputs[0].defuzzifier, kind=defz)  # type: ignore[arg-type]
    s = replace(s, outputs=tuple(replace(o, aggregation=agg, defuzzifier=d) for o in s.outputs),
                blocks=tuple(replace(b, implication=impl) for b in s.blocks))
    ev = fuzzydsl.compile(s)
    assert all(op.sampled is not None for op in ev._outs if op.slots)
    lo = np.array([v.minimum for v in s.inputs])
    hi = np.array([v.maximum for v in s.inputs])
    X = lo + (hi - lo) * np.random.default_rng(5).random((200, len(lo)))
    assert_close(s, ev.evaluate(X), numpy_only(s).evaluate(X))
    assert_close(s, ev.evaluate(X), reference(s, X))


@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.data())
def test_kernel_equals_numpy_on_random_systems(data: st.DataObject) -> None:
    system = data.draw(systems(kind="mamdani"))
    X = tile(data.draw(input_points(system, n=24)), outputs.JIT_MIN_ROWS)
    got = fuzzydsl.compile(system).evaluate(X)
    assert_close(system, got, numpy_only(system).evaluate(X))
    assert_close(system, got, reference(system, X))


def test_fuzzydsl_jit_0_keeps_every_output_in_numpy(monkeypatch: pytest.MonkeyPatch) -> None:
    s = fuzzydsl.load(str(ROOT / "rules" / "examples" / "tipper.fz"))
    s = replace(s, outputs=tuple(replace(o, aggregation="algebraic_sum") for o in s.outputs))
    X = np.random.default_rng(6).uniform(0, 10, (40, 2))
    on = fuzzydsl.compile(s)
    monkeypatch.setenv("FUZZYDSL_JIT", "0")
    off = fuzzydsl.compile(s)
    assert on._outs[0].sampled is not None and off._outs[0].sampled is None
    assert_close(s, on.evaluate(X), off.evaluate(X))
