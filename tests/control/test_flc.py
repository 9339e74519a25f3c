"""The FLC loop: the .fz system, Eq. (8), antagonistic cables, offsets, limits, a short run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.control.flc import (
    DEFAULT_RULES,
    INPUTS,
    OUTPUTS,
    Feedback,
    FuzzyController,
    Target,
)
from fuzzydsl.errors import FzError
from fuzzydsl.robot import kinematics, load_robot

ROBOT_FILE = Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml"
# the fast constant-curvature plant (cr3.yaml defaults to the Cosserat plant)
ROBOT = load_robot(ROBOT_FILE, ["plant.model=pcc"])


@pytest.fixture(scope="module")
def flc() -> FuzzyController:
    return FuzzyController(ROBOT)


def test_rules_are_the_papers_mamdani_system() -> None:
    system = fuzzydsl.load(str(DEFAULT_RULES))
    assert system.kind == "mamdani"
    assert system.input_names == INPUTS and len(INPUTS) == 11
    assert system.output_names == OUTPUTS and len(OUTPUTS) == 10
    for var in (*system.inputs, *system.outputs):
        kinds = {t.name: t.kind for t in var.terms}
        assert kinds == {"N": "z_shape", "P": "s_shape"}, var.name


def test_zero_error_gives_zero_output(flc: FuzzyController) -> None:
    state, _ = flc.reset()
    x = np.zeros((1, 11))
    x[0, 5:] = [10.0, 5.0, 1.0, 1.0, -3.0, -3.0]
    assert np.allclose(flc.evaluate(x), 0.0, atol=1e-9)


def test_outputs_are_odd_in_the_error(flc: FuzzyController) -> None:
    rng = np.random.default_rng(3)
    x = np.column_stack([rng.normal(0, 0.6, (50, 5)), rng.normal(0, 10, (50, 2)),
                         rng.normal(0, 2, (50, 4))])
    flipped = x.copy()
    flipped[:, :5] *= -1
    y, yf = flc.evaluate(x), flc.evaluate(flipped)
    assert np.allclose(y, -yf, atol=1e-9)
    assert np.abs(y).max() <= 1.0


def test_eq8_combines_xy_and_z_outputs_with_the_yaml_gains(flc: FuzzyController) -> None:
    g = ROBOT.controller.gains
    out = np.zeros((1, 10))
    out[0, OUTPUTS.index("ddl1")] = 1.0
    out[0, OUTPUTS.index("ddlz1")] = 1.0
    out[0, OUTPUTS.index("ddl6")] = -1.0
    out[0, OUTPUTS.index("ddlz6")] = 0.5
    out[0, OUTPUTS.index("ddl10")] = 1.0
    inc = flc.increments(out)[0]
    assert inc[0, 0] == pytest.approx(g.k1 + g.k2)
    assert inc[0, 1] == 0.0
    assert inc[1, 1] == pytest.approx(-g.k7 + 0.5 * g.k8)
    assert inc[2, 1] == pytest.approx(flc.settings.orientation_gain)


def test_reset_offsets_the_middle_section_out_of_the_singularity(flc: FuzzyController) -> None:
    state, motor = flc.reset(batch=2)
    v = state.ideal_mm
    assert np.all(v[:, 1] == [ROBOT.controller.delta5_mm, ROBOT.controller.delta6_mm])
    assert np.all(v[:, [0, 2]] == 0.0)
    assert np.allclose(motor, kinematics.motor_from_ideal(v, ROBOT), atol=1e-6)


def test_shape_offsets_bend_the_middle_towards_the_paths_side(flc: FuzzyController) -> None:
    c = ROBOT.controller
    d5, d6 = abs(c.delta5_mm), abs(c.delta6_mm)
    assert flc.shape_offsets() == (c.delta5_mm, c.delta6_mm)
    # a negative dl5 bends the middle towards +X (Table I): the signs follow the point
    assert flc.shape_offsets(np.array([30.0, 20.0, 150.0])) == (-d5, -d6)
    assert flc.shape_offsets(np.array([-30.0, 20.0, 150.0])) == (d5, -d6)
    assert flc.shape_offsets(np.array([-30.0, -20.0, 150.0])) == (d5, d6)
    # within shape_axis_mm of the axis a coordinate keeps the YAML's sign
    assert flc.shape_offsets(np.array([0.5, -20.0, 150.0])) == (c.delta5_mm, d6)
    state, _ = flc.reset(2, np.array([-30.0, 20.0, 150.0]))
    assert np.allclose(state.ideal_mm[:, 1], [[d5, -d6], [d5, -d6]])


def test_z_terms_yield_to_the_xy_error(flc: FuzzyController) -> None:
    rng = np.random.default_rng(5)
    out = rng.uniform(-0.7, 0.7, (3, 10))
    y0 = flc.settings.z_yield_mm
    assert y0 > 0
    err = np.array([0.0, y0, 2 * y0])
    got = flc.increments(out, err)
    xy, z = out.copy(), out.copy()
    xy[:, 4:8] = 0.0
    z[:, [0, 1, 2, 3, 8, 9]] = 0.0
    scale = np.array([1.0, 0.5, 0.2])[:, None, None]
    assert np.allclose(got, flc.increments(xy) + scale * flc.increments(z))
    assert np.allclose(flc.increments(out), flc.increments(out, np.zeros(3)))


def test_cables_of_a_section_are_antagonistic(flc: FuzzyController) -> None:
    v = np.random.default_rng(0).normal(0, 1.0, (4, 3, 2))
    m = flc.motor(v).reshape(4, 3, 4)
    assert np.allclose(m[..., 0], -m[..., 2]) and np.allclose(m[..., 1], -m[..., 3])
    # the tabulated map is the robot's ideal-to-actual mapping with the paper's routing
    exact = kinematics.motor_from_ideal(v, ROBOT)
    q = flc.settings.motor_resolution_mm
    assert np.abs(flc.motor(v) - exact).max() <= q / 2 + 1e-12
    assert np.allclose(flc.motor(v) / q, np.round(flc.motor(v) / q), atol=1e-6)


def test_limit_keeps_each_sections_own_bend(flc: FuzzyController) -> None:
    v = np.zeros((1, 3, 2))
    v[0, 0] = [20.0, 0.0]
    v[0, 1] = [0.0, -20.0]
    lim = flc.limit(v)
    own = np.hypot(*lim[0, :2].T)
    assert np.allclose(own, flc._limit_mm[:2])
    tip_own = lim[0, 2] - lim[0, 0] - lim[0, 1]
    assert np.hypot(*tip_own) <= flc._limit_mm[2] + 1e-9
    inside = np.array([[[1.0, 0.5], [-2.0, -1.0], [-0.5, 0.0]]])
    assert np.array_equal(flc.limit(inside), inside)


def test_feedback_is_the_tip_pose_only(flc: FuzzyController) -> None:
    state, _ = flc.reset()
    fb = Feedback(np.array([[1.0, 0.0, 164.0]]), np.array([0.2]), np.array([-0.1]), None)
    new, motor = flc.step(state, fb, Target(np.array([0.0, 0.0, 164.0])))
    assert motor.shape == (1, 12)
    # e_x < 0 -> Table II lets l1 out (base bends towards -X)
    assert new.ideal_mm[0, 0, 0] > state.ideal_mm[0, 0, 0]


def test_wrong_rule_file_is_a_clear_error(tmp_path: Path) -> None:
    f = tmp_path / "tiny.fz"
    f.write_text("system s { input a [0, 1] { term t = triangle(0, 0.5, 1) }\n"
                 "output b [0, 1] { defuzzify centroid aggregate maximum\n"
                 "term t = triangle(0, 0.5, 1) }\n"
                 "rules { and minimum implication minimum if a is t then b is t } }\n")
    with pytest.raises(FzError, match="the controller needs inputs"):
        FuzzyController(ROBOT, rules=f)


def test_short_run_regulates_the_tip_on_the_full_plant() -> None:
    """Default plant (every nonlinearity, 0.15 mm noise): from straight to a point, 8 s."""
    from fuzzydsl.sim import Plant

    ctrl = FuzzyController(ROBOT)
    plant = Plant(ROBOT, batch=1, seed=1)
    meas, true = plant.reset()
    state, _ = ctrl.reset()
    target = Target(np.array([8.0, -4.0, 163.0]))
    errors = []
    for i in range(800):
        fb = Feedback(meas.tip_position_mm, meas.pitch_deg, meas.yaw_deg)
        state, motor = ctrl.step(state, fb, target)
        meas, true = plant.step(motor[0], (i + 1) * ROBOT.controller.period_s)
        errors.append(np.linalg.norm(true.tip_position_mm[0] - target.position_mm))
    assert errors[0] > 8.0
    assert max(errors[-100:]) < 0.5
    assert abs(true.pitch_deg[0]) < 1.0 and abs(true.yaw_deg[0]) < 1.0


def test_middle_state_keeps_the_shape_offset_away_from_the_singularity(
        flc: FuzzyController) -> None:
    """δ5/δ6 choose the shape at the start *and* at the singularity: a middle-section state
    driven towards zero stops at |δ| with its sign; one carried past zero keeps its new sign."""
    d5, d6 = abs(ROBOT.controller.delta5_mm), abs(ROBOT.controller.delta6_mm)
    before = np.zeros((4, 3, 2))
    before[:, 1] = [[-d5, -d6], [0.05, -0.03], [-d5, d6], [0.0, 0.0]]
    after = before.copy()
    after[:, 1] = [[-1e-19, 1e-19], [0.001, -0.5], [d5 * 3, d6 * 0.5], [0.0, 0.0]]
    after[:, 0] = 0.3                       # base and tip are left alone
    v = flc.keep_shape(before, after)
    assert np.array_equal(v[:, 0], after[:, 0]) and np.array_equal(v[:, 2], after[:, 2])
    assert np.allclose(v[0, 1], [-d5, -d6])               # decayed: back at δ, old signs
    assert np.allclose(v[1, 1], [d5, -0.5])               # beyond δ: as the rules left it
    assert np.allclose(v[2, 1], [d5 * 3, d6])             # crossed by more than δ: new sign
    signs = np.sign([ROBOT.controller.delta5_mm, ROBOT.controller.delta6_mm])
    assert np.allclose(v[3, 1], signs * [d5, d6])         # exactly straight: the YAML's δ


def test_a_large_shape_offset_sets_the_start_not_a_lower_bound() -> None:
    """Fig. 8's sweep starts with δ5 up to 3 mm; the floor stays at ``singularity_mm``."""
    from dataclasses import replace

    robot = replace(ROBOT, controller=replace(ROBOT.controller, delta5_mm=-2.0, delta6_mm=0.5))
    ctrl = FuzzyController(robot)
    before = np.zeros((1, 3, 2))
    before[0, 1] = [-2.0, 0.5]
    after = before.copy()
    after[0, 1] = [-0.5, 0.001]
    v = ctrl.keep_shape(before, after)
    cap = ctrl.settings.singularity_mm
    assert np.allclose(v[0, 1], [-0.5, cap])


@pytest.mark.parametrize("resolution", ["exact", 201])
def test_controller_leaves_the_straight_middle_section_on_the_cosserat_plant(
        resolution: object) -> None:
    """Issue 15: the straight Cosserat robot sags below the home height, so at the start the
    Z rules straighten the middle section and drive its state from δ to ~1e-19 mm, where its
    rules cancel exactly. The exact controller stayed there (tip 1.63 mm off a target 2 mm
    down and 7 mm out, 5 s later); the sampled one left only by rounding noise. Noise-free
    sensor: the run is deterministic."""
    from fuzzydsl.control.flc import FlcSettings
    from fuzzydsl.interop import with_integration
    from fuzzydsl.sim import Plant

    robot = load_robot(ROBOT_FILE, ["plant.model=cosserat", "sensor.noise=false"])
    system = with_integration(fuzzydsl.load(str(DEFAULT_RULES)), resolution)
    ctrl = FuzzyController(robot, evaluator=fuzzydsl.compile(system),
                           settings=FlcSettings(keep_shape_offset=True))
    plant = Plant(robot, batch=1, seed=0)
    meas, true = plant.reset()
    goal = np.array([6.0, 4.0, 163.0])
    state, _ = ctrl.reset(1, goal)
    home = np.array([0.0, 0.0, robot.geometry.total_length_mm])
    errors, middle = [], []
    for i in range(600):
        target = home if i < 100 else goal   # 1 s at home: where the state decayed
        fb = Feedback(meas.tip_position_mm, meas.pitch_deg, meas.yaw_deg)
        state, motor = ctrl.step(state, fb, Target(target))
        meas, true = plant.step(motor[0], (i + 1) * robot.controller.period_s)
        errors.append(float(np.linalg.norm(true.tip_position_mm[0] - target)))
        middle.append(np.abs(state.ideal_mm[0, 1]).min())
    assert max(errors[-100:]) < 0.1
    assert np.abs(state.ideal_mm[0, 1]).min() > 1.0          # the middle section bent
    assert min(middle[:100]) >= 0.99 * abs(robot.controller.delta5_mm)
