"""Keys that only one plant model reads, and non-physical values, are refused naming the key."""

from __future__ import annotations

from pathlib import Path

import pytest

from fuzzydsl.errors import FzError
from fuzzydsl.robot import load_robot
from fuzzydsl.robot.config import model_only_key
from fuzzydsl.robot.rod_config import load_rod_robot

CR3 = Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml"


def _error(overrides: list[str], path: Path = CR3) -> str:
    with pytest.raises(FzError) as err:
        load_robot(path, overrides)
    return str(err.value)


def test_cr3_runs_the_cosserat_plant_by_default() -> None:
    assert load_robot(CR3).plant.model == "cosserat"
    assert load_robot(CR3, ["plant.model=pcc"]).plant.model == "pcc"


def test_rigid_cables_are_a_pcc_switch() -> None:
    text = _error(["plant.effects.elasticity=false"])
    assert "--set plant.effects.elasticity=false" in text       # points at the override
    assert "'plant.effects.elasticity'" in text and "PCC-plant switch" in text
    robot = load_robot(CR3, ["plant.model=pcc", "plant.effects.elasticity=false"])
    assert not robot.plant.effects.elasticity


def test_rigid_cables_in_the_file_point_at_its_line(tmp_path: Path) -> None:
    text = CR3.read_text(encoding="utf-8").replace("elasticity: true", "elasticity: false")
    bad = tmp_path / "rigid.yaml"
    bad.write_text(text, encoding="utf-8")
    line = next(i for i, s in enumerate(text.splitlines(), 1)
                if s.strip() == "elasticity: false")
    assert f"rigid.yaml:{line}:" in _error([], bad)


@pytest.mark.parametrize(("overrides", "key", "reads"), [
    (["geometry.sections.1.bending_stiffness_nmm_per_rad=60"],
     "geometry.sections.1.bending_stiffness_nmm_per_rad", "only the pcc plant reads it"),
    (["plant.model=pcc", "rod.backbone.youngs_modulus_gpa=60"],
     "rod.backbone.youngs_modulus_gpa", "only the cosserat plant reads it"),
    (["plant.model=pcc", "rod.sections.0.disk_mass_kg=0.002"],
     "rod.sections.0.disk_mass_kg", "only the cosserat plant reads it"),
])
def test_a_key_the_model_does_not_read_is_refused(overrides: list[str], key: str,
                                                  reads: str) -> None:
    text = _error(overrides)
    assert f"--set {overrides[-1]}" in text and f"'{key}' has no effect" in text
    assert reads in text


def test_the_same_keys_are_accepted_under_their_model() -> None:
    robot = load_robot(CR3, ["rod.backbone.youngs_modulus_gpa=60"])
    assert robot.rod.backbone.youngs_modulus_gpa == 60.0
    robot = load_robot(CR3, ["plant.model=pcc",
                             "geometry.sections.1.bending_stiffness_nmm_per_rad=60"])
    assert robot.geometry.sections[1].bending_stiffness_nmm_per_rad == 60.0
    # the rod statics read the rod whatever plant.model says
    robot = load_rod_robot(CR3, ["plant.model=pcc", "rod.backbone.youngs_modulus_gpa=60"])
    assert robot.rod.backbone.youngs_modulus_gpa == 60.0


def test_model_only_key_patterns() -> None:
    assert model_only_key("rod", "pcc") is not None
    assert model_only_key("rod.backbone", "cosserat") is None
    assert model_only_key("geometry.sections.2.bending_stiffness_nmm_per_rad", "pcc") is None
    assert model_only_key("geometry.sections.x.bending_stiffness_nmm_per_rad", "cosserat") is None
    assert model_only_key("plant.cable_stiffness_n_per_mm", "cosserat") is None
    assert model_only_key("plant.cable_stiffness_n_per_mm", "pcc") is None


def test_a_sampled_key_the_model_does_not_read_needs_models() -> None:
    entry = ("robustness.parameters=[{name: ei, key: geometry.sections.0."
             "bending_stiffness_nmm_per_rad, range: [40, 60]}]")
    text = _error([entry])
    assert "'robustness.parameters.0.key'" in text and "models: [pcc]" in text
    ok = entry.replace("range: [40, 60]", "range: [40, 60], models: [pcc]")
    assert load_robot(CR3, [ok]).robustness.parameters[0].models == ("pcc",)
    assert load_robot(CR3, ["plant.model=pcc", entry]).plant.model == "pcc"


@pytest.mark.parametrize(("override", "key", "problem"), [
    ("geometry.sections.0.length_mm=0", "geometry.sections.0.length_mm", "greater than 0"),
    ("rod.backbone.youngs_modulus_gpa=-1", "rod.backbone.youngs_modulus_gpa", "greater than 0"),
    ("rod.backbone.shear_modulus_gpa=-1", "rod.backbone.shear_modulus_gpa", "negative"),
    ("rod.backbone.poisson_ratio=0.6", "rod.backbone.poisson_ratio", "less than 0.5"),
    ("plant.cable_stiffness_n_per_mm=-3", "plant.cable_stiffness_n_per_mm", "greater than 0"),
    ("rod.disk_radius_mm=4", "rod.disk_radius_mm", "outside the disks"),
    ("rod.sections.0.length_mm=30", "rod.sections.0.length_mm", "differs from"),
    ("plant.cable_pretension_n=.inf", "plant.cable_pretension_n", "finite number"),
    ("rod.backbone.outer_radius_mm=.nan", "rod.backbone.outer_radius_mm", "finite number"),
    ("plant.gravity_direction=[.inf, 0, 0]", "plant.gravity_direction.0", "finite number"),
])
def test_non_physical_values_are_refused_naming_the_key(override: str, key: str,
                                                        problem: str) -> None:
    text = _error([override])
    assert f"--set {override}" in text and f"'{key}'" in text and problem in text
