"""Prepare the view of a system that the C templates render.

The evaluation is specialised, not interpreted: every rule becomes straight-line code, terms
are calls of small ``static inline`` helpers with literal parameters (the compiler folds them),
and each integral output is one loop over its grid that computes the aggregated, implied
membership and the defuzzifier's sums in the same pass.

The semantics are those of :mod:`fuzzydsl.semantics.reference` (fuzzylite 8), step by step:
inputs (clamped with ``lock_range``), rule blocks in order (activation methods, cumulative
consequent hedges, triggered degrees mapped NaN -> 0, -inf -> 0, +inf -> 1), outputs in order
(integral on the grid, weighted over term groups in order of first activation), then
``lock_previous``, ``default``, ``lock_range``. The previous outputs are the only state.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fuzzydsl.backends.c.cexpr import Exprs
from fuzzydsl.backends.c.exact import EXACT_INDEX, exact_index_type
from fuzzydsl.backends.c.literals import Real
from fuzzydsl.backends.c.naming import Names, c_prefix, check_identifier, unique_macro_parts
from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir
from fuzzydsl.passes.tables import block_rules
from fuzzydsl.semantics import activation as act
from fuzzydsl.semantics.exact import GL2, MAX_TOL
from fuzzydsl.semantics.hedges import apply_hedges, without_double_negations
from fuzzydsl.semantics.kinds import is_integral

FORMAT_VERSION = 1


@dataclass
class _Group:
    """An output's aggregated degree of one term so far (fuzzylite's grouped terms).

    ``value`` is the C local holding it (None: never activated); ``flag`` the C ``int`` local
    saying whether it was (None: known at compile time, present iff ``value`` is set).
    """

    term: ir.Term
    value: str | None = None
    flag: str | None = None
    mutable: bool = False


@dataclass
class _Slot:
    """One activation of an integral output: term, degree local, trigger flag (None: always)."""

    term: ir.Term
    degree: str
    implication: str | None
    flag: str | None


@dataclass
class _Out:
    var: ir.OutputVariable
    index: int
    slots: list[_Slot] = field(default_factory=list)
    groups: dict[str, _Group] = field(default_factory=dict)
    track_groups: bool = False
    triggered_flags: list[str] = field(default_factory=list)
    triggered_static: bool = False


class _Emitter:
    def __init__(self, system: ir.System, real: Real, names: Names, tables: str,
                 rule_tables: str = "auto") -> None:
        self.s = system
        self.tables = tables
        self.rule_tables = rule_tables
        self.index_tables: list[dict[str, Any]] = []  # see backends/c/rule_tables.py
        self.real = real
        self.names = names
        self.x = Exprs(real, names.helper)
        self.L = self.x.lit
        self.R = names.real
        self.n = 0
        self.lines: list[str] = []
        self.ind = 1
        self.used_inputs: set[int] = set()
        self.memberships: dict[tuple[int, str], str] = {}
        self.membership_lines: list[str] = []
        self.needs_state = False
        self.computed_outputs: set[int] = set()
        self.outs = {o.name: _Out(o, j) for j, o in enumerate(system.outputs)}
        referenced = set()
        for b in system.blocks:
            for r in block_rules(b):
                referenced |= _output_props(r.antecedent, set(self.outs))
        for o in self.outs.values():
            o.track_groups = o.var.name in referenced or not is_integral(o.var)

    # ------------------------------------------------------------ plumbing

    def tmp(self, stem: str) -> str:
        self.n += 1
        return f"{stem}{self.n}"

    def emit(self, line: str) -> None:
        self.lines.append("    " * self.ind + line)

    def const(self, stem: str, expr: str) -> str:
        v = self.tmp(stem)
        self.emit(f"const {self.R} {v} = {expr};")
        return v

    def hedge_chain(self, hedges: tuple[str, ...]) -> tuple[str, ...]:
        """The hedges this header computes: float drops "not not" (the identity), whose
        1 - (1 - y) is 0 in binary32 for y below 3e-8 (a weighted average of NaN where NumPy
        has a number); double keeps the reference's rounding."""
        return without_double_negations(hedges) if self.real.is_float else hedges

    def input_local(self, i: int) -> str:
        self.used_inputs.add(i)
        return f"x{i}"

    def env(self, point: str | None) -> dict[str, str]:
        """C locals for the names a formula may use, at this point of the evaluation."""
        env: dict[str, str] = {}
        for i, v in enumerate(self.s.inputs):
            env[v.name] = f"@in{i}"
        for j, o in enumerate(self.s.outputs):
            env[o.name] = f"@out{j}"
        if point is not None:
            env["x"] = point
        return env

    def resolve_env(self, text: str) -> str:
        """Replace the ``@inI``/``@outJ`` placeholders of :meth:`env` by the locals they mean."""
        import re

        def sub(m: re.Match[str]) -> str:
            kind, k = m.group(1), int(m.group(2))
            if kind == "in":
                return self.input_local(k)
            if k in self.computed_outputs:
                return f"o{k}"
            self.needs_state = True
            return f"st->prev[{k}]"

        return re.sub(r"@(in|out)(\d+)", sub, text)

    # ------------------------------------------------------------ terms

    def term_value(self, term: ir.Term, at: str, where: Any = None) -> str:
        """Membership expression of ``term`` at local ``at`` (shapes, constant, linear,
        function)."""
        k = term.kind
        if k == "constant":
            return self.L(term.params[0])
        if k == "linear":
            return self.x.linear(term, [self.input_local(i) for i in range(len(self.s.inputs))])
        if k == "function":
            if term.expr is None:
                raise FzError(f"function term '{term.name}' has no formula", term.span)
            return self.resolve_env(self.x.formula(term.expr, self.env(at), term))
        return self.x.shape(term, at)

    def input_membership(self, i: int, term: ir.Term) -> str:
        key = (i, term.name)
        if key not in self.memberships:
            saved, self.lines = self.lines, []
            saved_ind, self.ind = self.ind, 1
            expr = self.term_value(term, self.input_local(i))
            v = f"m{i}_{len(self.memberships)}"
            self.membership_lines.append(f"    const {self.R} {v} = {expr};")
            self.lines, self.ind = saved, saved_ind
            self.memberships[key] = v
        return self.memberships[key]

    # ------------------------------------------------------------ antecedents

    def degree(self, node: ir.Antecedent, block: ir.RuleBlock) -> str:
        if isinstance(node, ir.Proposition):
            var = _variable(self.s, node.variable, node)
            if not var.enabled:
                return self.L(0.0)
            if node.hedges and node.hedges[-1] == "any":
                return self.L(float(apply_hedges(node.hedges, np.nan)))
            term = _term(var, node.term, node)
            if isinstance(var, ir.InputVariable):
                y = self.input_membership(self.s.inputs.index(var), term)
            else:
                g = self.outs[var.name].groups.get(term.name)
                if g is None or g.value is None:
                    y = self.L(0.0)
                elif g.flag is None:
                    y = g.value
                else:
                    y = self.const("t", f"({g.flag} ? {g.value} : {self.L(0.0)})")
            for hedge in reversed(self.hedge_chain(node.hedges)):
                y = self.const("t", self.x.hedge(hedge, y))
            return y
        if isinstance(node, ir.And):
            if block.conjunction is None:
                raise FzError("rule uses 'and' but the block has no conjunction", node.span)
            a, b = self.degree(node.left, block), self.degree(node.right, block)
            return self.const("t", self.x.tnorm(block.conjunction, a, b))
        if block.disjunction is None:
            raise FzError("rule uses 'or' but the block has no disjunction", node.span)
        a, b = self.degree(node.left, block), self.degree(node.right, block)
        return self.const("t", self.x.snorm(block.disjunction, a, b))

    def rule_degree(self, rule: ir.Rule, block: ir.RuleBlock) -> str:
        self.emit(f"/* {_c_comment(_rule_text(rule))} */")
        y = self.degree(rule.antecedent, block)
        if float(rule.weight) == 1.0:
            return y  # 1 * y == y exactly, NaN included
        return self.const("d", f"{self.L(rule.weight)} * {y}")

    # ------------------------------------------------------------ triggering

    def effective(self, rule: ir.Rule) -> bool:
        """Whether triggering the rule changes anything (enabled, with an enabled output)."""
        return rule.enabled and any(
            _variable(self.s, c.variable, c).enabled for c in rule.consequents
        )

    def declare_mutables(self, rules: list[ir.Rule], block: ir.RuleBlock) -> dict[int, list]:
        """Before a block whose triggers are conditional: mutable locals for every group and
        slot its rules may touch. Returns, per rule index, its (output, term, slot) targets."""
        plan: dict[int, list] = {}
        for ri, rule in enumerate(rules):
            if not self.effective(rule):
                continue
            targets = []
            for c in rule.consequents:
                o = self.outs[c.variable]
                if not o.var.enabled:
                    targets.append(None)
                    continue
                term = _term(o.var, c.term, c)
                slot = None
                if is_integral(o.var):
                    a, f = self.tmp("a"), self.tmp("f")
                    self.emit(f"{self.R} {a} = {self.L(0.0)};")
                    self.emit(f"int {f} = 0;")
                    slot = _Slot(term, a, block.implication, f)
                    o.slots.append(slot)
                if o.track_groups:
                    g = o.groups.setdefault(term.name, _Group(term))
                    if not g.mutable:
                        v, f = self.tmp("g"), self.tmp("h")
                        init = g.value if g.value is not None else self.L(0.0)
                        flag = g.flag if g.flag is not None else ("1" if g.value else "0")
                        self.emit(f"{self.R} {v} = {init};")
                        self.emit(f"int {f} = {flag};")
                        g.value, g.flag, g.mutable = v, f, True
                    o.triggered_flags.append(g.flag)
                targets.append((o, term, slot))
            plan[ri] = targets
        return plan

    def trigger(self, rule: ir.Rule, d: str, block: ir.RuleBlock,
                targets: list | None = None) -> None:
        """Append the rule's activations; ``targets`` (from :meth:`declare_mutables`) when the
        trigger is conditional, None when it always happens."""
        if not rule.enabled:
            return
        running = d
        for ci, c in enumerate(rule.consequents):
            o = self.outs[c.variable]
            if not o.var.enabled:
                continue
            for hedge in reversed(self.hedge_chain(c.hedges)):
                running = self.const("c", self.x.hedge(hedge, running))
            # one helper call per activation, not the comparisons inline (flash)
            deg = self.const("e", f"{self.x.h('fire')}({running})")
            term = _term(o.var, c.term, c)
            agg = o.var.aggregation or "unbounded_sum"
            if targets is None:
                if is_integral(o.var):
                    o.slots.append(_Slot(term, deg, block.implication, None))
                o.triggered_static = True
                if o.track_groups:
                    g = o.groups.setdefault(term.name, _Group(term))
                    if g.value is None:
                        new = deg
                    elif g.flag is None:
                        new = self.x.snorm(agg, g.value, deg)
                    else:
                        new = f"({g.flag} ? {self.x.snorm(agg, g.value, deg)} : {deg})"
                    if g.mutable:
                        self.emit(f"{g.value} = {new};")
                        self.emit(f"{g.flag} = 1;")
                    else:
                        g.value, g.flag = self.const("g", new), None
            else:
                _, _, slot = targets[ci]
                if slot is not None:
                    self.emit(f"{slot.degree} = {deg};")
                    self.emit(f"{slot.flag} = 1;")
                if o.track_groups:
                    g = o.groups[term.name]
                    self.emit(f"{g.value} = {g.flag} ? {self.x.snorm(agg, g.value, deg)} : {deg};")
                    self.emit(f"{g.flag} = 1;")

    # ------------------------------------------------------------ blocks

    def block(self, block: ir.RuleBlock) -> None:
        a = block.activation or ir.Activation()
        kind = a.kind
        self.emit(f"/* rule block {_c_comment(block.name or '(unnamed)')}: {kind} */")
        if kind == "general":
            from fuzzydsl.backends.c.rule_tables import emit_table_block

            if emit_table_block(self, block):
                return
        rules = list(block_rules(block))  # (after the table form, which needs none)
        if kind == "general":
            for rule in rules:
                if self.effective(rule):
                    self.trigger(rule, self.rule_degree(rule, block), block)
            return
        p = act.parameters(kind, a.params, a.comparison)
        plan = self.declare_mutables(rules, block)
        if kind in ("first", "last", "threshold"):
            order = range(len(rules) - 1, -1, -1) if kind == "last" else range(len(rules))
            counted = kind != "threshold"
            cnt = self.tmp("n") if counted else ""
            if counted:
                self.emit(f"int {cnt} = 0;")
            for ri in order:
                d = self.rule_degree(rules[ri], block)
                if kind == "threshold":
                    cond = f"{d} {p[0]} {self.L(p[1])}"
                else:
                    cond = f"{cnt} < {p[0]} && {d} > {self.L(0.0)} && {d} >= {self.L(p[1])}"
                self.emit(f"if ({cond}) {{")
                self.ind += 1
                if ri in plan:
                    self.trigger(rules[ri], d, block, plan[ri])
                if counted:
                    self.emit(f"++{cnt};")
                self.ind -= 1
                self.emit("}")
            if counted:
                self.emit(f"(void){cnt};")
            return
        degrees = [self.rule_degree(rule, block) for rule in rules]
        zero = self.L(0.0)
        if kind == "proportional":
            tot = self.tmp("s")
            self.emit(f"{self.R} {tot} = {zero};")
            for d in degrees:
                self.emit(f"if ({d} > {zero}) {{ {tot} += {d}; }}")
            for ri, d in enumerate(degrees):
                if ri in plan:
                    self.emit(f"if ({d} > {zero}) {{")
                    self.ind += 1
                    self.trigger(rules[ri], self.const("q", f"{d} / {tot}"), block, plan[ri])
                    self.ind -= 1
                    self.emit("}")
            return
        if kind in ("highest", "lowest"):
            (n,) = p
            if not rules:
                return
            better = ">" if kind == "highest" else "<"
            if n >= len(rules):
                chosen = [f"({d} > {zero})" for d in degrees]
            else:
                dv, tr, k, j, best = (self.tmp(s) for s in ("dv", "tr", "k", "j", "b"))
                self.emit(f"const {self.R} {dv}[{len(rules)}] = {{{', '.join(degrees)}}};")
                self.emit(f"int {tr}[{len(rules)}] = {{0}};")
                self.emit(f"int {k};")
                self.emit(f"for ({k} = 0; {k} < {n}; ++{k}) {{")
                self.emit(f"    int {best} = -1;")
                self.emit(f"    int {j};")
                self.emit(f"    for ({j} = 0; {j} < {len(rules)}; ++{j}) {{")
                self.emit(f"        if (!{tr}[{j}] && {dv}[{j}] > {zero} && "
                          f"({best} < 0 || {dv}[{j}] {better} {dv}[{best}])) {{")
                self.emit(f"            {best} = {j};")
                self.emit("        }")
                self.emit("    }")
                self.emit(f"    if ({best} < 0) {{")
                self.emit("        break;")
                self.emit("    }")
                self.emit(f"    {tr}[{best}] = 1;")
                self.emit("}")
                chosen = [f"{tr}[{ri}]" for ri in range(len(rules))]
            for ri, d in enumerate(degrees):
                if ri in plan:
                    self.emit(f"if ({chosen[ri]}) {{")
                    self.ind += 1
                    self.trigger(rules[ri], d, block, plan[ri])
                    self.ind -= 1
                    self.emit("}")
            return
        raise FzError(f"unknown activation method {kind!r}", a.span)

    # ------------------------------------------------------------ outputs

    def output(self, o: _Out) -> None:
        var, j = o.var, o.index
        self.emit(f"/* output {j}: {var.name} */")
        v = f"o{j}"
        if not var.enabled:
            self.emit(f"const {self.R} {v} = {self.L(math.nan)};")
            self.computed_outputs.add(j)
            return
        dfz = var.defuzzifier
        if dfz is None:
            raise FzError(f"output '{var.name}' has no defuzzifier", var.span)
        self.emit(f"{self.R} {v};")
        if is_integral(var):
            self.integral(o, v)
        else:
            self.weighted(o, v)
        if var.lock_previous:
            self.needs_state = True
            self.emit(f"if (isnan({v})) {{ {v} = st->prev[{j}]; }}")
        if not math.isnan(var.default):
            self.emit(f"if (isnan({v})) {{ {v} = {self.L(var.default)}; }}")
        if var.lock_range:
            lo, hi = self.L(var.minimum), self.L(var.maximum)
            self.emit(f"{v} = {self.x.h('clip')}({v}, {lo}, {hi});")
        self.computed_outputs.add(j)

    def integral(self, o: _Out, v: str) -> None:
        from fuzzydsl.backends.c.integral import emit_integral

        emit_integral(self, o, v)

    def weighted(self, o: _Out, v: str) -> None:
        from fuzzydsl.backends.c.weighted import emit_weighted

        emit_weighted(self, o, v)


def _output_props(node: ir.Antecedent, outputs: set[str]) -> set[str]:
    if isinstance(node, ir.Proposition):
        return {node.variable} if node.variable in outputs else set()
    return _output_props(node.left, outputs) | _output_props(node.right, outputs)


def _variable(s: ir.System, name: str, where: Any) -> ir.InputVariable | ir.OutputVariable:
    try:
        return s.variable(name)
    except KeyError:
        raise FzError(f"unknown variable '{name}'", getattr(where, "span", None)) from None


def _term(var: ir.InputVariable | ir.OutputVariable, name: str | None, where: Any) -> ir.Term:
    for t in var.terms:
        if t.name == name:
            return t
    raise FzError(f"variable '{var.name}' has no term '{name}'", getattr(where, "span", None))


def _prop_text(p: ir.Proposition) -> str:
    return " ".join((p.variable, "is", *p.hedges, *([p.term] if p.term else [])))


def _ante_text(node: ir.Antecedent, top: bool = True) -> str:
    if isinstance(node, ir.Proposition):
        return _prop_text(node)
    op = "and" if isinstance(node, ir.And) else "or"
    text = f"{_ante_text(node.left, False)} {op} {_ante_text(node.right, False)}"
    return text if top else f"({text})"


def _rule_text(rule: ir.Rule) -> str:
    """The rule as one line of ``.fz`` (for a comment in the generated code)."""
    text = f"if {_ante_text(rule.antecedent)} then "
    text += " and ".join(_prop_text(c) for c in rule.consequents)
    if float(rule.weight) != 1.0:
        text += f" with {rule.weight!r}"
    return text + ("" if rule.enabled else " (disabled)")


def _c_comment(text: str) -> str:
    """Text safe inside a C block comment (names are identifiers, but be strict anyway)."""
    return "".join(c if (c.isascii() and (c.isalnum() or c in "_ ().-+e")) else "_"
                   for c in text)


#: helpers that call each libm function (the generated body calls them through these)
_LIBM_HELPERS: dict[str, tuple[str, ...]] = {
    "exp": ("gaussian", "gaussian_product", "logistic", "sigmoid", "sigmoid_difference",
            "spike"),
    "sqrt": ("semi_ellipse", "arc", "qroots"),
    "cos": ("cosine",),
    "pow": ("bell",),
    "fabs": ("bell", "sigmoid_difference", "spike", "arc", "exact_maxima"),
    "fmod": ("mod",),
    "nearbyint": ("round",),
}


def _share_equal(body: list[str], real: str) -> list[str]:
    """Common subexpressions: a top-level ``const`` local whose initialiser is the text of an
    earlier top-level one becomes that one (the same rule prefix in several rules, the same
    degree mapped for several consequents). Top-level definitions dominate all that follows,
    and the initialisers are pure, so values do not change."""
    decl = re.compile(r"^    const " + re.escape(real) + r" ([A-Za-z_][A-Za-z_0-9]*) = (.*);$")
    seen: dict[str, str] = {}
    alias: dict[str, str] = {}
    out: list[str] = []
    tok = re.compile(r"[A-Za-z_][A-Za-z_0-9]*")
    assigned = re.compile(r"([A-Za-z_][A-Za-z_0-9]*)(?:\[[^\]]*\])?\s*[-+*/]?=(?!=)")
    bumped = re.compile(r"(?:\+\+|--)([A-Za-z_][A-Za-z_0-9]*)")
    for line in body:
        if alias:
            line = tok.sub(lambda m: alias.get(m.group(0), m.group(0)), line)
        m = decl.match(line)
        if m:
            name, expr = m.group(1), m.group(2)
            if expr in seen:
                alias[name] = seen[expr]
                continue
            seen[expr] = name
        else:  # an assignment invalidates every initialiser that reads what it assigns
            hit = set(assigned.findall(line)) | set(bumped.findall(line))
            if hit:
                seen = {e: n for e, n in seen.items() if not hit & set(tok.findall(e))}
        out.append(line)
    return out


def _drop_unused(body: list[str], members: list[str], real: str
                 ) -> tuple[list[str], list[str]]:
    """Leave out ``const`` locals nothing reads (a grid point whose terms are all tabulated,
    a degree whose rule's consequent is disabled...): they would fail ``-Wunused-variable``.
    The initialisers are side-effect free, so this changes no value."""
    import re

    decl = re.compile(r"^\s*const " + re.escape(real) + r" ([A-Za-z_][A-Za-z_0-9]*)(\[\d+\])? = ")
    lines = [("m", x) for x in members] + [("b", x) for x in body]
    while True:
        text = "\n".join(x for _, x in lines)
        counts: dict[str, int] = {}
        for tok in re.findall(r"[A-Za-z_][A-Za-z_0-9]*", text):
            counts[tok] = counts.get(tok, 0) + 1
        keep = []
        for where, x in lines:
            m = decl.match(x)
            if m and counts.get(m.group(1), 0) == 1 and x.rstrip().endswith(";"):
                continue
            keep.append((where, x))
        if len(keep) == len(lines):
            break
        lines = keep
    return [x for w, x in lines if w == "b"], [x for w, x in lines if w == "m"]


def _float_ill_lines(system: ir.System) -> list[str]:
    """The header's list of outputs float cannot hold to 1e-5 of the range, wrapped for a
    comment (names are C identifiers, reasons our own text: nothing can close the comment)."""
    import textwrap

    from fuzzydsl.semantics.conditioning import float_ill_conditioned

    lines: list[str] = []
    for name, why in float_ill_conditioned(system).items():
        lines += textwrap.wrap(f"{name}: {why}.", width=92, initial_indent="  ",
                               subsequent_indent="    ")
    return lines


def prepare(system: ir.System, real: str = "double", prefix: str | None = None,
            tables: str = "auto", rule_tables: str = "auto") -> dict[str, Any]:
    """The template view of ``system`` for C type ``real`` and name ``prefix``; ``tables``
    (``auto``/``always``/``never``) says which output terms are precomputed on their grid
    (see :mod:`fuzzydsl.backends.c.integral`), ``rule_tables`` which rule blocks are index
    tables and a loop (:mod:`fuzzydsl.backends.c.rule_tables`)."""
    from fuzzydsl.backends.c.integral import TABLE_MODES
    from fuzzydsl.backends.c.rule_tables import check_mode

    if tables not in TABLE_MODES:
        raise FzError(f"unknown tables mode {tables!r}", hint="auto, always or never")
    check_mode(rule_tables)
    pfx = c_prefix(system.name, prefix, system.span)
    names = Names(pfx)
    r = Real(real, names.real)
    for v in (*system.inputs, *system.outputs):
        check_identifier(v.name, "variable name", v.span)
    em = _Emitter(system, r, names, tables, rule_tables)
    for b in system.blocks:
        if b.enabled:
            em.block(b)
    for o in em.outs.values():
        em.output(o)
    inputs_decl = []
    for i, v in enumerate(system.inputs):
        if i not in em.used_inputs:
            continue
        if v.lock_range:
            e = f"{em.x.h('clip')}(in[{i}], {r.lit(v.minimum)}, {r.lit(v.maximum)})"
        else:
            e = f"in[{i}]"
        inputs_decl.append(f"    const {names.real} x{i} = {e};")
    body, prologue = _drop_unused(_share_equal(em.lines, names.real),
                                  inputs_decl + em.membership_lines, names.real)
    # helpers and tables only the dropped lines called are left out too
    text = "\n".join(body + prologue)
    deps = {"pi_shape": ("s_curve", "z_curve"), "s_shape": ("s_curve",),
            "z_shape": ("z_curve",), "sigmoid_difference": ("logistic",),
            "sigmoid_product": ("logistic",), "interp": ("lerp",),
            "exact_centroid": ("exact_cuts",), "exact_bisector": ("exact_cuts", "exact_quad"),
            "exact_maxima": ("exact_cuts", "exact_quad"),
            "exact_cuts": ("qroots", "sort_reals", "exact_y", "exact_branch", "exact_off",
                           "exact_cell", "exact_join")}
    used = {h for h in em.x.used if names.helper(h) in text}
    todo = list(used)
    while todo:  # helpers the used ones call, transitively
        for dep in deps.get(todo.pop(), ()):
            if dep not in used:
                used.add(dep)
                todo.append(dep)
    libm = sorted({r.fn(f) for f in ("exp", "sqrt", "cos", "pow", "fabs", "fmod", "nearbyint",
                                     "frexp", "ldexp")
                   if re.search(r"\b" + r.fn(f) + r"\(", text)
                   or any(h in used for h in _LIBM_HELPERS.get(f, ()))})
    in_parts = unique_macro_parts(system.input_names)
    out_parts = unique_macro_parts(system.output_names)
    helper_names = {h: names.helper(h) for h in em.x.used}
    nan = r.lit(math.nan)
    xindex = exact_index_type(em.index_tables)
    return {
        "version": FORMAT_VERSION,
        "system_name": system.name,
        "real": names.real,
        "ctype": r.ctype,
        "N": names,
        "stateful": em.needs_state,
        "inputs": [
            {"index": i, "macro": names.input_macro(p), "name": v.name}
            for i, (v, p) in enumerate(zip(system.inputs, in_parts, strict=True))
        ],
        "outputs": [
            {"index": j, "macro": names.output_macro(p), "name": o.name}
            for j, (o, p) in enumerate(zip(system.outputs, out_parts, strict=True))
        ],
        "uses_in": any("in[" in line for line in prologue),
        "prologue": prologue,
        "body": body,
        "used": sorted(used),
        "libm": libm,
        "float_ill": _float_ill_lines(system) if r.ctype == "float" else [],
        "is_float": r.ctype == "float",
        "gl2": GL2,
        "max_tol": MAX_TOL,
        "neg_inf": r.lit(-math.inf),
        "tables": [{"name": n, "literals": v} for n, v in em.x.tables if n in text],
        "index_tables": [dict(t, ctype=xindex if t["ctype"] == EXACT_INDEX else t["ctype"])
                         for t in em.index_tables],
        "exact_index": xindex,
        "H": helper_names,
        "nan": nan,
        "lit": r.lit,
        "fn": {name: r.fn(name) for name in ("exp", "sqrt", "cos", "pow", "fabs", "fmod",
                                              "nearbyint")},
    }
