"""A small Table V on the Cosserat-rod plant (both controllers' rows), sized for the default run:
the first 6 s of the circle after a 3 s lead-in; the dual loop (whose start the FLC needs the
full lead-in for) is ``slow``. The full table is ``fuzzydsl experiment table-v --set
plant.model=cosserat`` (README)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.experiments.path_following import run_path_following
from fuzzydsl.experiments.paths import TipPath, get_path
from fuzzydsl.robot import load_robot

ROBOT_FILE = Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml"


def _first(path: TipPath, seconds: float) -> TipPath:
    keep = path.t_s <= path.t_s[0] + seconds
    return TipPath(path.name, path.t_s[keep], path.position_mm[keep], path.pitch_deg[keep],
                   path.yaw_deg[keep], path.description)


def test_small_table_v_on_the_cosserat_plant() -> None:
    _check("circle", 6.0, 3.0, 1.0)


@pytest.mark.slow
def test_dual_loop_table_v_rows_on_the_cosserat_plant() -> None:
    _check("dual-loop", 20.0, 10.0, 5.0)


def _check(name: str, seconds: float, lead_in: float, settle: float) -> None:
    robot = load_robot(ROBOT_FILE, ["plant.model=cosserat"])
    path = _first(get_path(name), seconds)
    rows = {ctrl: run_path_following(robot, path, ctrl, seed=0, lead_in_s=lead_in,
                                     settle_s=settle)
            for ctrl in ("flc", "pcc")}
    for res in rows.values():
        assert not res.metrics["diverged"]
        assert np.isfinite(res.metrics["rmse_mm"])
    flc, pcc = rows["flc"].metrics["rmse_mm"], rows["pcc"].metrics["rmse_mm"]
    # the paper's direction and its FLC figures (0.28 / 0.54 mm)
    assert flc <= (0.28 if name == "circle" else 0.54)
    assert flc < pcc
