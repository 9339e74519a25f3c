"""Semantic validation: every problem found at once, located, with a suggestion where useful."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from fuzzydsl.errors import FzError, FzErrors
from fuzzydsl.ir import nodes as ir
from fuzzydsl.lang.parser import parse
from fuzzydsl.passes.validate import validate

ROOT = Path(__file__).resolve().parents[2]
FUZZYLITE_EXAMPLES = Path(__import__("fuzzylite").__file__).parent / "examples"

GOOD = """system s {
  input x [0, 10] { term lo = triangle(0, 0, 5) term hi = triangle(5, 10, 10) }
  input y [0, 10] { term lo = ramp(5, 0) term hi = ramp(5, 10) }
  output z [0, 1] {
    defuzzify centroid
    aggregate maximum
    term a = triangle(0, 0.25, 0.5)
    term b = triangle(0.5, 0.75, 1)
  }
  rules {
    and minimum
    or maximum
    implication minimum
    if x is lo and y is hi then z is a
    if x is hi or y is lo then z is b
  }
}
"""


def errors(text: str) -> list[FzError]:
    """The semantic errors of ``text`` (which must parse)."""
    system = parse(text, "v.fz", validate=False)
    try:
        validate(system)
    except FzErrors as err:
        return err.errors
    return []


def messages(text: str) -> list[str]:
    return [e.message for e in errors(text)]


def test_good_system_validates() -> None:
    assert errors(GOOD) == []


@pytest.mark.parametrize("path", sorted((ROOT / "rules").rglob("*.fz")),
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_shipped_rule_files_validate(path: Path) -> None:
    validate(parse(path.read_text(), str(path), validate=False))


def test_all_errors_are_reported_together_in_source_order() -> None:
    text = GOOD.replace("triangle(0, 0, 5)", "triangle(5, 0)").replace(
        "z is b", "z is bb").replace("[0, 1]", "[1, 0]")
    errs = errors(text)
    assert [e.message for e in errs] == [
        "triangle takes 3 parameters (vertex_a, vertex_b, vertex_c), got 2",
        "output 'z': reversed range [1, 0] (minimum > maximum)",
        "output 'z': an integral defuzzifier needs a range of positive width, got [1, 0]",
        "unknown term 'bb' in variable 'z'",
    ]
    lines = [e.span.line for e in errs]
    assert lines == sorted(lines) and errs[0].span.file == "v.fz"
    assert errs[3].hint == "did you mean 'b'?"


# ---------------------------------------------------------------- names


def test_unknown_variable_suggests_the_closest_name() -> None:
    (err,) = errors(GOOD.replace("if x is lo and", "if xx is lo and"))
    assert err.message == "unknown variable 'xx'" and err.hint == "did you mean 'x'?"
    assert (err.span.line, err.span.column) == (14, 8)


@pytest.mark.parametrize("old, new, message", [
    ("input y [0, 10]", "input x [0, 10]", "duplicate variable 'x'"),
    ("term hi = triangle(5, 10, 10)", "term lo = triangle(5, 10, 10)",
     "duplicate term 'lo' in input 'x'"),
    ("rules {", "rules r { } rules r {", "duplicate rule block 'r'"),
])
def test_duplicate_names(old: str, new: str, message: str) -> None:
    errs = errors(GOOD.replace(old, new, 1))
    assert message in [e.message for e in errs]
    err = next(e for e in errs if e.message == message)
    assert err.hint is not None and err.hint.startswith("first declared at v.fz:")


def test_hostile_identifiers_from_other_front_ends() -> None:
    s = parse(GOOD, validate=False)
    x = s.inputs[0]
    bad = ir.InputVariable("x; rm -rf", 0.0, 1.0, (ir.Term("a b", "ramp", (0.0, 1.0)),))
    with pytest.raises(FzErrors) as info:
        validate(ir.System("1st", (bad, x), s.outputs, s.blocks))
    text = info.value.render()
    assert "invalid system name '1st'" in text
    assert "invalid variable name 'x; rm -rf'" in text and "invalid term name 'a b'" in text


def test_reserved_names() -> None:
    assert "'any' is reserved and cannot name a term" in messages(
        GOOD.replace("term lo = ramp(5, 0)", "term any = ramp(5, 0)"))
    assert "'very' is reserved and cannot name a variable" in messages(
        GOOD.replace("input y", "input very").replace("y is", "very is"))


# ---------------------------------------------------------------- terms


def term_messages(term: str, n_inputs_text: str = "") -> list[str]:
    return messages(f"system s {{ input x [0, 1] {{ term t = {term} }} {n_inputs_text} }}")


@pytest.mark.parametrize("term, message", [
    ("triangle(0, 1)", "triangle takes 3 parameters (vertex_a, vertex_b, vertex_c), got 2"),
    ("gaussian(1, 2, 3)", "gaussian takes 2 parameters (mean, standard_deviation), got 3"),
    ("triangle(0, 2, 1)", "term 'x.t': triangle vertices must satisfy a <= b <= c, got (0, 2, 1)"),
    ("trapezoid(0, 1, 3, 2)",
     "term 'x.t': trapezoid vertices must satisfy a <= b <= c <= d, got (0, 1, 3, 2)"),
    ("pi_shape(1, 0, 2, 3)", "term 'x.t': pi_shape needs bottom_left <= top_left and "
     "top_right <= bottom_right, got (1, 0, 2, 3)"),
    ("discrete(0, 1, 2)", "term 'x.t': discrete takes pairs x1, y1, x2, y2, ... "
     "(an even count >= 2), got 3"),
    ("discrete(1, 0, 0, 1)", "term 'x.t': discrete x values must be in ascending order"),
    ("gaussian(0, 0)", "term 'x.t': standard_deviation must not be 0 (division by zero)"),
    ("bell(0, 0, 2)", "term 'x.t': bell width must not be 0 (division by zero)"),
    ("cosine(0, -1)", "term 'x.t': cosine width must be > 0, got -1.0"),
    ("semi_ellipse(1, 1)", "term 'x.t': semi_ellipse needs start != end (its radius would be 0)"),
    ("triangle(0, nan, 1)", "term 'x.t': parameter 2 is nan"),
    ("trinagle(0, 1, 2)", "unknown term kind 'trinagle' in term 'x.t'"),
    ("ramp(0, 1) height -1", "term 'x.t': height must be a finite number >= 0, got -1.0"),
])
def test_bad_terms(term: str, message: str) -> None:
    assert message in term_messages(term)


@pytest.mark.parametrize("term", [
    "ramp(1, 0)", "binary(0.5, -inf)", "binary(0.5, inf)", "concave(0.5, 0.4)", "arc(0.6, 0)",
    "rectangle(1, 0)", "s_shape(1, 0)", "z_shape(1, 0)", "sigmoid(0.5, -30)", "triangle(0, 0, 0)",
    "trapezoid(-inf, -inf, 0, 1)", "gaussian(0, -1)", "spike(0, -1)", "discrete(0, 1, 0, 0)",
    "pi_shape(0, 0.5, 0.4, 1)", "constant(2)", "ramp(0, 1) height 0.5",
])
def test_terms_that_are_meaningful_either_way(term: str) -> None:
    assert term_messages(term) == []


def test_unknown_kind_suggests() -> None:
    (err,) = errors("system s { input x [0, 1] { term t = trinagle(0, 1, 2) } }")
    assert err.hint == "did you mean 'triangle'?"


def test_linear_needs_one_coefficient_per_input_plus_constant() -> None:
    text = ("system s { input a [0, 1] { } input b [0, 1] { } output y [0, 1] {"
            " defuzzify weighted_average term l = linear(1, 2) term ok = linear(1, 2, 3) } }")
    assert messages(text) == [
        "term 'y.l': linear takes one coefficient per input plus a constant "
        "(3 here: 2 inputs + 1), got 2"]


def test_function_terms_resolve_names_and_functions() -> None:
    text = ("system s { input a [0, 1] { } output y [0, 1] { defuzzify weighted_average"
            " term f = function(a * x + sin(pi) + q + foo(1) + max(1)) } }")
    assert messages(text) == [
        "term 'y.f': unknown name 'q' in the expression (use x for the point, a variable name, "
        "pi or e)",
        "term 'y.f': unknown function 'foo'",
        "term 'y.f': max() takes 2 arguments, got 1",
    ]


# ---------------------------------------------------------------- variables and outputs


@pytest.mark.parametrize("rng, message", [
    ("[1, 0]", "input 'x': reversed range [1, 0] (minimum > maximum)"),
    ("[nan, 1]", "input 'x': the range must be finite, got [nan, 1.0]"),
    ("[0, inf]", "input 'x': the range must be finite, got [0.0, inf]"),
])
def test_bad_ranges(rng: str, message: str) -> None:
    assert messages(f"system s {{ input x {rng} {{ }} }}") == [message]


def test_empty_range_is_fine_for_inputs_and_weighted_outputs() -> None:
    # fuzzylite's own juggler example has an output with range [0, 0]
    text = ("system s { input x [0, 0] { } output y [0, 0] { defuzzify weighted_average"
            " term c = constant(0) } }")
    assert messages(text) == []
    assert "an integral defuzzifier needs a range of positive width" in messages(
        text.replace("weighted_average", "centroid aggregate maximum"))[0]


@pytest.mark.parametrize("setting, message", [
    ("", "output 'z' has no defuzzifier"),
    ("defuzzify centroid", "output 'z' has an integral defuzzifier (centroid) but no aggregation"),
    ("defuzzify centriod aggregate maximum", "unknown defuzzifier 'centriod'"),
    ("defuzzify centroid aggregate maximim", "unknown aggregation (s-norm) 'maximim'"),
    ("defuzzify centroid aggregate minimum", "unknown aggregation (s-norm) 'minimum'"),
    ("defuzzify centroid resolution 0 aggregate maximum",
     "output 'z': resolution must be an integer >= 1 and is for integral defuzzifiers only"),
    ("defuzzify centroid grid linspace resolution 1 aggregate maximum",
     "output 'z': a linspace grid needs resolution >= 2"),
    ("defuzzify centroid grid fine aggregate maximum", "unknown grid 'fine'"),
    ("defuzzify weighted_average grid linspace",
     "output 'z': grid is for integral defuzzifiers only"),
    ("defuzzify centroid weighting automatic aggregate maximum",
     "output 'z': weighting is for weighted defuzzifiers only"),
])
def test_output_settings(setting: str, message: str) -> None:
    text = f"system s {{ output z [0, 1] {{ {setting} term a = triangle(0, 0.5, 1) }} }}"
    assert message in messages(text)


# ---------------------------------------------------------------- rules


def test_operators_needed_by_the_rules() -> None:
    text = GOOD.replace("    and minimum\n", "").replace("    or maximum\n", "").replace(
        "    implication minimum\n", "")
    assert messages(text) == [
        "rule uses 'and' but rule block sets no conjunction",
        "rule concludes on an integral-defuzzified output but rule block sets no implication",
        "rule uses 'or' but rule block sets no disjunction",
        "rule concludes on an integral-defuzzified output but rule block sets no implication",
    ]


def test_weighted_outputs_need_no_implication() -> None:
    text = ("system s { input x [0, 1] { term lo = ramp(1, 0) } output y [0, 1] {"
            " defuzzify weighted_average term c = constant(1) }"
            " rules { if x is lo then y is c } }")
    assert messages(text) == []


@pytest.mark.parametrize("rule, message", [
    ("if x is lo then x is hi", "'x' is an input: a consequent must be an output variable"),
    ("if x is lo then z is any", "'any' cannot be used in a consequent"),
    ("if x is any very lo then z is a", "'any' cannot be used except as the last word"),
    ("if x is verry lo then z is a", "unknown hedge 'verry'"),
    ("if x is lo then z is a with 1.5", "rule weight must be in [0, 1], got 1.5"),
    ("if x is lo then z is a with nan", "rule weight must be in [0, 1], got nan"),
    ("if x is lo then q is a", "unknown variable 'q'"),
])
def test_bad_rules(rule: str, message: str) -> None:
    text = GOOD.replace("if x is hi or y is lo then z is b", rule)
    assert message in messages(text)


def test_hint_for_a_missing_and() -> None:
    (err,) = errors(GOOD.replace("if x is hi or y is lo", "if x is hi y is lo"))
    assert err.message == "missing 'and', 'or' or 'then' before 'y' in the proposition on 'x'"
    assert err.hint == ("'is' in the middle of a proposition; "
                        "a proposition is 'VAR is [not] [HEDGE ...] TERM'")


def test_antecedents_may_read_outputs_for_chained_systems() -> None:
    text = GOOD.replace("if x is hi or y is lo then z is b", "if z is a then z is b")
    assert messages(text) == []


@pytest.mark.parametrize("activation, message", [
    ("activation highest(1, 2)", "activation highest takes 0 to 1 number(s), got 2"),
    ("activation threshold", "activation threshold takes 1 number(s), got 0"),
    ("activation general(>=)", "activation general takes no comparison"),
    ("activation genral", "unknown activation 'genral'"),
])
def test_bad_activation(activation: str, message: str) -> None:
    assert message in messages(GOOD.replace("implication minimum", "implication minimum "
                                            + activation))


def test_unknown_norms_suggest() -> None:
    errs = errors(GOOD.replace("and minimum", "and minimun").replace("or maximum", "or minimum"))
    assert [(e.message, e.hint) for e in errs] == [
        ("unknown conjunction (t-norm) 'minimun'", "did you mean 'minimum'?"),
        ("unknown disjunction (s-norm) 'minimum'", "did you mean 'maximum'?"),
    ]


# ---------------------------------------------------------------- tables


def table(body: str, settings: str = "and minimum implication minimum") -> str:
    return GOOD.split("  rules {")[0] + f"  rules {{ {settings}\n table {{\n{body}\n}} }}\n}}\n"


def test_good_table() -> None:
    assert messages(table("x | y => z\nlo | hi => a\nhi | / => b with 0.5")) == []
    assert messages(table("lab | y => z\nx lo | hi => a\ny very hi | / => b")) == []


@pytest.mark.parametrize("body, message", [
    ("x | y => z\nlo => a", "table row 1 has 1 => 1 cells, the header 2 => 1"),
    ("x | y => z\n/ | / => a", "table row 1 needs at least one input and one output cell"),
    ("e | y => z\nlo | hi => a",
     "column 'e' is not a declared input variable, and its cell does not name one"),
    ("x | y => z\nlo | hii => a", "unknown term 'hii' in variable 'y'"),
    ("x | y => out\nlo | hi => x lo", "'x' is an input: a consequent must be an output variable"),
    ("lab | y => z\nq lo | hi => a", "unknown variable 'q'"),
    ("x | y => z\nany | hi => a", "write '/' for don't care in a table, not 'any'"),
])
def test_bad_tables(body: str, message: str) -> None:
    assert message in messages(table(body))


def test_table_rows_need_the_blocks_operators() -> None:
    assert messages(table("x | y => z\nlo | hi => a", settings="")) == [
        "table row joins inputs with 'and' but rule block sets no conjunction",
        "table row concludes on an integral-defuzzified output but rule block sets no "
        "implication",
    ]


def test_table_cell_errors_point_at_the_cell() -> None:
    (err,) = errors(table("x | y => z\nlo | hii => a"))
    assert err.span.column == 6 and err.hint == "did you mean 'hi'?"


# ---------------------------------------------------------------- declarations


@pytest.mark.parametrize("decl, message", [
    ("property odd q in x", "property odd: 'q' is not an output variable"),
    ("property odd z in q", "property odd: 'q' is not an input variable"),
    ("property odd z", "property odd needs 'in INPUT, ...'"),
    ("property monotone z in x", "property monotone needs 'increasing' or 'decreasing'"),
    ("property monotone up z in x", "property monotone needs 'increasing' or 'decreasing'"),
    ("property monotone increasing z in x, y",
     "property monotone needs exactly one input ('in INPUT')"),
    ("property monotone increasing z in x over [2, 1]",
     "property monotone: 'over [LO, HI]' needs LO < HI"),
    ("property bounded z", "property bounded needs 'in [LO, HI]' with LO <= HI"),
    ("property lipschitz z -1", "property lipschitz needs one finite constant L > 0"),
    ("property even increasing z in x", "property even takes no direction ('increasing')"),
    ("property odder z in x", "unknown property 'odder'"),
    ("allow unused x \"r\"", "unknown lint check 'unused' in 'allow'"),
    ("allow unused_term x.q \"r\"", "unknown term 'q' in variable 'x'"),
    ("allow unused_term w.lo \"r\"", "unknown variable 'w' in allow target"),
    ("allow redundant blk \"r\"", "allow target 'blk' is neither a variable nor a rule block"),
])
def test_bad_declarations(decl: str, message: str) -> None:
    assert message in messages(GOOD.rstrip().rstrip("}") + decl + "\n}\n")


def test_good_declarations() -> None:
    decls = """
  property odd z in x, y about 5
  property monotone decreasing z in x over [0, 5]
  property bounded z in [0, 1]
  property lipschitz z 2 in x
  allow unused_term x.lo "reason"
  allow redundant "reason"
  allow incomplete x "reason"
"""
    assert messages(GOOD.rstrip().rstrip("}") + decls + "}\n") == []


# ---------------------------------------------------------------- other front ends' systems


def test_every_fuzzylite_example_validates_after_import() -> None:
    fll = pytest.importorskip("fuzzydsl.interop.fll")
    files = sorted(FUZZYLITE_EXAMPLES.rglob("*.fll"))
    assert len(files) > 50
    for path in files:
        system = fll.loads(path.read_text(), str(path))  # the reader validates too
        validate(system)


def test_errors_are_fzerrors_with_spans() -> None:
    with pytest.raises(FzErrors) as info:
        parse("system s { input x [0, 1] { term a = triangle(0, 1) } }", "f.fz")
    err = info.value
    assert isinstance(err, FzError) and err.span is not None and err.span.line == 1
    assert "^" in (err.errors[0].context or "")


def test_nan_in_num_nodes_is_canonical() -> None:
    assert ir.Term("t", "constant", (float("nan"),)) == ir.Term("t", "constant", (math.nan,))


def test_setting_errors_point_at_the_setting() -> None:
    text = GOOD.replace("    or maximum\n", "    or maxi\n").replace(
        "system s {\n", "system s {\n  kind fuzzy\n")
    # parse() hands validate the places of settings, which the IR does not hold
    with pytest.raises(FzErrors) as info:
        parse(text, "v.fz")
    errs = info.value.errors
    assert [(e.message, e.span.line, e.span.column) for e in errs] == [
        ("unknown system kind 'fuzzy'", 2, 3),
        ("unknown disjunction (s-norm) 'maxi'", 13, 5),
    ]
