"""Export the IR as ``.fis`` text that :func:`fuzzydsl.interop.fis.loads` reads back to a system
with the same evaluation; what ``.fis`` cannot express is refused with an FzError naming it.

The dialect is MATLAB's (``Version=2.0``) when the system fits it, else fuzzylite's
(``Version=6.0``, read back with fuzzylite's extensions); ``dialect=`` forces one. Both are
read with MATLAB's ``evalfis`` integration, so:

* integral defuzzifiers must sample 101 points on ``linspace`` (``resolution 101 grid
  linspace``): ``.fis`` has no place for another integration;
* one AndMethod/OrMethod/ImpMethod for every block, one AggMethod for the integral outputs,
  one integral DefuzzMethod; Sugeno outputs aggregate nothing (``aggregation`` none or
  ``unbounded_sum``); activation ``general``; no disabled rules; no input ``lock_range``;
* an antecedent is a flat ``and`` or flat ``or`` of propositions on distinct inputs (the rule
  index format), consequents on distinct outputs;
* MATLAB dialect only: MATLAB membership functions (and ``constant``/``linear``) with height
  1, hedge ``not`` only, min/prod, max/probor, max/sum/probor aggregation, one system type,
  every ``default`` the midpoint of its range (what ``evalfis`` returns when no rule fires),
  no ``lock_previous``/``lock_range``, ``som``/``lom`` only on ranges on one side of zero.

Rule tables are expanded (:mod:`fuzzydsl.passes.tables`). The system kind, descriptions,
declared properties and lint suppressions have no ``.fis`` form: they are written as ``%``
comments (both dialects skip them), so nothing disappears unseen, but they are not read back.
"""

from __future__ import annotations

import math

from fuzzydsl.errors import FzError
from fuzzydsl.interop._formula_text import formula_text
from fuzzydsl.interop.fis import FIS_EXTRA_TERMS, HEDGE_CODES, MATLAB_GRID, MATLAB_RESOLUTION
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import INTEGRAL_DEFUZZIFIERS, MATLAB_TERMS
from fuzzydsl.passes.tables import block_rules
from fuzzydsl.semantics.kinds import infer_weighting

__all__ = ["dumps"]

_FMT = ".fis"
_SUGENO = ("constant", "linear", "function")
_TNORM_NAMES = {"minimum": "min", "algebraic_product": "prod"}
_SNORM_NAMES = {"maximum": "max", "algebraic_sum": "probor", "unbounded_sum": "sum"}
_MATLAB_AND = ("minimum", "algebraic_product")
_MATLAB_OR = ("maximum", "algebraic_sum")
_MATLAB_AGG = ("maximum", "unbounded_sum", "algebraic_sum")
_DEFUZZ_NAMES = {
    "centroid": "centroid", "bisector": "bisector", "mean_of_maximum": "mom",
    "smallest_of_maximum": "som", "largest_of_maximum": "lom",
    "weighted_average": "wtaver", "weighted_sum": "wtsum",
}
# canonical kind -> (.fis type, permutation taking IR params to .fis params)
_TO_FIS: dict[str, tuple[str, tuple[int, ...]]] = {}
for _mtype, (_kind, _perm) in MATLAB_TERMS.items():
    _inverse = tuple(sorted(range(len(_perm)), key=lambda i: _perm[i]))
    _TO_FIS[_kind] = (_mtype, _inverse)
for _ftype, _kind in FIS_EXTRA_TERMS.items():
    _TO_FIS[_kind] = (_ftype, ())


def _refuse(message: str, node: object, hint: str | None = None) -> FzError:
    return FzError(f"cannot write {_FMT}: {message}", getattr(node, "span", None), hint)


def _number(x: float) -> str:
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "Inf" if x > 0 else "-Inf"
    if x.is_integer() and abs(x) < 2.0**53:
        return str(int(x))
    return repr(float(x))


def _name(text: str, node: object) -> str:
    if "'" in text:
        raise _refuse(f"name {text!r} contains a quote", node)
    return text


class _Writer:
    tnorm_names = _TNORM_NAMES
    snorm_names = _SNORM_NAMES
    version = {"matlab": "2.0", "fuzzylite": "6.0", "octave": "2.0"}

    def __init__(self, system: ir.System) -> None:
        self.s = system
        self.rules = [(b, r) for b in system.blocks for r in block_rules(b)]
        self.matlab_problems: list[FzError] = []

    def matlab_only(self, ok: bool, message: str, node: object, hint: str | None = None) -> None:
        """Record why the MATLAB dialect cannot hold the system (the fuzzylite one may)."""
        if not ok:
            self.matlab_problems.append(_refuse(f"{message} (MATLAB dialect)", node, hint))

    # ------------------------------------------------------------ checks

    def check(self) -> None:
        s = self.s
        self._operators()
        for v in s.inputs:
            if v.lock_range:
                raise _refuse(f"input '{v.name}' clamps to its range (lock_range); evalfis does "
                              "not", v, hint="remove lock_range")
            self.matlab_only(v.enabled, f"input '{v.name}' is disabled", v)
            for t in v.terms:
                if t.kind in _SUGENO:
                    raise _refuse(f"input term '{t.name}' is a {t.kind}", t)
                self._term_ok(t)
        self.types: set[str] = set()
        for v in s.outputs:
            self._output_ok(v)
        self._across_outputs()
        self.matlab_only(len(self.types) <= 1, "mixes Mamdani and Sugeno outputs", s)
        self.matlab_only(len(s.blocks) <= 1, "has several rule blocks", s)
        for block, rule in self.rules:
            self._rule_ok(block, rule)

    def _operators(self) -> None:
        s = self.s
        def one(attr: str, what: str) -> str | None:
            values = {getattr(b, attr) for b in s.blocks if getattr(b, attr) is not None}
            if len(values) > 1:
                raise _refuse(f"rule blocks use different {what}s ({', '.join(sorted(values))});"
                              f" .fis has one {what} for the system", s)
            return values.pop() if values else None
        self.conj = one("conjunction", "conjunction")
        self.disj = one("disjunction", "disjunction")
        self.imp = one("implication", "implication")
        for b in s.blocks:
            if b.activation is not None and b.activation.kind != "general":
                raise _refuse(f"rule block '{b.name}' uses activation {b.activation.kind}; "
                              ".fis rules all fire (general)", b)
            if not b.enabled:
                raise _refuse(f"rule block '{b.name}' is disabled", b)
        self.matlab_only(self.conj in (None, *_MATLAB_AND), f"AND method {self.conj}", s)
        self.matlab_only(self.disj in (None, *_MATLAB_OR), f"OR method {self.disj}", s)
        self.matlab_only(self.imp in (None, *_MATLAB_AND), f"implication {self.imp}", s)

    def _term_ok(self, t: ir.Term) -> None:
        if t.kind in ("constant", "linear", "function"):
            if t.height != 1.0:
                raise _refuse(f"term '{t.name}' has a height on a {t.kind}", t)
            self.matlab_only(t.kind != "function", f"term '{t.name}' is a function", t)
            return
        if t.kind not in _TO_FIS:
            raise _refuse(f"term '{t.name}' is a {t.kind}, which .fis cannot write", t,
                          hint="fuzzylite's .fis has: " + ", ".join(sorted(_TO_FIS)))
        self.matlab_only(t.kind in {k for k, _ in MATLAB_TERMS.values()},
                         f"term '{t.name}' is a {t.kind}", t)
        self.matlab_only(t.height == 1.0, f"term '{t.name}' has height {t.height}", t)

    def _output_ok(self, v: ir.OutputVariable) -> None:
        for t in v.terms:
            self._term_ok(t)
        kinds = {t.kind in _SUGENO for t in v.terms}
        if len(kinds) > 1:
            raise _refuse(f"output '{v.name}' mixes constant/linear/function terms with "
                          "membership functions", v)
        d = v.defuzzifier
        if d is None:
            raise _refuse(f"output '{v.name}' has no defuzzifier", v)
        sugeno = kinds == {True}
        self.matlab_only(v.enabled, f"output '{v.name}' is disabled", v)
        mid = (v.minimum + v.maximum) / 2.0
        self.matlab_only(v.default == mid, f"output '{v.name}' has default {v.default}; "
                         f"evalfis returns the midpoint {mid} when no rule fires", v,
                         hint=f"set 'default {mid}' to write MATLAB's dialect")
        self.matlab_only(not v.lock_previous, f"output '{v.name}' locks the previous value", v)
        self.matlab_only(not v.lock_range, f"output '{v.name}' clamps to its range", v)
        if d.kind in INTEGRAL_DEFUZZIFIERS:
            if d.resolution != MATLAB_RESOLUTION or d.grid != MATLAB_GRID:
                raise _refuse(
                    f"output '{v.name}' integrates with {d.resolution or 'the default'} points "
                    f"on grid {d.grid or 'midpoint'}; .fis carries no integration and is read "
                    "with evalfis's 101 points, both ends included", d,
                    hint=f"set 'defuzzify {d.kind} resolution 101 grid linspace' on "
                         f"'{v.name}', or write .fll/.fcl, which carry it")
            if sugeno:
                raise _refuse(f"output '{v.name}' has constant/linear terms and an integral "
                              "defuzzifier", d)
            if v.aggregation is None:
                raise _refuse(f"output '{v.name}' has no aggregation", v)
            self.types.add("mamdani")
            if d.kind in ("smallest_of_maximum", "largest_of_maximum"):
                self.matlab_only(v.minimum >= 0.0, f"output '{v.name}': MATLAB's som/lom "
                                 "compare absolute values; the range must be >= 0", v)
        else:
            if v.aggregation not in (None, "unbounded_sum"):
                raise _refuse(
                    f"output '{v.name}' aggregates repeated terms with {v.aggregation}; a "
                    ".fis Sugeno output counts every rule on its own", v,
                    hint="set no aggregation (or unbounded_sum) on the output")
            if d.weighting not in (None, "automatic", infer_weighting(v.terms)):
                raise _refuse(f"output '{v.name}' uses weighting {d.weighting}, which .fis "
                              "cannot state (it is inferred from the terms)", d)
            self.matlab_only(sugeno, f"output '{v.name}' is a Tsukamoto output", v)
            self.types.add("sugeno" if sugeno else "tsukamoto")

    def _across_outputs(self) -> None:
        self.integral = [o for o in self.s.outputs if o.defuzzifier is not None and
                         o.defuzzifier.kind in INTEGRAL_DEFUZZIFIERS]
        for attr, what in (("aggregation", "aggregation"), ("defuzzifier", "defuzzifier")):
            values = {getattr(o, attr) if attr == "aggregation" else o.defuzzifier.kind  # type: ignore[union-attr]
                      for o in self.integral}
            if len(values) > 1:
                raise _refuse(f"integral outputs use different {what}s "
                              f"({', '.join(sorted(map(str, values)))}); .fis has one", self.s)
        weighted = {o.defuzzifier.kind for o in self.s.outputs  # type: ignore[union-attr]
                    if o not in self.integral}
        if len(weighted) > 1 or (weighted and self.integral and weighted != {"weighted_average"}):
            raise _refuse("weighted outputs use different defuzzifiers, or a hybrid system "
                          "uses weighted_sum; .fis has one DefuzzMethod", self.s)

    def _rule_ok(self, block: ir.RuleBlock, rule: ir.Rule) -> None:
        if not rule.enabled:
            raise _refuse("a disabled rule has no .fis form", rule)
        _, conn = self._flatten(rule)
        if conn == "and" and self.conj is None or conn == "or" and self.disj is None:
            raise _refuse(f"a rule uses '{conn}' but no {conn} method is set", rule)

    def _flatten(self, rule: ir.Rule) -> tuple[list[ir.Proposition], str | None]:
        ops: set[str] = set()
        props: list[ir.Proposition] = []

        def walk(node: ir.Antecedent) -> None:
            if isinstance(node, ir.Proposition):
                props.append(node)
            else:
                ops.add("and" if isinstance(node, ir.And) else "or")
                walk(node.left)
                walk(node.right)
        walk(rule.antecedent)
        if len(ops) > 1:
            raise _refuse("a .fis rule joins its propositions with one connective, this rule "
                          "mixes 'and' and 'or'", rule, hint="split the rule")
        names = [p.variable for p in props]
        for p in props:
            if p.variable not in self.s.input_names:
                raise _refuse(f"the antecedent tests '{p.variable}', which is not an input "
                              "(.fis rules test inputs only)", p)
        if len(set(names)) != len(names):
            raise _refuse("a .fis rule tests each input at most once", rule)
        outs = [p.variable for p in rule.consequents]
        if len(set(outs)) != len(outs):
            raise _refuse("a .fis rule concludes each output at most once", rule)
        return props, (ops.pop() if ops else None)

    # ------------------------------------------------------------ text

    def code(self, p: ir.Proposition | None, var: ir.InputVariable | ir.OutputVariable) -> str:
        if p is None:
            return "0"
        hedges = p.hedges
        negated = hedges[:1] == ("not",)
        rest = hedges[1:] if negated else hedges
        if rest not in HEDGE_CODES:
            raise _refuse(f"hedges {' '.join(hedges)} on '{p.variable}' have no .fis code", p,
                          hint=".fis codes: not, then one of seldom, somewhat, very, extremely, "
                               "very very, any")
        self.matlab_only(not rest, f"hedge(s) {' '.join(rest)} on '{p.variable}'", p)
        index = 0 if p.term is None else [t.name for t in var.terms].index(p.term) + 1
        value = index + HEDGE_CODES[rest]
        text = _number(value) if not rest else f"{value:.2f}"
        return ("-" if negated else "") + text

    def term(self, t: ir.Term) -> str:
        if t.kind == "function":
            assert t.expr is not None
            return f"'function',[{formula_text(t.expr, _FMT)}]"
        if t.kind in ("constant", "linear"):
            return f"'{t.kind}',[{' '.join(map(_number, t.params))}]"
        ftype, perm = _TO_FIS[t.kind]
        params = [t.params[i] for i in perm] if perm else list(t.params)
        if t.height != 1.0:
            params.append(t.height)
        return f"'{ftype}',[{' '.join(map(_number, params))}]"

    def agg_method(self, agg: str | None) -> str:
        return agg or "maximum"

    def connection(self, props: list[ir.Proposition], conn: str | None) -> int:
        return 2 if conn == "or" else 1

    def text(self, dialect: str) -> str:
        s = self.s
        out = [f"% {s.name}: written by fuzzydsl ({dialect} dialect of .fis)"]
        if s.kind is not None:
            out.append(f"% kind: {s.kind} (no .fis form)")
        for d in s.description.splitlines():
            out.append(f"% description: {d}")
        for node in (*s.properties, *s.suppressions):
            out.append(f"% not expressible in .fis: {node}")
        types = self.types or {"mamdani"}
        fis_type = next(iter(types)) if len(types) == 1 else "hybrid"
        defuzz = (self.integral[0].defuzzifier.kind if self.integral  # type: ignore[union-attr]
                  else next((o.defuzzifier.kind for o in s.outputs  # type: ignore[union-attr]
                             if o.defuzzifier is not None), "centroid"))
        agg = self.integral[0].aggregation if self.integral else None
        out += [
            "", "[System]", f"Name='{_name(s.name, s)}'", f"Type='{fis_type}'",
            f"Version={self.version[dialect]}",
            f"NumInputs={len(s.inputs)}", f"NumOutputs={len(s.outputs)}",
            f"NumRules={len(self.rules)}",
            f"AndMethod='{self.tnorm_names.get(self.conj or 'minimum', self.conj)}'",
            f"OrMethod='{self.snorm_names.get(self.disj or 'maximum', self.disj)}'",
            f"ImpMethod='{self.tnorm_names.get(self.imp or 'minimum', self.imp)}'",
            f"AggMethod='{self.snorm_names.get(self.agg_method(agg), self.agg_method(agg))}'",
            f"DefuzzMethod='{_DEFUZZ_NAMES[defuzz]}'",
        ]
        for kind, variables in (("Input", s.inputs), ("Output", s.outputs)):
            for i, v in enumerate(variables, start=1):
                out += ["", f"[{kind}{i}]", f"Name='{_name(v.name, v)}'",
                        f"Range=[{_number(v.minimum)} {_number(v.maximum)}]",
                        f"NumMFs={len(v.terms)}"]
                for k, t in enumerate(v.terms, start=1):
                    out.append(f"MF{k}='{_name(t.name, t)}':{self.term(t)}")
                if dialect == "fuzzylite":
                    if not v.enabled:
                        out.append("Enabled=0")
                    if isinstance(v, ir.OutputVariable):
                        if not math.isnan(v.default):
                            out.append(f"Default={_number(v.default)}")
                        if v.lock_previous:
                            out.append("LockPrevious=1")
                        if v.lock_range:
                            out.append("LockRange=1")
        out += ["", "[Rules]"]
        many = len(s.blocks) > 1
        for block in s.blocks:
            if many:
                out.append(f"# RuleBlock {block.name}")
            for rule in block_rules(block):
                props, conn = self._flatten(rule)
                by_var = {p.variable: p for p in props}
                ins = [self.code(by_var.get(v.name), v) for v in s.inputs]
                by_out = {p.variable: p for p in rule.consequents}
                outs = [self.code(by_out.get(v.name), v) for v in s.outputs]
                out.append(f"{' '.join(ins)}, {' '.join(outs)} ({_number(rule.weight)}) : "
                           f"{self.connection(props, conn)}")
        return "\n".join(out) + "\n"


def dumps(system: ir.System, dialect: str | None = None) -> str:
    """The system as ``.fis`` text; raises :class:`FzError` for what ``.fis`` cannot express.

    ``dialect``: ``"matlab"``, ``"fuzzylite"``, or None for MATLAB's when the system fits it;
    ``"octave"`` writes for Octave's fuzzy-logic-toolkit (:mod:`._fis_octave`).
    """
    if dialect == "octave":
        from fuzzydsl.interop._fis_octave import dumps_octave

        return dumps_octave(system)
    if dialect not in (None, "matlab", "fuzzylite"):
        raise FzError(f"unknown .fis dialect '{dialect}'",
                      hint="matlab, octave or fuzzylite")
    w = _Writer(system)
    w.check()
    # the rule codes record hedge problems while writing: render once to collect them
    w.text("fuzzylite")
    if dialect == "matlab" and w.matlab_problems:
        raise w.matlab_problems[0]
    chosen = dialect or ("matlab" if not w.matlab_problems else "fuzzylite")
    return w.text(chosen)
