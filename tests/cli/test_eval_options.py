"""``fuzzydsl eval``: extra CSV columns, inputs beside the outputs, header-only CSV (issue 16)."""

from __future__ import annotations

from pathlib import Path

import pytest

from fuzzydsl.cli.main import main

TIPPER = Path(__file__).resolve().parents[2] / "rules" / "examples" / "tipper.fz"


def run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(args)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_header_only_csv_gives_a_header_only_result(tmp_path: Path, capsys) -> None:
    csv = tmp_path / "in.csv"
    csv.write_text("food,service\n")
    assert run(["eval", str(TIPPER), "-i", str(csv)], capsys) == (0, "tip\n", "")
    code, out, _ = run(["eval", str(TIPPER), "-i", str(csv), "--with-inputs"], capsys)
    assert (code, out) == (0, "food,service,tip\n")


def test_extra_column_refused_by_default_with_the_option_named(tmp_path: Path, capsys) -> None:
    csv = tmp_path / "in.csv"
    csv.write_text("id,service,food\nA1,3,7\n")
    code, out, err = run(["eval", str(TIPPER), "-i", str(csv)], capsys)
    assert code == 1 and out == ""
    assert "in.csv:1:1: error: column 'id' is not an input variable" in err
    assert "--ignore-extra-columns" in err


def test_ignore_extra_columns_and_with_inputs(tmp_path: Path, capsys) -> None:
    csv = tmp_path / "in.csv"
    csv.write_text('id,food,service\n"A,1",7,3\nB2,9,9\n')
    code, plain, _ = run(["eval", str(TIPPER), "-i", str(csv), "--ignore-extra-columns"], capsys)
    assert code == 0
    _, direct, _ = run(["eval", str(TIPPER), "service=3", "food=7"], capsys)
    assert plain.splitlines()[:2] == direct.splitlines()
    code, out, _ = run(["eval", str(TIPPER), "-i", str(csv), "--ignore-extra-columns",
                        "--with-inputs"], capsys)
    lines = out.splitlines()
    assert code == 0 and lines[0] == "id,food,service,tip"
    assert lines[1] == '"A,1",7,3,' + plain.splitlines()[1]
    assert lines[2].startswith("B2,9,9,")


def test_with_inputs_on_name_value_pairs(capsys) -> None:
    code, out, _ = run(["eval", str(TIPPER), "food=7", "service=3", "--with-inputs"], capsys)
    header, row = out.splitlines()
    assert code == 0 and header == "service,food,tip" and row.startswith("3.0,7.0,")
