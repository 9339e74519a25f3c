"""Exact defuzzification in C equals NumPy's exact one within 1e-9 of the output range: the
centroid, the bisector and the three maxima, for every supported implication and
aggregation, with closed-form terms and with terms integrated through their interpolant
(Gaussian, sigmoid, bell, cosine). All variants share one compiler run."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from c_support import tool

import fuzzydsl
from fuzzydsl.backends.c.build import compile_many
from fuzzydsl.semantics.exact import EXACT, EXACT_AGGREGATIONS, EXACT_IMPLICATIONS

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "semantics"))
from test_exact import SMOOTH, SYSTEM, _rows, _variant  # noqa: E402

pytestmark = pytest.mark.skipif(tool("gcc") is None, reason="no C compiler (install gcc)")


def _systems() -> list[tuple[str, object]]:
    base = fuzzydsl.parse(SYSTEM, "s.fz")
    smooth = fuzzydsl.parse(SMOOTH, "s.fz")
    out = [(f"{k}/{i}/{a}", _variant(base, i, a, k))
           for k in EXACT for i in EXACT_IMPLICATIONS for a in EXACT_AGGREGATIONS]
    out += [(f"smooth {k}/{i}/{a}", _variant(smooth, i, a, k))
            for k in EXACT for i, a in (("minimum", "maximum"),
                                         ("algebraic_product", "unbounded_sum"))]
    return out


def test_c_exact_equals_numpy_exact() -> None:
    named = _systems()
    evaluators = compile_many([s for _, s in named], real="double")
    X = _rows()
    for (name, system), ev in zip(named, evaluators, strict=True):
        want = np.asarray(fuzzydsl.compile(system, target="numpy").evaluate(X))
        got = ev.evaluate(X)
        assert np.array_equal(np.isnan(want), np.isnan(got)), name
        assert np.nanmax(np.abs(want - got)) / 13.0 <= 1e-9, name
