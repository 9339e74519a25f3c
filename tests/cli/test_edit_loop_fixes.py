"""Issue 16 fixes seen from the command line: explicit C prefixes, monotone intervals past the
range, warnings from `check`, the documented compile/fmt behaviour."""

from __future__ import annotations

from pathlib import Path

import pytest

from fuzzydsl.backends.c.integral import tabulated
from fuzzydsl.cli.main import build_parser, main
from fuzzydsl.ir.names import TERM_KINDS

ROOT = Path(__file__).resolve().parents[2]
TIPPER = ROOT / "rules" / "examples" / "tipper.fz"

MONO = """system m {
  input x [0, 100] {
    term lo = triangle(0, 0, 100)
    term hi = triangle(0, 100, 100)
    term far = triangle(100, 150, 200)
  }
  output y [0, 1] {
    defuzzify centroid
    aggregate maximum
    term small = triangle(0, 0, 1)
    term big = triangle(0, 1, 1)
  }
  rules {
    implication minimum
    if x is lo then y is small
    if x is hi then y is big
    if x is far then y is small
  }
  property monotone increasing y in x over [5, 200]
}
"""


def run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(args)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.mark.parametrize("prefix", ["cruise_ts", "crx", "my_ctl"])
def test_explicit_prefix_is_used_as_given(prefix: str, capsys) -> None:
    code, out, _ = run(["compile", str(TIPPER), "--prefix", prefix], capsys)
    assert code == 0 and f"{prefix}_eval(" in out and "fz_" + prefix not in out


@pytest.mark.parametrize("prefix, safe", [("total", "fz_total"), ("isx", "fz_isx"),
                                          ("int", "int_"), ("_x", "u_x")])
def test_explicit_reserved_prefix_is_refused_with_the_safe_one(prefix: str, safe: str,
                                                              capsys) -> None:
    code, out, err = run(["compile", str(TIPPER), "--prefix", prefix], capsys)
    assert code == 1 and out == ""
    assert f"--prefix '{prefix}' would make reserved C names" in err
    assert f"--prefix {safe}" in err


def test_monotone_interval_past_the_range_is_tested_as_written(tmp_path: Path, capsys) -> None:
    f = tmp_path / "m.fz"
    f.write_text(MONO)
    code, out, _ = run(["test", str(f)], capsys)
    assert code == 1 and "FAIL: property monotone increasing y in x over [5, 200]" in out
    code, out, err = run(["check", str(f)], capsys)
    assert code == 0 and "m.fz:19:3: warning: property monotone y: 'over [5, 200]'" in err
    assert "    property monotone increasing y in x over [5, 200]\n    ^" in err


def test_check_prints_range_warnings_and_still_succeeds(tmp_path: Path, capsys) -> None:
    f = tmp_path / "far.fz"
    f.write_text(TIPPER.read_text().replace("trimf(20, 25, 30)", "trimf(40, 45, 50)"))
    code, out, err = run(["check", str(f)], capsys)
    assert code == 0 and out.strip().endswith("ok")
    assert "warning: term 'tip.generous' is 0 over the whole range [0, 30] of output 'tip'" in err


def _help(command: str) -> str:
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    return sub.choices[command].format_help()


def test_compile_help_documents_the_lock_previous_signature() -> None:
    text = " ".join(_help("compile").split())
    assert "PREFIX_eval(&st, in, out)" in text and "PREFIX_init(&st)" in text


def test_compile_help_names_exactly_the_kinds_auto_tabulates() -> None:
    text = " ".join(_help("compile").split())
    skipped = sorted(k for k in TERM_KINDS if not tabulated(k, "auto"))
    assert "ramp" in [k for k in TERM_KINDS if tabulated(k, "auto")]
    for kind in skipped:
        assert kind in text, kind


def test_readme_says_fmt_rewrites_in_place() -> None:
    readme = (ROOT / "README.md").read_text()
    line = next(ln for ln in readme.splitlines() if ln.startswith("| `fuzzydsl fmt"))
    assert "in place" in line and "--stdout" in line and "--check" in line
