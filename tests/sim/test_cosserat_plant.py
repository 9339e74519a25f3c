"""The Cosserat-rod plant (plant.model: cosserat): actuation chain, hysteresis, slack, loads."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.errors import FzError
from fuzzydsl.robot import kinematics as kin
from fuzzydsl.robot import load_robot
from fuzzydsl.sim import Plant
from fuzzydsl.sim.cosserat_plant import CosseratPlant

CR3 = Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml"
QUIET = ["plant.model=cosserat", "sensor.noise=false", "plant.effects.misalignment=false"]


def _motor(robot, vx: float, vy: float = 0.0, section: int = 0) -> np.ndarray:
    v = np.zeros((3, 2))
    v[section] = vx, vy
    return kin.motor_from_ideal(v, robot)


def test_model_switch_selects_the_cosserat_plant() -> None:
    robot = load_robot(CR3, QUIET)
    assert isinstance(Plant(robot), CosseratPlant)
    assert not isinstance(Plant(load_robot(CR3, ["plant.model=pcc"])), CosseratPlant)


def test_straight_at_rest_and_bends_like_the_pcc_plant() -> None:
    robot = load_robot(CR3, QUIET)
    plant = Plant(robot)
    _, st = plant.reset()
    np.testing.assert_allclose(st.tip_position_mm[0, :2], 0.0, atol=1e-6)
    assert 164.0 < st.tip_position_mm[0, 2] < 165.0     # gravity and cable tension compress
    u = _motor(robot, -2.0)
    for k in range(1, 11):
        _, st = plant.step(u * k / 10)
    pcc = Plant(load_robot(CR3, QUIET[1:] + ["plant.model=pcc"]))
    pcc.reset()
    _, sp = pcc.step(u)
    # the same robot: both bend the base towards +X by about the same amount, not equally
    assert st.tip_position_mm[0, 0] > 20.0
    diff = np.linalg.norm(st.tip_position_mm - sp.tip_position_mm)
    assert 0.05 < diff < 5.0


def test_friction_gives_direction_dependent_hysteresis() -> None:
    def sweep(over: list[str]) -> float:
        robot = load_robot(CR3, QUIET + over)
        plant = Plant(robot)
        plant.reset()
        up = [plant.step(_motor(robot, -3.0 * k / 15))[1].tip_position_mm[0, 0]
              for k in range(16)]
        down = [plant.step(_motor(robot, -3.0 * k / 15))[1].tip_position_mm[0, 0]
                for k in range(15, -1, -1)]
        return float(np.max(np.abs(np.array(up) - np.array(down[::-1]))))

    with_friction = sweep(["plant.effects.backlash=false"])
    without = sweep(["plant.effects.backlash=false", "plant.effects.friction=false"])
    assert without < 0.05
    assert with_friction > 0.2


def test_released_cables_go_slack_and_the_tip_load_sags() -> None:
    robot = load_robot(CR3, QUIET)
    plant = Plant(robot)
    plant.reset()
    u = _motor(robot, -2.0)
    u[2] = 4.0    # pay out the cable opposite... l3 at -165 deg: released
    for k in range(1, 6):
        _, st = plant.step(u * k / 5)
    assert st.slack[0, 2] and st.tension_n[0, 2] == 0.0
    assert (st.tension_n >= 0).all()
    plant.schedule_tip_load([(0.1, plant.time + 0.005, 1e9)])
    _, loaded = plant.step(u * 1.0)
    assert loaded.tip_mass_kg[0] == pytest.approx(0.1)
    assert loaded.tip_position_mm[0, 2] < st.tip_position_mm[0, 2] - 0.5


def test_cosserat_without_rod_section_is_refused() -> None:
    import yaml

    from fuzzydsl.robot.config import robot_from_dict

    raw = yaml.safe_load(CR3.read_text())
    raw.pop("rod")
    raw["plant"]["model"] = "cosserat"
    with pytest.raises(FzError, match="needs a 'rod' section"):
        robot_from_dict(raw)
    raw["plant"]["model"] = "fem"
    with pytest.raises(FzError, match="plant.model"):
        robot_from_dict(raw)


def test_batched_kernel_and_per_robot_path_agree() -> None:
    """Same-grid batches go through the batch kernel, mixed grids robot by robot: a mixed
    batch must reproduce each robot's own single-robot plant."""
    robots = [load_robot(CR3, QUIET),
              load_robot(CR3, QUIET + ["plant.cable_stiffness_n_per_mm=8"]),
              load_robot(CR3, QUIET + ["rod.sections.0.disks=4"])]
    mixed = Plant(robots)
    assert not mixed._batched
    same = Plant(robots[:2])
    assert same._batched
    singles = [Plant(r) for r in robots]
    for pl in (mixed, same, *singles):
        pl.reset()
    for k in range(1, 6):
        u = _motor(robots[0], -0.6 * k, 0.3 * k, section=k % 2)
        tips_mixed = mixed.step(u)[1].tip_position_mm
        tips_same = same.step(u)[1].tip_position_mm
        tips_single = np.concatenate([pl.step(u)[1].tip_position_mm for pl in singles])
        np.testing.assert_allclose(tips_mixed, tips_single, atol=1e-5)
        np.testing.assert_allclose(tips_same, tips_single[:2], atol=1e-5)
    assert np.linalg.norm(tips_single[0] - tips_single[1]) > 0.1   # the robots differ


def test_a_robot_that_cannot_be_solved_is_reported_diverged() -> None:
    robot = load_robot(CR3, QUIET)
    for robots in ([robot, robot], [robot, load_robot(CR3, QUIET + ["rod.sections.0.disks=4"])]):
        plant = Plant(robots)
        plant.reset()
        u = np.zeros((2, 12))
        u[0, 0] = np.nan             # a broken command for robot 0 only
        _, st = plant.step(u)
        assert st.diverged.tolist() == [True, False]
        assert np.isnan(st.tip_position_mm[0]).all()
        assert np.isfinite(st.tip_position_mm[1]).all()
        _, st = plant.step(np.zeros((2, 12)))   # stays diverged, the other robot goes on
        assert st.diverged.tolist() == [True, False] and np.isfinite(st.tip_position_mm[1]).all()


def test_hysteresis_is_the_capstan_branch_of_the_statics() -> None:
    """A slow motor sweep out and back: at the same motor position the loading and unloading
    tips differ, each is the statics solution (sim.cosserat, checked against the capstan
    closed form in test_cosserat) for the sliding state the plant reached — +1 on the cables
    being pulled in, -1 on those paid out — and the difference vanishes with mu = 0."""
    from fuzzydsl.sim.cosserat import RodSolver

    def sweep(over: list[str]) -> tuple[object, list[np.ndarray], list[np.ndarray]]:
        robot = load_robot(CR3, QUIET + ["plant.effects.backlash=false"] + over)
        plant = Plant(robot)
        plant.reset()
        path = [_motor(robot, -3.0 * k / 30) for k in range(31)]
        seen = []
        for u in path + path[::-1]:
            _, st = plant.step(u)
            seen.append((st.tip_position_mm[0].copy(), plant._sigma[0].copy()))
        return plant, path[15], [seen[15], seen[46]]

    plant, u_mid, ((tip_up, sig_up), (tip_down, sig_down)) = sweep([])
    p = plant.params
    moving = np.abs(plant.models[0].r[:, 0]) > 1.0       # cables with a real share of the bend
    du = _motor(plant.robots[0], -0.1)
    assert np.all(sig_up[moving] == -np.sign(du[moving]))   # pulled in -> +1
    assert np.all(sig_down[moving] == np.sign(du[moving]))
    for tip, sig in ((tip_up, sig_up), (tip_down, sig_down)):
        sol = RodSolver(plant.models[0]).solve_displacements(
            u_mid, p.k_cable[0], p.pretension[0], gravity=p.gravity[0], friction=p.friction[0],
            sliding=sig, routing_wrap_rad=p.wrap0[0])
        assert sol.converged
        np.testing.assert_allclose(tip, sol.tip_position, atol=1e-4)
    assert np.linalg.norm(tip_up - tip_down) > 0.2
    _, _, ((tip_up0, _), (tip_down0, _)) = sweep(["plant.effects.friction=false"])
    assert np.linalg.norm(tip_up0 - tip_down0) < 1e-5


def test_a_small_cosserat_robustness_study_samples_the_material_and_is_chunk_independent() -> None:
    """Four Cosserat robots drawing E, Poisson ratio, payload-rod stiffness and friction (the
    cosserat entries of cr3's robustness section) reach each robot's rod, and a robot's
    numbers do not depend on the chunk it runs in."""
    from fuzzydsl.experiments.batch_run import Study, make_plant, robot_config, run_chunk
    from fuzzydsl.experiments.paths import TipPath

    robot = load_robot(CR3, ["plant.model=cosserat"])
    params = robot.robustness.for_model("cosserat")
    keys = [p.key for p in params]
    assert {"rod.backbone.youngs_modulus_gpa", "rod.backbone.poisson_ratio",
            "rod.backbone.extra_bending_stiffness_nmm2", "plant.friction_coefficient"} <= set(keys)
    t = np.linspace(0.0, 0.4, 5)
    pos = np.stack([12.0 + 1.0 * np.sin(t / 0.4 * np.pi), 0.5 * t, np.full_like(t, 162.0)], -1)
    z = np.zeros_like(t)
    study = Study(robot, params, TipPath("arc", t, pos, z, z.copy(), "test arc"), "pcc", 5,
                  None, "numpy", lead_in_s=0.4, settle_s=0.1)
    whole = run_chunk(study, 0, 4)
    part = run_chunk(study, 2, 4)
    np.testing.assert_array_equal(whole.rmse_mm[2:], part.rmse_mm)
    np.testing.assert_array_equal(whole.values[2:], part.values)
    assert np.isfinite(whole.rmse_mm).all() and not whole.diverged.any()
    # the sampled material is in each robot's rod: bending and shear stiffness differ
    configs = [robot_config(study, v) for v in whole.values]
    plant = make_plant(configs, 5, [0, 1, 2, 3])
    e = whole.values[:, keys.index("rod.backbone.youngs_modulus_gpa")]
    nu = whole.values[:, keys.index("rod.backbone.poisson_ratio")]
    extra = whole.values[:, keys.index("rod.backbone.extra_bending_stiffness_nmm2")]
    mu = whole.values[:, keys.index("plant.friction_coefficient")]
    inertia = configs[0].rod.backbone.second_moment_mm4
    area = configs[0].rod.backbone.area_mm2
    np.testing.assert_allclose(plant._bkbt[:, 0, 0], e * 1e3 * inertia + extra, rtol=1e-12)
    np.testing.assert_allclose(plant._bkse[:, 0, 0], e * 1e3 / (2 * (1 + nu)) * area,
                               rtol=1e-12)
    np.testing.assert_allclose(plant.params.friction, mu)
    assert np.ptp(e) > 1.0 and np.ptp(extra) > 1.0


def test_a_heavy_sideways_load_is_solved_by_continuation_or_reported_diverged() -> None:
    """Hanging 200 g sideways on the straight rod in one step needs the load continuation
    (and the rounded slack law: cables go slack on the way); 3 kg is beyond what the solver
    reaches: that robot is reported diverged, the other robot of the batch goes on."""
    side = QUIET + ["plant.gravity_direction=[1.0, 0.0, 0.0]"]
    light = load_robot(CR3, side + ["plant.tip_load.payload_kg=0.2"])
    heavy = load_robot(CR3, side + ["plant.tip_load.payload_kg=3.0"])
    plant = Plant([light, heavy])
    _, st = plant.reset()
    assert st.diverged.tolist() == [False, True]
    assert st.tip_position_mm[0, 0] > 40.0           # 200 g pull the tip far towards +X
    assert np.isnan(st.tip_position_mm[1]).all()
    assert (st.tension_n[0] >= 0).all() and st.slack[0].any()
