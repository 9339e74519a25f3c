"""Exports run in the peer: every shipped ``.fz`` and random systems, exported to ``.fll``, are
processed by pyfuzzylite 8 and give our numbers (within 1e-9 of each output's range)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import fuzzylite as fl
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fuzzydsl
from fuzzydsl.interop import fll
from fuzzydsl.ir import nodes as ir
from fuzzydsl.passes.tables import block_rules
from fuzzydsl.testing import input_points, systems

ROOT = Path(__file__).resolve().parents[2]
FZ_FILES = sorted((ROOT / "rules").rglob("*.fz"))


def fuzzylite_values(text: str, X: np.ndarray) -> np.ndarray:
    """pyfuzzylite's outputs for each row of ``X``, processing the rows in order (state kept)."""
    engine = fl.FllImporter().from_string(text)
    out = np.empty((X.shape[0], len(engine.output_variables)))
    for i, row in enumerate(X):
        for v, x in zip(engine.input_variables, row, strict=True):
            v.value = float(x)
        engine.process()
        out[i] = [float(np.asarray(v.value).ravel()[0]) for v in engine.output_variables]
    return out


def assert_close_to_range(system: ir.System, ours: np.ndarray, theirs: np.ndarray,
                          rel: float) -> None:
    for j, o in enumerate(system.outputs):
        span = o.maximum - o.minimum
        tol = rel * (span if math.isfinite(span) and span > 0 else 1.0)
        a, b = ours[:, j], theirs[:, j]
        assert np.array_equal(np.isnan(a), np.isnan(b)), (o.name, a, b)
        ok = ~np.isnan(a)
        np.testing.assert_allclose(a[ok], b[ok], rtol=0, atol=tol, err_msg=o.name)


def _points(system: ir.System, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(v.minimum, v.maximum, n) for v in system.inputs])


def test_the_repository_ships_fz_files() -> None:
    assert len(FZ_FILES) >= 4


@pytest.mark.parametrize("path", FZ_FILES, ids=[str(p.relative_to(ROOT)) for p in FZ_FILES])
def test_every_shipped_fz_runs_in_pyfuzzylite_with_our_numbers(path: Path) -> None:
    system = fuzzydsl.load(path)
    text = fll.dumps(system)
    assert "activation: none" not in text
    X = _points(system, 40, len(path.name))
    ours = np.asarray(fuzzydsl.compile(system, target="numpy").evaluate(X), float)
    assert_close_to_range(system, ours, fuzzylite_values(text, X), 1e-9)


def _without_disabled_rules(system: ir.System) -> ir.System:
    # FLL has no disabled rules (the writer refuses them, naming the rule)
    blocks = tuple(replace(b, items=tuple(r for r in block_rules(b) if r.enabled))
                   for b in system.blocks)
    return replace(system, blocks=tuple(b for b in blocks if b.items))


def _check_random(system: ir.System, X: np.ndarray) -> None:
    system = _without_disabled_rules(system)
    text = fll.dumps(system)
    ours = np.asarray(fuzzydsl.compile(system, target="numpy").evaluate(X), float)
    assert_close_to_range(system, ours, fuzzylite_values(text, X), 1e-9)


@settings(max_examples=12, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_random_systems_exported_to_fll_run_in_pyfuzzylite(data: st.DataObject) -> None:
    system = data.draw(systems(max_rules=4, resolutions=(11, 101)))
    _check_random(system, data.draw(input_points(system, n=4)))


@pytest.mark.slow
@settings(max_examples=300, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_random_systems_exported_to_fll_run_in_pyfuzzylite_many(data: st.DataObject) -> None:
    system = data.draw(systems())
    _check_random(system, data.draw(input_points(system, n=8)))
