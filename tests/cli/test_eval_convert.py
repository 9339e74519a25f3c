"""``fuzzydsl eval`` and ``fuzzydsl convert``, run in-process and once as a subprocess."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import fuzzylite as fl
import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.cli.main import main

EXAMPLES = Path(fl.__file__).resolve().parent / "examples"
TIPPER = EXAMPLES / "mamdani" / "octave" / "mamdani_tip_calculator.fll"  # FoodQuality, Service

NO_FIRE = """Engine: nofire
InputVariable: x
  range: 0.0 1.0
  term: a Triangle 0.0 0.1 0.2
OutputVariable: y
  range: 0.0 1.0
  defuzzifier: Centroid 100
  default: nan
  aggregation: Maximum
  term: b Triangle 0.0 0.5 1.0
RuleBlock: r
  conjunction: Minimum
  implication: Minimum
  activation: General
  rule: if x is a then y is b
"""


def run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(args)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _direct(path: Path, rows: list[list[float]]) -> np.ndarray:
    evaluator = fuzzydsl.compile(fuzzydsl.load(path), target="numpy")
    return np.asarray(evaluator.evaluate(np.asarray(rows, dtype=float)), dtype=float)


def _parse_csv(text: str) -> tuple[list[str], np.ndarray]:
    lines = text.strip().splitlines()
    return lines[0].split(","), np.array([[float(c) for c in ln.split(",")] for ln in lines[1:]])


# ---------------------------------------------------------------- eval


def test_eval_pairs_prints_one_full_precision_row(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(["eval", str(TIPPER), "Service=3.5", "FoodQuality=7.25"], capsys)
    assert code == 0, err
    header, values = _parse_csv(out)
    assert header == ["Tip", "CheckPlusTip"]
    expected = _direct(TIPPER, [[7.25, 3.5]])
    assert values.shape == (1, 2)
    np.testing.assert_array_equal(values, expected)  # repr keeps every bit


def test_eval_csv_any_column_order_matches_direct_and_fuzzylite(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rng = np.random.default_rng(7)
    rows = rng.uniform(1.0, 10.0, size=(25, 2))
    csv = tmp_path / "in.csv"
    body = "\n".join(f"{s!r}, {f!r}" for f, s in rows)
    csv.write_text("Service, FoodQuality\n" + body + "\n\n")
    code, out, err = run(["eval", str(TIPPER), "--input", str(csv)], capsys)
    assert code == 0, err
    header, values = _parse_csv(out)
    assert header == ["Tip", "CheckPlusTip"]
    np.testing.assert_array_equal(values, _direct(TIPPER, rows.tolist()))
    engine = fl.FllImporter().from_file(TIPPER)
    for (food, service), ours in zip(rows, values, strict=True):
        engine.input_variable("FoodQuality").value = food
        engine.input_variable("Service").value = service
        engine.process()
        theirs = np.asarray([v.value for v in engine.output_variables], float).ravel()
        np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-6)


def test_eval_prints_nan_when_no_rule_fires(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "nofire.fll"
    path.write_text(NO_FIRE)
    code, out, err = run(["eval", str(path), "x=0.9"], capsys)
    assert code == 0, err
    assert out.splitlines() == ["y", "nan"]
    code, out, _ = run(["eval", str(path), "x=0.1"], capsys)
    assert code == 0 and not math.isnan(float(out.splitlines()[1]))


def test_eval_rows_run_in_order_so_lock_previous_carries(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "locked.fll"
    path.write_text(NO_FIRE.replace("  default: nan\n", "  default: nan\n  lock-previous: true\n"))
    csv = tmp_path / "in.csv"
    csv.write_text("x\n0.9\n0.12\n0.9\n0.15\n0.95\n")
    code, out, err = run(["eval", str(path), "--input", str(csv)], capsys)
    assert code == 0, err
    ours = _parse_csv(out)[1][:, 0]
    engine = fl.FllImporter().from_file(path)
    theirs = []
    for x in (0.9, 0.12, 0.9, 0.15, 0.95):
        engine.input_variable("x").value = x
        engine.process()
        theirs.append(float(np.asarray(engine.output_variable("y").value).ravel()[0]))
    assert math.isnan(ours[0]) and ours[2] == ours[1] and ours[4] == ours[3]
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-9)


def test_eval_resolution_override_changes_the_result(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["eval", str(TIPPER), "Service=3.5", "FoodQuality=7.25"]
    _, fine, _ = run(args, capsys)
    _, coarse, _ = run([*args, "--resolution", "7"], capsys)
    assert fine != coarse
    system = fuzzydsl.load(TIPPER, resolution=7)
    expected = fuzzydsl.compile(system).evaluate(np.array([[7.25, 3.5]]))
    np.testing.assert_array_equal(_parse_csv(coarse)[1], np.asarray(expected, float))


CSV_ERRORS = [
    ("Service,Food\n1,2\n", "1:9", "column 'Food' is not an input"),
    ("Service\n1\n", "1:1", "missing column(s) for input(s): FoodQuality"),
    ("Service,FoodQuality\n1,abc\n", "2:3", "'abc' is not a number"),
    ("Service,FoodQuality\n\n1\n", "3:1", "expected 2 value(s), found 1"),
    ("Service,Service,FoodQuality\n1,2,3\n", "1:9", "appears twice"),
    ("", "", "empty CSV"),
]


@pytest.mark.parametrize(("text", "where", "message"), CSV_ERRORS, ids=[c[2] for c in CSV_ERRORS])
def test_eval_bad_csv_names_the_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, where: str, message: str
) -> None:
    csv = tmp_path / "bad.csv"
    csv.write_text(text)
    code, out, err = run(["eval", str(TIPPER), "--input", str(csv)], capsys)
    assert code == 1 and out == ""
    place = f"{csv}:{where}" if where else f"{csv}"
    assert err.startswith(f"{place}: error: "), err
    assert message in err and "Traceback" not in err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["Service=1"], "missing value for input(s): FoodQuality"),
        (["Service=1", "FoodQuality=x"], "'x' is not a number"),
        (["Service=1", "Food=2"], "'Food' is not an input variable"),
        (["Service=1", "Service=2"], "given twice"),
        (["Service"], "expected NAME=VALUE"),
    ],
)
def test_eval_bad_pairs(capsys: pytest.CaptureFixture[str], args: list[str], message: str) -> None:
    code, out, err = run(["eval", str(TIPPER), *args], capsys)
    assert code == 1 and out == "" and message in err and "Traceback" not in err


def test_eval_refuses_pairs_and_csv_together(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    csv = tmp_path / "in.csv"
    csv.write_text("Service,FoodQuality\n1,2\n")
    code, _, err = run(["eval", str(TIPPER), "Service=1", "--input", str(csv)], capsys)
    assert code == 1 and "not both" in err


# ---------------------------------------------------------------- convert


def test_convert_fll_json_fll_round_trip(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    as_json = tmp_path / "tip.json"
    as_fll = tmp_path / "tip.fll"
    assert run(["convert", str(TIPPER), str(as_json)], capsys)[0] == 0
    assert run(["convert", str(as_json), str(as_fll)], capsys)[0] == 0
    from fuzzydsl.passes.defaults import explicit

    assert fuzzydsl.load(as_fll) == explicit(fuzzydsl.load(TIPPER))
    # and fuzzylite reads what we wrote
    assert len(fl.FllImporter().from_file(as_fll).rule_blocks[0].rules) > 0


def test_convert_through_fz_when_available(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("fuzzydsl.lang.printer")
    as_fz = tmp_path / "tip.fz"
    back = tmp_path / "back.fll"
    code, _, err = run(["convert", str(TIPPER), str(as_fz)], capsys)
    assert code == 0, err
    assert run(["convert", str(as_fz), str(back)], capsys)[0] == 0
    from fuzzydsl.passes.defaults import explicit

    assert fuzzydsl.load(back) == explicit(fuzzydsl.load(TIPPER))


def test_convert_linspace_to_fll_keeps_the_sample_points(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out.fll"
    code, _, err = run(["convert", str(TIPPER), str(out), "--grid", "linspace"], capsys)
    assert code == 0, err
    assert "linspace" in out.read_text()  # the comment says how the grid was written
    assert len(fl.FllImporter().from_file(out).rule_blocks[0].rules) > 0


def test_convert_bad_input_reports_file_line_col(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.fll"
    bad.write_text("Engine: e\nInputVariable: x\n  range: 0 1\n  term: a Triangle 0 1\n")
    code, _, err = run(["convert", str(bad), str(tmp_path / "x.json")], capsys)
    assert code == 1
    assert err.startswith(f"{bad}:4:11: error: Triangle term 'a' takes 3 parameter"), err
    assert "Traceback" not in err


def test_convert_unknown_extension(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(["convert", str(TIPPER), str(tmp_path / "x.docx")], capsys)
    assert code == 1 and "unknown file format (.docx)" in err


# ---------------------------------------------------------------- as a real process


def test_as_subprocess_stdin_csv_and_error_exit(tmp_path: Path) -> None:
    cmd = [sys.executable, "-m", "fuzzydsl.cli.main"]
    done = subprocess.run(
        [*cmd, "eval", str(TIPPER), "--input", "-"],
        input="FoodQuality,Service\n7.25,3.5\n2,9\n", capture_output=True, text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    header, values = _parse_csv(done.stdout)
    assert header == ["Tip", "CheckPlusTip"]
    np.testing.assert_array_equal(values, _direct(TIPPER, [[7.25, 3.5], [2.0, 9.0]]))
    bad = tmp_path / "bad.fll"
    bad.write_text("Engine: e\nInputVariable: x\n  colour: red\n")
    done = subprocess.run([*cmd, "eval", str(bad), "x=1"], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 1
    assert done.stderr.startswith(f"{bad}:3:3: error: 'colour' is not a valid key")
    assert "Traceback" not in done.stderr
