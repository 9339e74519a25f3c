"""``fuzzydsl experiment statics`` on robots/tdcr_demo.yaml against the independent reference
over the issue's cases (tests/sim/tdcr_sweep.py): a subset in the default run, the whole
sweep under ``-m slow``. Target: 1 mm of tip position; the bound asserted is 0.05 mm, well
inside it (the sweep's largest difference is ~0.003 mm), so a regression shows long before the
target is missed."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import tdcr_sweep  # noqa: E402

TIP_MM = 0.05
FRAME = 1e-4


def _check(case: tdcr_sweep.Case, tmp_path: Path) -> None:
    row = tdcr_sweep.compare(case, tmp_path)
    assert row["converged"] and row["exit_code"] == 0
    assert row["reference_residual"] < 1e-4        # N, N mm: the reference really solved it
    assert row["tip_difference_mm"] < TIP_MM
    assert row["rotation_difference"] < FRAME


def _id(case: tdcr_sweep.Case) -> str:
    return f"{case.kind}-{'_'.join(f'{t:g}' for t in case.tensions)}-" \
           f"{'_'.join(f'{f:.2g}' for f in case.force)}"


FAST = tdcr_sweep.cases(fast=True)
FULL = [c for c in tdcr_sweep.cases() if c not in FAST]


@pytest.mark.parametrize("case", FAST, ids=_id)
def test_statics_matches_the_reference(case, tmp_path) -> None:
    _check(case, tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("case", FULL, ids=_id)
def test_statics_matches_the_reference_full_sweep(case, tmp_path) -> None:
    _check(case, tmp_path)


def test_the_sweep_covers_the_issue_cases() -> None:
    """Every kind, single tendons 1-8 N on all six, tip forces reaching 1 N, and a reference
    robot equal to what the YAML loader builds (else the comparison tests two robots)."""
    full = tdcr_sweep.cases()
    kinds = {c.kind for c in full}
    assert kinds == {"single", "S", "spatial", "force"}
    singles = {(int(np.argmax(c.tensions)), max(c.tensions)) for c in full if c.kind == "single"}
    assert singles == {(i, float(t)) for i in range(6) for t in range(1, 9)}
    assert max(np.linalg.norm(c.force) for c in full) == pytest.approx(1.0)
    from fuzzydsl.robot.rod_config import load_rod_robot
    from fuzzydsl.sim.cosserat import rod_model

    model = rod_model(load_rod_robot(tdcr_sweep.DEMO))
    kse, kbt, r = tdcr_sweep.reference_robot()
    np.testing.assert_allclose(model.kse[0], kse, rtol=1e-12)
    np.testing.assert_allclose(model.kbt[0], kbt, rtol=1e-12)
    np.testing.assert_allclose(model.r, r, atol=1e-12)
    np.testing.assert_allclose(model.section_lengths, tdcr_sweep.LENGTHS)
    np.testing.assert_array_equal(model.tendon_end_section, tdcr_sweep.END_SECTION)
