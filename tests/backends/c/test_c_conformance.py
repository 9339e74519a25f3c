"""The C backend equals the NumPy backend on every pyfuzzylite example and conformance engine.

One shared library per real type holds all systems (one compiler run each). Inputs are random,
20% beyond each range on both sides, with NaN and ±inf; rows run as one time sequence, so
``lock_previous`` state is exercised too.
"""

from __future__ import annotations

import numpy as np
import pytest
from c_support import (
    DOUBLE_TOL,
    FLOAT_EXCEPTIONS,
    FLOAT_TOL,
    example_files,
    file_id,
    load,
    random_inputs,
    scaled_error,
    stable_seed,
    tool,
)

from fuzzydsl.backends.c.build import compile_many
from fuzzydsl.backends.numpy import NumpyEvaluator
from fuzzydsl.semantics.conditioning import float_ill_conditioned

FILES = example_files()
IDS = [file_id(p) for p in FILES]
ROWS = 80

pytestmark = pytest.mark.skipif(tool("cc") is None and tool("gcc") is None,
                                reason="no C compiler (install gcc)")


@pytest.fixture(scope="module", params=["double", "float"])
def compiled(request: pytest.FixtureRequest) -> tuple[str, dict]:
    systems = [load(p) for p in FILES]
    evaluators = compile_many(systems, real=request.param)
    return request.param, dict(zip(FILES, evaluators, strict=True))


def test_all_examples_present() -> None:
    assert len(FILES) >= 61  # the pyfuzzylite examples alone


@pytest.mark.parametrize("path", FILES, ids=IDS)
def test_c_equals_numpy(compiled: tuple[str, dict], path) -> None:
    real, evaluators = compiled
    system = load(path)
    X = random_inputs(system, ROWS, seed=stable_seed(path))
    if real == "float":
        X = X.astype(np.float32).astype(float)  # what a float controller can be given
    ref = NumpyEvaluator(system).evaluate(X)
    got = evaluators[path].evaluate(X)
    assert got.shape == ref.shape
    assert np.array_equal(np.isnan(got), np.isnan(ref)), "NaN in different places"
    err = scaled_error(system, ref, got, relative_to_value=(real == "float"))
    tol = DOUBLE_TOL if real == "double" else FLOAT_TOL
    for j, out in enumerate(system.outputs):
        if real == "float" and (path.stem, out.name) in FLOAT_EXCEPTIONS:
            continue
        worst = float(np.max(err[:, j])) if len(err) else 0.0
        assert worst <= tol, f"output {out.name}: error {worst:.3g} of its scale > {tol}"


def test_float_exceptions_are_real(compiled: tuple[str, dict]) -> None:
    """Each excepted output really does differ in float (else the exception must go) and is
    exact in double."""
    real, evaluators = compiled
    for (stem, name), _reason in FLOAT_EXCEPTIONS.items():
        path = next(p for p in FILES if p.stem == stem)
        system = load(path)
        j = system.output_names.index(name)
        # and the float header states it (the same list the strict fuzzer exempts)
        assert name in float_ill_conditioned(system), (stem, name)
        X = random_inputs(system, ROWS, seed=stable_seed(path)).astype(np.float32).astype(float)
        ref = NumpyEvaluator(system).evaluate(X)
        err = scaled_error(system, ref, evaluators[path].evaluate(X), real == "float")[:, j]
        if real == "float":
            assert np.max(err) > FLOAT_TOL
        else:
            assert np.max(err) <= DOUBLE_TOL


def test_state_carries_between_calls(compiled: tuple[str, dict]) -> None:
    """evaluate(X) == step by step, threading the state (lock_previous systems)."""
    real, evaluators = compiled
    stateful = [p for p in FILES if evaluators[p].stateful]
    assert stateful, "some example has lock_previous"
    for path in stateful:
        ev = evaluators[path]
        system = load(path)
        X = random_inputs(system, 12, seed=3)
        whole = ev.evaluate(X)
        state = ev.initial_state()
        rows = []
        for row in X:
            y, state = ev.step(row, state)
            rows.append(y)
        np.testing.assert_array_equal(np.asarray(rows), whole)
        num = NumpyEvaluator(system)
        ref = num.evaluate(X[6:], state=_state_after(num, X[:6]))
        got = ev.evaluate(X[6:], state=_state_after(ev, X[:6]))
        assert np.array_equal(np.isnan(got), np.isnan(ref))
        assert np.all(scaled_error(system, ref, got, True) <= (
            DOUBLE_TOL if real == "double" else FLOAT_TOL))


def _state_after(ev, X):
    state = ev.initial_state()
    for row in X:
        _, state = ev.step(row, state)
    return state


@pytest.mark.parametrize("compiled", ["float"], indirect=True)  # double: test_c_equals_numpy
def test_float_with_huge_and_subnormal_rows(compiled: tuple[str, dict]) -> None:
    """float on NaN/±inf/±1e30/±1e8/subnormal rows: NumPy on the binary32-rounded system
    within FLOAT_TOL of max(range, |value|) per element, NaN where it has NaN, except where
    the float header's stated exception applies (degrees below binary32's normal range) and
    the outputs listed in FLOAT_EXCEPTIONS. (Regressions: the tip calculators gave NaN at
    subnormal inputs, membrn1/invkine/tsukamoto at huge ones.)"""
    from c_support import binary32
    from test_c_strict_fuzz import float_exempt, special_inputs

    real, evaluators = compiled
    assert real == "float"
    for path in FILES:
        system = load(path)
        X = special_inputs(system, 30, seed=stable_seed(path)).astype(np.float32).astype(float)
        want = NumpyEvaluator(binary32(system)).evaluate(X)
        got = evaluators[path].evaluate(X)
        width = np.array([max(o.maximum - o.minimum, 1e-300) for o in system.outputs])
        with np.errstate(all="ignore"):
            scale = np.maximum(width, np.where(np.isfinite(want), np.abs(want), 0.0))
            err = np.abs(got - want) / scale
        err = np.where(np.isnan(got) & np.isnan(want), 0.0, err)
        err = np.where(np.isinf(want) & (got == want), 0.0, err)
        err = np.where(np.isnan(got) != np.isnan(want), np.inf, err)
        err = np.where(float_exempt(system, X), 0.0, err)
        for j, out in enumerate(system.outputs):
            if (path.stem, out.name) in FLOAT_EXCEPTIONS:
                continue
            i = int(np.argmax(err[:, j]))
            assert err[i, j] <= FLOAT_TOL, (
                f"{file_id(path)} {out.name} at {X[i].tolist()}: C {got[i, j]!r} "
                f"NumPy float {want[i, j]!r}")
