"""Export the IR as FuzzyLite Language text that fuzzylite (and :func:`fll.loads`) read back.

Numbers are written with Python's shortest round-trip ``repr`` (``nan``, ``inf`` as words), so
``loads(dumps(s)) == s`` for every system FLL can express. What FLL cannot express is refused
with an :class:`FzError` naming it, never silently changed:

* nothing for the ``linspace`` grid: fuzzylite integrates with the midpoint rule, so the
  same sample points are written as a midpoint grid on a range widened by half a step (a
  comment says so; reading the file back gives that range);
* a resolution, grid or weighting on a defuzzifier that does not use it;
* ``height`` on ``constant``, ``linear`` and ``function`` terms (fuzzylite ignores it there);
* disabled rules; functions fuzzylite lacks (``hypot``, ``expm1``); multi-line descriptions
  or descriptions containing ``#``.

Implicit defaults (activation, resolution, weighting) are written as their values.
Rule tables are expanded into rules (their one meaning, :mod:`fuzzydsl.passes.tables`). The
system ``kind``, declared properties and lint suppressions have no FLL form and are written
as ``#`` comments for the reader; importing the file back leaves them out.
"""

from __future__ import annotations

import math
from dataclasses import replace

from fuzzydsl.errors import FzError
from fuzzydsl.interop._formula_text import number as formula_number
from fuzzydsl.interop._formula_text import positional
from fuzzydsl.interop.fll_parse import FLL_FUNCTIONS
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import CONSTANTS, DEFAULT_RESOLUTION, INTEGRAL_DEFUZZIFIERS, power_hedge
from fuzzydsl.passes.defaults import explicit
from fuzzydsl.passes.tables import block_rules

__all__ = ["dumps", "fll_number"]

_INDENT = "  "


def fll_class(name: str) -> str:
    """fuzzylite's class name for a canonical IR name: ``s_shape`` -> ``SShape``."""
    return "".join(part[:1].upper() + part[1:] for part in name.split("_"))


def fll_number(value: float) -> str:
    """A float as FLL text that parses back to the same float (``repr``; ``nan``, ``inf``)."""
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return repr(float(value))


def dumps(system: ir.System) -> str:
    """The system as FLL text; raises :class:`FzError` for what FLL cannot express.

    Defaults the IR leaves implicit are written out (:func:`fuzzydsl.passes.defaults.explicit`):
    ``activation: General``, ``Centroid 1000``, ``WeightedAverage Automatic``; pyfuzzylite 8
    refuses a rule block with ``activation: none``."""
    system = explicit(system)
    lines = [f"Engine: {system.name}"]
    if system.description:
        lines.append(_INDENT + "description: " + _text(system.description, system, "system"))
    if system.kind is not None:
        lines.append(f"# kind: {system.kind} (FLL has no kind: fuzzylite infers it)")
    for prop in system.properties:
        lines.append(f"# property (not expressible in FLL): {_describe(prop)}")
    for sup in system.suppressions:
        lines.append(f"# allow (not expressible in FLL): {_describe(sup)}")
    for v in system.inputs:
        lines.append(f"InputVariable: {v.name}")
        lines += _variable_head(v)
        lines += [_term(t, v.name) for t in v.terms]
    for v in system.outputs:
        lines.append(f"OutputVariable: {v.name}")
        widened = _linspace_as_midpoint(v)
        if widened is not None:
            d = v.defuzzifier
            assert d is not None and d.resolution is not None
            lines.append(f"# {d.kind} on {d.resolution} points of [{fll_number(v.minimum)}, "
                         f"{fll_number(v.maximum)}] both ends included (linspace), written as "
                         "fuzzylite's midpoint grid on a range widened by half a step")
            v = widened
        lines += _variable_head(v)
        lines.append(_INDENT + "aggregation: " + _class_or_none(v.aggregation))
        lines.append(_INDENT + "defuzzifier: " + _defuzzifier(v))
        lines.append(_INDENT + "default: " + fll_number(v.default))
        lines.append(_INDENT + "lock-previous: " + _bool(v.lock_previous))
        lines += [_term(t, v.name) for t in v.terms]
    for block in system.blocks:
        lines.append(f"RuleBlock: {block.name}")
        if block.description:
            lines.append(
                _INDENT + "description: " + _text(block.description, block, "rule block")
            )
        lines.append(_INDENT + "enabled: " + _bool(block.enabled))
        lines.append(_INDENT + "conjunction: " + _class_or_none(block.conjunction))
        lines.append(_INDENT + "disjunction: " + _class_or_none(block.disjunction))
        lines.append(_INDENT + "implication: " + _class_or_none(block.implication))
        lines.append(_INDENT + "activation: " + _activation(block.activation, block))
        lines += [_INDENT + "rule: " + _rule(rule) for rule in block_rules(block)]
    return "\n".join(lines) + "\n"


def _describe(node: object) -> str:
    fields = {k: v for k, v in vars(node).items() if k != "span" and v not in ((), None, "")}
    return " ".join(f"{k}={v!r}" for k, v in fields.items())


def _refuse(message: str, node: object, hint: str | None = None) -> FzError:
    return FzError(f"cannot export to FLL: {message}", getattr(node, "span", None), hint)


def _text(text: str, node: object, what: str) -> str:
    if "\n" in text or "\r" in text or "#" in text:
        raise _refuse(f"the {what} description has a line break or '#'", node)
    return text.strip()


def _bool(value: bool) -> str:
    return "true" if value else "false"


def _class_or_none(name: str | None) -> str:
    return "none" if name is None else fll_class(name)


def _variable_head(v: ir.InputVariable | ir.OutputVariable) -> list[str]:
    out = []
    if v.description:
        out.append(_INDENT + "description: " + _text(v.description, v, f"variable '{v.name}'"))
    out.append(_INDENT + "enabled: " + _bool(v.enabled))
    out.append(_INDENT + f"range: {fll_number(v.minimum)} {fll_number(v.maximum)}")
    out.append(_INDENT + "lock-range: " + _bool(v.lock_range))
    return out


def _term(term: ir.Term, variable: str) -> str:
    head = f"{_INDENT}term: {term.name} {fll_class(term.kind)}"
    if term.kind in ("constant", "linear", "function") and term.height != 1.0:
        raise _refuse(
            f"term '{variable}.{term.name}' ({term.kind}) has height {term.height}: "
            "fuzzylite has no height for constant, linear and function terms",
            term,
        )
    if term.kind == "function":
        if term.expr is None:
            raise _refuse(f"function term '{variable}.{term.name}' has no formula", term)
        return f"{head} {_formula(term.expr, top=True)}"
    words = [fll_number(p) for p in term.params]
    if term.height != 1.0:
        words.append(fll_number(term.height))
    return f"{head} {' '.join(words)}" if words else head


def _linspace_as_midpoint(v: ir.OutputVariable) -> ir.OutputVariable | None:
    """An output integrating on the ``linspace`` grid as one on fuzzylite's midpoint grid with
    the same sample points: ``res`` points ``min + i*h`` (``h = (max-min)/(res-1)``) are the
    midpoints of ``res`` steps over ``[min - h/2, max + h/2]``. The range is used for nothing
    else in fuzzylite but ``lock-range``, which then can only differ for a default outside
    ``[min, max]`` (refused)."""
    d = v.defuzzifier
    if d is None or d.kind not in INTEGRAL_DEFUZZIFIERS:
        return None
    if d.grid != "linspace" and not (d.grid == "trapezoid" and d.kind != "centroid"):
        return None  # (the maxima on the trapezoid grid are those of linspace)
    res = d.resolution if d.resolution is not None else DEFAULT_RESOLUTION
    if v.lock_range and math.isfinite(v.default) and not v.minimum <= v.default <= v.maximum:
        raise _refuse(
            f"output '{v.name}' integrates on the linspace grid, written for fuzzylite on a "
            f"range widened by half a step, and locks its range with a default ({v.default}) "
            "outside it: fuzzylite would clamp the default differently", d)
    h = (v.maximum - v.minimum) / (res - 1) if res > 1 else 1.0
    return replace(v, minimum=v.minimum - h / 2, maximum=v.maximum + h / 2,
                   defuzzifier=replace(d, resolution=res, grid="midpoint"))


def _defuzzifier(v: ir.OutputVariable) -> str:
    d = v.defuzzifier
    if d is None:
        return "none"
    name = fll_class(d.kind)
    if d.kind in INTEGRAL_DEFUZZIFIERS:
        if d.grid not in (None, "midpoint"):
            raise _refuse(
                f"output '{v.name}' integrates on the '{d.grid}' grid; fuzzylite always uses "
                "the midpoint rule, so its numbers would differ",
                d,
                hint="convert with '--grid midpoint' to accept the midpoint grid explicitly",
            )
        if d.weighting is not None:
            raise _refuse(f"output '{v.name}': {d.kind} takes no weighting", d)
        return name if d.resolution is None else f"{name} {d.resolution}"
    if d.resolution is not None or d.grid is not None:
        raise _refuse(f"output '{v.name}': {d.kind} takes no resolution or grid", d)
    return name if d.weighting is None else f"{name} {fll_class(d.weighting)}"


def _activation(act: ir.Activation | None, block: ir.RuleBlock) -> str:
    if act is None:
        return "none"
    name = fll_class(act.kind)
    if act.kind in ("first", "last", "highest", "lowest", "threshold"):
        # every parameter explicit: pyfuzzylite 8 reads `First` only with both of them
        from fuzzydsl.semantics.activation import parameters

        filled = parameters(act.kind, act.params, act.comparison)
        if act.kind == "threshold":
            act = replace(act, params=(filled[1],), comparison=filled[0])
        else:
            act = replace(act, params=tuple(float(p) for p in filled))
    if not act.params:
        return name
    if act.kind == "threshold":
        if act.comparison is None or len(act.params) != 1:
            raise _refuse("threshold activation needs a comparison and one value", act)
        return f"{name} {act.comparison} {fll_number(act.params[0])}"
    count = act.params[0]
    if count != int(count) or len(act.params) > 2:
        raise _refuse(
            f"rule block '{block.name}': {act.kind} activation takes an integer number of "
            f"rules (and for first/last a threshold), got {act.params}",
            act,
        )
    words = [str(int(count)), *(fll_number(p) for p in act.params[1:])]
    return f"{name} {' '.join(words)}"


# ---------------------------------------------------------------- rules

_PREC = {ir.Or: 1, ir.And: 2}


def _rule(rule: ir.Rule) -> str:
    if not rule.enabled:
        raise _refuse("FLL has no disabled rules", rule, hint="remove the rule or enable it")
    text = f"if {_antecedent(rule.antecedent)} then "
    text += " and ".join(_proposition(p) for p in rule.consequents)
    if rule.weight != 1.0:
        text += f" with {fll_number(rule.weight)}"
    return text


def _antecedent(node: ir.Antecedent) -> str:
    if isinstance(node, ir.Proposition):
        return _proposition(node)
    prec = _PREC[type(node)]
    word = "and" if isinstance(node, ir.And) else "or"
    left = _antecedent(node.left)
    right = _antecedent(node.right)
    # fuzzylite reads `and`/`or` left-associatively, and `and` before `or`
    if _PREC.get(type(node.left), 3) < prec:
        left = f"( {left} )"
    if _PREC.get(type(node.right), 3) <= prec:
        right = f"( {right} )"
    return f"{left} {word} {right}"


def _proposition(p: ir.Proposition) -> str:
    for h in p.hedges:
        if power_hedge(h) is not None:
            raise _refuse(f"hedge {h} on '{p.variable}' (Octave's power) has no fuzzylite form", p,
                          hint="write .fis for Octave (dialect octave), .fz or .json")
    words = [p.variable, "is", *p.hedges]
    if p.term is not None:
        words.append(p.term)
    return " ".join(words)


# ---------------------------------------------------------------- formulas


def _formula(e: ir.Expr, top: bool = False) -> str:
    if isinstance(e, ir.Num):
        return formula_number(e.value)
    if isinstance(e, ir.Name):
        if e.name == "e":  # fuzzylite has `pi` but no `e`
            return positional(CONSTANTS["e"])
        return e.name
    if isinstance(e, ir.Unary):
        op = {"-": ".-", "+": ".+", "!": "!"}.get(e.op)
        if op is None:
            raise _refuse(f"unknown unary operator '{e.op}' in formula", e)
        return _wrap(f"{op} {_formula(e.operand)}", top)
    if isinstance(e, ir.Binary):
        return _wrap(f"{_formula(e.left)} {e.op} {_formula(e.right)}", top)
    if isinstance(e, ir.Call):
        if e.fn == "not" and len(e.args) == 1:
            return _wrap(f"! {_formula(e.args[0])}", top)
        if e.fn in ("and", "or") and len(e.args) == 2:
            return _wrap(f"{_formula(e.args[0])} {e.fn} {_formula(e.args[1])}", top)
        if e.fn not in FLL_FUNCTIONS:
            raise _refuse(
                f"fuzzylite has no function '{e.fn}'", e,
                hint="FLL functions: " + ", ".join(sorted(FLL_FUNCTIONS)),
            )
        return f"{e.fn}({', '.join(_formula(a, top=True) for a in e.args)})"
    raise _refuse(f"not an expression: {e!r}", e)


def _wrap(text: str, top: bool) -> str:
    return text if top else f"( {text} )"
