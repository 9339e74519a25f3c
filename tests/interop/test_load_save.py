"""``fuzzydsl.load`` / ``fuzzydsl.save``: dispatch by extension and the integration override."""

from __future__ import annotations

from pathlib import Path

import fuzzylite as fl
import pytest

import fuzzydsl
from fuzzydsl.errors import FzError
from fuzzydsl.interop import FORMATS, Format, with_integration
from fuzzydsl.ir import nodes as ir

EXAMPLES = Path(fl.__file__).resolve().parent / "examples"
TIPPER = EXAMPLES / "mamdani" / "octave" / "mamdani_tip_calculator.fll"
HYBRID = EXAMPLES / "hybrid" / "tipper.fll"


def test_load_fll_by_extension() -> None:
    system = fuzzydsl.load(str(TIPPER))
    assert system.name == "mamdani_tip_calculator"
    assert str(system.inputs[0].span).startswith(f"{TIPPER}:")


def test_resolution_and_grid_override_only_integral_defuzzifiers() -> None:
    plain = fuzzydsl.load(HYBRID)
    kinds = {v.defuzzifier.kind for v in plain.outputs if v.defuzzifier}
    assert kinds == {"centroid", "weighted_average"}
    changed = fuzzydsl.load(HYBRID, resolution=77, grid="linspace")
    for before, after in zip(plain.outputs, changed.outputs, strict=True):
        assert before.defuzzifier is not None and after.defuzzifier is not None
        if before.defuzzifier.kind == "centroid":
            assert (after.defuzzifier.resolution, after.defuzzifier.grid) == (77, "linspace")
        else:
            assert after.defuzzifier == before.defuzzifier
    only_grid = with_integration(plain, grid="linspace")
    centroid = next(v.defuzzifier for v in only_grid.outputs if v.defuzzifier.kind == "centroid")
    assert centroid.resolution == next(
        v.defuzzifier.resolution for v in plain.outputs if v.defuzzifier.kind == "centroid"
    )


@pytest.mark.parametrize(("resolution", "grid"), [(0, None), (-5, None), (2.5, None),
                                                   (None, "simpson")])
def test_bad_override_is_an_error(resolution: object, grid: str | None) -> None:
    with pytest.raises(FzError):
        fuzzydsl.load(TIPPER, resolution=resolution, grid=grid)  # type: ignore[arg-type]


@pytest.mark.parametrize("ext", [".json", ".fll"])
def test_save_then_load_gives_the_same_system(tmp_path: Path, ext: str) -> None:
    system = fuzzydsl.load(HYBRID)
    out = tmp_path / f"copy{ext}"
    fuzzydsl.save(system, str(out))
    from fuzzydsl.passes.defaults import explicit

    assert fuzzydsl.load(out) == (explicit(system) if ext == ".fll" else system)


def test_fz_round_trip_when_the_language_front_end_exists(tmp_path: Path) -> None:
    pytest.importorskip("fuzzydsl.lang.parser")
    pytest.importorskip("fuzzydsl.lang.printer")
    system = fuzzydsl.load(HYBRID)
    out = tmp_path / "tipper.fz"
    fuzzydsl.save(system, out)
    assert fuzzydsl.load(out) == system


def test_unknown_extension_is_an_error(tmp_path: Path) -> None:
    path = tmp_path / "system.xyz"
    path.write_text("Engine: e\n")
    with pytest.raises(FzError) as info:
        fuzzydsl.load(path)
    assert "unknown file format (.xyz)" in info.value.render()
    assert ".fll" in (info.value.hint or "")
    with pytest.raises(FzError):
        fuzzydsl.save(ir.System("s"), str(tmp_path / "out.doc"))


def test_missing_file_is_an_error_naming_it(tmp_path: Path) -> None:
    path = tmp_path / "absent.fll"
    with pytest.raises(FzError) as info:
        fuzzydsl.load(path)
    assert info.value.render().startswith(f"{path}: error: cannot read file")


def test_a_registered_format_without_its_module_is_reported(monkeypatch: pytest.MonkeyPatch,
                                                            tmp_path: Path) -> None:
    monkeypatch.setitem(FORMATS, ".abc", Format("ABC", "fuzzydsl.interop.no_such:loads", None))
    path = tmp_path / "s.abc"
    path.write_text("")
    with pytest.raises(FzError, match="not available"):
        fuzzydsl.load(path)
    with pytest.raises(FzError, match="cannot be written"):
        fuzzydsl.save(ir.System("s"), path)


def test_json_syntax_error_has_a_position(tmp_path: Path) -> None:
    path = tmp_path / "bad.json"
    path.write_text('{"fuzzydsl_ir": 1,\n  "system": }\n')
    with pytest.raises(FzError) as info:
        fuzzydsl.load(path)
    assert info.value.render().startswith(f"{path}:2:")


def test_text_level_loads_dumps_by_extension() -> None:
    from fuzzydsl.interop import dumps, loads
    from fuzzydsl.passes.defaults import explicit

    system = fuzzydsl.load(TIPPER)
    for ext in (".fll", ".json"):
        want = explicit(system) if ext == ".fll" else system
        assert loads(dumps(system, ext), ext, "t") == want
    with pytest.raises(FzError, match="unknown file format"):
        loads("", ".nope")


def test_byte_order_mark_is_tolerated(tmp_path: Path) -> None:
    path = tmp_path / "bom.fll"
    path.write_bytes(b"\xef\xbb\xbf" + TIPPER.read_bytes())
    assert fuzzydsl.load(path) == fuzzydsl.load(TIPPER)
