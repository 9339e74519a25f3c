"""Reuse in the language: named term sets and variables declared together."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.errors import FzError, FzErrors
from fuzzydsl.interop import fll
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.serialize import dumps, loads
from fuzzydsl.lang.parser import parse
from fuzzydsl.passes.reuse import expand_reuse

ROOT = Path(__file__).resolve().parents[2]

REUSED = """system s {
  terms NP {
    term N = z_shape(-0.5, 0.5)
    term P = s_shape(-0.5, 0.5)
  }

  input e_x, e_y [-5, 5] uses NP

  input q [0, 1] uses NP {
    lock_range true
    term Z = triangle(-0.1, 0, 0.1)
  }

  output y1, y2 [-1, 1] {
    defuzzify centroid resolution 101
    aggregate maximum
    term N = triangle(-1, -0.5, 0)
    term P = triangle(0, 0.5, 1)
  }

  rules {
    and minimum
    implication minimum
    if e_x is N and e_y is P and q is Z then y1 is N and y2 is P
  }
}
"""

PLAIN = """system s {
  input e_x [-5, 5] {
    term N = z_shape(-0.5, 0.5)
    term P = s_shape(-0.5, 0.5)
  }
  input e_y [-5, 5] {
    term N = z_shape(-0.5, 0.5)
    term P = s_shape(-0.5, 0.5)
  }
  input q [0, 1] {
    lock_range true
    term N = z_shape(-0.5, 0.5)
    term P = s_shape(-0.5, 0.5)
    term Z = triangle(-0.1, 0, 0.1)
  }
  output y1 [-1, 1] {
    defuzzify centroid resolution 101
    aggregate maximum
    term N = triangle(-1, -0.5, 0)
    term P = triangle(0, 0.5, 1)
  }
  output y2 [-1, 1] {
    defuzzify centroid resolution 101
    aggregate maximum
    term N = triangle(-1, -0.5, 0)
    term P = triangle(0, 0.5, 1)
  }
  rules {
    and minimum
    implication minimum
    if e_x is N and e_y is P and q is Z then y1 is N and y2 is P
  }
}
"""


def test_reuse_expands_to_the_plain_system() -> None:
    s = parse(REUSED)
    assert s != parse(PLAIN)  # the IR keeps how it was written ...
    assert expand_reuse(s) == parse(PLAIN)  # ... and means the same
    assert [t.name for t in s.input("q").terms] == ["N", "P", "Z"]
    assert s.input("e_x").uses == ("NP",) and s.input("e_x").declared_with == ("e_x", "e_y")


def test_reuse_prints_back_as_written() -> None:
    s = parse(REUSED)
    assert fuzzydsl.to_text(s) == REUSED
    assert parse(fuzzydsl.to_text(s)) == s


def test_json_keeps_what_was_written() -> None:
    s = parse(REUSED)
    back = loads(dumps(s))
    assert back == s and back.term_sets[0].name == "NP"


def test_exports_expand() -> None:
    text = fll.dumps(parse(REUSED))
    assert text.count("InputVariable:") == 3 and text.count("OutputVariable:") == 2
    again = fll.loads(text)
    assert [v.name for v in again.inputs] == ["e_x", "e_y", "q"]
    assert all(len(v.terms) >= 2 for v in again.inputs)


def test_edited_variables_print_on_their_own() -> None:
    s = parse(REUSED)
    from dataclasses import replace

    edited = replace(s, inputs=(replace(s.inputs[0], minimum=-4.0), *s.inputs[1:]))
    text = fuzzydsl.to_text(edited)
    assert "input e_x [-4, 5] uses NP" in text and "input e_y [-5, 5] uses NP" in text
    assert expand_reuse(parse(text)) == expand_reuse(edited)


def test_several_term_sets_and_a_used_set_changed() -> None:
    text = REUSED.replace("uses NP {", "uses NP, ZS {").replace(
        "    term Z = triangle(-0.1, 0, 0.1)\n", "").replace(
        "  input e_x", "  terms ZS {\n    term Z = triangle(-0.1, 0, 0.1)\n  }\n\n  input e_x")
    s = parse(text)
    assert expand_reuse(s) == parse(PLAIN)
    assert parse(fuzzydsl.to_text(s)) == s


@pytest.mark.parametrize("text, message", [
    ("system s { input a [0, 1] uses NQ }", "unknown term set 'NQ'"),
    ("system s { terms A { } terms A { } }", "term set 'A' is declared twice"),
    ("system s { input a, a [0, 1] { } }", "duplicate variable 'a'"),
])
def test_reuse_errors(text: str, message: str) -> None:
    with pytest.raises((FzError, FzErrors)) as info:
        parse(text)
    assert message in str(info.value)


def test_a_variable_may_be_called_terms_or_uses() -> None:
    s = parse("system s { input terms [0, 1] { term uses = triangle(0, 0.5, 1) } }",
              validate=False)
    assert s.inputs[0].name == "terms" and s.inputs[0].terms[0].name == "uses"
    assert isinstance(s.inputs[0], ir.InputVariable)


def test_the_documented_fragment_reads_as_documented() -> None:
    docs = (Path(__file__).resolve().parents[2] / "docs" / "language.md").read_text()
    (fragment,) = [b for b in re.findall(r"```fz\n(.*?)```", docs, re.S) if "terms NP" in b]
    s = parse("system t {\n" + fragment + "}\n", "language.md")
    assert [v.name for v in s.inputs] == ["e_x", "e_y", "e_z", "x_a"]
    assert [t.name for t in s.input("x_a").terms] == ["N", "P", "Z"]
    assert s.input("x_a").lock_range and not s.input("e_y").lock_range
    assert [o.name for o in s.outputs] == ["ddl1", "ddl2"]
    assert parse(fuzzydsl.to_text(s)) == s


def _written_out(text: str) -> str:
    """The ``.fz`` text with every term set inlined and every declaration of several
    variables written once per variable (a textual expansion, independent of the parser)."""
    sets = dict(re.findall(r"\n  terms (\w+) \{\n(.*?)\n  \}\n", text, re.S))
    text = re.sub(r"\n  terms \w+ \{\n.*?\n  \}\n", "\n", text, flags=re.S)

    def one(m: re.Match[str]) -> str:
        word, names, rng, uses, body = m.groups()
        shared = "\n".join(sets[u.strip()] for u in uses.split(",")) if uses else ""
        inner = "\n".join(x for x in (body or "").split("\n") if x.strip())
        settings = [x for x in inner.split("\n") if x and not x.strip().startswith("term ")]
        terms = [x for x in inner.split("\n") if x.strip().startswith("term ")]
        block = "\n".join([*settings, *([shared] if shared else []), *terms])
        return "".join(f"\n  {word} {n.strip()} {rng} {{\n{block}\n  }}"
                       for n in names.split(","))

    return re.sub(r"\n  (input|output) ([\w, ]+?) (\[[^\]]*\])(?: uses ([\w, ]+?))?"
                  r"(?: \{\n(.*?)\n  \}|(?=\n))", one, text, flags=re.S)


def test_flc_rewrite_is_the_same_system() -> None:
    path = ROOT / "rules" / "cr3" / "flc.fz"
    text = path.read_text()
    assert len(text.splitlines()) <= 170
    s = parse(text)
    plain = parse(_written_out(text))
    assert expand_reuse(s) == plain and not plain.term_sets
    X = np.random.default_rng(7).uniform(-1, 1, (400, len(s.inputs))) * np.asarray(
        [v.maximum for v in s.inputs]) * 0.2
    assert np.array_equal(fuzzydsl.compile(s)(X), fuzzydsl.compile(plain)(X), equal_nan=True)
