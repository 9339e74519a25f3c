"""The simulated plant: pure PCC when everything is off, and each nonlinearity doing what it
claims (hysteresis width, elasticity, slack, tip load, misalignment, sensor noise)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.errors import FzError
from fuzzydsl.robot import kinematics as kin
from fuzzydsl.robot import load_robot
from fuzzydsl.sim import Plant
from fuzzydsl.sim.mechanics import tip_generalized_force

CR3 = Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml"
ALL_OFF = ["plant.effects.elasticity=false", "plant.effects.friction=false",
           "plant.effects.backlash=false", "plant.effects.misalignment=false",
           "plant.effects.tip_load=false", "sensor.noise=false"]
ALIGNED = [f"geometry.sections.{s}.hole_offset_deg=0" for s in range(3)]
FULL = (True, True, True)


def robot(*overrides: str):
    # these are the PCC plant's tests (cr3.yaml defaults to the Cosserat plant)
    return load_robot(CR3, ["plant.model=pcc", *overrides])


def only(*effects: str, extra: tuple[str, ...] = ()):
    sets = [s for s in ALL_OFF if not any(f".{e}=" in s for e in effects)]
    return robot(*sets, *extra)


def _residual(plant: Plant, state, mass: float = 0.0) -> float:
    """|dE/dw| of the equilibrium: K w + Gw^T T - Q."""
    p = plant.params
    w = state.bend.reshape(-1, 6)
    q = tip_generalized_force(state.bend, p.lengths, mass * p.gravity).reshape(-1, 6)
    res = p.backbone * w + np.einsum("bjk,bj->bk", p.gw, state.tension_n) - q
    return float(np.abs(res).max())


def test_everything_off_is_pure_pcc() -> None:
    r = robot(*ALL_OFF)
    rng = np.random.default_rng(1)
    for fast in (True, False):
        plant = Plant(r, seed=0, fast=fast)
        plant.reset()
        for _ in range(5):
            v = rng.normal(0, 2.5, (3, 2))
            u = kin.motor_from_ideal(v, r)
            meas, state = plant.step(u)
            w = kin.bend_from_cable_displacements(u, r)
            pose = kin.forward(w, r.geometry.lengths_mm)
            assert np.allclose(state.bend[0], w, atol=1e-12)
            assert np.allclose(state.tip_position_mm[0], pose.tip_position, atol=1e-9)
            assert np.allclose(meas.markers_mm[0, 1:], pose.section_ends, atol=1e-9)
            assert np.allclose(meas.markers_mm[0, 0], 0.0)


def test_straight_after_reset_and_step_shape_errors() -> None:
    plant = Plant(robot(*ALL_OFF), batch=3)
    meas, state = plant.reset()
    assert np.allclose(state.tip_position_mm, [0, 0, 165.0])
    assert meas.markers_mm.shape == (3, 4, 3) and state.bend.shape == (3, 3, 2)
    with pytest.raises(FzError, match="shape"):
        plant.step(np.zeros(11))
    with pytest.raises(FzError, match="12 values"):
        Plant(robot(*ALL_OFF)).step([0.0] * 11)


def test_fast_single_robot_path_matches_the_numpy_path() -> None:
    r = robot("plant.cable_pretension_n=3", "plant.tip_load.events=[{mass_kg: 0.1, t_on_s: 0.15,"
              " t_off_s: 0.45}]")
    fast, slow = Plant(r, seed=4, fast=True), Plant(r, seed=4, fast=False)
    for p in (fast, slow):
        p.reset()
    v = np.array([[-4.0, 1.5], [3.0, 2.0], [0.5, -1.0]])
    slack_seen = 0
    for n in range(60):
        u = kin.motor_from_ideal(v * np.sin(n / 12.0), r)
        (m1, s1), (m2, s2) = fast.step(u), slow.step(u)
        slack_seen += int(s1.slack.any())
        for name in ("bend", "section_ends_mm", "tip_rotation", "tension_n", "roll_deg",
                     "effective_displacement_mm", "tip_mass_kg"):
            assert np.allclose(getattr(s1, name), getattr(s2, name), atol=1e-9), name
        assert np.array_equal(s1.slack, s2.slack)
        for name in ("markers_mm", "tip_position_mm", "pitch_deg", "yaw_deg"):
            assert np.allclose(getattr(m1, name), getattr(m2, name), atol=1e-9), name
    assert slack_seen > 0  # the comparison covered slack cables and the tip load


def _loop_width(r, amplitude: float = 3.0, n: int = 400) -> float:
    """Sweep the base's ideal X displacement up and down; input width of the output loop at
    zero output (base bend)."""
    plant = Plant(r, seed=0)
    plant.reset()
    cmd = amplitude * np.sin(np.linspace(0, 4 * np.pi, n))
    out = []
    for c in cmd:
        v = np.zeros((3, 2))
        v[0, 0] = c
        _, state = plant.step(kin.motor_from_ideal(v, r, FULL))
        out.append(kin.ideal_from_bend(state.bend[0, 0, 0], r.geometry.cable_hole_radius_mm))
    cmd, out = cmd[n // 8:], np.array(out[n // 8:])  # from the first peak: loop settled
    falling = np.diff(cmd) < 0
    x_down = x_up = None
    for i in range(len(cmd) - 1):
        if out[i] * out[i + 1] <= 0 and out[i] != out[i + 1]:
            x = cmd[i] + (cmd[i + 1] - cmd[i]) * out[i] / (out[i] - out[i + 1])
            if falling[i]:
                x_down = x
            else:
                x_up = x
    return float(x_up - x_down)


@pytest.mark.parametrize("width", [0.1, 0.3])
def test_backlash_gives_a_hysteresis_loop_of_the_configured_width(width: float) -> None:
    r = only("backlash", extra=(*ALIGNED, f"plant.backlash_mm={width}"))
    assert _loop_width(r) == pytest.approx(width, rel=0.02)


def test_no_hysteresis_without_backlash_and_friction() -> None:
    r = only("elasticity", extra=tuple(ALIGNED))
    assert abs(_loop_width(r)) < 1e-9


def test_friction_hysteresis_grows_with_the_friction_coefficient() -> None:
    widths = [_loop_width(only("elasticity", "friction", extra=(
        *ALIGNED, f"plant.friction_coefficient={mu}")), n=200) for mu in (0.05, 0.2)]
    assert 0 < widths[0] < widths[1]


def test_friction_play_is_two_mu_psi_t_over_k() -> None:
    """Each cable end lags its motor by at most mu psi T / k (half the dead band), psi the
    routing wrap plus the bending of every section the cable runs through."""
    r = only("elasticity", "friction", extra=("plant.friction_coefficient=0.2",))
    plant = Plant(r)
    _, prev = plant.reset()
    v = np.array([[-2.0, 1.0], [1.0, 0.0], [0.0, 0.0]])
    p = plant.params
    clipped = 0
    for c in np.concatenate([np.linspace(0, 1, 15), np.linspace(1, -0.5, 15)]):
        u = kin.motor_from_ideal(c * v, r)
        psi = p.wrap0[0] + np.repeat(np.cumsum(prev.theta[0]), 4)
        half = p.friction[0] * psi * prev.tension_n[0] / p.k_cable[0]
        _, state = plant.step(u)
        lag = np.abs(u - state.effective_displacement_mm[0])
        assert np.all(lag <= half + 1e-12)
        moved = np.abs(u - prev.effective_displacement_mm[0]) > half
        assert np.allclose(lag[moved], half[moved], rtol=1e-12)
        clipped += int(moved.sum())
        prev = state
    assert clipped > 50


def test_elastic_cables_bend_less_and_balance_the_backbone() -> None:
    r = only("elasticity")
    plant = Plant(r)
    plant.reset()
    v = np.array([[-3.0, 1.0], [2.0, -1.0], [1.0, 1.0]])
    _, state = plant.step(kin.motor_from_ideal(v, r, FULL))
    w_kin = kin.bend_from_ideal(v, r.geometry.cable_hole_radius_mm)
    ratio = np.hypot(*state.bend[0].T) / np.hypot(*w_kin.T)
    assert np.all((ratio > 0.8) & (ratio < 0.999))
    assert _residual(plant, state) < 1e-9
    assert not state.slack.any()
    # elongation = tension / stiffness on every cable
    p = plant.params
    e = p.e_pre[0] + p.gw[0] @ state.bend[0].ravel() - state.effective_displacement_mm[0]
    assert np.allclose(state.tension_n[0], p.k_cable[0] * e)


def test_large_bends_slacken_the_outer_cable() -> None:
    r = only("elasticity", extra=("plant.cable_pretension_n=2",))
    plant = Plant(r)
    plant.reset()
    v = np.zeros((3, 2))
    v[0, 0] = -5.0
    _, state = plant.step(kin.motor_from_ideal(v, r, FULL))
    assert state.slack.any()
    assert np.all(state.tension_n[state.slack] == 0.0)
    assert _residual(plant, state) < 1e-9


def test_tip_generalized_force_is_the_gradient_of_the_load_work() -> None:
    rng = np.random.default_rng(3)
    w = rng.normal(0, 0.6, (5, 3, 2))
    w[0] = 0.0
    lengths = np.tile([55.0, 55.0, 55.0], (5, 1))
    force = rng.normal(0, 1, (5, 3))
    q = tip_generalized_force(w, lengths, force)
    h = 1e-6
    for s in range(3):
        for c in range(2):
            dw = np.zeros_like(w)
            dw[:, s, c] = h
            work = [(kin.forward(w + k * dw, lengths).tip_position * force).sum(-1)
                    for k in (1, -1)]
            assert np.allclose(q[:, s, c], (work[0] - work[1]) / (2 * h), atol=1e-5)


def test_tip_mass_lowers_the_tip_and_removal_restores_it() -> None:
    r = only("elasticity", "tip_load",
             extra=("plant.tip_load.events=[{mass_kg: 0.1, t_on_s: 1.0, t_off_s: 2.0}]",))
    plant = Plant(r)
    plant.reset()
    u = kin.motor_from_ideal(np.array([[-3.0, 0.0], [0.0, 0.0], [0.0, 0.0]]), r)
    _, free = plant.step(u, t=0.99)
    _, loaded = plant.step(u, t=1.0)
    _, removed = plant.step(u, t=2.0)
    drop = free.tip_position_mm[0] - loaded.tip_position_mm[0]
    assert loaded.tip_mass_kg[0] == 0.1 and removed.tip_mass_kg[0] == 0.0
    assert drop[2] > 0.5  # mm, along gravity (-Z)
    assert _residual(plant, loaded, 0.1) < 1e-5  # N mm, against moments of ~100 N mm
    assert np.allclose(removed.tip_position_mm, free.tip_position_mm, atol=1e-9)


def test_small_tip_mass_matches_the_linear_compliance() -> None:
    mass = 0.002
    r = only("elasticity", "tip_load", extra=(
        f"plant.tip_load.events=[{{mass_kg: {mass}, t_on_s: 1.0, t_off_s: 2.0}}]",
        "plant.gravity_direction=[1, 0, 0]"))
    plant = Plant(r, fast=False)
    plant.reset()
    u = kin.motor_from_ideal(np.array([[-2.0, 1.0], [1.0, 0.0], [0.0, 0.5]]), r)
    _, free = plant.step(u, t=0.5)
    _, loaded = plant.step(u, t=1.5)
    p = plant.params
    w0 = free.bend[0]
    jac = np.empty((3, 6))
    for k in range(6):
        dw = np.zeros(6)
        dw[k] = 1e-6
        jac[:, k] = (kin.forward(w0 + dw.reshape(3, 2), p.lengths[0]).tip_position
                     - kin.forward(w0 - dw.reshape(3, 2), p.lengths[0]).tip_position) / 2e-6
    predicted = jac @ p.hinv_full[0] @ jac.T @ (mass * p.gravity[0])
    moved = loaded.tip_position_mm[0] - free.tip_position_mm[0]
    assert moved[0] > 0
    assert np.allclose(moved, predicted, rtol=0.02, atol=2e-4)


def test_misalignment_moves_the_holes_by_the_configured_spread() -> None:
    plant = Plant(robot("plant.hole_misalignment_deg=1.0"), batch=1000, seed=5)
    err = np.degrees(plant.hole_angles_rad - plant.params.beta_nominal)
    assert err.std() == pytest.approx(1.0, rel=0.05)
    assert np.abs(err).max() <= 3.0 + 1e-12
    off = Plant(robot("plant.effects.misalignment=false"), batch=3)
    assert np.array_equal(off.hole_angles_rad, off.params.beta_nominal)
    # the same command puts misaligned robots elsewhere
    r = only("misalignment", extra=("plant.hole_misalignment_deg=2.0",))
    many = Plant(r, batch=50, seed=1)
    many.reset()
    _, state = many.step(kin.motor_from_ideal(np.array([[-3.0, 0], [2.0, 1.0], [0, 0]]), r))
    assert state.tip_position_mm.std(axis=0).max() > 0.5


def test_sensor_noise_has_the_configured_spread() -> None:
    r = only(extra=("sensor.noise=true", "sensor.position_noise_mm=0.15",
                    "sensor.orientation_noise_deg=0.3"))
    plant = Plant(r, batch=1500, seed=2)
    meas, state = plant.reset()
    markers_true = np.concatenate([np.zeros((1500, 1, 3)), state.section_ends_mm], axis=1)
    assert (meas.markers_mm - markers_true).std() == pytest.approx(0.15, rel=0.03)
    assert (meas.pitch_deg - state.pitch_deg).std() == pytest.approx(0.3, rel=0.05)
    assert np.array_equal(meas.tip_position_mm, meas.markers_mm[:, 3])
    meas2, _ = plant.step(np.zeros(12))
    assert not np.allclose(meas.markers_mm, meas2.markers_mm)  # a new sample every step


def test_a_batch_of_parameter_sets_equals_separate_plants() -> None:
    configs = [only("elasticity", "backlash", extra=(f"plant.backlash_mm={b}",
                                                     f"plant.cable_stiffness_n_per_mm={k}"))
               for b, k in ((0.0, 15.0), (0.3, 5.0), (0.1, 30.0))]
    batch = Plant(configs)
    singles = [Plant(c) for c in configs]
    for p in (batch, *singles):
        p.reset()
    for n in range(30):
        u = kin.motor_from_ideal(np.array([[-3.0, 1.0], [1.0, 0.0], [0.0, 0.0]])
                                 * np.cos(n / 5), configs[0])
        _, sb = batch.step(u)
        for i, single in enumerate(singles):
            _, ss = single.step(u)
            assert np.allclose(sb.bend[i], ss.bend[0], atol=1e-10)


def test_tip_load_schedule_boundaries() -> None:
    plant = Plant(robot(), batch=2)
    plant.schedule_tip_load([(0.1, 1.0, 2.0), (0.05, 1.5, 3.0)], rows=[1])
    assert plant.tip_mass(0.99).tolist() == [0.0, 0.0]
    assert plant.tip_mass(1.0).tolist() == [0.0, 0.1]
    assert plant.tip_mass(1.5).tolist() == pytest.approx([0.0, 0.15])
    assert plant.tip_mass(2.0).tolist() == pytest.approx([0.0, 0.05])
    assert plant.tip_mass(3.0).tolist() == [0.0, 0.0]
    with pytest.raises(ValueError):
        plant.schedule_tip_load([(0.1, 2.0, 1.0)])
