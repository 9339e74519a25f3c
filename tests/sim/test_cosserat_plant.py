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
