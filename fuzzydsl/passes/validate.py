"""Semantic checks of a system: names resolve, parameters make sense, operators are set.

:func:`validate` reports *every* problem at once (as :class:`~fuzzydsl.errors.FzErrors`), each
located by the span of the node it concerns. It follows fuzzylite's own readiness rules
(``Engine.is_ready``): an output needs a defuzzifier, an integral defuzzifier needs an
aggregation, a block whose rules use ``and``/``or`` needs that operator, and a rule concluding
on an integral-defuzzified output needs an implication. Rules may read output variables
(chained systems such as fuzzylite's ``SimpleDimmerChained``) but conclude only on outputs.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterator, Mapping

from fuzzydsl.errors import FzError, FzErrors, FzWarning, Span
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import (
    ACTIVATIONS,
    COMPARISONS,
    DEFUZZIFIERS,
    GRIDS,
    HEDGES,
    INTEGRAL_DEFUZZIFIERS,
    LINT_CHECKS,
    PROPERTY_KINDS,
    SNORMS,
    SYSTEM_KINDS,
    TNORMS,
    WEIGHTINGS,
    is_hedge,
    is_identifier,
)
from fuzzydsl.ir.table_rows import TableRows
from fuzzydsl.messages import PROPOSITION_FORM, TABLE_MESSAGES
from fuzzydsl.passes.validate_terms import check_term

# Words the .fz grammar reads as keywords right after a term name, so a term so named could
# not be written after a hedge; ``any`` is the don't-care hedge.
RESERVED_TERM_NAMES: frozenset[str] = frozenset({
    "any", "and", "or", "then", "with", "is", "if", "disabled", "table", "implication",
    "activation", "enabled", "description",
})
# A variable named like a hedge (or ``with``) could not name its variable in a table cell.
RESERVED_VARIABLE_NAMES: frozenset[str] = frozenset(HEDGES) | {"with"}

_ACTIVATION_PARAMS: dict[str, tuple[int, int]] = {  # kind -> (min, max) number of params
    "general": (0, 0), "proportional": (0, 0), "first": (0, 2), "last": (0, 2),
    "highest": (0, 1), "lowest": (0, 1), "threshold": (1, 1),
}


def suggest(name: str, choices: tuple[str, ...] | list[str]) -> str | None:
    """``did you mean 'x'?`` for the closest of ``choices``, or None."""
    close = difflib.get_close_matches(name, list(choices), n=1, cutoff=0.6)
    return f"did you mean '{close[0]}'?" if close else None


class _Checker:
    def __init__(self, system: ir.System, anchors: Mapping[tuple[Span, str], Span]) -> None:
        self.system = system
        self.anchors = anchors
        self.errors: list[FzError] = []
        self.variables: dict[str, ir.InputVariable | ir.OutputVariable] = {}
        for v in (*system.inputs, *system.outputs):
            self.variables.setdefault(v.name, v)

    def report(self, message: str, span: Span | None, hint: str | None = None) -> None:
        self.errors.append(FzError(message, span or self.system.span, hint))

    def name(self, name: object, what: str, span: Span | None) -> bool:
        if not isinstance(name, str) or not is_identifier(name):
            self.report(f"invalid {what} name {name!r}: names are letters, digits and '_', "
                        "not starting with a digit", span)
            return False
        return True

    def at(self, owner: object, key: str) -> Span | None:
        """Where setting ``key`` of ``owner`` was written, else where ``owner`` was."""
        span = getattr(owner, "span", None)
        return self.anchors.get((span, key), span) if span is not None else None

    def choice(self, value: str | None, choices: tuple[str, ...], what: str,
               span: Span | None) -> None:
        if value is not None and value not in choices:
            self.report(f"unknown {what} '{value}'", span, suggest(value, choices))

    # ------------------------------------------------------------ system
    def run(self) -> None:
        s = self.system
        self.name(s.name, "system", s.span)
        self.choice(s.kind, SYSTEM_KINDS, "system kind", self.at(s, "kind"))
        eps = s.lint_epsilon
        if eps is not None and not 0.0 <= eps <= 1.0:  # also refuses NaN
            self.report(f"lint epsilon must be in [0, 1], got {eps}", self.at(s, "lint_epsilon"))
        self.duplicates(((v.name, v.span) for v in (*s.inputs, *s.outputs)), "variable")
        self.duplicates(((b.name, b.span) for b in s.blocks if b.name), "rule block")
        for v in s.inputs:
            self.variable(v)
        for o in s.outputs:
            self.variable(o)
            self.output(o)
        for b in s.blocks:
            self.block(b)
        for p in s.properties:
            self.property(p)
        for sup in s.suppressions:
            self.suppression(sup)

    def duplicates(self, items: Iterator[tuple[str, Span | None]], what: str,
                   where: str = "") -> None:
        first: dict[str, Span | None] = {}
        for name, span in items:
            if name in first:
                earlier = first[name]
                hint = f"first declared at {earlier}" if earlier and earlier.line else None
                self.report(f"duplicate {what} '{name}'{where}", span, hint)
            else:
                first[name] = span

    # ------------------------------------------------------------ variables
    def variable(self, v: ir.InputVariable | ir.OutputVariable) -> None:
        what = "input" if isinstance(v, ir.InputVariable) else "output"
        if self.name(v.name, "variable", v.span) and v.name in RESERVED_VARIABLE_NAMES:
            self.report(f"'{v.name}' is reserved and cannot name a variable", v.span)
        lo, hi = v.minimum, v.maximum
        if math.isnan(lo) or math.isnan(hi) or math.isinf(lo) or math.isinf(hi):
            self.report(f"{what} '{v.name}': the range must be finite, got [{lo}, {hi}]", v.span)
        elif lo > hi:
            self.report(f"{what} '{v.name}': reversed range [{lo:g}, {hi:g}] (minimum > maximum)",
                        v.span, f"write [{hi:g}, {lo:g}]")
        self.duplicates(((t.name, t.span) for t in v.terms), "term", f" in {what} '{v.name}'")
        names = frozenset(self.variables)
        n_inputs = len(self.system.inputs)
        for t in v.terms:
            if self.name(t.name, "term", t.span) and t.name in RESERVED_TERM_NAMES:
                self.report(f"'{t.name}' is reserved and cannot name a term", t.span)
            check_term(t, v.name, n_inputs, names, self.report, suggest)

    def output(self, o: ir.OutputVariable) -> None:
        d = o.defuzzifier
        if d is None:
            self.report(f"output '{o.name}' has no defuzzifier", o.span,
                        "add e.g. 'defuzzify centroid' or 'defuzzify weighted_average'")
        else:
            self.choice(d.kind, DEFUZZIFIERS, "defuzzifier", d.span or o.span)
            integral = d.kind in INTEGRAL_DEFUZZIFIERS
            if d.resolution is not None and (not integral or d.resolution < 1):
                self.report(f"output '{o.name}': resolution must be an integer >= 1 and is for "
                            "integral defuzzifiers only", d.span or o.span)
            if d.grid is not None:
                self.choice(d.grid, GRIDS, "grid", d.span or o.span)
                if not integral:
                    self.report(f"output '{o.name}': grid is for integral defuzzifiers only",
                                d.span or o.span)
                elif d.grid == "exact" and d.resolution is not None:
                    self.report(f"output '{o.name}': an exact integral has no resolution",
                                d.span or o.span)
                elif d.grid == "trapezoid" and d.kind == "bisector":
                    self.report(f"output '{o.name}': the bisector has no trapezoid-grid form",
                                d.span or o.span, "use grid linspace or midpoint")
                elif (d.grid in ("linspace", "trapezoid") and d.resolution is not None
                      and d.resolution < 2):
                    self.report(f"output '{o.name}': a linspace grid needs resolution >= 2",
                                d.span or o.span)
            if d.weighting is not None:
                self.choice(d.weighting, WEIGHTINGS, "weighting", d.span or o.span)
                if integral:
                    self.report(f"output '{o.name}': weighting is for weighted defuzzifiers only",
                                d.span or o.span)
            if integral:
                if o.aggregation is None:
                    self.report(f"output '{o.name}' has an integral defuzzifier ({d.kind}) but "
                                "no aggregation", o.span,
                                "add e.g. 'aggregate maximum' (it has no default)")
                if not o.minimum < o.maximum and not math.isnan(o.minimum - o.maximum):
                    self.report(f"output '{o.name}': an integral defuzzifier needs a range of "
                                f"positive width, got [{o.minimum:g}, {o.maximum:g}]", o.span)
        self.choice(o.aggregation, SNORMS, "aggregation (s-norm)", self.at(o, "aggregation"))

    # ------------------------------------------------------------ rules
    def block(self, b: ir.RuleBlock) -> None:
        label = f"rule block '{b.name}'" if b.name else "rule block"
        if b.name:
            self.name(b.name, "rule block", b.span)
        self.choice(b.conjunction, TNORMS, "conjunction (t-norm)", self.at(b, "conjunction"))
        self.choice(b.disjunction, SNORMS, "disjunction (s-norm)", self.at(b, "disjunction"))
        self.choice(b.implication, TNORMS, "implication (t-norm)", self.at(b, "implication"))
        if b.activation is not None:
            self.activation(b.activation, b.span)
        for item in b.items:
            if isinstance(item, ir.RuleTable):
                self.table(item, b)
            elif isinstance(item, ir.Rule):
                self.rule(item, b, label)
            else:
                self.report(f"{label}: not a rule or a table: {type(item).__name__}", b.span)

    def activation(self, a: ir.Activation, span: Span | None) -> None:
        at = a.span or span
        if a.kind not in ACTIVATIONS:
            self.report(f"unknown activation '{a.kind}'", at, suggest(a.kind, ACTIVATIONS))
            return
        lo, hi = _ACTIVATION_PARAMS[a.kind]
        if not lo <= len(a.params) <= hi:
            count = f"{lo}" if lo == hi else f"{lo} to {hi}"
            self.report(f"activation {a.kind} takes {count} number(s), got {len(a.params)}", at)
        if any(math.isnan(x) for x in a.params):
            self.report(f"activation {a.kind}: nan parameter", at)
        if a.comparison is not None:
            if a.kind != "threshold":
                self.report(f"activation {a.kind} takes no comparison", at)
            elif a.comparison not in COMPARISONS:
                self.report(f"unknown comparison {a.comparison!r}", at)

    def rule(self, r: ir.Rule, b: ir.RuleBlock, label: str, origin: str = "rule",
             skip: frozenset[str] = frozenset()) -> None:
        """The checks of one rule, written as a rule or expanded from a table row (``origin``
        says which in the messages); propositions on the columns in ``skip`` were reported
        already and are not checked again."""
        if math.isnan(r.weight) or not 0.0 <= r.weight <= 1.0:
            self.report(f"{origin} weight must be in [0, 1], got {r.weight!r}", r.span)
        uses_and = uses_or = False
        stack: list[ir.Antecedent] = [r.antecedent]
        while stack:  # explicit stack: antecedents may be long chains
            node = stack.pop()
            if isinstance(node, ir.Proposition):
                if node.variable not in skip:
                    self.proposition(node, consequent=False)
            elif isinstance(node, ir.And):
                uses_and = True
                stack.extend((node.right, node.left))
            elif isinstance(node, ir.Or):
                uses_or = True
                stack.extend((node.right, node.left))
            else:
                self.report(f"not an antecedent: {type(node).__name__}", r.span)
        joins = "joins inputs with" if origin == "table row" else "uses"
        if uses_and and b.conjunction is None:
            self.report(f"{origin} {joins} 'and' but {label} sets no conjunction", r.span,
                        "add e.g. 'and minimum' to the block (it has no default)")
        if uses_or and b.disjunction is None:
            self.report(f"{origin} uses 'or' but {label} sets no disjunction", r.span,
                        "add e.g. 'or maximum' to the block (it has no default)")
        if not r.consequents:
            self.report(f"{origin} has no consequent", r.span)
        needs_implication = False
        for c in r.consequents:
            if c.variable in skip:
                continue
            out = self.proposition(c, consequent=True)
            if isinstance(out, ir.OutputVariable) and out.defuzzifier is not None:
                needs_implication |= out.defuzzifier.kind in INTEGRAL_DEFUZZIFIERS
        if needs_implication and b.implication is None:
            self.report(f"{origin} concludes on an integral-defuzzified output but {label} sets "
                        "no implication", r.span,
                        "add e.g. 'implication minimum' to the block (it has no default)")

    def proposition(self, p: ir.Proposition, consequent: bool
                    ) -> ir.InputVariable | ir.OutputVariable | None:
        var = self.variables.get(p.variable)
        if var is None:
            self.report(f"unknown variable '{p.variable}'", p.span,
                        suggest(p.variable, list(self.variables)))
            return None
        if consequent and not isinstance(var, ir.OutputVariable):
            self.report(f"'{p.variable}' is an input: a consequent must be an output variable",
                        p.span)
        if "is" in p.hedges:
            # `x is a y is b`: the grammar read `a y is` as hedges; say what is likely wrong.
            words = (*p.hedges, p.term or "")
            k = words.index("is")
            before = words[k - 1] if k >= 1 else p.variable
            self.report(f"missing 'and', 'or' or 'then' before '{before}' in the proposition on "
                        f"'{p.variable}'", p.span,
                        f"'is' in the middle of a proposition; {PROPOSITION_FORM}")
            return var
        for i, h in enumerate(p.hedges):
            if not is_hedge(h):
                self.report(f"unknown hedge '{h}'", p.span, suggest(h, HEDGES) or (
                    PROPOSITION_FORM))
            elif h == "any" and (consequent or i != len(p.hedges) - 1 or p.term is not None):
                where = "in a consequent" if consequent else "except as the last word"
                self.report(f"'any' cannot be used {where}", p.span)
        if p.term is None:
            if not p.hedges or p.hedges[-1] != "any":
                self.report("proposition without a term", p.span)
            return var
        names = [t.name for t in var.terms]
        if p.term not in names:
            self.report(f"unknown term '{p.term}' in variable '{p.variable}'", p.span,
                        suggest(p.term, names))
        return var

    def label_cell(self, header: str, cell: ir.Cell, side: str, at: Span | None
                   ) -> tuple[str, Span | None, str]:
        """The error for a one-word cell under a header that is not a declared variable."""
        hint = suggest(header, list(self.variables))
        if hint is None:
            pool = self.system.inputs if side == "input" else self.system.outputs
            owner = next((v for v in pool if cell.term in {t.name for t in v.terms}),
                         pool[0] if pool else None)
            example = f"'{owner.name} {cell.term}'" if owner else f"'VARIABLE {cell.term}'"
            hint = (f"under a label column each cell names its variable, e.g. {example}; or "
                    f"head the column with the {side} variable's name")
        return (TABLE_MESSAGES["unknown_column"].format(header=header, side=side),
                cell.span or at, hint)

    def table(self, t: ir.RuleTable, b: ir.RuleBlock) -> None:
        span = t.span or b.span
        if not t.inputs or not t.outputs:
            self.report("a rule table needs input and output columns", span)
        for h in (*t.inputs, *t.outputs):
            self.name(h, "column", span)
        if self.table_sound(t, b):
            return
        good: list[ir.TableRow] = []
        for i, row in enumerate(t.rows, 1):
            at = row.span or span
            if len(row.inputs) != len(t.inputs) or len(row.outputs) != len(t.outputs):
                self.report(f"table row {i} has {len(row.inputs)} => {len(row.outputs)} cells, "
                            f"the header {len(t.inputs)} => {len(t.outputs)}", at)
                continue
            if all(c is None for c in row.inputs) or all(c is None for c in row.outputs):
                self.report(f"table row {i} needs at least one input and one output cell", at)
                continue
            for side, pairs in (("input", zip(t.inputs, row.inputs, strict=True)),
                                ("output", zip(t.outputs, row.outputs, strict=True))):
                for header, cell in pairs:
                    if cell is not None and cell.variable is None and header not in self.variables:
                        self.report(*self.label_cell(header, cell, side, at))
                    if cell is not None and cell.term == "any":
                        self.report("write '/' for don't care in a table, not 'any'",
                                    cell.span or at)
            good.append(row)
        bad_columns = frozenset(h for h in (*t.inputs, *t.outputs) if h not in self.variables)
        label = f"rule block '{b.name}'" if b.name else "rule block"
        # The checks of self.rule on the rule each row stands for (row_rule), read from the
        # cells: a proposition found sound once (same variable, term, hedges and side) is not
        # checked again, which keeps a big table linear in its cells.
        sound: set[tuple[str, str | None, tuple[str, ...], bool]] = set()
        for row in good:
            self.table_row(t, row, b, label, bad_columns, sound)

    def table_sound(self, t: ir.RuleTable, b: ir.RuleBlock) -> bool:
        """Whether the row-by-row checks below would find nothing, decided from the table's
        columns (each distinct cell checked once): the usual case of a big table. When they
        might find something, nothing is reported here and the rows are checked one by one
        (same messages, same order)."""
        rows = t.rows
        n_in = len(t.inputs)
        if (not isinstance(rows, TableRows) or rows.shapes is not None
                or rows.n_inputs != n_in or len(rows.columns) != n_in + len(t.outputs)):
            return False
        if n_in > 1 and b.conjunction is None:
            return False
        if not all(0.0 <= w <= 1.0 for w in rows.weights):  # (nan fails too)
            return False
        for cols in (rows.columns[:n_in], rows.columns[n_in:]):
            if any(-1 in c for c in cols) and any(
                    all(k < 0 for k in ks) for ks in zip(*cols, strict=True)):
                return False
        before = len(self.errors)
        skip = frozenset(h for h in (*t.inputs, *t.outputs) if h not in self.variables)
        sound: set[tuple[str, str | None, tuple[str, ...], bool]] = set()
        needs_implication = False
        headers = (*t.inputs, *t.outputs)
        for j, cells in enumerate(rows.vocab):
            header, consequent = headers[j], j >= n_in
            for cell in cells:
                if (cell.variable is None and header not in self.variables) or cell.term == "any":
                    del self.errors[before:]
                    return False
                var = self.cell(cell, header, consequent, skip, sound)
                if consequent and isinstance(var, ir.OutputVariable) and (
                        var.defuzzifier is not None):
                    needs_implication |= var.defuzzifier.kind in INTEGRAL_DEFUZZIFIERS
        if len(self.errors) != before or (needs_implication and b.implication is None):
            del self.errors[before:]
            return False
        return True

    def table_row(self, t: ir.RuleTable, row: ir.TableRow, b: ir.RuleBlock, label: str,
                  skip: frozenset[str],
                  sound: set[tuple[str, str | None, tuple[str, ...], bool]]) -> None:
        """What :meth:`rule` reports on ``row_rule(t, row)``, in the same order."""
        origin = "table row"
        if math.isnan(row.weight) or not 0.0 <= row.weight <= 1.0:
            self.report(f"{origin} weight must be in [0, 1], got {row.weight!r}", row.span)
        n_in = 0
        for header, cell in zip(t.inputs, row.inputs, strict=False):
            if cell is not None:
                n_in += 1
                self.cell(cell, header, False, skip, sound)
        if n_in > 1 and b.conjunction is None:
            self.report(f"{origin} joins inputs with 'and' but {label} sets no conjunction",
                        row.span, "add e.g. 'and minimum' to the block (it has no default)")
        needs_implication = False
        for header, cell in zip(t.outputs, row.outputs, strict=False):
            if cell is None:
                continue
            out = self.cell(cell, header, True, skip, sound)
            if isinstance(out, ir.OutputVariable) and out.defuzzifier is not None:
                needs_implication |= out.defuzzifier.kind in INTEGRAL_DEFUZZIFIERS
        if needs_implication and b.implication is None:
            self.report(f"{origin} concludes on an integral-defuzzified output but {label} sets "
                        "no implication", row.span,
                        "add e.g. 'implication minimum' to the block (it has no default)")

    def cell(self, cell: ir.Cell, header: str, consequent: bool, skip: frozenset[str],
             sound: set[tuple[str, str | None, tuple[str, ...], bool]]
             ) -> ir.InputVariable | ir.OutputVariable | None:
        """:meth:`proposition` on a cell's proposition, unless one like it was found sound."""
        variable = cell.variable or header
        if variable in skip:
            return None
        key = (variable, cell.term, cell.hedges, consequent)
        if key in sound:
            return self.variables.get(variable)
        before = len(self.errors)
        var = self.proposition(ir.Proposition(variable, cell.term, cell.hedges, cell.span),
                               consequent)
        if len(self.errors) == before:
            sound.add(key)
        return var

    # ------------------------------------------------------------ declarations
    def property(self, p: ir.Property) -> None:
        if p.kind not in PROPERTY_KINDS:
            self.report(f"unknown property '{p.kind}'", p.span, suggest(p.kind, PROPERTY_KINDS))
            return
        out = self.variables.get(p.output)
        if not isinstance(out, ir.OutputVariable):
            self.report(f"property {p.kind}: '{p.output}' is not an output variable", p.span,
                        suggest(p.output, [o.name for o in self.system.outputs]))
        for name in p.inputs:
            if not isinstance(self.variables.get(name), ir.InputVariable):
                self.report(f"property {p.kind}: '{name}' is not an input variable", p.span,
                            suggest(name, [v.name for v in self.system.inputs]))
        if any(math.isnan(a) for a in p.args):
            self.report(f"property {p.kind}: nan argument", p.span)
            return
        if p.direction is not None and p.kind != "monotone":
            self.report(f"property {p.kind} takes no direction ('{p.direction}')", p.span)
        if p.kind in ("odd", "even"):
            if not p.inputs:
                self.report(f"property {p.kind} needs 'in INPUT, ...'", p.span)
            if len(p.args) > 1:
                self.report(f"property {p.kind} takes at most one centre ('about C')", p.span)
        elif p.kind == "monotone":
            if p.direction not in ("increasing", "decreasing"):
                directions = ("increasing", "decreasing")
                self.report("property monotone needs 'increasing' or 'decreasing'", p.span,
                            suggest(p.direction, directions) if p.direction else None)
            if len(p.inputs) != 1:
                self.report("property monotone needs exactly one input ('in INPUT')", p.span)
            if p.args and (len(p.args) != 2 or not p.args[0] < p.args[1]):
                self.report("property monotone: 'over [LO, HI]' needs LO < HI", p.span)
        elif p.kind == "bounded":
            if len(p.args) != 2 or not p.args[0] <= p.args[1]:
                self.report("property bounded needs 'in [LO, HI]' with LO <= HI", p.span)
            if p.inputs:
                self.report("property bounded takes no inputs", p.span)
        elif p.kind == "lipschitz":
            if len(p.args) != 1 or not (math.isfinite(p.args[0]) and p.args[0] > 0):
                self.report("property lipschitz needs one finite constant L > 0", p.span)

    def suppression(self, s: ir.Suppression) -> None:
        if s.check not in LINT_CHECKS:
            self.report(f"unknown lint check '{s.check}' in 'allow'", s.span,
                        suggest(s.check, LINT_CHECKS))
        if s.target is None:
            return
        parts = s.target.split(".")
        if not all(is_identifier(x) for x in parts) or len(parts) > 2:
            self.report(f"invalid allow target {s.target!r}: write VARIABLE, VARIABLE.TERM or "
                        "a rule block name", s.span)
            return
        blocks = {b.name for b in self.system.blocks if b.name}
        var = self.variables.get(parts[0])
        if len(parts) == 1:
            if var is None and parts[0] not in blocks:
                self.report(f"allow target '{s.target}' is neither a variable nor a rule block",
                            s.span, suggest(parts[0], [*self.variables, *blocks]))
        elif var is None:
            self.report(f"unknown variable '{parts[0]}' in allow target", s.span,
                        suggest(parts[0], list(self.variables)))
        elif parts[1] not in (names := [t.name for t in var.terms]):
            self.report(f"unknown term '{parts[1]}' in variable '{parts[0]}'", s.span,
                        suggest(parts[1], names))


def validate(system: ir.System,
             anchors: Mapping[tuple[Span, str], Span] | None = None) -> None:
    """Raise :class:`~fuzzydsl.errors.FzErrors` listing every semantic error of ``system``.

    Returns None when the system is valid. Never raises anything else for a well-typed IR.
    ``anchors`` (from :func:`fuzzydsl.lang.parser.parse_source`) locate settings such as
    ``aggregate`` more precisely than their owner's span.
    """
    checker = _Checker(system, anchors or {})
    try:
        checker.run()
    except RecursionError:
        checker.report("system nested too deeply to check", system.span)
    if checker.errors:
        # Report in source order (stable: errors without a place keep their order, first).
        errors = sorted(checker.errors, key=lambda e: (e.span.line, e.span.column)
                        if e.span is not None else (0, 0))
        raise FzErrors(errors)


def warnings(system: ir.System) -> list[FzWarning]:
    """What is legal but most likely a mistake (see :mod:`fuzzydsl.passes.validate_ranges`),
    for a system that :func:`validate` accepts."""
    from fuzzydsl.passes.validate_ranges import warnings as _warnings

    return _warnings(system)
