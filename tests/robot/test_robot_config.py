"""Loading robots/*.yaml: the paper's values, and errors that name file, line and key."""

from __future__ import annotations

from pathlib import Path

import pytest

from fuzzydsl.errors import FzError
from fuzzydsl.robot import apply_overrides, load_robot
from fuzzydsl.robot.config import load_raw

CR3 = Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml"


def _variant(tmp_path: Path, old: str, new: str) -> tuple[Path, int]:
    """A copy of cr3.yaml with one line replaced; returns the file and that line's number."""
    lines = CR3.read_text().splitlines()
    idx = next(i for i, ln in enumerate(lines) if old in ln)
    lines[idx] = lines[idx].replace(old, new)
    path = tmp_path / "robot.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path, idx + 1


def test_cr3_holds_the_papers_values() -> None:
    robot = load_robot(CR3)
    geo = robot.geometry
    assert geo.total_length_mm == pytest.approx(165.0)
    assert geo.outer_diameter_mm == 12.7
    assert len(geo.sections) == 3
    g = robot.controller.gains
    # paper: k1 = k3 = k6 = k8 = 0.01 and k2 = k4 = k5 = k7 = 0.003; raised for Z tracking
    # (issue 11, documented in robots/cr3.yaml and rules/cr3/flc.fz): base X/Y 0.0125, middle
    # Z 0.0175, base Z 0.005
    assert (g.k1, g.k3, g.k6, g.k8) == (0.0125, 0.0125, 0.0175, 0.0175)
    assert (g.k2, g.k4, g.k5, g.k7) == (0.005, 0.005, 0.003, 0.003)
    assert robot.controller.delta5_mm < 0 and robot.controller.delta6_mm < 0
    assert robot.sensor.position_noise_mm == 0.15
    assert robot.plant.tip_load.disturbance_mass_kg == 0.1
    assert robot.source == str(CR3)


def test_wrong_type_names_file_line_and_key(tmp_path: Path) -> None:
    path, line = _variant(tmp_path, "backlash_mm: 0.1", "backlash_mm: lots")
    with pytest.raises(FzError) as err:
        load_robot(path)
    assert err.value.span is not None
    assert (err.value.span.file, err.value.span.line) == (str(path), line)
    assert "plant.backlash_mm" in err.value.message and "number" in err.value.message
    assert err.value.render().startswith(f"{path}:{line}:")


def test_negative_length_is_rejected(tmp_path: Path) -> None:
    path, line = _variant(tmp_path, "backlash_mm: 0.1", "backlash_mm: -0.1")
    with pytest.raises(FzError) as err:
        load_robot(path)
    assert err.value.span.line == line
    assert "must not be negative" in err.value.message


def test_zero_section_length_is_rejected(tmp_path: Path) -> None:
    path, line = _variant(tmp_path, "length_mm: 55.0", "length_mm: 0")
    with pytest.raises(FzError) as err:
        load_robot(path)
    assert err.value.span.line == line
    assert "geometry.sections.0.length_mm" in err.value.message


def test_unknown_key_is_an_error_with_a_hint(tmp_path: Path) -> None:
    path, line = _variant(tmp_path, "backlash_mm: 0.1", "backlassh_mm: 0.1")
    with pytest.raises(FzError) as err:
        load_robot(path)
    messages = [e.message for e in getattr(err.value, "errors", [err.value])]
    assert any("unknown key 'plant.backlassh_mm'" in m for m in messages)
    assert any("missing key 'plant.backlash_mm'" in m for m in messages)
    unknown = next(e for e in getattr(err.value, "errors", [err.value]) if "unknown" in e.message)
    assert unknown.span.line == line
    assert unknown.hint and "backlash_mm" in unknown.hint


def test_missing_key_is_reported(tmp_path: Path) -> None:
    path, _ = _variant(tmp_path, "orientation_noise_deg: 0.3", "# removed")
    with pytest.raises(FzError, match="missing key 'sensor.orientation_noise_deg'"):
        load_robot(path)


def test_duplicate_key_and_bad_yaml(tmp_path: Path) -> None:
    path, line = _variant(tmp_path, "backlash_mm: 0.1", "backlash_mm: 0.1\n  backlash_mm: 0.2")
    with pytest.raises(FzError, match="duplicate key 'plant.backlash_mm'") as err:
        load_robot(path)
    assert err.value.span.line == line + 1
    path, line = _variant(tmp_path, "backlash_mm: 0.1", "backlash_mm: [0.1")
    with pytest.raises(FzError, match="invalid YAML"):
        load_robot(path)


def test_overrides_set_values_by_dotted_path() -> None:
    robot = load_robot(CR3, ["plant.backlash_mm=0.25", "plant.effects.friction=false",
                             "geometry.sections.2.hole_offset_deg=0",
                             "plant.gravity_direction=[1, 0, 0]",
                             "plant.tip_load.events=[{mass_kg: 0.1, t_on_s: 1, t_off_s: 2}]"])
    assert robot.plant.backlash_mm == 0.25
    assert robot.plant.effects.friction is False
    assert robot.geometry.sections[2].hole_offset_deg == 0.0
    assert robot.plant.gravity_direction == (1.0, 0.0, 0.0)
    assert robot.plant.tip_load.events[0].t_off_s == 2.0


def test_bad_overrides_point_at_the_override() -> None:
    with pytest.raises(FzError) as err:
        load_robot(CR3, ["plant.backlash_mm=-1"])
    assert err.value.span.file == "--set plant.backlash_mm=-1"
    with pytest.raises(FzError, match="unknown key 'plantt'"):
        load_robot(CR3, ["plantt.backlash_mm=1"])
    with pytest.raises(FzError, match="unknown key 'plant.backlashh_mm'"):
        load_robot(CR3, ["plant.backlashh_mm=1"])
    with pytest.raises(FzError, match="out of range"):
        load_robot(CR3, ["geometry.sections.3.length_mm=1"])
    with pytest.raises(FzError, match="KEY=VALUE"):
        load_robot(CR3, ["plant.backlash_mm"])
    with pytest.raises(FzError, match="t_off_s"):
        load_robot(CR3, ["plant.tip_load.events=[{mass_kg: 0.1, t_on_s: 2, t_off_s: 1}]"])


def test_apply_overrides_copies() -> None:
    raw, _ = load_raw(CR3)
    new = apply_overrides(raw, ["sensor.noise=false"])
    assert new["sensor"]["noise"] is False and raw["sensor"]["noise"] is True


def test_cli_reports_yaml_errors_without_traceback(tmp_path: Path, capsys) -> None:
    from fuzzydsl.cli.main import main

    path, line = _variant(tmp_path, "cable_stiffness_n_per_mm: 15.0",
                          "cable_stiffness_n_per_mm: -15.0")
    assert main(["experiment", "orientation-coupling", "--robot", str(path)]) == 1
    out = capsys.readouterr().err
    assert out.startswith(f"{path}:{line}:") and "error:" in out and "Traceback" not in out
    assert main(["experiment", "orientation-coupling", "--robot", str(CR3),
                 "--set", "sensor.noise=maybe"]) == 1
    assert "--set sensor.noise=maybe: error:" in capsys.readouterr().err
