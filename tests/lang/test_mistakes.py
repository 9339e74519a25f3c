"""The mistakes a new user makes, each with the message it must give (issue 16).

Like Lark's ``match_examples``: a table of labelled bad programs. Each row is run through what
``fuzzydsl check`` runs (parse, validate, warnings) and must give exactly one first diagnostic
with the expected words, at the expected ``LINE:COL``, with the expected hint. A message
changing for the worse fails here.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from fuzzydsl.cli.check import diagnose

HEAD = """system s {
  input x [0, 10] {
    term lo = triangle(0, 0, 5)
    term hi = triangle(5, 10, 10)
  }
  output y [0, 1] {
    defuzzify centroid
    aggregate maximum
    term small = triangle(0, 0, 0.5)
    term big = triangle(0.5, 1, 1)
  }
"""  # lines 1-11; what a case adds starts on line 12


def program(body: str, head: str = HEAD) -> str:
    return head + body + "\n}\n"


def rules(*lines: str, ops: str = "and minimum or maximum implication minimum") -> str:
    return program("  rules {\n    " + ops + "\n" + "\n".join("    " + ln for ln in lines)
                   + "\n  }")


def out_block(settings: str) -> str:
    return HEAD.replace("    defuzzify centroid\n    aggregate maximum\n", settings)


# (label, source, severity, where "LINE:COL", message words, hint words or None)
MISTAKES: list[tuple[str, str, str, str, str, str | None]] = [
    ("missing then", rules("if x is hi y is big", "if x is lo then y is small"),
     "error", "14:16", "missing 'and', 'or' or 'then' before 'y'",
     "'VAR is [not] [HEDGE ...] TERM'"),
    ("missing then on the last rule", rules("if x is hi y is big"),
     "error", "14:16", "missing 'and', 'or' or 'then' before 'y'", "write 'and', 'or' or 'then'"),
    ("missing and inside the antecedent", rules("if x is hi x is lo then y is big"),
     "error", "14:8", "missing 'and', 'or' or 'then' before 'x'", "'is' in the middle"),
    ("not before the variable", rules("if x is hi and not x is very lo then y is big"),
     "error", "14:20", "'not' goes after 'is': write 'x is not ...'",
     "'VAR is [not] [HEDGE ...] TERM'"),
    ("very before the variable", rules("if very x is lo then y is big"),
     "error", "14:8", "'very' goes after 'is'", "[not] [HEDGE ...]"),
    ("is missing", rules("if x hi then y is big"),
     "error", "14:10", "expected 'is' after the variable name", "'VAR is [not] [HEDGE ...] TERM'"),
    ("unknown hedge", rules("if x is vry hi then y is big"),
     "error", "14:8", "unknown hedge 'vry'", "did you mean 'very'?"),
    ("unknown term", rules("if x is hig then y is big"),
     "error", "14:8", "unknown term 'hig' in variable 'x'", "did you mean 'hi'?"),
    ("unknown variable", rules("if xx is hi then y is big"),
     "error", "14:8", "unknown variable 'xx'", "did you mean 'x'?"),
    ("input as consequent", rules("if x is hi then x is lo"),
     "error", "14:21", "'x' is an input: a consequent must be an output variable", None),
    ("rule weight out of range", rules("if x is hi then y is big with 2"),
     "error", "14:5", "rule weight must be in [0, 1], got 2.0", None),
    ("table weight out of range", rules("table {", "  x  => y", "  lo => small with 2", "}"),
     "error", "16:7", "table row weight must be in [0, 1], got 2.0", None),
    ("negative table weight", rules("table {", "  x  => y", "  lo => small with -0.5", "}"),
     "error", "16:7", "table row weight must be in [0, 1], got -0.5", None),
    ("table hedge typo", rules("table {", "  x  => y", "  vry lo => small", "}"),
     "error", "16:7", "unknown hedge 'vry'", "did you mean 'very'?"),
    ("unknown label column", rules("table {", "  xx => y", "  lo => small", "}"),
     "error", "16:7",
     "column 'xx' is not a declared input variable, and its cell does not name one",
     "did you mean 'x'?"),
    ("unknown label column, no close name",
     rules("table {", "  speed => y", "  lo => small", "}"),
     "error", "16:7", "column 'speed' is not a declared input variable",
     "e.g. 'x lo'"),
    ("table without and", rules("table {", "  x  | x  => y", "  lo | hi => small", "}",
                                ops="implication minimum"),
     "error", "16:7", "table row joins inputs with 'and' but rule block sets no conjunction",
     "it has no default"),
    ("rule without implication", rules("if x is hi then y is big", ops=""),
     "error", "14:5", "sets no implication", "it has no default"),
    ("centroid without aggregation",
     program("  rules { implication minimum\n if x is hi then y is big }",
             out_block("    defuzzify centroid\n")),
     "error", "6:3", "has an integral defuzzifier (centroid) but no aggregation",
     "add e.g. 'aggregate maximum'"),
    ("aggregate twice", program("  rules { implication minimum\n if x is hi then y is big }",
                                out_block("    defuzzify centroid\n    aggregate maximum\n"
                                          "    aggregate maximum\n")),
     "error", "9:5", "'aggregate' is set twice in output 'y'", "first set at line 8"),
    ("aggregation instead of aggregate",
     program("  rules { implication minimum\n if x is hi then y is big }",
             out_block("    defuzzify centroid\n    aggregation maximum\n")),
     "error", "8:5", "unexpected 'aggregation'", "did you mean 'aggregate'?"),
    ("defuzify typo", program("  rules { implication minimum\n if x is hi then y is big }",
                              out_block("    defuzify centroid\n    aggregate maximum\n")),
     "error", "7:5", "found 'defuzify'", "did you mean 'defuzzify'?"),
    ("implicaton typo", rules("if x is hi then y is big", ops="implicaton minimum"),
     "error", "13:5", "'implicaton'", "did you mean 'implication'?"),
    ("inputs instead of input", program("  inputs z [0, 1] { }"),
     "error", "12:3", "unexpected 'inputs'", "did you mean 'input'?"),
    ("unknown defuzzifier", program("", out_block("    defuzzify centriod\n")),
     "error", "7:5", "unknown defuzzifier 'centriod'", "did you mean 'centroid'?"),
    ("unknown norm", rules("if x is hi then y is big", ops="implication minimun"),
     "error", "13:5", "unknown implication (t-norm) 'minimun'", "did you mean 'minimum'?"),
    ("unknown lint check in allow", program('  allow unused_terms x.lo "why"'),
     "error", "12:3", "unknown lint check 'unused_terms' in 'allow'",
     "did you mean 'unused_term'?"),
    ("monotone direction typo", program("  property monotone increasng y in x"),
     "error", "12:3", "property monotone needs 'increasing' or 'decreasing'",
     "did you mean 'increasing'?"),
    ("property kind typo", program("  property monotonic increasing y in x"),
     "error", "12:3", "unknown property 'monotonic'", "did you mean 'monotone'?"),
    ("lint epsilon typo", program("  lint epsilo 0.1"),
     "error", "12:8", "'epsilo'", "did you mean 'epsilon'?"),
    ("defuzzifier option typo", program("", out_block("    defuzzify centroid resolutoin 100\n"
                                                      "    aggregate maximum\n")),
     "error", "7:24", "'resolutoin'", "did you mean 'resolution'?"),
    ("property on an input", program("  property bounded x in [0, 1]"),
     "error", "12:3", "property bounded: 'x' is not an output variable", None),
    ("triangle vertices out of order", program("", HEAD.replace("triangle(0, 0, 5)",
                                                                "triangle(5, 0, 0)")),
     "error", "3:5", "triangle vertices must satisfy a <= b <= c", None),
    ("term far outside the range", rules("if x is hi then y is big")
     .replace("triangle(5, 10, 10)", "triangle(20, 30, 40)"),
     "warning", "4:5", "term 'x.hi' is 0 over the whole range [0, 10] of input 'x'",
     "check its parameters"),
    ("monotone interval past the range",
     rules("if x is hi then y is big").rstrip().rstrip("}")
     + "  property monotone increasing y in x over [5, 200]\n}\n",
     "warning", "16:3", "'over [5, 200]' reaches outside the range [0, 10] of input 'x'",
     "tested over the interval as written"),
    ("empty rule block", program("  rules { }"),
     "warning", "12:3", "rule block has no rules", "every output then takes its default"),
    ("empty table", rules("table { }"), "error", "14:12",
     "a rule table needs input and output columns", None),
    ("unterminated string", program('  description "tip'),
     "error", "12:15", "unterminated string", "same line"),
]


@pytest.mark.parametrize("label, source, severity, where, message, hint", MISTAKES,
                         ids=[m[0] for m in MISTAKES])
def test_mistake_gives_its_message(tmp_path: Path, label: str, source: str, severity: str,
                                   where: str, message: str, hint: str | None) -> None:
    f = tmp_path / "m.fz"
    f.write_text(source)
    err, warnings, _ = diagnose(str(f))
    first = err.errors[0] if err is not None and hasattr(err, "errors") else err
    if severity == "warning":
        assert err is None, err.render()
        assert warnings, "no warning"
        first = warnings[0]
    assert first is not None, "no error"
    text = first.render()
    assert f"{f}:{where}: {severity}: " in text.splitlines()[0], text
    assert message in first.message, text
    if hint is not None:
        assert first.hint is not None and hint in first.hint, text
    assert "Traceback" not in text and "Token(" not in text
