"""table-v: the mismatch overrides, the report layout, and (slow) the full command."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fuzzydsl.cli.main import main
from fuzzydsl.experiments.table_v import PAPER_RMSE_MM, format_report, mismatch_overrides
from fuzzydsl.robot import load_robot

ROBOT_FILE = Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml"


def test_mismatch_doubles_elasticity_backlash_and_misalignment() -> None:
    robot = load_robot(ROBOT_FILE)
    x2 = load_robot(ROBOT_FILE, mismatch_overrides(robot))
    assert x2.plant.cable_stiffness_n_per_mm == pytest.approx(
        robot.plant.cable_stiffness_n_per_mm / 2)
    assert x2.plant.backlash_mm == pytest.approx(2 * robot.plant.backlash_mm)
    assert x2.plant.hole_misalignment_deg == pytest.approx(2 * robot.plant.hole_misalignment_deg)
    assert x2.plant.friction_coefficient == robot.plant.friction_coefficient


def _row(path: str, ctrl: str, rmse: float | None) -> dict:
    return {"path": path, "controller": ctrl, "rmse_mm": rmse, "max_error_mm": rmse,
            "orientation_rmse_deg": 0.1, "paper_rmse_mm": PAPER_RMSE_MM[(path, ctrl)],
            "wall_time_s": 1.0, "diverged": rmse is None}


def test_report_prints_table_v_beside_the_paper() -> None:
    data = {
        "backend": "numpy",
        "table_v": [_row("circle", "pcc", 0.3), _row("circle", "flc", 0.1),
                    _row("dual-loop", "pcc", None), _row("dual-loop", "flc", 0.12)],
        "disturbance": [dict(_row("dual-loop", "flc", 0.2), peak_error_mm=1.5, recovery_s=0.4,
                             disturbance="100g@20:10")],
        "robustness": {"runs": [{"path": "circle", "nominal_rmse_mm": 0.1, "rmse_mm": 0.15,
                                 "ratio": 1.5, "within_2x": True}]},
    }
    text = format_report(data)
    assert "Circle (PCC)" in text and "7.37" in text and "0.300" in text
    assert "Dual loop-shaped path (PCC)" in text and "diverged" in text
    assert "peak 1.500 mm, recovery 0.40 s (under the load never" in text
    assert "nominal 0.100 mm -> 0.150 mm (x1.50, within 2x)" in text


@pytest.mark.slow
def test_table_v_command_meets_the_targets(tmp_path: Path) -> None:
    """The full reproduction (a few minutes of CPU): the issue's targets on the default plant
    (cr3.yaml: the Cosserat rod), where the FLC also beats the PCC baseline on both paths."""
    out = tmp_path / "table_v.json"
    fig11, fig12 = tmp_path / "fig11.png", tmp_path / "fig12.png"
    assert main(["experiment", "table-v", "--robot", str(ROBOT_FILE), "--json", str(out),
                 "--plot", str(fig11), "--fig12", str(fig12)]) == 0
    data = json.loads(out.read_text())
    rmse = {(r["path"], r["controller"]): r["rmse_mm"] for r in data["table_v"]}
    assert rmse[("circle", "flc")] <= 0.28
    assert rmse[("dual-loop", "flc")] <= 0.54
    assert data["plant_model"] == "cosserat"
    assert all(rmse[(p, "flc")] < rmse[(p, "pcc")] for p in ("circle", "dual-loop"))
    for r in data["disturbance"]:
        if r["controller"] == "flc":
            assert not r["diverged"] and r["recovery_s"] is not None
    assert all(r["within_2x"] for r in data["robustness"]["runs"])
    assert fig11.stat().st_size > 10_000 and fig12.stat().st_size > 10_000


def test_report_gives_mean_and_sd_over_seeds() -> None:
    row = dict(_row("circle", "flc", 0.12), rmse_mm_mean=0.13, rmse_mm_sd=0.01)
    text = format_report({"backend": "c", "seeds": 3, "table_v": [row]})
    assert "mean +- sd over 3 seeds" in text and "0.130 +- 0.010" in text


def test_bad_seed_count_is_a_clear_error(capsys: pytest.CaptureFixture) -> None:
    assert main(["experiment", "table-v", "--robot", str(ROBOT_FILE), "--seeds", "0"]) == 1
    assert "--seeds must be at least 1" in capsys.readouterr().err
