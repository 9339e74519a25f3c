"""Software in the loop: the FLC's fuzzy system as generated C gives the NumPy run's numbers."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.control.flc import DEFAULT_RULES, FuzzyController
from fuzzydsl.experiments.path_following import run_path_following
from fuzzydsl.experiments.paths import TipPath, circle
from fuzzydsl.robot import load_robot

ROBOT_FILE = Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml"
SMOOTH = ["plant.effects.friction=false", "plant.effects.backlash=false"]


def c_evaluator() -> object:
    if shutil.which("cc") is None and shutil.which("gcc") is None:
        pytest.skip("no C compiler")
    system = fuzzydsl.load(str(DEFAULT_RULES))
    try:
        return fuzzydsl.compile(system, target="c")
    except (ImportError, AttributeError, NotImplementedError) as err:
        pytest.skip(f"the C backend is not available: {err}")


def short_circle() -> TipPath:
    full = circle()
    return TipPath("arc", full.t_s[:501], full.position_mm[:501], full.pitch_deg[:501],
                   full.yaw_deg[:501])


def test_c_and_numpy_evaluators_agree_on_the_controllers_inputs() -> None:
    c = c_evaluator()
    n = fuzzydsl.compile(fuzzydsl.load(str(DEFAULT_RULES)), target="numpy")
    rng = np.random.default_rng(0)
    x = np.column_stack([rng.normal(0, 0.6, (500, 5)), rng.normal(0, 10, (500, 2)),
                         rng.normal(0, 2, (500, 4))])
    assert np.abs(np.asarray(c.evaluate(x)) - n.evaluate(x)).max() < 1e-12


@pytest.mark.parametrize("overrides", [[], SMOOTH], ids=["full-plant", "no-play"])
def test_closed_loop_rmse_is_the_same_with_generated_c(overrides: list[str]) -> None:
    """The default plant (every nonlinearity, noise) and one without the backlash/friction play.

    The evaluators differ in the last bits; the play operators would amplify that into visibly
    different runs, which the controller's 1 nm motor resolution absorbs
    (``FlcSettings.motor_resolution_mm``). Without the play the loop is contracting anyway."""
    robot = load_robot(ROBOT_FILE, ["plant.model=pcc", *overrides])  # the fast plant
    runs = {}
    for backend, ev in (("c", c_evaluator()), ("numpy", None)):
        ctrl = FuzzyController(robot, evaluator=ev) if ev is not None else None
        runs[backend] = run_path_following(robot, short_circle(), "flc", seed=4, lead_in_s=6.0,
                                           settle_s=1.0, backend=backend, ctrl=ctrl)
    assert abs(runs["c"].metrics["rmse_mm"] - runs["numpy"].metrics["rmse_mm"]) < 1e-6
    assert np.abs(runs["c"].actual_mm - runs["numpy"].actual_mm).max() < 1e-6
