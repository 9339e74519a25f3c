"""The Z boost of Eq. (8)'s Z terms (issue 11): a persistent Z error raises the Z rate cap,
most near the straight pose; the sensor noise of a hold does not (the small-signal gain stays
Eq. (8)'s)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.control.flc import INPUTS, FlcSettings, FlcState, FuzzyController
from fuzzydsl.experiments.path_following import run_path_following
from fuzzydsl.experiments.paths import min_jerk
from fuzzydsl.robot import load_robot

ROBOT_FILE = Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml"
ROBOT = load_robot(ROBOT_FILE, ["plant.model=pcc"])
EZ = INPUTS.index("e_z")


@pytest.fixture(scope="module")
def flc() -> FuzzyController:
    return FuzzyController(ROBOT)


def state_with(bend_mm: float, filtered_ez: float | None) -> FlcState:
    """One robot whose base and middle cable state has norm ``bend_mm``."""
    v = np.zeros((1, 3, 2))
    v[0, :2] = -bend_mm / 2.0
    return FlcState(v, None, None if filtered_ez is None else np.array([filtered_ez]))


def inputs(ez: float, exy: float = 0.0) -> np.ndarray:
    x = np.zeros((1, len(INPUTS)))
    x[0, EZ] = ez
    x[0, INPUTS.index("e_x")] = exy
    return x


def test_a_persistent_z_error_raises_the_z_rate_cap_most_near_straight(
        flc: FuzzyController) -> None:
    s = flc.settings
    assert s.z_boost > 1.0
    far, _ = flc.z_boost(state_with(1.5 * s.z_boost_bend_mm, 1.0), inputs(1.0))
    near, _ = flc.z_boost(state_with(0.25 * s.z_boost_bend_mm, 1.0), inputs(1.0))
    assert far[0] == pytest.approx(s.z_boost)
    assert near[0] == pytest.approx(2.0 * s.z_boost)
    # the largest Z increment (every Z output at its 0.71 top) grows by the factor
    out = np.zeros((1, 10))
    out[0, 4:8] = 0.71
    plain = flc.increments(out)
    boosted = flc.increments(out, np.zeros(1), near)
    assert np.allclose(boosted, near[0] * plain) and np.abs(boosted).max() > np.abs(plain).max()


def test_small_errors_keep_eq8s_gain(flc: FuzzyController) -> None:
    lo, _ = flc.settings.z_boost_error_mm
    for bend in (0.5, 5.0):
        f, _ = flc.z_boost(state_with(bend, 0.9 * lo), inputs(0.9 * lo))
        assert f[0] == 1.0
    # a large X/Y error holds the boost back (it would swing the tip sideways)
    f, _ = flc.z_boost(state_with(1.0, 1.0), inputs(1.0, exy=2.0))
    g, _ = flc.z_boost(state_with(1.0, 1.0), inputs(1.0))
    assert 1.0 < f[0] < 0.2 * g[0]


def test_the_sensor_noise_of_a_hold_does_not_trigger_the_boost(flc: FuzzyController) -> None:
    """The boost reads the filtered Z error: the 0.15 mm noise of a hold (~0.03 mm filtered)
    crosses its threshold in well under 1 % of the periods, and a single 0.6 mm outlier not
    at all; the unfiltered error would cross it in about half of them."""
    rng = np.random.default_rng(3)
    noise = rng.normal(0.0, ROBOT.sensor.position_noise_mm, 5000)
    state = state_with(1.0, None)
    factors = []
    for e in noise:
        f, filt = flc.z_boost(state, inputs(float(e)))
        state = replace(state, z_error_mm=filt)
        factors.append(f[0])
    factors = np.array(factors[10:])
    assert np.mean(factors > 1.0) < 0.01 and factors.mean() < 1.01
    assert np.mean(np.abs(noise) > flc.settings.z_boost_error_mm[0]) > 0.4
    f, filt = flc.z_boost(state_with(1.0, 0.0), inputs(0.6))
    assert f[0] == 1.0 and 0.0 < filt[0] < 0.1


def test_off_is_eq8_as_printed() -> None:
    ctrl = FuzzyController(ROBOT, settings=replace(FlcSettings(), z_boost=1.0))
    f, _ = ctrl.z_boost(state_with(0.5, 2.0), inputs(2.0))
    assert f[0] == 1.0


def test_a_near_axis_descent_tracks() -> None:
    """4 mm down at 2.9 mm/s from 164.5 mm at 3 mm from the axis, the bends small (PCC plant,
    sensor noise): the Z lag of Eq. (8)'s fixed cap (k x 0.71 per period) is what the boost
    removes."""
    path = min_jerk(np.array([[3.0, 0.0, 164.5], [3.0, 0.0, 160.5]]), 2.9, name="descent")
    rmse = {}
    for boost in (1.0, FlcSettings().z_boost):
        ctrl = FuzzyController(ROBOT, settings=replace(FlcSettings(), z_boost=boost))
        res = run_path_following(ROBOT, path, "flc", 1, lead_in_s=4.0, settle_s=2.0, ctrl=ctrl)
        rmse[boost] = res.metrics["rmse_mm"]
    plain, boosted = rmse.values()
    # measured: 0.27-0.28 mm boosted, 0.85-0.86 mm without (noise seeds 1, 2)
    assert boosted < 0.35 and boosted < 0.5 * plain


def test_the_boost_fades_out_at_a_bending_limit(flc: FuzzyController) -> None:
    """At the limit a Z error is the workspace's edge, not lag: no boost there (it drove the
    base harder and swung the tip sideways at the low edge of the workspace)."""
    lim = flc._limit_mm[1]
    room = flc.settings.z_boost_headroom
    assert room > 0

    def factor(used: float) -> float:
        v = np.zeros((1, 3, 2))
        v[0, 0, 0] = 2.0                      # the base bent, well within its limit
        v[0, 1, 0] = -used * lim              # the middle at this fraction of its limit
        f, _ = flc.z_boost(FlcState(v, np.ones(1), np.array([1.0])), inputs(1.0))
        return float(f[0])

    assert factor(0.5) == pytest.approx(flc.settings.z_boost)
    assert 1.0 < factor(1.0 - room / 2) < factor(0.5)
    assert factor(1.0) == 1.0
