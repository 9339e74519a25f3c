"""IEC 61131-7 Fuzzy Control Language (``.fcl``): import into the IR (:func:`loads`) and export
(:func:`dumps`, in :mod:`fuzzydsl.interop._fcl_writer`).

Read: ``FUNCTION_BLOCK``, ``VAR_INPUT``/``VAR_OUTPUT`` (``REAL``), ``FUZZIFY`` and ``DEFUZZIFY``
with ``TERM`` point lists ``(x1, y1) (x2, y2) ...`` (piecewise linear, constant beyond the end
points; recognised as ``triangle``/``trapezoid`` when they are one, else ``discrete``) and
singletons ``TERM t := 5;`` (``constant``), ``RANGE := (min .. max)``, ``METHOD : COG | COGS
| COA | LM | RM``, ``DEFAULT := value | NC``, ``ACCU``; ``RULEBLOCK`` with ``AND``/``OR``
(``MIN PROD BDIF`` / ``MAX ASUM BSUM``), ``ACT`` (``MIN PROD``), ``ACCU`` (``MAX BSUM NSUM``) and
``RULE n : IF x IS a AND y IS NOT b THEN z IS c WITH 0.5;``. Also what fuzzylite's
``FclExporter`` writes: named terms (``Triangle 0 1 2``, ``Gaussian 5 1.5``, ``Linear ...``,
``Function sin(x)/x``, an extra last parameter being the height), ``METHOD : MM | COGSS``,
``ACCU`` inside ``DEFUZZIFY``, the norms ``DPROD EPROD HPROD NMIN DSUM ESUM HSUM NMAX``,
``LOCK : PREVIOUS | RANGE``, ``ENABLED : TRUE | FALSE`` and its lower-case rule text with hedges
(``very somewhat extremely seldom any``).

Semantics with no options follow the IEC 61131-7 text:

* ``COG`` is the continuous centre of gravity
  :math:`U = \\int_{min}^{max} u\\,\\mu(u)\\,du \\big/ \\int_{min}^{max} \\mu(u)\\,du` over the
  ``RANGE``, ``COA`` the point splitting that area in halves, ``LM``/``RM`` the left/right-most
  maximum. The IR samples integrals, so a ``.fcl`` gets the midpoint rule with
  :data:`FCL_RESOLUTION` panels (``grid="midpoint"``), whose error on the piecewise-linear sets
  of FCL is of order ``1e-8`` of the range — an approximation of the standard's integral, not
  fuzzylite's 100/1000 points. ``fuzzydsl.load(path, resolution=, grid=)`` replaces it, and a
  file written by :mod:`fuzzydsl.interop._fcl_writer` carries its own integration in a vendor
  ``OPTION`` block (``FUZZYDSL_RESOLUTION out := 200; FUZZYDSL_GRID out := MIDPOINT;``),
  the standard's place for manufacturer-specific parameters.
* ``COGS`` (singletons) is ``weighted_average`` over the accumulated degree of each term
  (``ACCU``); ``COG`` over singleton terms is read as ``COGS`` (the standard's COG for
  singletons).
* ``DEFAULT`` is the output when no rule is active; ``NC`` ("no change") keeps the previous
  output (``lock_previous``). Without ``DEFAULT`` the output is NaN (our choice: no value).
* AND and OR are used pair-wise: a block that names only one gets the De Morgan dual of it.
* ``ACCU`` defaults to ``MAX`` and ``ACT`` to ``MIN`` where an integral method needs them and
  the file gives none (the standard's basic level; our choice where it is silent).
* ``NSUM`` is read as fuzzylite's ``normalized_sum`` (what fuzzylite writes for it).
* Without ``RANGE`` the range spans the terms' points and singletons.

What is outside both dialects (``VAR`` blocks, singletons placed at variables, unknown
keywords or vendor options) raises :class:`~fuzzydsl.errors.FzError` naming the line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from fuzzydsl.errors import FzError, Span, warn
from fuzzydsl.interop._fcl_syntax import (
    DUAL_NORMS,
    Statement,
    Tok,
    parse_rule,
    resolve_not,
    statements,
)
from fuzzydsl.interop._fcl_terms import extent, fix_linear, number, split, term
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import (
    DEFUZZIFIERS,
    GRIDS,
    INTEGRAL_DEFUZZIFIERS,
    SNORMS,
    TNORMS,
    canonical,
    is_identifier,
)

__all__ = ["loads", "dumps", "FCL_RESOLUTION", "FCL_GRID", "FCL_TNORMS", "FCL_SNORMS",
           "FCL_METHODS"]

FCL_RESOLUTION = 10_000
FCL_GRID = "midpoint"

FCL_TNORMS: dict[str, str] = {
    "MIN": "minimum", "PROD": "algebraic_product", "BDIF": "bounded_difference",
    "DPROD": "drastic_product", "EPROD": "einstein_product", "HPROD": "hamacher_product",
    "NMIN": "nilpotent_minimum",
}
FCL_SNORMS: dict[str, str] = {
    "MAX": "maximum", "ASUM": "algebraic_sum", "BSUM": "bounded_sum", "NSUM": "normalized_sum",
    "DSUM": "drastic_sum", "ESUM": "einstein_sum", "HSUM": "hamacher_sum",
    "NMAX": "nilpotent_maximum",
}
FCL_METHODS: dict[str, str] = {
    "COG": "centroid", "COA": "bisector", "LM": "smallest_of_maximum",
    "RM": "largest_of_maximum", "MM": "mean_of_maximum", "COGS": "weighted_average",
    "COGSS": "weighted_sum",
}
_TYPES = ("REAL", "LREAL", "INT", "DINT", "SINT", "LINT")


def dumps(system: ir.System) -> str:
    """The system as FCL text (see :mod:`fuzzydsl.interop._fcl_writer`)."""
    from fuzzydsl.interop._fcl_writer import dumps as _dumps

    return _dumps(system)


@dataclass
class _Var:
    name: str
    output: bool
    span: Span
    range: tuple[float, float] | None = None
    terms: list[ir.Term] = field(default_factory=list)
    method: str | None = None
    method_span: Span | None = None
    accu: str | None = None
    default: float = math.nan
    lock_previous: bool = False
    lock_range: bool = False
    enabled: bool = True
    seen: bool = False


def loads(text: str, filename: str = "<string>", *, resolution: int | None = None,
          grid: str | None = None) -> ir.System:
    """Parse FCL text into a validated :class:`fuzzydsl.ir.System`; ``resolution``/``grid``
    replace the integration (default :data:`FCL_RESOLUTION`, :data:`FCL_GRID`)."""
    from fuzzydsl.interop import validated, with_integration

    system = _Reader(filename, text).read(statements(text, filename))
    return validated(with_integration(system, resolution, grid))


def read(path: str | Path, resolution: int | None = None, grid: str | None = None) -> ir.System:
    """Read a ``.fcl`` file (see :func:`loads`)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as err:
        raise FzError(f"cannot read file: {err.strerror or err}", Span(str(path))) from None
    return loads(text, str(path), resolution=resolution, grid=grid)


class _Reader:
    def __init__(self, file: str, source: str) -> None:
        self.file = file
        self.source = source
        self.vars: dict[str, _Var] = {}
        self.order: list[str] = []
        self.blocks: list[ir.RuleBlock] = []
        self.block_accu: dict[str, tuple[str, Span]] = {}
        self.options: dict[tuple[str, str], tuple[str, Span]] = {}
        self.name = ""
        self.span = Span(file, 1, 1)

    def read(self, stmts: list[Statement]) -> ir.System:
        i = 0
        if not stmts or stmts[0].keyword != "FUNCTION_BLOCK":
            raise FzError("expected FUNCTION_BLOCK", stmts[0].span() if stmts else self.span)
        head = stmts[0]
        self.span = head.span()
        if len(head.tokens) > 2:
            raise FzError("expected 'FUNCTION_BLOCK name'", head.span(head.tokens[2]))
        if len(head.tokens) == 2:
            self.name = head.tokens[1].text
        i = 1
        while i < len(stmts):
            st = stmts[i]
            kw = st.keyword
            if kw == "END_FUNCTION_BLOCK":
                if i + 1 < len(stmts):
                    raise FzError("one FUNCTION_BLOCK per file is supported",
                                  stmts[i + 1].span())
                return self._system()
            end = {"VAR_INPUT": "END_VAR", "VAR_OUTPUT": "END_VAR", "FUZZIFY": "END_FUZZIFY",
                   "DEFUZZIFY": "END_DEFUZZIFY", "RULEBLOCK": "END_RULEBLOCK",
                   "OPTION": "END_OPTION"}.get(kw)
            if end is None:
                raise FzError(f"unexpected '{st.tokens[0].text}' outside a block", st.span(),
                              hint="blocks: VAR_INPUT VAR_OUTPUT FUZZIFY DEFUZZIFY RULEBLOCK")
            j = i + 1
            while j < len(stmts) and stmts[j].keyword != end:
                if stmts[j].keyword in ("FUZZIFY", "DEFUZZIFY", "RULEBLOCK", "VAR_INPUT",
                                        "VAR_OUTPUT", "END_FUNCTION_BLOCK"):
                    raise FzError(f"expected {end} before '{stmts[j].tokens[0].text}'",
                                  stmts[j].span())
                j += 1
            if j == len(stmts):
                raise FzError(f"{kw} without {end}", st.span())
            if len(stmts[j].tokens) > 1:
                raise FzError(f"unexpected '{stmts[j].tokens[1].text}' after {end}",
                              stmts[j].span(stmts[j].tokens[1]))
            getattr(self, "_" + kw.lower())(st, stmts[i + 1:j])
            i = j + 1
        raise FzError("FUNCTION_BLOCK without END_FUNCTION_BLOCK", head.span())

    # ------------------------------------------------------------ blocks

    def _declare(self, head: Statement, body: list[Statement], output: bool) -> None:
        if len(head.tokens) > 1:
            raise FzError("unexpected text after the VAR keyword", head.span(head.tokens[1]))
        for st in body:
            t = st.tokens
            if len(t) < 3 or t[0].kind != "name" or t[1].text != ":" or \
                    t[2].upper not in _TYPES or (len(t) > 3 and t[3].text != ":="):
                raise FzError("expected 'name : REAL;'", st.span())
            if t[0].text in self.vars:
                raise FzError(f"variable '{t[0].text}' declared twice", st.span())
            self.vars[t[0].text] = _Var(t[0].text, output, st.span())
            self.order.append(t[0].text)

    def _var_input(self, head: Statement, body: list[Statement]) -> None:
        self._declare(head, body, output=False)

    def _var_output(self, head: Statement, body: list[Statement]) -> None:
        self._declare(head, body, output=True)

    def _var_block(self, head: Statement, output: bool) -> _Var:
        kw = "DEFUZZIFY" if output else "FUZZIFY"
        if len(head.tokens) != 2:
            raise FzError(f"expected '{kw} variable'", head.span())
        name = head.tokens[1].text
        var = self.vars.get(name)
        if var is None or var.output != output:
            raise FzError(f"'{name}' is not declared in {'VAR_OUTPUT' if output else 'VAR_INPUT'}",
                          head.span(head.tokens[1]))
        if var.seen:
            raise FzError(f"second {kw} block for '{name}'", head.span())
        var.seen = True
        var.span = head.span(head.tokens[1])
        return var

    def _fuzzify(self, head: Statement, body: list[Statement]) -> None:
        var = self._var_block(head, output=False)
        for st in body:
            if not self._common(var, st):
                raise FzError(f"unexpected '{st.tokens[0].text}' in FUZZIFY", st.span(),
                              hint="FUZZIFY holds RANGE and TERM statements")

    def _defuzzify(self, head: Statement, body: list[Statement]) -> None:
        var = self._var_block(head, output=True)
        for st in body:
            if self._common(var, st):
                continue
            kw = st.keyword
            if kw not in ("METHOD", "ACCU", "DEFAULT", "LOCK"):
                raise FzError(f"unexpected '{st.tokens[0].text}' in DEFUZZIFY", st.span(),
                              hint="DEFUZZIFY holds RANGE, TERM, METHOD, ACCU and DEFAULT")
            value = self._after(st, ":=" if kw == "DEFAULT" else ":")
            if kw == "METHOD":
                var.method = self._method(st, value)
                var.method_span = st.span()
            elif kw == "ACCU":
                var.accu = self._norm(st, value, FCL_SNORMS, SNORMS, "ACCU")
            elif kw == "DEFAULT":
                self._default(var, st, value)
            elif kw == "LOCK":
                words = [t.upper for t in value if t.text != "|"]
                if not words or any(w not in ("PREVIOUS", "RANGE") for w in words):
                    raise FzError("expected 'LOCK : PREVIOUS | RANGE'", st.span())
                var.lock_previous = var.lock_previous or "PREVIOUS" in words
                var.lock_range = "RANGE" in words

    def _common(self, var: _Var, st: Statement) -> bool:
        kw = st.keyword
        if kw == "TERM":
            term = self._term(var, st)
            for i, t in enumerate(var.terms):
                if t.name == term.name:
                    # fuzzylite keeps both; its rules reach the last one, so the earlier is
                    # renamed (as the FLL reader does)
                    taken = {x.name for x in var.terms} | {term.name}
                    k = 1
                    while f"{t.name}_{k}" in taken:
                        k += 1
                    var.terms[i] = replace(t, name=f"{t.name}_{k}")
                    warn(f"term '{term.name}' defined again in '{var.name}': the earlier one is "
                         f"imported as '{t.name}_{k}' (rules name the last, as in fuzzylite)",
                         st.span())
            var.terms.append(term)
        elif kw == "RANGE":
            value = self._after(st, ":=")
            inner = value[1:-1] if value and value[0].text == "(" and value[-1].text == ")" \
                else None
            parts = split(inner, "..") if inner is not None else None
            if parts is None:
                raise FzError("expected 'RANGE := (min .. max)'", st.span())
            lo, hi = number(st, parts[0], "RANGE"), number(st, parts[1], "RANGE")
            if not lo <= hi:
                raise FzError(f"RANGE minimum {lo} is above its maximum {hi}", st.span())
            var.range = (lo, hi)
        elif kw == "ENABLED":
            value = self._after(st, ":")
            if len(value) != 1 or value[0].upper not in ("TRUE", "FALSE"):
                raise FzError("expected 'ENABLED : TRUE' or 'FALSE'", st.span())
            var.enabled = value[0].upper == "TRUE"
        else:
            return False
        return True

    def _ruleblock(self, head: Statement, body: list[Statement]) -> None:
        if len(head.tokens) > 2:
            raise FzError("expected 'RULEBLOCK name'", head.span(head.tokens[2]))
        name = head.tokens[1].text if len(head.tokens) == 2 else ""
        conj = disj = imp = None
        given: set[str] = set()
        accu: str | None = None
        enabled = True
        raw_rules: list[tuple[Statement, object, tuple[ir.Proposition, ...], float]] = []
        for st in body:
            kw = st.keyword
            if kw == "RULE":
                toks = st.tokens
                colon = next((k for k, t in enumerate(toks) if t.text == ":"), None)
                if colon is None or colon > 2:
                    raise FzError("expected 'RULE n : IF ...'", st.span())
                cond, concl, weight = parse_rule(toks[colon + 1:], self.file)
                raw_rules.append((st, cond, concl, weight))
            elif kw in ("AND", "ACT"):
                given.add(kw)
                norm = self._norm(st, self._after(st, ":"), FCL_TNORMS, TNORMS, kw)
                if kw == "AND":
                    conj = norm
                else:
                    imp = norm
            elif kw == "OR":
                given.add(kw)
                disj = self._norm(st, self._after(st, ":"), FCL_SNORMS, SNORMS, kw)
            elif kw == "ACCU":
                accu = self._norm(st, self._after(st, ":"), FCL_SNORMS, SNORMS, kw)
                accu_span = st.span()
            elif kw == "ENABLED":
                value = self._after(st, ":")
                if len(value) != 1 or value[0].upper not in ("TRUE", "FALSE"):
                    raise FzError("expected 'ENABLED : TRUE' or 'FALSE'", st.span())
                enabled = value[0].upper == "TRUE"
            else:
                raise FzError(f"unexpected '{st.tokens[0].text}' in RULEBLOCK", st.span(),
                              hint="RULEBLOCK holds AND, OR, ACT, ACCU and RULE statements")
        # IEC 61131-7 uses AND and OR pair-wise (De Morgan duals)
        duals = {v: k for k, v in DUAL_NORMS.items()}
        if conj is not None and "OR" not in given:
            disj = DUAL_NORMS.get(conj)
        elif disj is not None and "AND" not in given:
            conj = duals.get(disj)
        rules = []
        for st, cond, concl, weight in raw_rules:
            rules.append(ir.Rule(resolve_not(cond, conj, disj), concl, weight, True, st.span()))
            if accu is not None:
                for p in concl:
                    prev = self.block_accu.get(p.variable)
                    if prev is not None and prev[0] != accu:
                        raise FzError(f"ACCU for '{p.variable}' is {prev[0]} in one block and "
                                      f"{accu} in another", accu_span)
                    self.block_accu[p.variable] = (accu, accu_span)
        self.blocks.append(ir.RuleBlock(name, tuple(rules), conj, disj, imp,
                                        ir.Activation("general"), enabled, span=head.span()))

    def _option(self, head: Statement, body: list[Statement]) -> None:
        for st in body:
            t = st.tokens
            kw = st.keyword
            if kw not in ("FUZZYDSL_RESOLUTION", "FUZZYDSL_GRID") or len(t) != 4 or \
                    t[2].text != ":=":
                raise FzError(f"unsupported OPTION '{' '.join(x.text for x in t)}'", st.span(),
                              hint="fuzzydsl reads FUZZYDSL_RESOLUTION out := N; and "
                                   "FUZZYDSL_GRID out := MIDPOINT | LINSPACE;")
            self.options[(kw, t[1].text)] = (t[3].text, st.span(t[3]))

    # ------------------------------------------------------------ pieces

    def _after(self, st: Statement, sep: str) -> list[Tok]:
        if len(st.tokens) < 2 or st.tokens[1].text != sep:
            raise FzError(f"expected '{st.tokens[0].text} {sep} ...'", st.span())
        return st.tokens[2:]

    def _norm(self, st: Statement, value: list[Tok], table: dict[str, str],
              choices: tuple[str, ...], what: str) -> str | None:
        if len(value) != 1:
            raise FzError(f"expected '{what} : NAME'", st.span())
        word = value[0].text
        if word.upper() == "NONE":
            return None
        found = table.get(word.upper()) or canonical(word, choices)
        if found is None:
            raise FzError(f"unknown {what} operator '{word}'", st.span(value[0]),
                          hint="one of: " + ", ".join(table))
        return found

    def _method(self, st: Statement, value: list[Tok]) -> str | None:
        if len(value) != 1:
            raise FzError("expected 'METHOD : NAME'", st.span())
        word = value[0].text
        if word.upper() == "NONE":
            return None
        found = FCL_METHODS.get(word.upper()) or canonical(word, DEFUZZIFIERS)
        if found is None:
            raise FzError(f"unknown defuzzification method '{word}'", st.span(value[0]),
                          hint="one of: " + ", ".join(FCL_METHODS))
        return found

    def _default(self, var: _Var, st: Statement, value: list[Tok]) -> None:
        parts = [value]
        if (halves := split(value, "|")) is not None:
            parts = [halves[0], halves[1]]
        for part in parts:
            if len(part) == 1 and part[0].upper == "NC":
                var.lock_previous = True
            else:
                var.default = number(st, part, "DEFAULT")

    def _term(self, var: _Var, st: Statement) -> ir.Term:
        return term(st, set(self.vars), self.source)

    # ------------------------------------------------------------ the system

    def _integration(self, var: _Var) -> tuple[int, str]:
        res, grid = FCL_RESOLUTION, FCL_GRID
        if (opt := self.options.get(("FUZZYDSL_RESOLUTION", var.name))) is not None:
            text, span = opt
            if not text.isdigit() or int(text) < 1:
                raise FzError(f"FUZZYDSL_RESOLUTION must be a positive integer, got {text}",
                              span)
            res = int(text)
        if (opt := self.options.get(("FUZZYDSL_GRID", var.name))) is not None:
            text, span = opt
            if text.lower() not in GRIDS:
                raise FzError(f"unknown grid '{text}'", span, hint="MIDPOINT or LINSPACE")
            grid = text.lower()
        return res, grid

    def _system(self) -> ir.System:
        for (kw, name), (_, span) in self.options.items():
            if name not in self.vars or not self.vars[name].output:
                raise FzError(f"{kw} names '{name}', which is not an output", span)
        n_inputs = sum(not v.output for v in self.vars.values())
        inputs: list[ir.InputVariable] = []
        outputs: list[ir.OutputVariable] = []
        for name in self.order:
            var = self.vars[name]
            terms = tuple(fix_linear(t, n_inputs) for t in var.terms)
            lo, hi = var.range or extent(var.name, var.span, terms)
            if not var.output:
                inputs.append(ir.InputVariable(name, lo, hi, terms, enabled=var.enabled,
                                               span=var.span))
                continue
            outputs.append(self._output(var, terms, lo, hi))
        blocks = tuple(self._implied_act(b, outputs) for b in self.blocks)
        name = self.name or Path(self.file).stem
        if not is_identifier(name):
            raise FzError(f"function block name '{name}' is not an identifier", self.span)
        return ir.System(name, tuple(inputs), tuple(outputs), blocks, None, span=self.span)

    @staticmethod
    def _implied_act(block: ir.RuleBlock, outputs: list[ir.OutputVariable]) -> ir.RuleBlock:
        """A block without ``ACT`` that concludes on an integral output activates with MIN."""
        integral = {o.name for o in outputs
                    if o.defuzzifier is not None and o.defuzzifier.kind in INTEGRAL_DEFUZZIFIERS}
        concludes = {p.variable for r in block.items if isinstance(r, ir.Rule)
                     for p in r.consequents}
        if block.implication is None and concludes & integral:
            return replace(block, implication="minimum")
        return block

    def _output(self, var: _Var, terms: tuple[ir.Term, ...], lo: float,
                hi: float) -> ir.OutputVariable:
        method = var.method
        singletons = bool(terms) and all(t.kind in ("constant", "linear", "function")
                                         for t in terms)
        if method == "centroid" and singletons:
            method = "weighted_average"
        accu = var.accu
        if (blk := self.block_accu.get(var.name)) is not None:
            if accu is not None and accu != blk[0]:
                raise FzError(f"ACCU for '{var.name}' is {accu} in DEFUZZIFY and {blk[0]} in "
                              "its RULEBLOCK", blk[1])
            accu = blk[0]
        defuzzifier = None
        if method in INTEGRAL_DEFUZZIFIERS:
            res, grid = self._integration(var)
            defuzzifier = ir.Defuzzifier(method, res, grid, span=var.method_span)
            if accu is None:
                accu = "maximum"
        elif method is not None:
            defuzzifier = ir.Defuzzifier(method, span=var.method_span)
        return ir.OutputVariable(
            var.name, lo, hi, terms, defuzzifier, accu, var.default,
            lock_previous=var.lock_previous, lock_range=var.lock_range, enabled=var.enabled,
            span=var.span,
        )
