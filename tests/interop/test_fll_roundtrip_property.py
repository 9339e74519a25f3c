"""Property: any valid system FLL can express survives
``loads(dumps(s)) == explicit(s)`` (implicit defaults written out) bit for bit,
and fuzzylite reads the text to an engine with the same structure."""

from __future__ import annotations

import fuzzylite as fl
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzydsl.interop import fll
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import SNORMS, TNORMS
from fuzzydsl.passes.defaults import explicit

finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
positive = st.floats(min_value=1e-6, max_value=1e3)
unit = st.floats(min_value=0.0, max_value=1.0)
HEDGES = st.lists(st.sampled_from(["not", "very", "somewhat", "extremely", "seldom"]), max_size=2)


@st.composite
def membership(draw: st.DrawFn, name: str) -> ir.Term:
    kind = draw(st.sampled_from(["triangle", "trapezoid", "gaussian", "bell", "discrete",
                                 "sigmoid", "ramp"]))
    height = draw(st.one_of(st.just(1.0), unit))
    if kind in ("triangle", "trapezoid"):
        params = tuple(sorted(draw(st.lists(finite, min_size=3 + (kind == "trapezoid"),
                                            max_size=3 + (kind == "trapezoid")))))
    elif kind == "gaussian":
        params = (draw(finite), draw(positive))
    elif kind == "bell":
        params = (draw(finite), draw(positive), draw(positive))
    elif kind == "discrete":
        xs = sorted(draw(st.lists(finite, min_size=1, max_size=4, unique=True)))
        params = tuple(v for x in xs for v in (x, draw(unit)))
    else:
        a, b = draw(st.lists(finite, min_size=2, max_size=2, unique=True))
        params = (a, b)
    return ir.Term(name, kind, params, height)


@st.composite
def antecedent(draw: st.DrawFn, inputs: list[ir.InputVariable], depth: int = 0) -> ir.Antecedent:
    if depth >= 3 or draw(st.booleans()):
        v = draw(st.sampled_from(inputs))
        if draw(st.integers(0, 5)) == 0:
            return ir.Proposition(v.name, None, (*draw(HEDGES), "any"))
        return ir.Proposition(v.name, draw(st.sampled_from(v.terms)).name, tuple(draw(HEDGES)))
    node = draw(st.sampled_from([ir.And, ir.Or]))
    return node(draw(antecedent(inputs, depth + 1)), draw(antecedent(inputs, depth + 1)))


@st.composite
def systems(draw: st.DrawFn) -> ir.System:
    inputs = []
    for i in range(draw(st.integers(1, 3))):
        lo, hi = sorted(draw(st.lists(finite, min_size=2, max_size=2, unique=True)))
        terms = tuple(draw(membership(f"t{j}")) for j in range(draw(st.integers(1, 3))))
        inputs.append(ir.InputVariable(f"x{i}", lo, hi, terms, lock_range=draw(st.booleans())))
    outputs = []
    for i in range(draw(st.integers(1, 2))):
        lo, hi = sorted(draw(st.lists(finite, min_size=2, max_size=2, unique=True)))
        if draw(st.booleans()):
            terms = tuple(draw(membership(f"o{j}")) for j in range(draw(st.integers(1, 3))))
            d = ir.Defuzzifier(
                draw(st.sampled_from(["centroid", "bisector", "mean_of_maximum"])),
                draw(st.one_of(st.none(), st.integers(1, 5000))), "midpoint",
            )
            aggregation = draw(st.sampled_from(SNORMS))
        else:
            n = len(inputs)
            terms = tuple(
                ir.Term(f"o{j}", "linear", tuple(draw(finite) for _ in range(n + 1)))
                if draw(st.booleans()) else ir.Term(f"o{j}", "constant", (draw(finite),))
                for j in range(draw(st.integers(1, 3)))
            )
            d = ir.Defuzzifier(draw(st.sampled_from(["weighted_average", "weighted_sum"])),
                               weighting=draw(st.sampled_from([None, "automatic",
                                                               "takagi_sugeno"])))
            aggregation = None
        outputs.append(ir.OutputVariable(
            f"y{i}", lo, hi, terms, d, aggregation,
            default=draw(st.one_of(finite, st.just(float("nan")))),
            lock_previous=draw(st.booleans()), lock_range=draw(st.booleans()),
        ))
    rules = []
    for _ in range(draw(st.integers(1, 4))):
        outs = draw(st.lists(st.sampled_from(outputs), min_size=1, max_size=2, unique_by=id))
        consequents = tuple(
            ir.Proposition(o.name, draw(st.sampled_from(o.terms)).name, tuple(draw(HEDGES)))
            for o in outs
        )
        rules.append(ir.Rule(draw(antecedent(inputs)), consequents,
                             draw(st.one_of(st.just(1.0), unit))))
    activation = draw(st.sampled_from([
        ir.Activation("general"), ir.Activation("proportional"),
        ir.Activation("highest", (2.0,)), ir.Activation("lowest", (1.0,)),
        ir.Activation("first", (3.0, 0.25)), ir.Activation("last", (1.0, 0.0)),
        ir.Activation("threshold", (0.5,), ">="), None,
    ]))
    block = ir.RuleBlock(draw(st.sampled_from(["", "rb"])), tuple(rules),
                         draw(st.sampled_from(TNORMS)), draw(st.sampled_from(SNORMS)),
                         draw(st.sampled_from(TNORMS)), activation)
    return ir.System("generated", tuple(inputs), tuple(outputs), (block,),
                     description=draw(st.sampled_from(["", "a generated system"])))


def _from_fuzzylite(node: object) -> ir.Antecedent:
    """fuzzylite's parsed antecedent tree as IR (to compare how it grouped our text)."""
    if isinstance(node, fl.Proposition):
        term = node.term.name if node.term is not None else None
        return ir.Proposition(node.variable.name, term, tuple(h.name for h in node.hedges))
    assert isinstance(node, fl.Operator)
    kind = ir.And if node.name == "and" else ir.Or
    return kind(_from_fuzzylite(node.left), _from_fuzzylite(node.right))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(systems())
def test_dumps_then_loads_is_identity(system: ir.System) -> None:
    text = fll.dumps(system)
    assert fll.loads(text, "gen.fll") == explicit(system)
    engine = fl.FllImporter().from_string(text)
    assert [v.name for v in engine.input_variables] == list(system.input_names)
    theirs_rules = engine.rule_blocks[0].rules
    assert len(theirs_rules) == len(system.blocks[0].items)
    for rule, theirs_rule in zip(system.blocks[0].items, theirs_rules, strict=True):
        assert _from_fuzzylite(theirs_rule.antecedent.expression) == rule.antecedent
        assert theirs_rule.weight == rule.weight
    for ours, theirs in zip(system.outputs, engine.output_variables, strict=True):
        assert [t.name for t in theirs.terms] == [t.name for t in ours.terms]
