"""The generated C on an emulated Cortex-M4F (``fuzzydsl run-on-target``, QEMU mps2-an386):
every system in rules/ gives NumPy float's numbers (NumPy on the binary32-rounded system and
inputs) within 1e-5 of each output's range, NaN where NumPy has NaN; double too (1e-12)."""

from __future__ import annotations

import numpy as np
import pytest
from c_support import REPO, binary32, random_inputs, scaled_error

import fuzzydsl
from fuzzydsl.backends.c import target
from fuzzydsl.cli.main import main
from fuzzydsl.interop import with_integration

MISSING = target.missing_tools()
pytestmark = pytest.mark.skipif(bool(MISSING), reason=f"needs {', '.join(MISSING)} "
                                "(apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi "
                                "qemu-system-arm)")
RULES = sorted(p for p in (REPO / "rules").rglob("*") if p.suffix in (".fz", ".fis"))


def _numpy_float(system, X):
    Xf = X.astype(np.float32).astype(float)
    return Xf, np.asarray(fuzzydsl.compile(binary32(system)).evaluate(Xf), dtype=float)


@pytest.mark.parametrize("path", RULES, ids=lambda p: str(p.relative_to(REPO)))
def test_repo_systems_on_cortex_m4f_equal_numpy_float(path) -> None:
    system = fuzzydsl.load(str(path))
    X = random_inputs(system, 24, seed=1)
    Xf, want = _numpy_float(system, X)
    got = target.run(system, Xf, real="float")
    err = scaled_error(system, want, got.outputs, relative_to_value=False)
    assert np.all(err <= 1e-5), float(np.max(err))
    assert np.all(got.instructions > 0)


def test_paper_controller_exact_on_target_and_smaller_than_sampled() -> None:
    system = fuzzydsl.load(str(REPO / "rules/cr3/flc.fz"))
    exact = with_integration(system, "exact")
    X = random_inputs(system, 12, seed=2) * 0.1
    Xf, want = _numpy_float(exact, X)
    got = target.run(exact, Xf, real="float")
    assert np.all(scaled_error(exact, want, got.outputs, relative_to_value=False) <= 1e-5)
    sampled = target.run(system, Xf, real="float")
    assert got.text < sampled.text
    assert np.median(got.instructions) < np.median(sampled.instructions)


def test_double_on_target_equals_numpy() -> None:
    system = fuzzydsl.load(str(REPO / "rules/examples/matlab/tipper.fis"))
    X = random_inputs(system, 16, seed=3)
    want = np.asarray(fuzzydsl.compile(system).evaluate(X), dtype=float)
    got = target.run(system, X, real="double")
    assert np.all(scaled_error(system, want, got.outputs, relative_to_value=False) <= 1e-12)


def test_cli_prints_eval_csv_and_stats(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    csv = tmp_path / "in.csv"
    csv.write_text("food,service\n2,1\n5,5\nnan,3\n")
    fis = str(REPO / "rules/examples/matlab/tipper.fis")
    assert main(["run-on-target", fis, "--board", "mps2-an386", "--input", str(csv),
                 "--stats"]) == 0
    got = capsys.readouterr()
    assert main(["eval", fis, "--input", str(csv)]) == 0
    ref = capsys.readouterr().out.splitlines()
    lines = got.out.splitlines()
    assert lines[0] == ref[0] == "tip" and len(lines) == len(ref) == 4
    for a, b in zip(lines[1:], ref[1:], strict=True):
        assert abs(float(a) - float(b)) <= 1e-5 * 30
    assert "instructions per evaluation" in got.err and ".text" in got.err


def test_unknown_board_is_a_clear_error() -> None:
    system = fuzzydsl.load(str(REPO / "rules/examples/matlab/tipper.fis"))
    with pytest.raises(fuzzydsl.FzError, match="unknown board"):
        target.run(system, np.zeros((1, 2)), board="nope")
