"""Hypothesis strategies for fuzzydsl IR: names, terms, variables, rules, whole systems, inputs.

Every system drawn is valid (it passes :func:`fuzzydsl.passes.validate.validate`): term
parameters are ordered as each kind requires, rules name declared variables and terms, every
operator a rule needs is set. Use them in your own tests::

    from hypothesis import given
    from fuzzydsl.testing import systems, input_points

    @given(systems())
    def test_prints_back(system):
        assert fuzzydsl.parse(fuzzydsl.to_text(system)) == system
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from hypothesis import strategies as st

from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import COMPARISONS, INTEGRAL_DEFUZZIFIERS, SNORMS, TNORMS

__all__ = [
    "KEYWORDS",
    "SHAPE_KINDS",
    "TSUKAMOTO_KINDS",
    "names",
    "numbers",
    "terms",
    "input_variables",
    "output_variables",
    "antecedents",
    "rules",
    "rule_tables",
    "rule_blocks",
    "systems",
    "conjunctive_systems",
    "input_points",
]

#: words a generated name avoids: the grammar's keywords, hedges, function-term constants
KEYWORDS: frozenset[str] = frozenset(
    """system kind description input output term height function defuzzify aggregate default
    lock_previous enabled lock_range resolution grid weighting rules and or implication
    activation table if then is with property allow in over about nan inf true false disabled
    not very somewhat extremely seldom any x pi e""".split()
)

#: membership shapes the strategies draw (each with parameters it accepts)
SHAPE_KINDS: tuple[str, ...] = (
    "triangle", "trapezoid", "rectangle", "discrete", "semi_ellipse", "bell", "cosine",
    "gaussian", "gaussian_product", "pi_shape", "sigmoid_difference", "sigmoid_product",
    "spike", "ramp", "sigmoid", "s_shape", "z_shape",
)

#: monotonic shapes, usable as Tsukamoto consequents
TSUKAMOTO_KINDS: tuple[str, ...] = ("ramp", "sigmoid", "s_shape", "z_shape")

_HEDGES = ("not", "very", "somewhat", "extremely", "seldom")


# Strategies are built once at module level and scaled per draw: building strategies inside
# every draw makes Hypothesis re-validate them, which dominated the generation time.
_LOWER = "abcdefghijklmnopqrstuvwxyz"
_NAMES = st.builds(
    str.__add__, st.sampled_from(_LOWER), st.text(_LOWER + "0123456789_", max_size=6)
).filter(lambda s: s not in KEYWORDS)
_UNIT = st.one_of(
    st.integers(0, 20).map(lambda i: i / 20),  # round values, as people write them
    st.floats(0.0, 1.0, allow_nan=False, allow_subnormal=False),  # raw doubles: exact printing
)


def names() -> st.SearchStrategy[str]:
    """Identifiers that are no keyword: ``[a-z][a-z0-9_]{0,6}`` minus :data:`KEYWORDS`."""
    return _NAMES


def numbers(lo: float = -100.0, hi: float = 100.0) -> st.SearchStrategy[float]:
    """Finite floats in ``[lo, hi]``, round ones (a twentieth of the way) and raw doubles."""
    return _UNIT.map(lambda u: _scale(u, lo, hi))


def _scale(u: float, lo: float, hi: float) -> float:
    return min(max(lo + u * (hi - lo), lo), hi)


def _num(draw: st.DrawFn, lo: float, hi: float) -> float:
    return _scale(draw(_UNIT), lo, hi)


def _sorted(draw: st.DrawFn, n: int, lo: float, hi: float, distinct: bool = False) -> list[float]:
    vals: list[float] = []
    while len(vals) < n:
        v = _num(draw, lo, hi)
        if distinct and v in vals:
            v = lo + (hi - lo) * (len(vals) + 0.5) / n  # a deterministic fresh value
            if v in vals:
                continue
        vals.append(v)
    return sorted(vals)


def _shape_params(draw: st.DrawFn, kind: str, lo: float, hi: float) -> tuple[float, ...]:
    w = hi - lo
    a, b = lo - w / 4, hi + w / 4

    def pos() -> float:  # a positive width on this scale
        return _num(draw, w / 50, w)

    if kind == "triangle":
        return tuple(_sorted(draw, 3, a, b))
    if kind in ("trapezoid", "pi_shape"):
        return tuple(_sorted(draw, 4, a, b))
    if kind in ("rectangle", "semi_ellipse", "s_shape", "z_shape", "ramp"):
        s, e = _sorted(draw, 2, a, b, distinct=True)
        if kind == "ramp" and draw(st.booleans()):
            s, e = e, s  # a falling ramp
        return (s, e)
    if kind in ("gaussian", "cosine", "spike"):
        return (_num(draw, a, b), pos())
    if kind == "bell":
        return (_num(draw, a, b), pos(), _num(draw, 0.5, 5.0))
    if kind == "gaussian_product":
        m1, m2 = _sorted(draw, 2, a, b)
        return (m1, pos(), m2, pos())
    if kind in ("sigmoid_difference", "sigmoid_product"):
        left, right = _sorted(draw, 2, a, b, distinct=True)
        return (left, _num(draw, 1.0 / w, 50.0 / w), _num(draw, 1.0 / w, 50.0 / w), right)
    if kind == "sigmoid":
        slope = _num(draw, 1.0 / w, 50.0 / w) * draw(st.sampled_from((1.0, -1.0)))
        return (_num(draw, a, b), slope)
    if kind == "discrete":
        xs = _sorted(draw, draw(st.integers(2, 5)), a, b, distinct=True)
        return tuple(v for x in xs for v in (x, _num(draw, 0.0, 1.0)))
    raise ValueError(f"no parameter strategy for {kind!r}")


def _term(draw: st.DrawFn, lo: float, hi: float, kinds: Sequence[str], name: str) -> ir.Term:
    kind = draw(st.sampled_from(tuple(kinds)))
    if kind == "constant":
        return ir.Term(name, "constant", (_num(draw, lo, hi),))
    if kind.startswith("linear"):
        n = int(kind.split(":")[1]) if ":" in kind else 1
        return ir.Term(name, "linear", tuple(_num(draw, -2.0, 2.0) for _ in range(n + 1)))
    height = 1.0 if draw(st.booleans()) else _num(draw, 0.1, 1.0)
    return ir.Term(name, kind, _shape_params(draw, kind, lo, hi), height)


@st.composite
def terms(
    draw: st.DrawFn,
    lo: float = 0.0,
    hi: float = 1.0,
    kinds: Sequence[str] = SHAPE_KINDS,
    name: str | None = None,
) -> ir.Term:
    """A membership term on ``[lo, hi]`` of one of ``kinds`` (parameters valid for the kind),
    or a Takagi–Sugeno ``constant``/``linear`` term (``linear`` needs ``kinds`` to give the
    number of inputs as ``"linear:N"``)."""
    return _term(draw, lo, hi, kinds, name or draw(_NAMES))


def _range(draw: st.DrawFn) -> tuple[float, float]:
    lo = _num(draw, -100.0, 100.0)
    return lo, lo + _num(draw, 0.5, 100.0)


def _unique_names(draw: st.DrawFn, n: int) -> list[str]:
    return draw(st.lists(_NAMES, min_size=n, max_size=n, unique=True))


def _term_set(
    draw: st.DrawFn, lo: float, hi: float, kinds: Sequence[str], n: int
) -> tuple[ir.Term, ...]:
    return tuple(_term(draw, lo, hi, kinds, t) for t in _unique_names(draw, n))


@st.composite
def input_variables(
    draw: st.DrawFn, name: str | None = None, kinds: Sequence[str] = SHAPE_KINDS, max_terms: int = 4
) -> ir.InputVariable:
    """An input with a finite range and 1..``max_terms`` terms."""
    return _input(draw, name or draw(_NAMES), kinds, max_terms)


def _input(draw: st.DrawFn, name: str, kinds: Sequence[str], max_terms: int) -> ir.InputVariable:
    lo, hi = _range(draw)
    ts = _term_set(draw, lo, hi, kinds, draw(st.integers(1, max_terms)))
    return ir.InputVariable(name, lo, hi, ts, lock_range=draw(st.booleans()))


@st.composite
def output_variables(
    draw: st.DrawFn,
    name: str | None = None,
    kind: str = "mamdani",
    n_inputs: int = 1,
    max_terms: int = 4,
    resolutions: tuple[int, int] = (11, 201),
) -> ir.OutputVariable:
    """An output for a ``mamdani`` (shapes, integral defuzzifier, aggregation), a
    ``takagi_sugeno`` (constant/linear terms) or a ``tsukamoto`` system (monotonic terms;
    both with weighted average/sum)."""
    return _output(draw, name or draw(_NAMES), kind, n_inputs, max_terms, resolutions)


def _output(
    draw: st.DrawFn, name: str, kind: str, n_inputs: int, max_terms: int,
    resolutions: tuple[int, int],
) -> ir.OutputVariable:
    lo, hi = _range(draw)
    n = draw(st.integers(1, max_terms))
    aggregation: str | None
    if kind in ("takagi_sugeno", "tsukamoto"):
        kinds = ("constant", f"linear:{n_inputs}") if kind == "takagi_sugeno" else TSUKAMOTO_KINDS
        ts = _term_set(draw, lo, hi, kinds, n)
        defuzz = ir.Defuzzifier(draw(st.sampled_from(("weighted_average", "weighted_sum"))))
        aggregation = None
    else:
        ts = _term_set(draw, lo, hi, SHAPE_KINDS, n)
        resolution = None if draw(st.booleans()) else draw(st.integers(*resolutions))
        defuzz = ir.Defuzzifier(
            draw(st.sampled_from(INTEGRAL_DEFUZZIFIERS)),
            resolution,
            draw(st.sampled_from((None, "midpoint", "linspace"))),
        )
        aggregation = draw(st.sampled_from(SNORMS))
    default = math.nan if draw(st.booleans()) else _num(draw, lo, hi)
    return ir.OutputVariable(
        name, lo, hi, ts, defuzz, aggregation, default, lock_range=draw(st.booleans())
    )


def _proposition(draw: st.DrawFn, inputs: Sequence[ir.InputVariable]) -> ir.Proposition:
    var = inputs[draw(st.integers(0, len(inputs) - 1))]
    if draw(st.integers(0, 9)) == 0:
        return ir.Proposition(var.name, None, ("any",))
    n = draw(st.integers(0, 2))
    hedges = tuple(draw(st.sampled_from(_HEDGES)) for _ in range(n))
    term = var.terms[draw(st.integers(0, len(var.terms) - 1))]
    return ir.Proposition(var.name, term.name, hedges)


def _antecedent(
    draw: st.DrawFn, inputs: Sequence[ir.InputVariable], leaves: int, ors: bool
) -> ir.Antecedent:
    if leaves <= 1 or draw(st.integers(0, 2)) == 0:
        return _proposition(draw, inputs)
    left = draw(st.integers(1, leaves - 1))
    op = ir.Or if ors and draw(st.integers(0, 2)) == 0 else ir.And
    return op(
        _antecedent(draw, inputs, left, ors), _antecedent(draw, inputs, leaves - left, ors)
    )


@st.composite
def antecedents(
    draw: st.DrawFn, inputs: Sequence[ir.InputVariable], max_leaves: int = 4, ors: bool = True
) -> ir.Antecedent:
    """Antecedent trees over the inputs' terms (with hedges, ``any``, ``and``/``or``)."""
    return _antecedent(draw, inputs, draw(st.integers(1, max_leaves)), ors)


def _pick(draw: st.DrawFn, items: Sequence) -> list:
    """A non-empty sub-sequence of ``items`` in order."""
    keep = [x for x in items if draw(st.booleans())]
    return keep or [items[draw(st.integers(0, len(items) - 1))]]


def _consequents(
    draw: st.DrawFn, outputs: Sequence[ir.OutputVariable], hedges: bool
) -> tuple[ir.Proposition, ...]:
    out = []
    for var in _pick(draw, outputs):
        hs: tuple[str, ...] = ()
        if hedges and draw(st.integers(0, 4)) == 0:
            hs = (draw(st.sampled_from(("very", "somewhat"))),)
        term = var.terms[draw(st.integers(0, len(var.terms) - 1))]
        out.append(ir.Proposition(var.name, term.name, hs))
    return tuple(out)


def _weight(draw: st.DrawFn) -> float:
    return 1.0 if draw(st.booleans()) else _num(draw, 0.0, 1.0)


def _rule(
    draw: st.DrawFn,
    inputs: Sequence[ir.InputVariable],
    outputs: Sequence[ir.OutputVariable],
    consequent_hedges: bool,
    ors: bool,
) -> ir.Rule:
    antecedent = _antecedent(draw, inputs, draw(st.integers(1, 4)), ors)
    consequents = _consequents(draw, outputs, consequent_hedges)
    return ir.Rule(antecedent, consequents, _weight(draw), enabled=draw(st.integers(0, 9)) != 0)


@st.composite
def rules(
    draw: st.DrawFn,
    inputs: Sequence[ir.InputVariable],
    outputs: Sequence[ir.OutputVariable],
    consequent_hedges: bool = False,
    ors: bool = True,
) -> ir.Rule:
    """A rule over the given variables (weight 1 or in ``[0, 1]``, sometimes disabled)."""
    return _rule(draw, inputs, outputs, consequent_hedges, ors)


def _table(
    draw: st.DrawFn, inputs: Sequence[ir.InputVariable], outputs: Sequence[ir.OutputVariable]
) -> ir.RuleTable:
    ins, outs = _pick(draw, inputs), _pick(draw, outputs)

    def cells(vs: list) -> tuple[ir.Cell | None, ...]:
        row = [
            None if draw(st.integers(0, 3)) == 0
            else ir.Cell(v.terms[draw(st.integers(0, len(v.terms) - 1))].name)
            for v in vs
        ]
        if all(c is None for c in row):
            k = draw(st.integers(0, len(vs) - 1))
            row[k] = ir.Cell(vs[k].terms[0].name)
        return tuple(row)

    rows = tuple(
        ir.TableRow(cells(ins), cells(outs), _weight(draw))
        for _ in range(draw(st.integers(1, 5)))
    )
    return ir.RuleTable(tuple(v.name for v in ins), tuple(v.name for v in outs), rows)


@st.composite
def rule_tables(
    draw: st.DrawFn, inputs: Sequence[ir.InputVariable], outputs: Sequence[ir.OutputVariable]
) -> ir.RuleTable:
    """A rule table: columns are some inputs and outputs; cells a term or ``/``; every row has
    at least one input and one output cell."""
    return _table(draw, inputs, outputs)


def _block(
    draw: st.DrawFn,
    inputs: Sequence[ir.InputVariable],
    outputs: Sequence[ir.OutputVariable],
    kind: str,
    max_rules: int,
    tables: bool,
    activations: bool = True,
) -> ir.RuleBlock:
    items: list[ir.RuleItem] = [
        _rule(draw, inputs, outputs, kind == "mamdani", True)
        for _ in range(draw(st.integers(1, max_rules)))
    ]
    if tables and draw(st.booleans()):
        items.insert(draw(st.integers(0, len(items))), _table(draw, inputs, outputs))
    return ir.RuleBlock(
        "" if draw(st.booleans()) else draw(_NAMES),
        tuple(items),
        conjunction=draw(st.sampled_from(TNORMS)),
        disjunction=draw(st.sampled_from(SNORMS)),
        implication=draw(st.sampled_from(TNORMS)) if kind == "mamdani" else None,
        activation=_activation(draw) if activations else None,
    )


def _activation(draw: st.DrawFn) -> ir.Activation | None:
    kind = draw(st.sampled_from((None, "general", "general", "proportional", "first", "last",
                                 "highest", "lowest", "threshold")))
    if kind is None or kind in ("general", "proportional"):
        return None if kind is None else ir.Activation(kind)
    if kind in ("first", "last"):
        n = draw(st.integers(0, 2))
        params = (float(draw(st.integers(1, 3))), _num(draw, 0.0, 1.0))[:n]
        return ir.Activation(kind, params)
    if kind in ("highest", "lowest"):
        return ir.Activation(kind, () if draw(st.booleans()) else (float(draw(st.integers(1, 3))),))
    comparison = draw(st.sampled_from(COMPARISONS))
    return ir.Activation("threshold", (_num(draw, 0.0, 1.0),), comparison)


@st.composite
def rule_blocks(
    draw: st.DrawFn,
    inputs: Sequence[ir.InputVariable],
    outputs: Sequence[ir.OutputVariable],
    kind: str = "mamdani",
    max_rules: int = 6,
    tables: bool = True,
    activations: bool = True,
) -> ir.RuleBlock:
    """A block with its operators set and 1..``max_rules`` rules (and maybe a table);
    ``activations`` draws every activation method (else the default, general)."""
    return _block(draw, inputs, outputs, kind, max_rules, tables, activations)


_DESCRIPTIONS = st.text(alphabet="abc xyz.,-'\"\\", max_size=12)


@st.composite
def systems(
    draw: st.DrawFn,
    kind: str | None = None,
    max_inputs: int = 3,
    max_outputs: int = 2,
    max_rules: int = 6,
    tables: bool = True,
    resolutions: tuple[int, int] = (11, 201),
    activations: bool = True,
) -> ir.System:
    """A valid system: ``kind`` ``"mamdani"``, ``"takagi_sugeno"`` or ``"tsukamoto"``
    (default: any of them),
    1..``max_inputs`` inputs, 1..``max_outputs`` outputs, one or two rule blocks (every
    activation method unless ``activations`` is False)."""
    kind = kind or draw(st.sampled_from(("mamdani", "takagi_sugeno", "tsukamoto")))
    n_in = draw(st.integers(1, max_inputs))
    n_out = draw(st.integers(1, max_outputs))
    vnames = _unique_names(draw, n_in + n_out)
    inputs = tuple(_input(draw, n, SHAPE_KINDS, 4) for n in vnames[:n_in])
    outputs = tuple(_output(draw, n, kind, n_in, 4, resolutions) for n in vnames[n_in:])
    blocks = [
        _block(draw, inputs, outputs, kind, max_rules, tables, activations)
        for _ in range(draw(st.integers(1, 2)))
    ]
    if len(blocks) == 2 and blocks[0].name == blocks[1].name:  # block names are unique
        blocks[1] = replace(blocks[1], name=blocks[0].name + "_2" if blocks[0].name else "")
    return ir.System(
        draw(_NAMES),
        inputs,
        outputs,
        tuple(blocks),
        kind=None if draw(st.booleans()) else kind,
        description=draw(_DESCRIPTIONS),
    )


def input_points(system: ir.System, n: int = 16) -> st.SearchStrategy[np.ndarray]:
    """``(k, inputs)`` arrays of 1..``n`` points, each coordinate in (or at the ends of) its
    input's range -- and a little outside it, to exercise range locking."""
    cols = []
    for v in system.inputs:
        w = v.maximum - v.minimum
        cols.append(
            st.one_of(
                st.sampled_from([v.minimum, v.maximum, (v.minimum + v.maximum) / 2]),
                st.floats(v.minimum - w / 10, v.maximum + w / 10, allow_nan=False),
            )
        )
    row = st.tuples(*cols)
    return st.lists(row, min_size=1, max_size=n).map(lambda rows: np.array(rows, dtype=float))


#: compact support (triangle ... spike) and infinite support (gaussian, bell, sigmoid ...)
_CONJ_KINDS = ("triangle", "trapezoid", "rectangle", "cosine", "gaussian", "bell", "sigmoid",
         "z_shape", "s_shape", "ramp")
_ZERO_HEDGES = ((), (), (), ("very",), ("somewhat",), ("extremely",), ("very", "very"))
_CONJ_TNORMS = ("minimum", "algebraic_product", "bounded_difference", "drastic_product",
          "einstein_product", "hamacher_product", "nilpotent_minimum")


def _conj_term(draw: st.DrawFn, name: str) -> ir.Term:
    kind = draw(st.sampled_from(_CONJ_KINDS))
    c = draw(st.floats(-1.2, 1.2))
    w = draw(st.floats(0.05, 1.0))
    params = {
        "triangle": (c - w, c, c + w),
        "trapezoid": (c - w, c - w / 3, c + w / 4, c + w),
        "rectangle": (c - w, c + w),
        "cosine": (c, w),
        "gaussian": (c, w / 3),
        "bell": (c, w, 2.0),
        "sigmoid": (c, 8.0 / w),
        "z_shape": (c - w, c + w),
        "s_shape": (c - w, c + w),
        "ramp": (c - w, c + w),
    }[kind]
    height = draw(st.sampled_from((1.0, 1.0, 0.8)))
    return ir.Term(name, kind, params, height)


@st.composite
def conjunctive_systems(draw: st.DrawFn) -> ir.System:
    """Mamdani systems of conjunctive rules (what sparse evaluation applies to,
    :mod:`fuzzydsl.passes.rule_index`): and-only rules over 1..4 inputs (some don't care),
    terms of compact and of infinite support, zero-preserving hedges, weights (0 included),
    disabled rules, every t-norm, one or two blocks and outputs."""
    n_in = draw(st.integers(1, 4))
    inputs = tuple(
        ir.InputVariable(f"x{i}", -1.0, 1.0,
                         tuple(_conj_term(draw, f"t{j}") for j in range(draw(st.integers(1, 5)))),
                         lock_range=draw(st.booleans()))
        for i in range(n_in))
    outputs = []
    for k in range(draw(st.integers(1, 2))):
        terms = tuple(ir.Term(f"o{j}", "triangle", (-1 + j * 0.5 - 0.5, -1 + j * 0.5,
                                                     -1 + j * 0.5 + 0.5)) for j in range(5))
        outputs.append(ir.OutputVariable(
            f"y{k}", -1.0, 1.0, terms,
            ir.Defuzzifier(draw(st.sampled_from(("centroid", "bisector", "mean_of_maximum"))),
                           draw(st.sampled_from((51, 101)))),
            "maximum", default=draw(st.sampled_from((np.nan, 0.0)))))
    blocks = []
    for _ in range(draw(st.integers(1, 2))):
        rules = []
        for _ in range(draw(st.integers(1, 40))):
            chosen = [v for v in inputs if draw(st.integers(0, 3))] or [inputs[0]]
            props = [ir.Proposition(v.name, draw(st.sampled_from(v.terms)).name,
                                    draw(st.sampled_from(_ZERO_HEDGES))) for v in chosen]
            ante: ir.Antecedent = props[0]
            for p in props[1:]:
                ante = ir.And(ante, p)
            cons = tuple(ir.Proposition(o.name, draw(st.sampled_from(o.terms)).name)
                         for o in draw(st.permutations(outputs))[:draw(st.integers(1, 2))])
            rules.append(ir.Rule(ante, cons, draw(st.sampled_from((1.0, 1.0, 0.5, 0.0))),
                                 draw(st.integers(0, 9)) > 0))
        blocks.append(ir.RuleBlock(
            f"b{len(blocks)}", tuple(rules), draw(st.sampled_from(_CONJ_TNORMS)), None,
            draw(st.sampled_from(("minimum", "algebraic_product")))))
    return ir.System("random", inputs, tuple(outputs), tuple(blocks))
