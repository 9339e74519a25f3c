"""Workspace sampling, the new paths, step metrics, path-suite / configurations /
shape-selection commands, and the FLC on z-moving paths (the issue-11 targets)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.cli.main import main
from fuzzydsl.errors import FzError
from fuzzydsl.experiments import paths as P
from fuzzydsl.experiments.path_following import run_path_following
from fuzzydsl.experiments.path_suite import step_metrics
from fuzzydsl.experiments.workspace import check_path, upright_workspace
from fuzzydsl.robot import kinematics, load_robot

ROOT = Path(__file__).resolve().parents[2]
ROBOT_FILE = ROOT / "robots" / "cr3.yaml"
# the fast constant-curvature plant (cr3.yaml defaults to the Cosserat plant)
FAST = ["plant.model=pcc"]
ROBOT = load_robot(ROBOT_FILE, FAST)
FAST_ARGS = ["--robot", str(ROBOT_FILE), "--set", FAST[0]]


@pytest.fixture(scope="module")
def ws():
    return upright_workspace(ROBOT)


def test_workspace_bounds_are_conservative_against_a_finer_grid(ws) -> None:
    fine = upright_workspace(ROBOT, 61, 144)
    rho = np.linspace(0.0, 40.0, 41)
    lo, hi = ws.bounds(rho)
    flo, fhi = fine.bounds(rho)
    # sampling only misses points: the coarse region lies inside the fine one, nearly equal
    assert np.all(lo >= flo - 0.05) and np.all(hi <= fhi + 0.05)
    assert np.all(lo - flo < 0.6) and np.all(fhi - hi < 0.1)
    # straight robot on the axis: the top of the workspace is the full length
    assert hi[0] == pytest.approx(ROBOT.geometry.total_length_mm, abs=1e-6)


def test_workspace_points_reach_with_pcc_inside_the_limits(ws) -> None:
    """Points drawn inside are reached by an upright PCC shape within the bending limits."""
    from fuzzydsl.experiments.configurations import solve_configurations

    pts = ws.sample_inside(np.random.default_rng(5), 1, margin_mm=1.0, max_rho_mm=30.0)
    for p in pts:
        assert solve_configurations(ROBOT, p, n_seeds=16), p


def test_check_path_reports_samples_outside_by_how_much(ws) -> None:
    lo, _ = ws.bounds(12.0)
    edge_lo, edge_hi = ws.bounds(ws.rho_max_mm)
    pos = np.array([[12.0, 0.0, 160.0], [12.0, 0.0, lo - 2.0], [0.0, 0.0, 170.0],
                    [0.0, 200.0, 0.5 * (edge_lo + edge_hi)]])
    rep = check_path(ws, pos, np.arange(4.0))
    assert rep["outside"] == 3
    got = {s["index"]: s["shortfall_mm"] for s in rep["outside_samples"]}
    assert got[1] == pytest.approx(2.0, abs=1e-6)
    assert got[2] == pytest.approx(5.0, abs=1e-6)
    assert got[3] == pytest.approx(200.0 - ws.rho_max_mm, abs=1e-6)


def test_random_waypoints_are_seeded_inside_and_speed_limited(ws) -> None:
    a = P.random_waypoints(ROBOT, 3, workspace=ws, max_rho_mm=25.0)
    b = P.random_waypoints(ROBOT, 3, workspace=ws, max_rho_mm=25.0)
    c = P.random_waypoints(ROBOT, 4, workspace=ws, max_rho_mm=25.0)
    assert np.array_equal(a.position_mm, b.position_mm)
    assert not np.array_equal(a.position_mm, c.position_mm)
    assert ws.shortfall(a.position_mm).max() == 0.0
    assert np.hypot(a.position_mm[:, 0], a.position_mm[:, 1]).max() <= 25.0 + 1e-9
    speed = np.linalg.norm(np.diff(a.position_mm, axis=0), axis=1) / np.diff(a.t_s)
    assert speed.max() <= 3.0 * 1.01
    assert np.ptp(a.position_mm[:, 2]) > 1.0


def test_helix_and_steps_paths(ws) -> None:
    h = P.helix()
    assert h.position_mm[0, 2] == pytest.approx(162.0) and h.position_mm[-1, 2] == \
        pytest.approx(158.0)
    assert check_path(ws, h.position_mm)["outside"] == 0
    s = P.steps()
    jumps = P.step_times(s)
    assert len(jumps) == 5
    sizes = [np.linalg.norm(s.sample(t + 0.01)[0] - s.sample(t - 0.01)[0]) for t in jumps]
    assert np.allclose(sizes, 5.0)
    assert check_path(ws, s.position_mm)["outside"] == 0


def test_step_metrics_on_a_synthetic_response() -> None:
    from fuzzydsl.experiments.path_following import RunResult

    t = np.arange(0.0, 10.0, 0.01)
    des = np.zeros((len(t), 3))
    des[t >= 5.0, 0] = 5.0
    act = des.copy()
    after = t >= 5.0
    tau = t[after] - 5.0
    act[after, 0] = 5.0 * (1 - np.exp(-tau / 0.3)) + 0.6 * np.exp(-tau) * np.sin(3 * tau)
    res = RunResult("flc", "x", t, des, act, act, np.linalg.norm(act - des, axis=1),
                    t * 0, t * 0, t * 0, t * 0, [], None, 0.0)
    (m,) = step_metrics(res, np.array([5.0]))
    assert m["size_mm"] == pytest.approx(5.0)
    err = np.abs(act[after, 0] - 5.0)
    last_bad = tau[np.flatnonzero(err >= 0.3)[-1]]
    assert m["settling_time_s"] == pytest.approx(last_bad + 0.01, abs=0.011)
    assert m["overshoot_mm"] == pytest.approx((act[after, 0] - 5.0).max(), abs=1e-9)
    assert m["steady_state_error_mm"] < 0.01


def test_flc_steps_settle_within_3s_without_overshoot() -> None:
    p = P.steps()
    res = run_path_following(ROBOT, p, "flc")
    for m in step_metrics(res, P.step_times(p)):
        assert m["settling_time_s"] is not None and m["settling_time_s"] <= 3.0, m
        assert m["overshoot_mm"] <= 1.0, m
        assert m["steady_state_error_mm"] < 0.3, m


def lissajous() -> P.TipPath:
    """Not tuned for: 3:2 Lissajous 20 x 12 mm, z 158.5-161.5 mm, <= 3 mm/s."""
    t = np.linspace(0.0, 70.0, 7001)
    w = 2 * math.pi / 70.0
    pos = np.stack([10 * np.sin(3 * w * t), 6 * np.sin(2 * w * t),
                    160.0 + 1.5 * np.sin(5 * w * t)], -1)
    z = np.zeros_like(t)
    return P.TipPath("lissajous", t, pos, z, z.copy())


@pytest.mark.slow
def test_flc_follows_z_moving_paths_better_than_pcc(ws) -> None:
    """The helix of the issue (4 mm down) and a z-wobbling Lissajous not used for tuning."""
    for path in (P.helix(), lissajous()):
        assert check_path(ws, path.position_mm)["outside"] == 0
        speed = np.linalg.norm(np.diff(path.position_mm, axis=0), axis=1) / np.diff(path.t_s)
        assert speed.max() <= 3.0
        flc = run_path_following(ROBOT, path, "flc").metrics["rmse_mm"]
        pcc = run_path_following(ROBOT, path, "pcc").metrics["rmse_mm"]
        assert flc <= 0.2 and flc < pcc, (path.name, flc, pcc)


def test_flc_limit_is_on_the_estimated_actual_bend(ws) -> None:
    """The estimated actual/commanded ratio drops below 1 on the elastic plant, so the
    commanded bend may exceed the physical limit while the actual one stays within it."""
    from fuzzydsl.control.flc import Feedback, FuzzyController, Target
    from fuzzydsl.sim import Plant

    ctrl = FuzzyController(ROBOT)
    plant = Plant(ROBOT, batch=1, seed=0)
    meas, true = plant.reset()
    state, _ = ctrl.reset()
    lo, _ = ws.bounds(10.0)
    target = Target(np.array([10.0, 0.0, float(lo) + 0.3]))   # the workspace's low edge
    lim = np.radians([s.max_bending_deg for s in ROBOT.geometry.sections])
    for i in range(1500):
        fb = Feedback(meas.tip_position_mm, meas.pitch_deg, meas.yaw_deg)
        state, motor = ctrl.step(state, fb, target)
        meas, true = plant.step(motor[0], (i + 1) * ROBOT.controller.period_s)
        assert np.all(true.theta[0] <= lim * 1.02)
    eta = float(state.efficiency[0])
    assert 0.6 < eta < 0.97
    commanded = np.hypot(*ctrl.own_bends(state.ideal_mm)[0].T)
    assert commanded.max() > true.theta[0].max()
    assert np.linalg.norm(true.tip_position_mm[0] - target.position_mm) < 0.5


def test_path_suite_reports_a_csv_outside_the_workspace_before_the_run(
        tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    csv = tmp_path / "low.csv"
    rows = ["t,x,y,z,pitch,yaw"] + [f"{s:.1f},10,0,{160 - s:.2f},0,0" for s in np.arange(5.0)]
    csv.write_text("\n".join(rows) + "\n")
    out = tmp_path / "s.json"
    code = main(["experiment", "path-suite", *FAST_ARGS, "--paths", "",
                 "--random", "0", "--path", str(csv), "--controllers", "flc",
                 "--json", str(out)])
    assert code == 0
    err = capsys.readouterr().err
    assert "OUTSIDE the reachable upright workspace" in err
    assert err.index("OUTSIDE") < err.index("running")
    (entry,) = json.loads(out.read_text())["paths"]
    lo, _ = upright_workspace(ROBOT).bounds(10.0)
    # z = 160, 159, ... 156 at rho 10: the samples below the lowest height, by how much
    below = [i for i in range(5) if 160 - i < lo]
    assert [s["index"] for s in entry["workspace"]["outside_samples"]] == below
    assert entry["workspace"]["max_shortfall_mm"] == pytest.approx(lo - 156.0, abs=1e-6)
    assert entry["controllers"]["flc"]["rmse_mm"] is not None   # run as given, not clipped


@pytest.mark.slow
def test_path_suite_command(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    csv = tmp_path / "low.csv"
    rows = ["t,x,y,z,pitch,yaw"] + [f"{s:.1f},10,0,{160 - s:.2f},0,0" for s in np.arange(6.0)]
    csv.write_text("\n".join(rows) + "\n")
    out, png = tmp_path / "s.json", tmp_path / "s.png"
    code = main(["experiment", "path-suite", *FAST_ARGS, "--random", "1",
                 "--max-rho", "15", "--paths", "steps", "--path", str(csv),
                 "--controllers", "flc,pcc", "--json", str(out), "--plot", str(png)])
    assert code == 0
    captured = capsys.readouterr()
    # the CSV goes below the workspace (z 155 at rho 10): reported before the table
    assert "OUTSIDE the reachable upright workspace" in captured.err
    data = json.loads(out.read_text())
    names = [e["path"] for e in data["paths"]]
    assert names == ["steps", "random-0", "low"]
    low = data["paths"][-1]["workspace"]
    assert low["outside"] >= 2 and low["max_shortfall_mm"] > 1.5
    assert data["paths"][1]["workspace"]["outside"] == 0
    assert len(data["paths"][0]["controllers"]["flc"]["step_response"]) == 5
    rand = data["paths"][1]["controllers"]
    assert rand["flc"]["rmse_mm"] <= 0.2 and rand["flc"]["rmse_mm"] < rand["pcc"]["rmse_mm"]
    assert captured.err.index("OUTSIDE") < captured.err.index("running")
    assert "random-0" in captured.out and png.stat().st_size > 20_000


@pytest.mark.parametrize(("argv", "message"), [
    (["--controllers", "flc,lqr"], "lqr"), (["--paths", "square"], "square"),
    (["--paths", "", "--random", "0"], "nothing to run"), (["--max-speed", "0"], "max-speed")])
def test_path_suite_bad_options(argv: list[str], message: str,
                                capsys: pytest.CaptureFixture) -> None:
    code = main(["experiment", "path-suite", *FAST_ARGS, *argv])
    err = capsys.readouterr().err
    assert code == 1 and message in err and "Traceback" not in err


def test_configurations_command(tmp_path: Path) -> None:
    out, png = tmp_path / "c.json", tmp_path / "c.png"
    assert main(["experiment", "configurations", *FAST_ARGS, "--json",
                 str(out), "--plot", str(png)]) == 0
    data = json.loads(out.read_text())
    a, b = data["configurations"]
    assert a["category"] != b["category"]
    assert np.linalg.norm(np.subtract(a["tip_position_mm"], b["tip_position_mm"])) < 0.5
    for c in (a, b):
        w = np.array(c["bend"])
        pose = kinematics.forward(w, ROBOT.geometry.lengths_mm)
        assert np.allclose(pose.section_ends, c["section_ends_mm"], atol=1e-9)
        assert np.allclose(pose.tip_rotation[:, 2], [0, 0, 1], atol=1e-6)   # upright
        assert np.all(np.degrees(np.hypot(w[:, 0], w[:, 1])) <= 60.0 + 1e-9)
    assert png.stat().st_size > 20_000


def test_obstacles_parse_and_measure() -> None:
    from fuzzydsl.experiments.shape_selection import clearance, parse_obstacle

    s = parse_obstacle("sphere:0,0,200,10")
    c = parse_obstacle("cylinder:20,0,2")
    pts = np.array([[0.0, 0.0, 185.0], [15.0, 0.0, 0.0]])
    assert np.allclose(s.distance(pts), [5.0, math.hypot(15, 200) - 10])
    assert np.allclose(c.distance(pts), [18.0, 3.0])
    straight = np.zeros((3, 2))
    # the straight 165 mm robot (radius 6.35) against the post at x = 20, r = 2
    assert clearance(ROBOT, straight, (c,)) == pytest.approx(20 - 2 - 6.35)
    for bad in ("box:1,2,3", "sphere:1,2,3", "cylinder:1,2,-1", "sphere:a,b,c,d"):
        with pytest.raises(FzError, match="bad obstacle"):
            parse_obstacle(bad)


@pytest.mark.slow
def test_shape_selection_command(tmp_path: Path) -> None:
    out, png = tmp_path / "s.json", tmp_path / "s.png"
    assert main(["experiment", "shape-selection", *FAST_ARGS, "--json",
                 str(out), "--plot", str(png)]) == 0
    data = json.loads(out.read_text())
    assert data["distinct_shapes"] >= 3
    for e in data["delta5_sweep"]:
        assert set(e) >= {"delta5_mm", "delta6_mm", "category", "section_ends_mm"}
    ob = data["obstacle"]
    assert ob["min_clearance_mm"] > 0 and ob["tip_rmse_mm"] <= 0.3
    assert png.stat().st_size > 20_000


def test_shape_selection_scene_file_errors(tmp_path: Path, capsys: pytest.CaptureFixture
                                           ) -> None:
    bad = tmp_path / "scene.yaml"
    bad.write_text("obstacles: [{cube: [1, 2, 3]}]\n")
    code = main(["experiment", "shape-selection", *FAST_ARGS, "--scene",
                 str(bad)])
    err = capsys.readouterr().err
    assert code == 1 and "bad obstacle" in err and "Traceback" not in err


@pytest.mark.slow
def test_flc_follows_the_descending_helix_better_than_pcc() -> None:
    """The issue's helix (FLC 0.300 / PCC 0.289 mm before): z 4 mm down in two turns."""
    path = P.helix()
    flc = run_path_following(ROBOT, path, "flc").metrics["rmse_mm"]
    pcc = run_path_following(ROBOT, path, "pcc").metrics["rmse_mm"]
    assert flc <= 0.2 and flc < pcc, (flc, pcc)
