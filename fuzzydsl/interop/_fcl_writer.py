"""Export the IR as FCL text that :func:`fuzzydsl.interop.fcl.loads` reads back to a system with
the same evaluation; what FCL cannot express is refused with an FzError naming it.

IEC 61131-7 forms are used where they exist (``RANGE``, point lists for triangles,
trapezoids and discrete terms with finite vertices, singletons for constants, ``METHOD``,
``DEFAULT := v | NC``, ``AND``/``OR``/``ACT``, ``RULE n : IF ... THEN ... WITH w;``), fuzzylite's
extensions elsewhere (other terms as ``Gaussian 5 1.5``, ``Linear``, ``Function``; ``ACCU`` per
output; ``LOCK : RANGE``; ``ENABLED : FALSE``; hedges other than ``not``; norms without an IEC
name by their fuzzylite class name). Rule keywords are written in lower case, which IEC
(case-insensitive keywords) and fuzzylite both read.

Integration: FCL's COG is an integral; an integral defuzzifier whose resolution/grid differ
from the reader's default (:data:`fuzzydsl.interop.fcl.FCL_RESOLUTION`, midpoint) is recorded
in a vendor ``OPTION`` block (``FUZZYDSL_RESOLUTION out := N; FUZZYDSL_GRID out := LINSPACE;``;
no resolution means fuzzylite's 1000).

Refused: activation other than ``general``; disabled rules; input ``lock_range``; a weighting
that differs from the one inferred from the terms; ``centroid`` over singleton terms (read back
as COGS); names that are FCL keywords. Descriptions, the system kind, declared properties and
lint suppressions have no FCL form and are written as ``//`` comments (not read back).
"""

from __future__ import annotations

import math

from fuzzydsl.errors import FzError
from fuzzydsl.interop._fcl_syntax import HEADERS, NAMED, STARTS
from fuzzydsl.interop._formula_text import formula_text
from fuzzydsl.interop.fcl import FCL_GRID, FCL_METHODS, FCL_RESOLUTION, FCL_SNORMS, FCL_TNORMS
from fuzzydsl.interop.fll_writer import fll_class
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import DEFAULT_RESOLUTION, INTEGRAL_DEFUZZIFIERS, power_hedge
from fuzzydsl.passes.tables import block_rules
from fuzzydsl.semantics.kinds import infer_weighting

__all__ = ["dumps"]

_FMT = ".fcl"
_IND = "  "
_NORM_NAMES = {v: k for k, v in {**FCL_TNORMS, **FCL_SNORMS}.items()}
_METHOD_NAMES = {v: k for k, v in FCL_METHODS.items()}
_SUGENO = ("constant", "linear", "function")
_PREC = {ir.Or: 1, ir.And: 2}


def _refuse(message: str, node: object, hint: str | None = None) -> FzError:
    return FzError(f"cannot write {_FMT}: {message}", getattr(node, "span", None), hint)


# words FCL (case-insensitively) or fuzzylite's rules reserve: a name spelled so would misread
RESERVED_NAMES = frozenset({"IF", "THEN", "IS", "AND", "OR", "NOT", "WITH", "ANY", "VERY",
                       "SOMEWHAT", "EXTREMELY", "SELDOM", "NC", "NONE"} | STARTS | HEADERS
                      | NAMED)


def _names(s: ir.System) -> None:
    nodes: list[tuple[str, object]] = [(s.name, s)]
    for v in (*s.inputs, *s.outputs):
        nodes.append((v.name, v))
        nodes += [(t.name, t) for t in v.terms]
    nodes += [(b.name, b) for b in s.blocks if b.name]
    for name, node in nodes:
        if name.upper() in RESERVED_NAMES:
            raise _refuse(f"the name '{name}' is an FCL keyword", node, hint="rename it")


def _number(x: float) -> str:
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x.is_integer() and abs(x) < 2.0**53:
        return str(int(x))
    return repr(float(x))


def _norm(name: str | None) -> str:
    return "NONE" if name is None else _NORM_NAMES.get(name, fll_class(name))


def _comment(text: str) -> list[str]:
    return [f"// {line}" for line in text.splitlines()]


def _term(t: ir.Term) -> str:
    p = t.params
    if t.kind == "constant":
        return _number(p[0])
    if t.kind == "function":
        assert t.expr is not None
        return "Function " + formula_text(t.expr, _FMT)
    finite = all(math.isfinite(x) for x in p) and t.height > 0.0
    increasing = all(b > a for a, b in zip(p, p[1:], strict=False))
    h = t.height
    if t.kind == "triangle" and finite and increasing:
        return f"({_number(p[0])}, 0) ({_number(p[1])}, {_number(h)}) ({_number(p[2])}, 0)"
    if t.kind == "trapezoid" and finite and increasing:
        return (f"({_number(p[0])}, 0) ({_number(p[1])}, {_number(h)}) "
                f"({_number(p[2])}, {_number(h)}) ({_number(p[3])}, 0)")
    if t.kind == "discrete" and t.height == 1.0 and all(math.isfinite(x) for x in p[0::2]):
        pts = [f"({_number(x)}, {_number(y)})" for x, y in zip(p[0::2], p[1::2], strict=True)]
        if not _is_shape(p):  # a point list that looks like a triangle would read back as one
            return " ".join(pts)
    words = [fll_class(t.kind), *map(_number, p)]
    if t.height != 1.0:
        words.append(_number(t.height))
    return " ".join(words)


def _is_shape(p: tuple[float, ...]) -> bool:
    xs, ys = p[0::2], p[1::2]
    if not all(b > a for a, b in zip(xs, xs[1:], strict=False)):
        return False
    if len(xs) == 3:
        return ys[0] == ys[2] == 0.0 and ys[1] > 0.0
    if len(xs) == 4:
        return ys[0] == ys[3] == 0.0 and ys[1] == ys[2] > 0.0
    return False


def _antecedent(node: ir.Antecedent) -> str:
    if isinstance(node, ir.Proposition):
        return _proposition(node)
    prec = _PREC[type(node)]
    word = "and" if isinstance(node, ir.And) else "or"
    left, right = _antecedent(node.left), _antecedent(node.right)
    # read back with `and` before `or`, both left-associative
    if _PREC.get(type(node.left), 3) < prec:
        left = f"({left})"
    if _PREC.get(type(node.right), 3) <= prec:
        right = f"({right})"
    return f"{left} {word} {right}"


def _proposition(p: ir.Proposition) -> str:
    for h in p.hedges:
        if power_hedge(h) is not None:
            raise _refuse(f"hedge {h} on '{p.variable}' (Octave's power) has no FCL form", p,
                          hint="write .fis for Octave (dialect octave), .fz or .json")
    return " ".join([p.variable, "is", *p.hedges, *([p.term] if p.term is not None else [])])


def dumps(system: ir.System) -> str:
    """The system as FCL text; raises :class:`FzError` for what FCL cannot express."""
    s = system
    _names(s)
    out = [f"// {s.name}: written by fuzzydsl (IEC 61131-7 FCL with fuzzylite extensions)"]
    if s.kind is not None:
        out.append(f"// kind: {s.kind} (no FCL form)")
    out += _comment(s.description)
    for node in (*s.properties, *s.suppressions):
        out.append(f"// not expressible in FCL: {node}")
    out += ["", f"FUNCTION_BLOCK {s.name}", "", "VAR_INPUT"]
    out += [f"{_IND}{v.name}: REAL;" for v in s.inputs]
    out += ["END_VAR", "", "VAR_OUTPUT"]
    out += [f"{_IND}{v.name}: REAL;" for v in s.outputs]
    out += ["END_VAR", ""]
    for v in s.inputs:
        if v.lock_range:
            raise _refuse(f"input '{v.name}' clamps to its range (lock_range); FCL cannot say "
                          "so", v)
        out.append(f"FUZZIFY {v.name}")
        out += [_IND + c for c in _comment(v.description)]
        out.append(f"{_IND}RANGE := ({_number(v.minimum)} .. {_number(v.maximum)});")
        if not v.enabled:
            out.append(f"{_IND}ENABLED : FALSE;")
        out += [f"{_IND}TERM {t.name} := {_term(t)};" for t in v.terms]
        out += ["END_FUZZIFY", ""]
    options: list[str] = []
    for v in s.outputs:
        out += _output(v, options)
    for b in s.blocks:
        out += _block(b, s)
    if options:
        out += ["OPTION", *options, "END_OPTION", ""]
    out.append("END_FUNCTION_BLOCK")
    return "\n".join(out) + "\n"


def _output(v: ir.OutputVariable, options: list[str]) -> list[str]:
    out = [f"DEFUZZIFY {v.name}"]
    out += [_IND + c for c in _comment(v.description)]
    out.append(f"{_IND}RANGE := ({_number(v.minimum)} .. {_number(v.maximum)});")
    if not v.enabled:
        out.append(f"{_IND}ENABLED : FALSE;")
    out += [f"{_IND}TERM {t.name} := {_term(t)};" for t in v.terms]
    d = v.defuzzifier
    singletons = bool(v.terms) and all(t.kind in _SUGENO for t in v.terms)
    if d is None:
        out.append(f"{_IND}METHOD : NONE;")
    else:
        if d.kind in INTEGRAL_DEFUZZIFIERS:
            if singletons and d.kind == "centroid":
                raise _refuse(f"output '{v.name}' applies centroid to singleton terms; FCL reads "
                              "COG on singletons as COGS", d)
            res = d.resolution or DEFAULT_RESOLUTION
            grid = d.grid or "midpoint"
            if res != FCL_RESOLUTION:
                options.append(f"{_IND}FUZZYDSL_RESOLUTION {v.name} := {res};")
            if grid != FCL_GRID:
                options.append(f"{_IND}FUZZYDSL_GRID {v.name} := {grid.upper()};")
        else:
            if d.resolution is not None or d.grid is not None:
                raise _refuse(f"output '{v.name}': {d.kind} takes no resolution or grid", d)
            if d.weighting not in (None, "automatic", infer_weighting(v.terms)):
                raise _refuse(f"output '{v.name}' uses weighting {d.weighting}, which FCL "
                              "cannot state (it is inferred from the terms)", d)
        out.append(f"{_IND}METHOD : {_METHOD_NAMES[d.kind]};")
    if v.aggregation is not None:
        out.append(f"{_IND}ACCU : {_norm(v.aggregation)};")
    elif d is not None and d.kind in INTEGRAL_DEFUZZIFIERS:
        raise _refuse(f"output '{v.name}' has an integral defuzzifier but no aggregation", v)
    default = _number(v.default) + (" | NC" if v.lock_previous else "")
    out.append(f"{_IND}DEFAULT := {default};")
    if v.lock_range:
        out.append(f"{_IND}LOCK : RANGE;")
    return out + ["END_DEFUZZIFY", ""]


def _block(b: ir.RuleBlock, s: ir.System) -> list[str]:
    if b.activation is not None and b.activation.kind != "general":
        raise _refuse(f"rule block '{b.name}' uses activation {b.activation.kind}; FCL rules all "
                      "fire (general)", b)
    out = [f"RULEBLOCK {b.name}".rstrip()]
    out += [_IND + c for c in _comment(b.description)]
    if not b.enabled:
        out.append(f"{_IND}ENABLED : FALSE;")
    # the reader completes a lone AND/OR with its dual; write both so nothing is implied
    out.append(f"{_IND}AND : {_norm(b.conjunction)};")
    out.append(f"{_IND}OR : {_norm(b.disjunction)};")
    if b.implication is not None:
        out.append(f"{_IND}ACT : {_norm(b.implication)};")
    for n, rule in enumerate(block_rules(b), start=1):
        if not rule.enabled:
            raise _refuse("a disabled rule has no FCL form", rule)
        text = f"if {_antecedent(rule.antecedent)} then "
        text += " and ".join(_proposition(p) for p in rule.consequents)
        if rule.weight != 1.0:
            text += f" with {_number(rule.weight)}"
        out.append(f"{_IND}RULE {n} : {text};")
    return out + ["END_RULEBLOCK", ""]
