"""docs/language.md tells one story about defaults, the one of fuzzydsl.ir.names and `check`."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from fuzzydsl.ir.names import REQUIRED_WHERE_USED, SETTING_DEFAULTS
from fuzzydsl.lang.parser import parse

DOC = (Path(__file__).resolve().parents[2] / "docs" / "language.md").read_text()
SECTION = " ".join(DOC.split("## Settings in detail", 1)[1].split("\n## ", 1)[0].split())


def _shown(value: object) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float) and math.isnan(value):
        return "nan"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value) if value != "" else "empty"


@pytest.mark.parametrize("name", sorted(SETTING_DEFAULTS))
def test_every_optional_setting_is_documented_with_its_default(name: str) -> None:
    optional = SECTION.split("**required", 1)[0]
    assert re.search(rf"`{name}` \({re.escape(_shown(SETTING_DEFAULTS[name]))}\)", optional), name


@pytest.mark.parametrize("name", REQUIRED_WHERE_USED)
def test_every_required_setting_is_documented_as_required(name: str) -> None:
    assert f"`{name}`" in SECTION.split("**required", 1)[1]


BASE = """system s {{
  input x [0, 1] {{ term a = triangle(0, 0.5, 1) }}
  input z [0, 1] {{ term a = triangle(0, 0.5, 1) }}
  output y [0, 1] {{ defuzzify centroid {agg} term b = triangle(0, 0.5, 1) }}
  rules {{ {ops}
    {body}
  }}
}}
"""


@pytest.mark.parametrize("agg, ops, body, missing", [
    ("", "implication minimum", "if x is a then y is b", "no aggregation"),
    ("aggregate maximum", "", "if x is a then y is b", "sets no implication"),
    ("aggregate maximum", "implication minimum", "table {\n x | z => y\n a | a => b\n}",
     "sets no conjunction"),
    ("aggregate maximum", "implication minimum", "if x is a or z is a then y is b",
     "sets no disjunction"),
])
def test_check_refuses_what_the_docs_call_required(agg: str, ops: str, body: str,
                                                   missing: str) -> None:
    with pytest.raises(Exception) as info:
        parse(BASE.format(agg=agg, ops=ops, body=body))
    assert missing in str(info.value)
    assert "it has no default" in str(info.value) or missing == "no aggregation"
