"""Table V on the Cosserat-rod plant (both controllers' rows), sized for the default run: the
first 6 s of the circle after a 3 s lead-in, the first 8 s of the dual loop after a 5 s lead-in,
and the 100 g impact during that piece of the dual loop. The full-length rows are ``slow``; the
full table is ``fuzzydsl experiment table-v`` (README; ``plant.model: cosserat`` is cr3.yaml's
default, pinned here all the same so that the test keeps its meaning)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.experiments.path_following import (
    RECOVERED_MM,
    Disturbance,
    RunResult,
    run_path_following,
)
from fuzzydsl.experiments.paths import TipPath, get_path
from fuzzydsl.robot import load_robot

ROBOT_FILE = Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml"
COSSERAT = ["plant.model=cosserat"]
#: the paper's FLC figures (Table V, hardware)
PAPER_FLC_MM = {"circle": 0.28, "dual-loop": 0.54}


def _first(path: TipPath, seconds: float) -> TipPath:
    keep = path.t_s <= path.t_s[0] + seconds
    return TipPath(path.name, path.t_s[keep], path.position_mm[keep], path.pitch_deg[keep],
                   path.yaw_deg[keep], path.description)


def _rows(name: str, seconds: float | None, lead_in: float, settle: float,
          disturbance: Disturbance | None = None) -> dict[str, RunResult]:
    robot = load_robot(ROBOT_FILE, COSSERAT)
    path = get_path(name) if seconds is None else _first(get_path(name), seconds)
    return {ctrl: run_path_following(robot, path, ctrl, seed=0, disturbance=disturbance,
                                     lead_in_s=lead_in, settle_s=settle)
            for ctrl in ("flc", "pcc")}


def _check(name: str, seconds: float | None, lead_in: float, settle: float) -> None:
    rows = _rows(name, seconds, lead_in, settle)
    for res in rows.values():
        assert not res.metrics["diverged"]
        assert np.isfinite(res.metrics["rmse_mm"])
    flc, pcc = rows["flc"].metrics["rmse_mm"], rows["pcc"].metrics["rmse_mm"]
    # the paper's FLC figure and its direction: the FLC beats the model-based PCC baseline
    assert flc <= PAPER_FLC_MM[name]
    assert flc < pcc


def test_small_table_v_circle_rows_on_the_cosserat_plant() -> None:
    _check("circle", 6.0, 3.0, 1.0)


def test_small_table_v_dual_loop_rows_on_the_cosserat_plant() -> None:
    _check("dual-loop", 8.0, 5.0, 1.0)


def test_flc_recovers_from_the_100g_impact_while_loaded_on_the_cosserat_plant() -> None:
    rows = _rows("dual-loop", 8.0, 5.0, 1.0, Disturbance(0.1, 2.0, 4.0))
    flc = rows["flc"].metrics
    # the load moves the tip by millimetres, and the FLC brings it back under 1 mm while the
    # mass still hangs (the target); the PCC baseline's run is only reported
    assert flc["peak_error_mm"] > 2 * RECOVERED_MM
    assert not flc["diverged"] and flc["recovery_loaded_s"] is not None
    assert flc["recovery_loaded_s"] < 2.0
    assert np.isfinite(rows["pcc"].metrics["peak_error_mm"])


@pytest.mark.slow
@pytest.mark.parametrize("name", ["circle", "dual-loop"])
def test_full_table_v_rows_on_the_cosserat_plant(name: str) -> None:
    _check(name, None, 10.0, 5.0)


def test_a_failed_rod_solve_stops_the_run_and_the_json_says_diverged(
        tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """20 kg at the tip: the rod solve does not converge; the command ends normally."""
    import json

    from fuzzydsl.cli.main import main

    csv = tmp_path / "arc.csv"
    csv.write_text("t,x,y,z,pitch,yaw\n0,10,0,162,0,0\n1,11,0.4,162,0,0\n")
    out = tmp_path / "run.json"
    code = main(["experiment", "path-following", "--robot", str(ROBOT_FILE), "--set",
                 COSSERAT[0], "--path", str(csv), "--lead-in", "0.5", "--settle", "0.1",
                 "--disturbance", "20kg@0.3:0.5", "--json", str(out)])
    captured = capsys.readouterr()
    assert code == 0 and "Traceback" not in captured.err
    data = json.loads(out.read_text())
    assert data["diverged"] is True and data["rmse_mm"] is None
    assert data["stopped_at_s"] == pytest.approx(0.3, abs=0.011)
    assert "diverged (non-finite pose at t = 0.30 s" in captured.out
