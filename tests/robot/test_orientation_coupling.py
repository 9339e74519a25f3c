"""The Fig. 5 study (``fuzzydsl experiment orientation-coupling``) on a small grid."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.cli.main import main
from fuzzydsl.experiments.orientation_coupling import (
    ideal_samples,
    kinematic_changes,
    orientation_coupling,
    plot,
)
from fuzzydsl.robot import load_robot

CR3 = Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml"
# the fast constant-curvature plant (cr3.yaml defaults to the Cosserat plant)
ROBOT = load_robot(CR3, ["plant.model=pcc"])


def test_planar_sweeps_keep_the_orientation() -> None:
    v = ideal_samples(ROBOT, 7, "square")
    v[:, :, 1] = 0.0  # every section bends in the X-Z plane
    yaw, pitch, roll, _ = kinematic_changes(ROBOT, v)
    assert np.abs(yaw).max() < 1e-9 and np.abs(pitch).max() < 1e-9 and np.abs(roll).max() < 1e-9


def test_spread_grows_with_the_workspace_and_is_symmetric() -> None:
    res = orientation_coupling(ROBOT, grid=7)
    assert res["n_samples"] == 7**4
    assert abs(res["yaw"]["mean_deg"]) < 1e-9 and abs(res["pitch"]["mean_deg"]) < 1e-9
    sens = [s["yaw_three_sigma_deg"] for s in res["sensitivity"]]
    assert all(a < b for a, b in zip(sens, sens[1:], strict=False))
    assert res["max_displacement_mm"][0] == pytest.approx(5.0 * np.radians(60) / np.sqrt(2))
    assert 0.9 < res["yaw"]["within_three_sigma"] < 1.0


def test_plant_model_runs_and_stays_close_to_kinematics() -> None:
    kinematic = orientation_coupling(ROBOT, grid=5)
    plant = orientation_coupling(ROBOT, grid=5, model="plant")
    assert plant["n_samples"] == kinematic["n_samples"]
    ratio = plant["yaw"]["three_sigma_deg"] / kinematic["yaw"]["three_sigma_deg"]
    assert 0.5 < ratio < 1.5


def test_cli_writes_json(tmp_path: Path, capsys) -> None:
    out = tmp_path / "oc.json"
    rc = main(["experiment", "orientation-coupling", "--robot", str(CR3), "--grid", "5",
               "--json", str(out), "--set", "plant.backlash_mm=0.2"])
    assert rc == 0
    data = json.loads(out.read_text())
    assert data["paper"]["yaw_three_sigma_deg"] == 7.91
    assert data["yaw"]["three_sigma_deg"] > 0 and "samples" not in data
    assert "paper +-7.91 deg" in capsys.readouterr().out


@pytest.mark.slow  # matplotlib import and rendering: seconds
def test_plot_writes_a_png(tmp_path: Path) -> None:
    fig = tmp_path / "oc.png"
    plot(orientation_coupling(ROBOT, grid=4), str(fig))
    assert fig.read_bytes()[:4] == b"\x89PNG"
