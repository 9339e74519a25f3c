"""`fuzzydsl lint --list`, the docs' table of checks, and `allow` suggestions (issue 16)."""

from __future__ import annotations

from pathlib import Path

import pytest

from fuzzydsl.cli.main import main
from fuzzydsl.ir.names import LINT_CHECKS, LINT_DESCRIPTIONS

ROOT = Path(__file__).resolve().parents[2]


def test_every_check_has_a_description() -> None:
    assert tuple(LINT_DESCRIPTIONS) == LINT_CHECKS
    assert all(d and "\n" not in d for d in LINT_DESCRIPTIONS.values())


def test_lint_list_prints_one_line_per_check(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["lint", "--list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [ln.split()[0] for ln in lines] == list(LINT_CHECKS)
    for ln, check in zip(lines, LINT_CHECKS, strict=True):
        assert ln.endswith(LINT_DESCRIPTIONS[check])


def test_docs_list_every_check_with_its_description() -> None:
    doc = (ROOT / "docs" / "language.md").read_text()
    for check, text in LINT_DESCRIPTIONS.items():
        assert f"| `{check}` | {text} |" in doc


def test_allow_on_the_wrong_check_suggests_the_right_one(tmp_path: Path, capsys) -> None:
    src = (ROOT / "rules" / "examples" / "pd_table.fz").read_text()
    src = src.replace("    term NB = triangle(-1.5, -1, -0.5)\n",
                      "    term NB = triangle(-1.5, -1, -0.5)\n    term XX = triangle(-1, 0, 1)\n")
    src = src.rstrip().rstrip("}") + '  allow unused_term force.XX "kept"\n}\n'
    f = tmp_path / "a.fz"
    f.write_text(src)
    main(["lint", str(f)])
    out = capsys.readouterr().out
    assert ("`allow unused_term force.XX` matches no finding; did you mean "
            "`allow unreached_term force.XX`?") in out


def test_lint_without_files_is_a_clear_error(capsys) -> None:
    assert main(["lint"]) == 1
    assert "no file to lint" in capsys.readouterr().err
