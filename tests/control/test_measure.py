"""Sensor-side filtering of the FLC (fuzzydsl/control/measure.py; issue 11): the filters'
lag and noise figures, the hold gate, and the closed loop holding a step under noise."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.control.flc import Feedback, FlcSettings, FuzzyController, Target
from fuzzydsl.control.measure import (
    AlphaBetaFilter,
    HoldGate,
    RegressionFilter,
    alpha_beta_variance_ratio,
    regression_variance_ratio,
    regression_weights,
)
from fuzzydsl.robot import load_robot

ROBOT_FILE = Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml"
ROBOT = load_robot(ROBOT_FILE, ["plant.model=pcc"])


def run_filter(f: RegressionFilter | AlphaBetaFilter, z: np.ndarray) -> np.ndarray:
    """Filter a ``(N, B, C)`` sequence sample by sample."""
    state, out = None, []
    for zk in z:
        state, y = f.update(state, zk)
        out.append(y)
    return np.array(out)


@pytest.mark.parametrize("n", [2, 5, 8, 16])
def test_regression_weights_pass_a_ramp_and_sum_to_one(n: int) -> None:
    w = regression_weights(n)
    assert w.sum() == pytest.approx(1.0)
    assert (w * np.arange(n)).sum() == pytest.approx(n - 1)
    assert (w * w).sum() == pytest.approx(regression_variance_ratio(n))


def test_regression_filter_has_no_lag_on_a_ramp() -> None:
    t = np.arange(200.0)
    ramp = np.stack([0.03 * t - 2.0, -0.01 * t], -1)[:, None, :]    # (N, 1, 2)
    out = run_filter(RegressionFilter(8), ramp)
    # from the second sample on (the line through those seen): exact
    assert np.allclose(out[1:], ramp[1:], atol=1e-12)


def test_regression_filter_reduces_white_noise_by_the_stated_factor() -> None:
    rng = np.random.default_rng(4)
    z = rng.normal(0.0, 0.15, (20000, 4, 3))
    out = run_filter(RegressionFilter(8), z)[8:]
    ratio = out.var() / z.var()
    assert ratio == pytest.approx(regression_variance_ratio(8), rel=0.05)   # 0.417
    assert ratio < 0.45


def test_exponential_filter_variance_and_tracking() -> None:
    """beta = 0 is the exponential average (the default): variance ratio alpha / (2 - alpha);
    with beta > 0 the constant-velocity tracker follows a ramp without steady lag."""
    rng = np.random.default_rng(5)
    z = rng.normal(0.0, 0.15, (20000, 2, 5))
    ema = AlphaBetaFilter(0.5, 0.0)
    ratio = run_filter(ema, z)[50:].var() / z.var()
    assert alpha_beta_variance_ratio(0.5, 0.0) == pytest.approx(0.5 / 1.5)
    assert ratio == pytest.approx(1.0 / 3.0, rel=0.05)
    ab = AlphaBetaFilter(0.5, 0.1)
    assert run_filter(ab, z)[50:].var() / z.var() == pytest.approx(
        alpha_beta_variance_ratio(0.5, 0.1), rel=0.05)
    ramp = (0.02 * np.arange(400.0))[:, None, None] * np.ones((1, 1, 3))
    assert np.allclose(run_filter(ab, ramp)[-1], ramp[-1], atol=1e-6)
    # the exponential average lags a ramp by (1 - alpha) / alpha samples
    assert run_filter(ema, ramp)[-1, 0, 0] == pytest.approx(ramp[-1, 0, 0] - 0.02, abs=1e-9)


def test_unstable_filter_settings_are_refused() -> None:
    with pytest.raises(ValueError, match="unstable"):
        AlphaBetaFilter(1.5, 0.0)
    with pytest.raises(ValueError, match="at least one sample"):
        RegressionFilter(0)


def test_hold_gate_closes_inside_the_band_with_hysteresis_and_opens_on_a_move() -> None:
    gate = HoldGate(0.1, 0.2, 0.3, 0.6, after=5, smoothing=1.0, gain=0.25)
    target = np.array([[1.0, 2.0, 160.0, 0.0, 0.0]])
    small = np.array([[0.05, 0.0, 0.0, 0.0, 0.0]])
    state = None
    for k in range(5):
        state, out = gate.update(state, target, small)
        assert np.array_equal(out, small), k     # still for fewer than 5 periods: open
    state, out = gate.update(state, target, small)
    assert state.closed[0] and np.allclose(out, 0.25 * small)
    # between enter and leave: stays closed; beyond leave: opens
    mid = np.array([[0.15, 0.0, 0.0, 0.0, 0.0]])
    state, out = gate.update(state, target, mid)
    assert state.closed[0] and np.allclose(out, 0.25 * mid)
    big = np.array([[0.25, 0.0, 0.0, 0.0, 0.0]])
    state, out = gate.update(state, target, big)
    assert not state.closed[0] and np.array_equal(out, big)
    # back inside enter: closed again (still held); then the target moves: open at once
    state, _ = gate.update(state, target, small)
    assert state.closed[0]
    state, out = gate.update(state, target + 0.01, small)
    assert not state.closed[0] and np.array_equal(out, small)
    # an orientation error beyond its band keeps it open
    for _ in range(10):
        state, _ = gate.update(state, target, np.array([[0.0, 0.0, 0.0, 0.7, 0.0]]))
    assert not state.closed[0]


def hold_run(settings: FlcSettings, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A 5 mm step in X from a settled point on the noisy PCC plant, held 8 s: the true tip
    error (N,) and the motor commands (N, 12) after the step."""
    from fuzzydsl.sim import Plant

    ctrl = FuzzyController(ROBOT, settings=settings)
    plant = Plant(ROBOT, batch=1, seed=seed)
    meas, true = plant.reset()
    state, _ = ctrl.reset()
    dt = ROBOT.controller.period_s
    errs, motors = [], []
    for i in range(1800):
        p = np.array([3.0, 2.0, 163.5]) if i < 1000 else np.array([8.0, 2.0, 163.5])
        fb = Feedback(meas.tip_position_mm, meas.pitch_deg, meas.yaw_deg)
        state, motor = ctrl.step(state, fb, Target(p))
        meas, true = plant.step(motor[0], (i + 1) * dt)
        if i >= 1000:
            errs.append(np.linalg.norm(true.tip_position_mm[0] - p))
            motors.append(motor[0])
    return np.array(errs), np.array(motors)


def test_closed_loop_with_noise_holds_a_step_and_stops_dithering() -> None:
    """With the filter and the hold gate the step settles and the hold stays within 0.3 mm,
    and the cables travel far less at the hold than with the raw measurement (no gate)."""
    raw = replace(FlcSettings(), tip_filter="none", hold_enter_mm=0.0)
    for seed in (0, 1):
        err, motor = hold_run(FlcSettings(), seed)
        err0, motor0 = hold_run(raw, seed)
        settled = np.flatnonzero(err >= 0.3)
        assert len(settled) and settled[-1] * ROBOT.controller.period_s < 3.0, seed
        travel = np.abs(np.diff(motor[-300:], axis=0)).sum()
        travel0 = np.abs(np.diff(motor0[-300:], axis=0)).sum()
        assert travel < 0.5 * travel0, (seed, travel, travel0)
        # the gate holds the tip inside its band: it closes within hold_enter_mm (0.1) of the
        # measured error and opens beyond hold_leave_mm (0.2)
        assert err[-300:].mean() < 0.1 and err[-300:].max() < 0.2, (seed, err[-300:].max())
