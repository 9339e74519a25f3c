"""Each row of Tables II-IV, as written in rules/cr3/flc.fz, moves the tip the way it says.

The plant here is pure PCC with the paper's routing (every nonlinearity off): the controller's
ideal displacements -> ``motor_from_ideal`` -> ``bend_from_cable_displacements`` -> forward
kinematics. Configurations of every shape category (Table I) are solved with the tip upright
at (±10, ±3, 160) mm. A row's consequent is applied as Eq. (8) does it: each output cell's sign
times its gain (k1/k3 base X/Y, k5/k7 middle X/Y, k2/k4/k6/k8 Z, k9 = k10 orientation).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.control.flc import DEFAULT_RULES, YAW_SIGN, FlcSettings, Target
from fuzzydsl.control.pcc import PccController, full_bend
from fuzzydsl.control.shape import category
from fuzzydsl.ir import nodes as ir
from fuzzydsl.robot import kinematics, load_robot

# the fast constant-curvature plant (cr3.yaml defaults to the Cosserat plant)
ROBOT = load_robot(Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml",
                   ["plant.model=pcc"])
GAINS = ROBOT.controller.gains
# output variable -> (section, axis, gain of Eq. 8)
OUTPUT_CABLE = {
    "ddl1": (0, 0, GAINS.k1), "ddl2": (0, 1, GAINS.k3),
    "ddl5": (1, 0, GAINS.k5), "ddl6": (1, 1, GAINS.k7),
    "ddlz1": (0, 0, GAINS.k2), "ddlz2": (0, 1, GAINS.k4),
    "ddlz5": (1, 0, GAINS.k6), "ddlz6": (1, 1, GAINS.k8),
    "ddl9": (2, 0, FlcSettings().orientation_gain), "ddl10": (2, 1, FlcSettings().orientation_gain),
}
STATE_CABLE = {"dl1": (0, 0), "dl2": (0, 1), "dl5": (1, 0), "dl6": (1, 1)}
SIGN = {"N": -1.0, "P": 1.0}


def tables() -> dict[str, ir.RuleTable]:
    system = fuzzydsl.load(str(DEFAULT_RULES))
    out = {}
    for block in system.blocks:
        (table,) = [item for item in block.items if isinstance(item, ir.RuleTable)]
        out[block.name] = table
    return out


TABLES = tables()


def cells(table: ir.RuleTable, row: ir.TableRow) -> tuple[dict[str, str], dict[str, str]]:
    """{variable: term} of a row's input and output cells."""
    ins = {c.variable or h: c.term for h, c in zip(table.inputs, row.inputs, strict=True)
           if c is not None}
    outs = {c.variable or h: c.term for h, c in zip(table.outputs, row.outputs, strict=True)
            if c is not None}
    return ins, outs


def pose(v: np.ndarray) -> tuple[np.ndarray, float, float]:
    """Tip position, pitch, yaw (deg) of the pure-PCC plant for controller ideal ``v (3, 2)``."""
    motor = kinematics.motor_from_ideal(v, ROBOT)
    w = kinematics.bend_from_cable_displacements(motor, ROBOT)
    p = kinematics.forward(w, ROBOT.geometry.lengths_mm)
    pitch, yaw, _ = kinematics.pitch_yaw_roll(p.tip_rotation)
    return p.tip_position, float(np.degrees(pitch)), float(np.degrees(yaw))


def configuration(x: float, y: float, cat: str) -> np.ndarray:
    """Controller ideal displacements of an upright pose at (x, y, 160) in category ``cat``."""
    s = {"I": (1, 1), "II": (-1, 1), "III": (-1, -1), "IV": (1, -1)}[cat]
    seed = (-0.3 * s[0], -0.3 * s[1], 0.6 * s[0], 0.6 * s[1])
    pcc = PccController(ROBOT)
    pcc = PccController(ROBOT, replace(pcc.settings, seed_bend_rad=seed))
    state, _ = pcc.reset(1, Target(np.array([x, y, 160.0])))
    w = full_bend(state.q_pref, np.array([[0.0, 0.0, 1.0]]))[0]
    v = kinematics.ideal_from_bend(w, ROBOT.geometry.cable_hole_radius_mm)
    v[2] = v[2] + v[0] + v[1]  # the tip's cables are not compensated (III.C)
    assert np.allclose(pose(v)[0], [x, y, 160.0], atol=1e-3)
    assert category(v[1, 0], v[1, 1]) == cat
    return v


CONFIGS = {(cat, sx, sy): configuration(10.0 * sx, 3.0 * sy, cat)
           for cat in ("I", "II", "III", "IV") for sx in (1, -1) for sy in (1, -1)}


def matching(ins: dict[str, str]) -> list[np.ndarray]:
    """The test configurations in which a row's state/position cells hold."""
    out = []
    for (_cat, sx, sy), v in CONFIGS.items():
        tip = {"x_a": sx, "y_a": sy}
        ok = all(np.sign(v[STATE_CABLE[var]]) == SIGN[t] for var, t in ins.items()
                 if var in STATE_CABLE)
        ok = ok and all(tip[var] == SIGN[t] for var, t in ins.items() if var in tip)
        if ok:
            out.append(v)
    return out


def apply(v: np.ndarray, outs: dict[str, str], only: tuple[str, ...] | None = None) -> np.ndarray:
    v = v.copy()
    for var, term in outs.items():
        if only is None or var in only:
            s, a, k = OUTPUT_CABLE[var]
            v[s, a] += SIGN[term] * k
    return v


XY_ROWS = list(enumerate(TABLES["position_xy"].rows, start=1))


def test_tables_read_like_the_paper() -> None:
    assert [len(t.rows) for t in TABLES.values()] == [16, 16, 4]
    assert TABLES["position_xy"].inputs == ("e", "dl5", "dl6", "x_a", "y_a")


@pytest.mark.parametrize(("n", "row"), XY_ROWS, ids=[f"II.{n}" for n, _ in XY_ROWS])
def test_table_two_row_moves_the_tip_along_its_error(n: int, row: ir.TableRow) -> None:
    """The row's axis moves the error's way; its middle cell reduces the base's change of Z."""
    table = TABLES["position_xy"]
    ins, outs = cells(table, row)
    (err_var,) = [v for v in ins if v.startswith("e_")]
    axis = "xy".index(err_var[-1])
    base = "ddl1" if axis == 0 else "ddl2"
    configs = matching(ins)
    assert len(configs) == 4
    for v in configs:
        p0 = pose(v)[0]
        moved = pose(apply(v, outs))[0] - p0
        base_only = pose(apply(v, outs, only=(base,)))[0] - p0
        assert np.sign(moved[axis]) == SIGN[ins[err_var]]
        assert abs(moved[axis]) > 5 * abs(moved[1 - axis])
        assert abs(moved[2]) < abs(base_only[2])


Z_ROWS = list(enumerate(TABLES["position_z"].rows, start=1))


@pytest.mark.parametrize(("n", "row"), Z_ROWS, ids=[f"III.{n}" for n, _ in Z_ROWS])
def test_table_three_row(n: int, row: ir.TableRow) -> None:
    """Middle-section rows move Z the error's way in every category. A base row does so where
    the base bends towards the tip's side of the axis along its cable's axis; in the S shapes
    where it bends away (the base bends against the middle) the row moves Z the wrong way and
    is outweighed (k2 = k4 = 0.005 against k6 = k8 = 0.0175): the block test below checks that."""
    ins, outs = cells(TABLES["position_z"], row)
    (cable,) = [v for v in ins if v in STATE_CABLE]
    section, axis = STATE_CABLE[cable]
    want = SIGN[ins["e_z"]]
    checked = 0
    for v in matching(ins):
        tip = pose(v)[0]
        dz = pose(apply(v, outs))[0][2] - tip[2]
        # pulling a cable in (v < 0) bends towards it: the base bends along -v
        towards_tip = np.sign(-v[0, axis]) == np.sign(tip[axis])
        if section == 1 or towards_tip:
            assert np.sign(dz) == want, (cable, dz)
            checked += 1
    assert checked >= (8 if section == 1 else 2)


@pytest.mark.parametrize("e_z", ["N", "P"])
def test_table_three_block_moves_z_everywhere(e_z: str) -> None:
    """All rows of Table III that fire for an error sign, together, move Z its way."""
    table = TABLES["position_z"]
    for v in CONFIGS.values():
        total = v.copy()
        fired = 0
        for row in table.rows:
            ins, outs = cells(table, row)
            (cable,) = [c for c in ins if c in STATE_CABLE]
            if ins["e_z"] == e_z and np.sign(v[STATE_CABLE[cable]]) == SIGN[ins[cable]]:
                total += apply(v, outs) - v
                fired += 1
        assert fired == 4
        dz = pose(total)[0][2] - pose(v)[0][2]
        assert np.sign(dz) == SIGN[e_z]


OR_ROWS = list(enumerate(TABLES["orientation"].rows, start=1))


@pytest.mark.parametrize(("n", "row"), OR_ROWS, ids=[f"IV.{n}" for n, _ in OR_ROWS])
def test_table_four_row_turns_the_tip_the_errors_way(n: int, row: ir.TableRow) -> None:
    """e_yaw is fed as YAW_SIGN * (yaw_d - yaw_a): the row must move YAW_SIGN * yaw its way."""
    ins, outs = cells(TABLES["orientation"], row)
    ((err_var, term),) = ins.items()
    for v in CONFIGS.values():
        _, pitch0, yaw0 = pose(v)
        _, pitch1, yaw1 = pose(apply(v, outs))
        if err_var == "e_yaw":
            assert np.sign(YAW_SIGN * (yaw1 - yaw0)) == SIGN[term]
            assert abs(pitch1 - pitch0) < 0.2 * abs(yaw1 - yaw0)
        else:
            assert np.sign(pitch1 - pitch0) == SIGN[term]
            assert abs(yaw1 - yaw0) < 0.2 * abs(pitch1 - pitch0)
