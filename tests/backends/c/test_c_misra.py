"""cppcheck's MISRA C:2012 addon on generated headers: every rule it reports is one of the
deviations listed (and justified) in docs/misra.md."""

from __future__ import annotations

import re

import pytest
from c_support import CPPCHECK_DEFINES, REPO, run, tool

import fuzzydsl
from fuzzydsl.backends.c import render_header
from fuzzydsl.interop import with_integration

pytestmark = pytest.mark.skipif(tool("cppcheck") is None, reason="needs cppcheck")


def documented() -> set[str]:
    text = (REPO / "docs" / "misra.md").read_text()
    rules: set[str] = set()
    for cell in re.findall(r"^\| ([0-9., ]+) \|", text, flags=re.M):
        rules.update(r.strip() for r in cell.split(",") if r.strip())
    return rules


def misra_rules(header: str, tmp_path) -> set[str]:
    (tmp_path / "h.h").write_text(header)
    (tmp_path / "m.c").write_text('#include "h.h"\n')
    proc = run(["cppcheck", "--addon=misra", "--std=c99", *CPPCHECK_DEFINES, "--quiet",
                "m.c"], cwd=tmp_path)
    return set(re.findall(r"misra-c2012-([0-9.]+)", proc.stdout + proc.stderr))


def test_docs_list_the_deviations() -> None:
    assert {"12.1", "14.4", "15.5", "2.5", "8.9", "9.3"} <= documented()


def test_exact_tipper_header_only_documented_deviations(tmp_path) -> None:
    # small (cppcheck's addon is slow on large headers), with the exact-integration helpers
    system = with_integration(fuzzydsl.load(str(REPO / "rules/examples/matlab/tipper.fis")),
                              "exact")
    found = misra_rules(render_header(system, real="float"), tmp_path)
    assert found, "cppcheck reported nothing: is the MISRA addon installed?"
    assert found <= documented(), sorted(found - documented())


@pytest.mark.slow
@pytest.mark.parametrize("path", sorted((REPO / "generated").rglob("*.h")),
                         ids=lambda p: p.name)
def test_generated_headers_only_documented_deviations(path, tmp_path) -> None:
    found = misra_rules(path.read_text(), tmp_path)
    assert found <= documented(), sorted(found - documented())
