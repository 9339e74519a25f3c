"""Print the IR as canonical ``.fz`` text, such that ``parse(to_text(s)) == s``.

Canonical means: fixed order of sections and settings, two-space indentation, canonical kind
names (MATLAB aliases are never printed), settings equal to their default left out, numbers in
the shortest form that reads back exactly (:func:`fuzzydsl.lang.literals.format_number`),
minimal parentheses, and rule tables aligned in columns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from fuzzydsl.errors import FzError, Span
from fuzzydsl.ir import nodes as ir
from fuzzydsl.lang.literals import format_number, quote

_INDENT = "  "

# Expression precedence, loosest first; atoms bind tightest.
_PREC = {"or": 1, "and": 2, "+": 3, "-": 3, "*": 4, "/": 4, "%": 4, "^": 6}
_UNARY_PREC = 5
_ATOM_PREC = 7


def fmt_number(x: float) -> str:
    """A number as ``.fz`` writes it."""
    return format_number(x)


def _numbers(values: tuple[float, ...]) -> str:
    return ", ".join(fmt_number(v) for v in values)


# ------------------------------------------------------------------ expressions


def _expr(e: ir.Expr) -> tuple[str, int]:
    """Text and precedence of an expression."""
    if isinstance(e, ir.Num):
        text = fmt_number(e.value)
        return text, (_UNARY_PREC if text.startswith("-") else _ATOM_PREC)
    if isinstance(e, ir.Name):
        return e.name, _ATOM_PREC
    if isinstance(e, ir.Call):
        return f"{e.fn}({', '.join(expr_text(a) for a in e.args)})", _ATOM_PREC
    if isinstance(e, ir.Unary):
        inner, p = _expr(e.operand)
        # A minus straight before a literal would fold into the number when read back.
        if p < _UNARY_PREC or (e.op == "-" and isinstance(e.operand, ir.Num)):
            inner = f"({inner})"
        return f"{e.op}{inner}", _UNARY_PREC
    if isinstance(e, ir.Binary):
        prec = _PREC.get(e.op, 0)
        left, lp = _expr(e.left)
        right, rp = _expr(e.right)
        if e.op == "^":  # right-associative, its right operand may be unary
            if lp <= prec:
                left = f"({left})"
            if rp < _UNARY_PREC:
                right = f"({right})"
            return f"{left}^{right}", prec
        if lp < prec:
            left = f"({left})"
        if rp <= prec:
            right = f"({right})"
        return f"{left} {e.op} {right}", prec
    raise FzError(f"cannot print expression node {type(e).__name__}")


def expr_text(e: ir.Expr) -> str:
    """An expression with minimal parentheses (``^`` binds tightest, right-associative)."""
    return _expr(e)[0]


# ------------------------------------------------------------------ single lines


def term_shape(t: ir.Term) -> str:
    """``triangle(0, 5, 10)`` / ``function(x^2)``, without name and height."""
    if t.kind == "function" and t.expr is not None:
        return f"function({expr_text(t.expr)})"
    return f"{t.kind}({_numbers(t.params)})"


def defuzzifier_text(d: ir.Defuzzifier) -> str:
    """``centroid resolution 101 grid linspace`` (options only when set)."""
    text = d.kind
    if d.resolution is not None:
        text += f" resolution {d.resolution}"
    if d.grid == "exact":
        text += " exact"
    elif d.grid is not None:
        text += f" grid {d.grid}"
    if d.weighting is not None:
        text += f" weighting {d.weighting}"
    return text


def proposition_text(p: ir.Proposition) -> str:
    """``x is not very small`` / ``x is any``."""
    words = list(p.hedges)
    if p.term is not None:
        words.append(p.term)
    elif not words or words[-1] != "any":
        words.append("any")
    return f"{p.variable} is {' '.join(words)}"


def _antecedent(a: ir.Antecedent) -> tuple[str, int]:
    # Iterative along the left spine: long and/or chains must not exhaust the stack.
    if isinstance(a, ir.Proposition):
        return proposition_text(a), 3
    ops: list[tuple[str, ir.Antecedent, int]] = []
    node: ir.Antecedent = a
    while isinstance(node, (ir.And, ir.Or)):
        word, prec = ("and", 2) if isinstance(node, ir.And) else ("or", 1)
        ops.append((word, node.right, prec))
        node = node.left
    text, prec_left = _antecedent(node)
    for word, right, prec in reversed(ops):
        if prec_left < prec:
            text = f"({text})"
        right_text, rp = _antecedent(right)
        if rp <= prec:
            right_text = f"({right_text})"
        text, prec_left = f"{text} {word} {right_text}", prec
    return text, prec_left


def antecedent_text(a: ir.Antecedent) -> str:
    """An antecedent with minimal parentheses (``and`` binds tighter than ``or``)."""
    return _antecedent(a)[0]


def rule_text(r: ir.Rule) -> str:
    """``if ... then ... [with W]``, prefixed with ``disabled`` for a disabled rule."""
    text = f"if {antecedent_text(r.antecedent)} then "
    text += " and ".join(proposition_text(c) for c in r.consequents)
    if r.weight != 1.0:
        text += f" with {fmt_number(r.weight)}"
    return ("disabled " + text) if not r.enabled else text


def cell_text(c: ir.Cell | None) -> str:
    """A table cell: ``/``, ``N``, ``very N`` or ``e_x N``."""
    if c is None:
        return "/"
    return " ".join(([c.variable] if c.variable else []) + list(c.hedges) + [c.term])


def activation_text(a: ir.Activation) -> str:
    """``general`` / ``highest(2)`` / ``threshold(>=, 0.5)``."""
    args = ([a.comparison] if a.comparison else []) + [fmt_number(p) for p in a.params]
    return f"{a.kind}({', '.join(args)})" if args else a.kind


def property_text(p: ir.Property) -> str:
    """``property monotone increasing tip in service over [0, 10]`` and the like."""
    words = ["property", p.kind] + ([p.direction] if p.direction else []) + [p.output]
    lipschitz = p.kind == "lipschitz" and len(p.args) == 1
    if lipschitz:
        words.append(fmt_number(p.args[0]))
    if p.inputs:
        words.append("in " + ", ".join(p.inputs))
    if lipschitz or not p.args:
        pass
    elif p.kind == "bounded" and len(p.args) == 2:
        words.append(f"in [{_numbers(p.args)}]")
    elif len(p.args) == 2:
        words.append(f"over [{_numbers(p.args)}]")
    elif len(p.args) == 1:
        words.append(f"about {fmt_number(p.args[0])}")
    else:
        raise FzError(f"cannot print property {p.kind} with {len(p.args)} arguments", p.span)
    return " ".join(words)


def suppression_text(s: ir.Suppression) -> str:
    """``allow CHECK [TARGET] ["reason"]``."""
    words = ["allow", s.check] + ([s.target] if s.target else [])
    if s.reason:
        words.append(quote(s.reason))
    return " ".join(words)


# ------------------------------------------------------------------ whole files

Anchors = dict[tuple[Span, str], Span]
"""Places of what the IR does not locate: ``(owner span, setting) -> span`` for settings
such as ``aggregate`` (keys as the IR field: ``aggregation``, ``conjunction``, ``kind`` ...),
closing braces (``"}"``) and the last line of a rule written over several lines (``"end"``).
Built by the parser; used to keep comments (:mod:`fuzzydsl.lang.comments`) and to locate
validation errors about settings."""


@dataclass(frozen=True)
class Line:
    """One printed line and the source lines it came from (None if unknown): ``source`` to
    ``end`` (``end`` is set only when the construct spanned several lines)."""

    text: str
    source: int | None = None
    end: int | None = None


class _Printer:
    def __init__(self, anchors: Anchors | None) -> None:
        self.anchors = anchors or {}
        self.lines: list[Line] = []

    def emit(self, depth: int, text: str, source: int | None, end: int | None = None) -> None:
        self.lines.append(Line(_INDENT * depth + text, source, end))

    def at(self, node: object) -> int | None:
        span = getattr(node, "span", None)
        return span.line if span is not None and span.line > 0 else None

    def anchor(self, owner: object, key: str) -> int | None:
        span = getattr(owner, "span", None)
        where = self.anchors.get((span, key)) if span is not None else None
        return where.line if where is not None else None

    def blank(self) -> None:
        if self.lines and self.lines[-1].text and not self.lines[-1].text.endswith("{"):
            self.lines.append(Line(""))

    def system(self, s: ir.System) -> None:
        self.emit(0, f"system {s.name} {{", self.at(s))
        if s.kind is not None:
            self.emit(1, f"kind {s.kind}", self.anchor(s, "kind"))
        if s.description:
            self.emit(1, f"description {quote(s.description)}", self.anchor(s, "description"))
        sets = {ts.name: ts for ts in s.term_sets}
        for ts in s.term_sets:
            self.blank()
            self.term_set(ts)
        for vs in (s.inputs, s.outputs):
            for group in _declarations(vs):
                self.blank()
                self.variable(group, sets)
        for b in s.blocks:
            self.blank()
            self.block(b)
        if s.properties or s.suppressions or s.lint_epsilon is not None:
            self.blank()
        if s.lint_epsilon is not None:
            self.emit(1, f"lint epsilon {fmt_number(s.lint_epsilon)}",
                      self.anchor(s, "lint_epsilon"))
        for p in s.properties:
            self.emit(1, property_text(p), self.at(p))
        for x in s.suppressions:
            self.emit(1, suppression_text(x), self.at(x))
        self.emit(0, "}", self.anchor(s, "}"))

    def term_set(self, ts: ir.TermSet) -> None:
        self.emit(1, f"terms {ts.name} {{", self.at(ts))
        self.terms(ts.terms)
        self.emit(1, "}", self.anchor(ts, "}"))

    def terms(self, terms: tuple[ir.Term, ...]) -> None:
        width = max((len(t.name) for t in terms), default=0)
        for t in terms:
            text = f"term {t.name.ljust(width)} = {term_shape(t)}"
            if t.height != 1.0:
                text += f" height {fmt_number(t.height)}"
            self.emit(2, text, self.at(t))

    def variable(self, group: list[ir.InputVariable] | list[ir.OutputVariable],
                 sets: dict[str, ir.TermSet]) -> None:
        """One declaration: a variable, or several declared together (same but for names)."""
        v = group[0]
        word = "input" if isinstance(v, ir.InputVariable) else "output"
        rng = f"[{fmt_number(v.minimum)}, {fmt_number(v.maximum)}]"
        names = ", ".join(x.name for x in group)
        shared = _shared_terms(v, sets)
        own = v.terms[len(shared):] if shared is not None else v.terms
        head = f"{word} {names} {rng}" + (f" uses {', '.join(v.uses)}" if shared is not None
                                          else "")
        body_start = len(self.lines)
        self.emit(1, f"{head} {{", self.at(v))
        if v.description:
            self.emit(2, f"description {quote(v.description)}", self.anchor(v, "description"))
        if not v.enabled:
            self.emit(2, "enabled false", self.anchor(v, "enabled"))
        if isinstance(v, ir.OutputVariable):
            if v.defuzzifier is not None:
                self.emit(2, f"defuzzify {defuzzifier_text(v.defuzzifier)}",
                          self.at(v.defuzzifier) or self.anchor(v, "defuzzifier"))
            if v.aggregation is not None:
                self.emit(2, f"aggregate {v.aggregation}", self.anchor(v, "aggregation"))
            if not math.isnan(v.default):
                self.emit(2, f"default {fmt_number(v.default)}", self.anchor(v, "default"))
            if v.lock_previous:
                self.emit(2, "lock_previous true", self.anchor(v, "lock_previous"))
        if v.lock_range:
            self.emit(2, "lock_range true", self.anchor(v, "lock_range"))
        self.terms(own)
        if shared is not None and len(self.lines) == body_start + 1:
            # nothing but the shared terms: no body
            self.lines[-1] = Line(_INDENT + head, self.lines[-1].source,
                                  self.anchor(v, "}"))
            return
        self.emit(1, "}", self.anchor(v, "}"))

    def block(self, b: ir.RuleBlock) -> None:
        self.emit(1, f"rules {b.name} {{" if b.name else "rules {", self.at(b))
        if b.description:
            self.emit(2, f"description {quote(b.description)}", self.anchor(b, "description"))
        if not b.enabled:
            self.emit(2, "enabled false", self.anchor(b, "enabled"))
        for word, key, value in (("and", "conjunction", b.conjunction),
                                 ("or", "disjunction", b.disjunction),
                                 ("implication", "implication", b.implication)):
            if value is not None:
                self.emit(2, f"{word} {value}", self.anchor(b, key))
        if b.activation is not None:
            self.emit(2, f"activation {activation_text(b.activation)}",
                      self.at(b.activation) or self.anchor(b, "activation"))
        for item in b.items:
            if isinstance(item, ir.RuleTable):
                self.table(item)
            else:
                self.emit(2, rule_text(item), self.at(item), self.anchor(item, "end"))
        self.emit(1, "}", self.anchor(b, "}"))

    def table(self, t: ir.RuleTable) -> None:
        """A rule table with its columns aligned."""
        self.emit(2, "table {", self.anchor(t, "table"))
        header = [*t.inputs, *t.outputs]
        rows = [[cell_text(c) for c in (*r.inputs, *r.outputs)] for r in t.rows]
        widths = [0] * max([len(header), *(len(r) for r in rows)])
        for cells in [header, *rows]:
            for i, cell in enumerate(cells):
                widths[i] = max(widths[i], len(cell))

        def line(cells: list[str], split: int, weight: float) -> str:
            parts = [cell.ljust(widths[i]) for i, cell in enumerate(cells)]
            text = " | ".join(parts[:split]) + " => " + " | ".join(parts[split:])
            if weight != 1.0:
                text += f" with {fmt_number(weight)}"
            return text.rstrip()

        if header:
            self.emit(3, line(header, len(t.inputs), 1.0), self.at(t))
        for r, cells in zip(t.rows, rows, strict=True):
            self.emit(3, line(cells, len(r.inputs), r.weight), self.at(r))
        self.emit(2, "}", self.anchor(t, "}"))


def _shared_terms(v: ir.InputVariable | ir.OutputVariable,
                  sets: dict[str, ir.TermSet]) -> tuple[ir.Term, ...] | None:
    """The terms ``v`` takes from the sets it ``uses``, if its terms still start with them
    (else None: its terms are printed in full)."""
    if not v.uses or not all(name in sets for name in v.uses):
        return None
    shared = tuple(t for name in v.uses for t in sets[name].terms)
    return shared if v.terms[:len(shared)] == shared else None


def _declarations(variables: tuple[ir.InputVariable, ...] | tuple[ir.OutputVariable, ...]
                  ) -> list[list]:
    """The variables in declarations: those declared together stay together where they are
    still alike (the same but for their names) and consecutive; others one by one."""
    out: list[list] = []
    k = 0
    while k < len(variables):
        v = variables[k]
        n = len(v.declared_with)
        members = list(variables[k:k + n])
        if (n > 1 and v.name == v.declared_with[0]
                and tuple(m.name for m in members) == v.declared_with
                and all(replace(m, name=v.name) == v for m in members)):
            out.append(members)
            k += n
        else:
            out.append([v])
            k += 1
    return out


def to_lines(system: ir.System, anchors: Anchors | None = None) -> list[Line]:
    """The canonical text of ``system`` line by line, each with its source line if known."""
    printer = _Printer(anchors)
    try:
        printer.system(system)
    except RecursionError:
        raise FzError("system nested too deeply to print", system.span) from None
    return printer.lines


def to_text(system: ir.System) -> str:
    """The canonical ``.fz`` text of ``system`` (ends with a newline)."""
    return "".join(line.text + "\n" for line in to_lines(system))
