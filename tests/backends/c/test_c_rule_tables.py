"""Table-driven rule blocks in C (``backends/c/rule_tables.py``): the numbers of NumPy, the
strict flags, and the unrolled form kept for small systems."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from c_support import DOUBLE_TOL, FLOAT_TOL, STRICT, compile_headers, near_jump, scaled_error, tool
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fuzzydsl
from fuzzydsl.backends.c.render import render_header
from fuzzydsl.full_tables import full_table_fz
from fuzzydsl.ir import nodes as ir
from fuzzydsl.testing import conjunctive_systems

ROOT = Path(__file__).resolve().parents[3]
pytestmark = pytest.mark.skipif(tool("gcc") is None, reason="needs gcc")
MARK = "rules as index tables and a loop"


def _check(system: ir.System, X: np.ndarray, real: str = "double") -> None:
    c = fuzzydsl.compile(system, target="c", real=real, rule_tables="always")
    assert MARK in c.header
    ref = fuzzydsl.compile(system, sparse=False)(X)
    err = scaled_error(system, ref, c(X), relative_to_value=False)
    if real == "double":
        # a discontinuous output (a bisector's two straddling points) at a row within ulps
        # of its tie: C's and NumPy's exp differ in the last bit there
        err = np.where(near_jump(system, X, "double"), 0.0, err)
    assert err.max(initial=0.0) <= (DOUBLE_TOL if real == "double" else FLOAT_TOL)


@settings(max_examples=8, deadline=None, suppress_health_check=list(HealthCheck))
@given(conjunctive_systems(), st.integers(0, 2**31))
def test_tables_give_numpys_numbers_on_random_systems(system: ir.System,
                                                      seed: int) -> None:
    X = np.random.default_rng(seed).uniform(-1.3, 1.3, (64, len(system.inputs)))
    X[0] = np.nan  # NaN memberships are inactive, as NaN degrees count 0
    _check(system, X)


@pytest.mark.parametrize("real", ["double", "float"])
def test_full_table_matches_numpy(real: str) -> None:
    s = fuzzydsl.parse(full_table_fz((6, 6, 6, 2)))
    _check(s, np.random.default_rng(2).uniform(-1.1, 1.1, (400, 4)), real)


@pytest.mark.parametrize("real", ["double", "float"])
def test_tables_pass_the_strict_flags(real: str, tmp_path: Path) -> None:
    s = fuzzydsl.parse(full_table_fz((6, 6, 3)))
    table = s.blocks[0].items[0]
    rows = tuple(r if i % 3 else replace(r, weight=0.5)  # weights: the weight tables too
                 for i, r in enumerate(table.rows))
    s = replace(s, blocks=(replace(s.blocks[0], items=(replace(table, rows=rows),)),))
    header = render_header(s, real=real, rule_tables="always")
    assert MARK in header and "_weight[" in header
    flags = STRICT + (("-Wdouble-promotion",) if real == "float" else ())
    out = compile_headers([("full_table", header)], flags, tmp_path)
    assert out.returncode == 0, out.stderr


def test_small_systems_stay_unrolled_by_default() -> None:
    for name in ("tipper.fz", "pd_table.fz"):
        s = fuzzydsl.load(str(ROOT / "rules" / "examples" / name))
        assert MARK not in render_header(s)
    big = fuzzydsl.parse(full_table_fz((6, 6, 2)))
    assert MARK in render_header(big)
    assert MARK not in render_header(big, rule_tables="never")


def test_unknown_mode_is_an_error() -> None:
    s = fuzzydsl.load(str(ROOT / "rules" / "examples" / "pd_table.fz"))
    with pytest.raises(fuzzydsl.FzError, match="rule_tables"):
        render_header(s, rule_tables="sometimes")
