"""FLL import/export: every shipped example imports, exports back for fuzzylite, round-trips."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import fuzzylite as fl
import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.errors import FzError
from fuzzydsl.interop import fll
from fuzzydsl.interop.fll_writer import fll_class
from fuzzydsl.ir import nodes as ir
from fuzzydsl.passes.defaults import explicit
from fuzzydsl.passes.tables import expand_tables

SHARED = Path(__file__).resolve().parents[2] / ".." / "shared" / "conformance" / "fuzzylite"
PACKAGE_EXAMPLES = Path(fl.__file__).resolve().parent / "examples"
FILES = sorted(PACKAGE_EXAMPLES.glob("**/*.fll")) + sorted(SHARED.glob("**/*.fll"))
IDS = [
    str(p.relative_to(PACKAGE_EXAMPLES if PACKAGE_EXAMPLES in p.parents else SHARED.parent))
    for p in FILES
]


def test_examples_found() -> None:
    assert len(list(PACKAGE_EXAMPLES.glob("**/*.fll"))) >= 50
    if not SHARED.is_dir():
        pytest.skip(f"shared conformance data not found at {SHARED}")
    assert len(list(SHARED.glob("**/*.fll"))) >= 20


def _load(path: Path) -> ir.System:
    return fll.loads(path.read_text(encoding="utf-8"), str(path))


def _fl_params(term: fl.Term) -> list[float]:
    return [float(w) for w in term.parameters().split()]


# ---------------------------------------------------------------- import


@pytest.mark.parametrize("path", FILES, ids=IDS)
def test_import_matches_fuzzylite_engine(path: Path) -> None:
    """Our IR holds what pyfuzzylite's own importer reads from the same file."""
    system = _load(path)
    engine = fl.FllImporter().from_file(path)
    assert system.input_names == tuple(v.name for v in engine.input_variables)
    assert system.output_names == tuple(v.name for v in engine.output_variables)
    for ours, theirs in zip(
        (*system.inputs, *system.outputs),
        (*engine.input_variables, *engine.output_variables),
        strict=True,
    ):
        assert (ours.minimum, ours.maximum) == (theirs.minimum, theirs.maximum)
        assert ours.lock_range == theirs.lock_range and ours.enabled == theirs.enabled
        assert len(ours.terms) == len(theirs.terms)
        # repeated names: all but the last renamed NAME_k (test_duplicate_term_names...)
        assert all(t.name == u.name or t.name.startswith(u.name + "_")
                   for t, u in zip(ours.terms, theirs.terms, strict=True))
        for t, u in zip(ours.terms, theirs.terms, strict=True):
            assert fll_class(t.kind) == type(u).__name__
            if t.kind == "function":
                assert t.expr is not None
            elif t.kind == "linear":
                n = len(system.inputs)
                assert list(t.params) == (u.coefficients + [0.0])[: n + 1]
            elif t.kind == "discrete":
                assert list(t.params) == [float(v) for v in u.values.ravel()]
                assert t.height == u.height
            elif t.kind == "constant":
                assert t.params == (u.value,)
            else:
                values = _fl_params(u)
                if len(values) == len(t.params) + 1:
                    assert t.height == values.pop()
                assert list(t.params) == values
    for ours, theirs in zip(system.outputs, engine.output_variables, strict=True):
        assert ours.default == theirs.default_value or (
            math.isnan(ours.default) and math.isnan(theirs.default_value)
        )
        assert ours.lock_previous == theirs.lock_previous
        d, e = ours.defuzzifier, theirs.defuzzifier
        assert (d is None) == (e is None)
        if d is not None:
            assert fll_class(d.kind) == type(e).__name__
            if hasattr(e, "resolution") and d.resolution is not None:
                assert d.resolution == e.resolution
    assert len(system.blocks) == len(engine.rule_blocks)
    for block, rb in zip(system.blocks, engine.rule_blocks, strict=True):
        assert len(block.items) == len(rb.rules)
        for rule, theirs_rule in zip(block.items, rb.rules, strict=True):
            assert isinstance(rule, ir.Rule)
            assert rule.weight == theirs_rule.weight
            assert len(rule.consequents) == len(theirs_rule.consequent.conclusions)
        for key in ("conjunction", "disjunction", "implication"):
            norm = getattr(rb, key)
            ours_norm = getattr(block, key)
            assert (ours_norm is None) == (norm is None)
            if norm is not None:
                assert fll_class(ours_norm) == type(norm).__name__


def test_spans_point_at_the_source() -> None:
    text = (
        "Engine: demo\n"
        "InputVariable: x\n"
        "  range: 0.0 1.0\n"
        "  term: low Triangle 0.0 0.0 1.0\n"
        "OutputVariable: y\n"
        "  range: 0.0 1.0\n"
        "  defuzzifier: Centroid 100\n"
        "  term: a Triangle 0.0 0.5 1.0 0.5\n"
        "  aggregation: Maximum\n"
        "RuleBlock: rb\n"
        "  implication: Minimum\n"
        "  rule: if x is low then y is a\n"
    )
    s = fll.loads(text, "demo.fll")
    assert str(s.inputs[0].span) == "demo.fll:2:16"
    assert str(s.inputs[0].terms[0].span) == "demo.fll:4:9"
    assert s.outputs[0].terms[0].height == 0.5
    assert s.outputs[0].defuzzifier == ir.Defuzzifier("centroid", 100, "midpoint")
    rule = s.blocks[0].items[0]
    assert str(rule.span) == "demo.fll:12:9"
    assert str(rule.antecedent.span) == "demo.fll:12:12"
    assert str(rule.consequents[0].span) == "demo.fll:12:26"


def _rule(text: str) -> ir.Rule:
    from fuzzydsl.interop.fll_parse import parse_rule

    return parse_rule(text, "<t>", 1, 1)


def P(var: str, term: str | None, *hedges: str) -> ir.Proposition:  # noqa: N802
    return ir.Proposition(var, term, hedges)


def test_rule_precedence_and_binds_tighter_than_or() -> None:
    r = _rule("if a is x or b is y and c is z then o is t")
    assert r.antecedent == ir.Or(P("a", "x"), ir.And(P("b", "y"), P("c", "z")))
    r = _rule("if a is x and b is y or c is z then o is t")
    assert r.antecedent == ir.Or(ir.And(P("a", "x"), P("b", "y")), P("c", "z"))
    r = _rule("if a is x and b is y and c is z then o is t")
    assert r.antecedent == ir.And(ir.And(P("a", "x"), P("b", "y")), P("c", "z"))


def test_rule_parentheses_hedges_any_weight() -> None:
    r = _rule("if (a is not very x or b is any) and (c is z) then o is somewhat t and p is u "
              "with 0.25")
    assert r.antecedent == ir.And(
        ir.Or(P("a", "x", "not", "very"), P("b", None, "any")), P("c", "z")
    )
    assert r.consequents == (P("o", "t", "somewhat"), P("p", "u"))
    assert r.weight == 0.25


# ---------------------------------------------------------------- errors

BAD = [
    ("Engine: e\nInputVariable: x\n  term: a Triangel 0 1 2\n", "<t>:3:11", "unknown term class"),
    ("Engine: e\nInputVariable: x\n  term: a Triangle 0 1\n", "<t>:3:11", "takes 3 parameter"),
    ("Engine: e\nInputVariable: x\n  term: a Triangle 0 1x 2\n", "<t>:3:22", "not a number"),
    ("Engine: e\nInputVariable: x\n  colour: red\n", "<t>:3:3", "not a valid key"),
    ("Engine: e\nInputVariable: x\n  range: 0\n", "<t>:3:10", "two numbers"),
    ("Engine: e\nInputVariable: x\n  enabled: yes\n", "<t>:3:12", "'true' or 'false'"),
    ("  term: a Triangle 0 1 2\n", "<t>:1:3", "outside of a section"),
    ("Engine: e\nInputVariable: x y\n", "<t>:2:16", "not an identifier"),
    ("Engine: e\nOutputVariable: y\n  defuzzifier: Centroid 1.5\n", "<t>:3:25", "not an integer"),
    ("Engine: e\nOutputVariable: y\n  defuzzifier: Centre\n", "<t>:3:16", "unknown defuzzifier"),
    ("Engine: e\nOutputVariable: y\n  aggregation: Maximal\n", "<t>:3:16", "unknown s-norm"),
    ("Engine: e\nRuleBlock: r\n  conjunction: Maximum\n", "<t>:3:16", "unknown t-norm"),
    ("Engine: e\nRuleBlock: r\n  activation: Highest x\n", "<t>:3:23", "not an integer"),
    ("Engine: e\nRuleBlock: r\n  activation: Threshold => 0.5\n", "<t>:3:25", "comparison"),
    ("Engine: e\nRuleBlock: r\n  rule: x is a then y is b\n", "<t>:3:9", "expected 'if'"),
    ("Engine: e\nRuleBlock: r\n  rule: if x a then y is b\n", "<t>:3:14", "expected 'is'"),
    ("Engine: e\nRuleBlock: r\n  rule: if x is vry a then y is b\n", "<t>:3:17", "not a hedge"),
    ("Engine: e\nRuleBlock: r\n  rule: if x is a then y is b with w\n", "<t>:3:36", "weight"),
    ("Engine: e\nRuleBlock: r\n  rule: if x is a then y is any\n", "<t>:3:29", "'any'"),
    ("Engine: e\nRuleBlock: r\n  rule: if (x is a then y is b\n", "<t>:3:20", "expected ')'"),
    ("Engine: e\nOutputVariable: y\n  term: f Function sinh(x, 2)\n", "<t>:3:20", "argument"),
    ("Engine: e\nOutputVariable: y\n  term: f Function foo(x)\n", "<t>:3:20", "unknown function"),
    ("Engine: e\nOutputVariable: y\n  term: f Function x + * 2\n", "<t>:3:24", "expected a num"),
    ("Engine: e\nOutputVariable: y\n  term: f Function (x + 2\n", "<t>:3:26", "expected ')'"),
    ("Engine: e\nOutputVariable: y\n  term: f Function x $ 2\n", "<t>:3:22", "unexpected char"),
    ("Engine: e\nInputVariable: a\nOutputVariable: y\n  term: f Linear 1 2 3\n", "<t>:4:9",
     "Linear term 'f' needs 1"),
    ("Engine: e\nOutputVariable: y\n  term: d Discrete 1\n", "<t>:3:11", "at least one"),
    ("Engine: e\nInputVariable: x\n  range: 0 1\n  range: 0 2\n", "<t>:4:3", "duplicate"),
    ("Engine: e\nInputVariable: x\n  no colon here\n", "<t>:3:3", "expected 'key: value'"),
]


@pytest.mark.parametrize(("text", "where", "message"), BAD, ids=[b[2] for b in BAD])
def test_bad_input_is_an_error_at_the_place(text: str, where: str, message: str) -> None:
    with pytest.raises(FzError) as info:
        fll.loads(text, "<t>")
    rendered = info.value.render()
    assert rendered.startswith(f"{where}: error: "), rendered
    assert message in info.value.message


# ---------------------------------------------------------------- formulas

_OPS = {
    "+": np.add, "-": np.subtract, "*": np.multiply, "/": np.true_divide, "%": np.remainder,
    "^": np.float_power,
    "and": lambda a, b: float(np.logical_and(a, b)), "or": lambda a, b: float(np.logical_or(a, b)),
}
_FNS = {
    "sin": np.sin, "cos": np.cos, "exp": np.exp, "fabs": np.fabs, "abs": np.fabs, "sqrt": np.sqrt,
    "pow": np.float_power, "atan2": np.arctan2, "fmod": np.fmod, "log": np.log,
    "lt": lambda a, b: float(a < b), "gt": lambda a, b: float(a > b),
    "eq": lambda a, b: float(a == b), "le": lambda a, b: float(a <= b),
    "min": min, "max": max,
}


def _eval(e: ir.Expr, env: dict[str, float]) -> float:
    """A direct reading of the IR expression (test oracle for precedence, not the backend)."""
    if isinstance(e, ir.Num):
        return e.value
    if isinstance(e, ir.Name):
        return {"pi": math.pi, "e": math.e}.get(e.name, env.get(e.name, math.nan))
    if isinstance(e, ir.Unary):
        v = _eval(e.operand, env)
        return {"-": -v, "+": v, "!": float(v == 0)}[e.op]
    if isinstance(e, ir.Binary):
        return float(_OPS[e.op](_eval(e.left, env), _eval(e.right, env)))
    assert isinstance(e, ir.Call)
    return float(_FNS[e.fn](*(_eval(a, env) for a in e.args)))


FORMULAS = [
    "x", "2*x+1", "1-2-3*x", "x/2/4", "2^3^x", "~x^2", ".-x^2", "x^.-2", ".+x*3", "x*~2",
    "~2^2", "!x", "!x+1", "x % 0.3", "x + 1 and 0 or 1", "x - 1 or 0 and 1", "sin(x)/x",
    "fabs(x - 0.5) * exp(~x)", "lt(x, 0.333) * (x - 0) / (0.333 - 0) + eq(x, 0.333)",
    "pow(x, 2) - atan2(x, 2) + fmod(x, 0.25)", "((x))", "x ** 2 ** 0.5", "1e3 * x",
    "sqrt(x) * log(x + 1)", "x + ~0.5", "2 * (x + 3) ^ 2", "pi * x", "pi() - x",
    "max(x, 0.5) - min(x, 0.25)",
]


@pytest.mark.parametrize("formula", FORMULAS)
def test_formula_reads_as_fuzzylite_reads_it(formula: str) -> None:
    from fuzzydsl.interop.fll_parse import parse_formula

    expr = parse_formula(formula, "<t>", 1, 1)
    theirs = fl.Function.parse(formula) if "e3" not in formula else None
    exported = fll.dumps(ir.System("s", outputs=(
        ir.OutputVariable("y", 0.0, 1.0, (ir.Term("f", "function", expr=expr),)),
    ))).split("Function ", 1)[1].strip()
    again = fl.Function.parse(exported)
    for x in (0.1, 0.333, 0.5, 0.77, 2.0):
        ours = _eval(expr, {"x": x})
        if theirs is not None:
            assert ours == pytest.approx(float(theirs.evaluate({"x": x})), nan_ok=True)
        # what we write, fuzzylite reads to the same function
        assert ours == pytest.approx(float(again.evaluate({"x": x})), nan_ok=True)
    assert parse_formula(exported, "<t>", 1, 1) == expr


# ---------------------------------------------------------------- export


@pytest.mark.parametrize("path", FILES, ids=IDS)
def test_export_round_trips(path: Path) -> None:
    system = _load(path)
    assert fll.loads(fll.dumps(system), "again.fll") == explicit(system)


@pytest.mark.parametrize("path", FILES, ids=IDS)
def test_fuzzylite_reads_the_export_and_evaluates_the_same(path: Path) -> None:
    original = fl.FllImporter().from_file(path)
    exported = fl.FllImporter().from_string(fll.dumps(_load(path)))
    rng = np.random.default_rng(len(path.name))
    for _ in range(8):
        for va, vb in zip(original.input_variables, exported.input_variables, strict=True):
            lo, hi = va.minimum, va.maximum
            x = rng.uniform(lo, hi) if np.isfinite(lo) and np.isfinite(hi) else rng.normal()
            va.value = vb.value = x
        original.process()
        exported.process()
        ya = [v.value for v in original.output_variables]
        yb = [v.value for v in exported.output_variables]
        np.testing.assert_array_equal(np.asarray(ya, float), np.asarray(yb, float))


def _system(**output_changes: object) -> ir.System:
    x = ir.InputVariable("x", -1.0, 1.0, (
        ir.Term("neg", "ramp", (0.0, -1.0)), ir.Term("pos", "ramp", (0.0, 1.0), 0.75),
    ))
    y = ir.OutputVariable(
        "y", -2.5, 2.5,
        (ir.Term("lo", "triangle", (-2.5, -1.25, 1e-05)), ir.Term("hi", "gaussian", (1.0, 0.3))),
        ir.Defuzzifier("centroid", 333, "midpoint"), "maximum", 0.0,
    )
    y = replace(y, **output_changes)  # type: ignore[arg-type]
    block = ir.RuleBlock("", (
        ir.Rule(P("x", "neg", "very"), (P("y", "lo"),), 0.5),
        ir.Rule(ir.Or(P("x", "pos"), ir.Or(P("x", "neg", "not"), P("x", None, "any"))),
                (P("y", "hi"),)),
    ), "minimum", "maximum", "minimum", ir.Activation("highest", (2.0,)))
    return ir.System("demo", (x,), (y,), (block,), description="a demo system")


def test_handmade_system_round_trips_with_exact_numbers() -> None:
    s = _system()
    text = fll.dumps(s)
    assert "1e-05" in text and "Highest 2" in text and "( x is not neg or x is any )" in text
    assert fll.loads(text, "d.fll") == explicit(s)
    engine = fl.FllImporter().from_string(text)
    assert engine.rule_blocks[0].activation.rules == 2


def test_export_expands_rule_tables() -> None:
    s = _system()
    table = ir.RuleTable(("x",), ("y",), (
        ir.TableRow((ir.Cell("neg"),), (ir.Cell("lo"),)),
        ir.TableRow((ir.Cell("pos"),), (ir.Cell("hi", ("very",)),), 0.5),
    ))
    s = replace(s, blocks=(replace(s.blocks[0], items=(table,)),))
    back = fll.loads(fll.dumps(s), "t.fll")
    assert back == explicit(expand_tables(s))
    assert len(back.blocks[0].items) == 2


def test_negative_and_tiny_numbers_in_formulas_survive() -> None:
    expr = ir.Binary("+", ir.Num(-2.5), ir.Binary("*", ir.Num(1e-07), ir.Unary("-", ir.Name("x"))))
    s = _system()
    y = s.outputs[0]
    s = replace(s, outputs=(replace(y, terms=(*y.terms, ir.Term("f", "function", expr=expr))),))
    text = fll.dumps(s)
    assert "e-07" not in text  # fuzzylite would split the exponent at '-'
    assert fll.loads(text, "f.fll") == s
    fn = fl.Function.parse(text.split("Function ", 1)[1].splitlines()[0])
    assert float(fn.evaluate({"x": 2.0})) == pytest.approx(-2.5 - 2e-07)


REFUSED = [
    (dict(defuzzifier=ir.Defuzzifier("centroid", 101, "linspace"), lock_range=True,
          default=9.0), "linspace"),
    (dict(defuzzifier=ir.Defuzzifier("weighted_average", 100)), "no resolution"),
    (dict(terms=(ir.Term("c", "constant", (1.0,), 0.5),)), "height"),
    (dict(description="two\nlines"), "description"),
    (dict(terms=(ir.Term("f", "function", expr=ir.Call("hypot", (ir.Name("x"), ir.Num(1.0)))),)),
     "hypot"),
]


@pytest.mark.parametrize(("changes", "message"), REFUSED, ids=[r[1] for r in REFUSED])
def test_export_refuses_what_fll_cannot_express(changes: dict, message: str) -> None:
    with pytest.raises(FzError) as info:
        fll.dumps(_system(**changes))
    assert "cannot export to FLL" in info.value.message and message in info.value.message


def test_export_refuses_disabled_rules() -> None:
    s = _system()
    block = s.blocks[0]
    rules = (replace(block.items[0], enabled=False), *block.items[1:])
    with pytest.raises(FzError, match="disabled"):
        fll.dumps(replace(s, blocks=(replace(block, items=rules),)))


def test_duplicate_term_names_keep_fuzzylites_meaning() -> None:
    """fuzzylite's rules take the last term of a repeated name (juggler.fll has nine)."""
    text = (
        "Engine: dup\nInputVariable: x\n  range: 0 1\n  term: a Ramp 0 1\n"
        "OutputVariable: y\n  range: 0 9\n  defuzzifier: WeightedAverage\n"
        "  term: k Constant 1\n  term: k_1 Constant 2\n  term: k Constant 3\n"
        "  term: k Constant 4\nRuleBlock: r\n  conjunction: Minimum\n  activation: General\n"
        "  rule: if x is a then y is k\n"
    )
    s = fll.loads(text, "dup.fll")
    assert [(t.name, t.params) for t in s.outputs[0].terms] == [
        ("k_2", (1.0,)), ("k_1", (2.0,)), ("k_3", (3.0,)), ("k", (4.0,))
    ]
    engine = fl.FllImporter().from_string(text)
    engine.input_variable("x").value = 0.5
    engine.process()
    assert engine.output_variable("y").value == 4.0


def test_kind_and_properties_become_comments() -> None:
    s = replace(_system(), kind="mamdani",
                properties=(ir.Property("bounded", "y", args=(-2.5, 2.5)),))
    text = fll.dumps(s)
    assert "# kind: mamdani" in text and "# property" in text
    assert fll.loads(text, "k.fll") == explicit(replace(s, kind=None, properties=()))


def test_bare_threshold_activation_gets_fuzzylites_defaults() -> None:
    from fuzzydsl.interop.fll import _activation, _Line

    act = _activation(_Line("activation", "Threshold", "<t>", 1, 1, 13))
    assert (act.kind, act.params, act.comparison) == ("threshold", (0.0,), ">")
    assert fl.Threshold().comparator.value == ">" and fl.Threshold().threshold == 0.0


def test_linspace_grid_is_written_as_the_same_points_for_fuzzylite() -> None:
    """MATLAB's 101 points from min to max are fuzzylite's midpoints on a range widened by
    half a step: pyfuzzylite gives our numbers."""
    s = _system(defuzzifier=ir.Defuzzifier("centroid", 101, "linspace"))
    text = fll.dumps(s)
    assert "linspace" in text and "range: -2.525 2.525" in text and "Centroid 101" in text
    engine = fl.FllImporter().from_string(text)
    ours = fuzzydsl.compile(s, target="numpy")
    for x in (-0.9, -0.2, 0.0, 0.35, 0.8):
        engine.input_variable("x").value = x
        engine.process()
        want = float(np.asarray(ours.evaluate(np.array([[x]]))).ravel()[0])
        assert abs(float(np.asarray(engine.output_variable("y").value).ravel()[0]) - want) < 1e-12
