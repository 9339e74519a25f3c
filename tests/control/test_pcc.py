"""The PCC baseline: inverse kinematics, per-section X/Y marker feedback, a short run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.control.flc import Feedback, Target
from fuzzydsl.control.pcc import PccController, full_bend, tip_axis
from fuzzydsl.robot import kinematics, load_robot

# the fast constant-curvature plant (cr3.yaml defaults to the Cosserat plant)
ROBOT = load_robot(Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml",
                   ["plant.model=pcc"])


def test_tip_axis_matches_the_plants_angles() -> None:
    axis = tip_axis(np.array([10.0, -20.0]), np.array([-30.0, 5.0]))
    # a rotation whose third column is this axis reports the same pitch/yaw
    for (p, y), n in zip([(10.0, -30.0), (-20.0, 5.0)], axis, strict=True):
        assert np.degrees(np.arctan2(n[0], n[2])) == pytest.approx(y)
        assert np.degrees(np.arctan2(-n[1], np.hypot(n[0], n[2]))) == pytest.approx(p)


def test_inverse_kinematics_reaches_pose_and_orientation() -> None:
    ctrl = PccController(ROBOT)
    target = Target(np.array([12.0, -5.0, 161.0]), pitch_deg=3.0, yaw_deg=-2.0)
    state, _ = ctrl.reset(1, target)
    axis = tip_axis(3.0, -2.0)[None]
    w = full_bend(state.q_pref, axis)
    pose = kinematics.forward(w, ROBOT.geometry.lengths_mm)
    assert np.allclose(pose.tip_position[0], target.position_mm, atol=1e-3)
    pitch, yaw, _ = kinematics.pitch_yaw_roll(pose.tip_rotation)
    assert np.degrees(pitch[0]) == pytest.approx(3.0, abs=1e-6)
    assert np.degrees(yaw[0]) == pytest.approx(-2.0, abs=1e-6)


def test_needs_section_markers() -> None:
    ctrl = PccController(ROBOT)
    state, _ = ctrl.reset(1, Target(np.array([5.0, 0.0, 163.0])))
    fb = Feedback(np.zeros((1, 3)), np.zeros(1), np.zeros(1), None)
    with pytest.raises(ValueError, match="section-end markers"):
        ctrl.step(state, fb, Target(np.array([5.0, 0.0, 163.0])))


def test_marker_feedback_bends_a_short_section_end_outwards() -> None:
    """A measured base end short of the model's in +X makes the base bend further to +X."""
    ctrl = PccController(ROBOT)
    target = Target(np.array([10.0, 0.0, 162.0]))
    state, _ = ctrl.reset(1, target)
    w = full_bend(state.q_pref, tip_axis(0.0, 0.0)[None])
    ends = kinematics.forward(w, ROBOT.geometry.lengths_mm).section_ends[0]
    markers = np.concatenate([np.zeros((1, 3)), ends])[None].copy()
    state = type(state)(state.q_pref.copy(), state.q_pref, state.correction_mm)
    fb = Feedback(markers[:, 3], np.zeros(1), np.zeros(1), markers)
    s1, _ = ctrl.step(state, fb, target)
    assert np.allclose(s1.correction_mm, 0.0, atol=1e-6)
    markers[0, 1, 0] -= 1.0  # base end 1 mm short in X, the middle's chord 1 mm long
    fb = Feedback(markers[:, 3], np.zeros(1), np.zeros(1), markers)
    s2, _ = ctrl.step(state, fb, target)
    assert s2.correction_mm[0, 0, 0] < 0.0   # pull the base's +X cable in
    assert s2.correction_mm[0, 1, 0] > 0.0   # the middle's chord is too long in +X


def test_short_run_tracks_on_the_full_plant() -> None:
    from fuzzydsl.experiments.path_following import run_path_following
    from fuzzydsl.experiments.paths import TipPath, circle

    full = circle()
    short = TipPath("arc", full.t_s[:301], full.position_mm[:301], full.pitch_deg[:301],
                    full.yaw_deg[:301])
    res = run_path_following(ROBOT, short, "pcc", seed=2, lead_in_s=4.0, settle_s=2.0)
    assert not res.metrics["diverged"]
    assert res.metrics["rmse_mm"] < 1.0
    assert res.error_mm[0] < 1.0  # already on the path at its start


def test_plan_gives_the_same_numbers_on_every_call() -> None:
    # NumPy's AVX-512 arctan2 and its scalar loop differ in the last bit, and which one a
    # strided argument got varied with the heap: the same plan differed between calls (and so
    # did a Monte-Carlo chunk). Churn the heap between calls; every plan must be identical.
    from fuzzydsl.experiments.path_following import targets
    from fuzzydsl.experiments.paths import dual_loop

    _, pos, pitch, yaw = targets(ROBOT, dual_loop(), 1.0, 0.3)
    pos, pitch, yaw = pos[:251], pitch[:251], yaw[:251]
    ctrl = PccController(ROBOT)
    first = ctrl.plan(np.array(ctrl.settings.seed_bend_rad), pos, pitch, yaw)
    rng = np.random.default_rng(0)
    heap = []
    for _ in range(40):
        heap.append(np.empty(int(rng.integers(1, 20000))))
        if len(heap) > 20:
            heap.pop(int(rng.integers(0, 20)))
        again = ctrl.plan(np.array(ctrl.settings.seed_bend_rad), pos, pitch, yaw)
        assert np.array_equal(again, first)
