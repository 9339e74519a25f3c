"""The reference interpreter: a plain, row-at-a-time evaluation of a System (fuzzylite 8).

This is the definition the fast backends are tested against, so it favours being obviously
right over being fast: one row at a time, one rule at a time, in fuzzylite's order.

For each row (``Engine.process``):

1. inputs take the row's values (clamped to their range when ``lock_range``);
2. each enabled rule block, in order, activates its rules (:mod:`.activation`); a rule's
   degree is ``weight * antecedent`` where a proposition on an input is the term's membership
   of the input value, a proposition on an *output* is that output's aggregated activation
   degree of the term so far, hedges apply innermost first, ``and``/``or`` are the block's
   conjunction/disjunction, and a disabled variable gives 0. A triggered rule appends, for
   each consequent on an enabled output, an activation (term, degree) to the output's fuzzy
   set, the degree passed through the consequent's hedges (cumulatively across the rule's
   consequents, as fuzzylite does) and then NaN -> 0, -inf -> 0, +inf -> 1;
3. each enabled output, in order, is defuzzified: integral defuzzifiers sample
   ``S_k I(d_k, mu_k(x))`` (``S`` the aggregation from 0, ``I`` the block's implication) on the
   grid; weighted ones group activations by term (degrees joined with the aggregation, or a
   plain sum when there is none) and take ``z = mu(w)`` (Takagi–Sugeno) or the inverse
   (Tsukamoto). A NaN result becomes the previous value with ``lock_previous``, then the
   ``default``; ``lock_range`` clamps. A disabled output gives NaN.

State: the previous output values (NaN at first) — read by ``lock_previous`` and by ``function``
terms that name an output not yet computed in this step.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir
from fuzzydsl.passes.tables import block_rules
from fuzzydsl.semantics import activation as act
from fuzzydsl.semantics import defuzzifiers as dz
from fuzzydsl.semantics.hedges import apply_hedges
from fuzzydsl.semantics.kinds import infer_weighting, is_integral
from fuzzydsl.semantics.norms import SNORMS, TNORMS, unbounded_sum
from fuzzydsl.semantics.terms import term_inverse, term_membership


@dataclass
class _Activated:
    term: ir.Term
    degree: float
    implication: str | None


@dataclass
class _Row:
    """Everything one evaluation step reads and writes."""

    inputs: np.ndarray  # (1, n_inputs), after lock_range
    values: dict[str, float]  # variable name -> current value (outputs: previous until computed)
    fuzzy: dict[str, list[_Activated]] = field(default_factory=dict)


def _num(x: Any) -> float:
    return float(np.asarray(x, dtype=float).reshape(-1)[0])


class ReferenceEvaluator:
    """Row-at-a-time evaluator of ``system`` (fuzzylite 8 semantics).

    ``evaluate(X)`` treats the rows of ``X`` as a time sequence starting from
    :meth:`initial_state`; :meth:`step` evaluates one row from a given state.
    """

    def __init__(self, system: ir.System) -> None:
        self.system = system
        self.input_names = system.input_names
        self.output_names = system.output_names
        self._rules = [list(block_rules(b)) for b in system.blocks]

    # ------------------------------------------------------------ public API

    def initial_state(self) -> tuple[float, ...]:
        """No previous output values yet."""
        return tuple(np.nan for _ in self.system.outputs)

    def evaluate(self, X: Any) -> np.ndarray:
        """Evaluate rows ``X`` (``(N, n_inputs)`` or one row) in sequence; ``(N, n_outputs)``."""
        X = np.asarray(X, dtype=float)
        if X.ndim == 1:
            X = X[None, :]
        state = self.initial_state()
        out = np.empty((X.shape[0], len(self.system.outputs)))
        for i, row in enumerate(X):
            y, state = self.step(row, state)
            out[i] = y
        return out

    def step(self, row: Any, state: tuple[float, ...]) -> tuple[np.ndarray, tuple[float, ...]]:
        """Evaluate one row from ``state``; returns ``(outputs, new_state)``."""
        s = self.system
        row = np.asarray(row, dtype=float).reshape(-1)
        if row.shape[0] != len(s.inputs):
            raise FzError(f"expected {len(s.inputs)} input values, got {row.shape[0]}")
        values: dict[str, float] = {}
        clamped = []
        for v, x in zip(s.inputs, row, strict=True):
            x = float(np.clip(x, v.minimum, v.maximum)) if v.lock_range else float(x)
            values[v.name] = x
            clamped.append(x)
        for o, prev in zip(s.outputs, state, strict=True):
            values[o.name] = prev
        r = _Row(np.asarray([clamped]), values, {o.name: [] for o in s.outputs})
        for block, rules in zip(s.blocks, self._rules, strict=True):
            if block.enabled:
                self._activate(block, rules, r)
        out = []
        for o, prev in zip(s.outputs, state, strict=True):
            y = self._defuzzify(o, r, prev) if o.enabled else np.nan
            r.values[o.name] = y
            out.append(y)
        return np.asarray(out, dtype=float), tuple(out)

    # ------------------------------------------------------------ rules

    def _activate(self, block: ir.RuleBlock, rules: list[ir.Rule], r: _Row) -> None:
        a = block.activation or ir.Activation()
        kind = a.kind
        if kind in ("general", "first", "last", "threshold"):
            order = range(len(rules) - 1, -1, -1) if kind == "last" else range(len(rules))
            p = act.parameters(kind, a.params, a.comparison)
            activated = 0
            for i in order:
                rule = rules[i]
                d = rule.weight * self._degree(rule.antecedent, block, r)
                if kind == "general":
                    fire = True
                elif kind == "threshold":
                    fire = bool(act.COMPARATORS[p[0]](d, p[1]))
                else:
                    fire = activated < p[0] and d > 0.0 and d >= p[1]
                if fire:
                    self._trigger(rule, d, block, r)
                    activated += 1
            return
        degrees = [rule.weight * self._degree(rule.antecedent, block, r) for rule in rules]
        if kind in ("highest", "lowest"):
            (n,) = act.parameters(kind, a.params, a.comparison)
            chosen = [i for i in act.trigger_order(kind, a.params, np.asarray(degrees))
                      if degrees[i] > 0.0][:n]
            for i in chosen:
                self._trigger(rules[i], degrees[i], block, r)
        elif kind == "proportional":
            total = 0.0
            for d in degrees:
                if d > 0.0:
                    total += d
            for rule, d in zip(rules, degrees, strict=True):
                if d > 0.0:
                    self._trigger(rule, d / total, block, r)
        else:
            raise FzError(f"unknown activation method {kind!r}", a.span)

    def _trigger(self, rule: ir.Rule, degree: float, block: ir.RuleBlock, r: _Row) -> None:
        if not rule.enabled:
            return
        for c in rule.consequents:
            out = self.system.output(c.variable)
            if not out.enabled:
                continue
            # fuzzylite carries the hedged degree on to the next consequent of the same rule
            degree = self._hedged(c.hedges, degree)
            term = _term(out, c.term, c)
            d = float(np.nan_to_num(degree, nan=0.0, neginf=0.0, posinf=1.0))
            r.fuzzy[out.name].append(_Activated(term, d, block.implication))

    def _degree(self, node: ir.Antecedent, block: ir.RuleBlock, r: _Row) -> float:
        if isinstance(node, ir.Proposition):
            var = self.system.variable(node.variable)
            if not var.enabled:
                return 0.0
            if node.hedges and node.hedges[-1] == "any":
                return _num(apply_hedges(node.hedges, np.nan))
            term = _term(var, node.term, node)
            if isinstance(var, ir.InputVariable):
                y = self._membership(term, var, r)
            else:
                y = self._grouped(var, r).get(term.name, 0.0)
            return self._hedged(node.hedges, y)
        if isinstance(node, ir.And):
            if block.conjunction is None:
                raise FzError("rule uses 'and' but the block has no conjunction", node.span)
            f = TNORMS[block.conjunction]
        else:
            if block.disjunction is None:
                raise FzError("rule uses 'or' but the block has no disjunction", node.span)
            f = SNORMS[block.disjunction]
        left = self._degree(node.left, block, r)
        right = self._degree(node.right, block, r)
        return _num(f(left, right))

    def _hedged(self, hedges: tuple[str, ...], y: float) -> float:
        """``hedges`` (outermost first) applied to degree ``y`` (a seam for
        :mod:`.conditioning`'s probe: binary32 rounds the degree between two hedges too)."""
        return _num(apply_hedges(hedges, y))

    def _membership(self, term: ir.Term, var: ir.InputVariable, r: _Row) -> float:
        """An input term's membership at the row's value, before hedges (a seam for
        :mod:`.conditioning`'s probe and the float fuzzer's watch on tiny memberships)."""
        return _num(term_membership(term, r.values[var.name], r.inputs, r.values))

    def _on_grid(self, term: ir.Term, x: np.ndarray, r: _Row) -> np.ndarray:
        """An output term's membership on the integration grid (a seam for
        :mod:`.conditioning`'s perturbation probe)."""
        return term_membership(term, x, r.inputs, r.values)

    def _aggregated(self, y: np.ndarray) -> np.ndarray:
        """The aggregated set on the grid after each activation is joined in (a seam for
        :mod:`.conditioning`'s probe: rounding of the joined values decides near-ties)."""
        return y

    def _grouped(self, out: ir.OutputVariable, r: _Row) -> dict[str, float]:
        """Activation degree per term name, joined with the aggregation (fuzzylite's
        ``Aggregated.grouped_terms``), in order of first activation."""
        agg = SNORMS[out.aggregation] if out.aggregation else unbounded_sum
        groups: dict[str, float] = {}
        for a in r.fuzzy[out.name]:
            if a.term.name in groups:
                groups[a.term.name] = _num(agg(groups[a.term.name], a.degree))
            else:
                groups[a.term.name] = a.degree
        return groups

    # ------------------------------------------------------------ outputs

    def _defuzzify(self, o: ir.OutputVariable, r: _Row, previous: float) -> float:
        dfz = o.defuzzifier
        if dfz is None:
            raise FzError(f"output '{o.name}' has no defuzzifier", o.span)
        acts = r.fuzzy[o.name]
        if is_integral(o) and dfz.grid == "exact":
            from fuzzydsl.semantics import exact

            imps = [str(a.implication) for a in acts]
            form = exact.lower(o, imps)
            D = np.array([[_num(a.degree) for a in acts]])
            value = float(exact.defuzzify(form, dfz.kind, [o.terms.index(a.term) for a in acts],
                                          imps, str(o.aggregation), D)[0]) if acts else np.nan
        elif is_integral(o):
            x = dz.grid(o.minimum, o.maximum, dfz.resolution, dfz.grid)
            y = np.zeros_like(x)
            if acts:
                if o.aggregation is None:
                    raise FzError(f"output '{o.name}' needs an aggregation", o.span)
                agg = SNORMS[o.aggregation]
            for a in acts:
                if a.implication is None:
                    raise FzError(f"a rule block implying '{o.name}' has no implication", o.span)
                y = self._aggregated(
                    agg(y, TNORMS[a.implication](a.degree, self._on_grid(a.term, x, r))))
            value = _num(dz.integral(dfz.kind, dfz.grid)(x, y[None, :]))
        else:
            groups = self._grouped(o, r)
            terms = {a.term.name: a.term for a in acts}
            weighting = dfz.weighting or "automatic"
            if weighting == "automatic":
                weighting = infer_weighting([terms[n] for n in groups]) or ""
                if not weighting:
                    raise FzError(
                        f"cannot infer the weighting of output '{o.name}': its activated terms "
                        "mix Takagi-Sugeno and Tsukamoto kinds", o.span,
                        hint="set 'weighting takagi_sugeno' or 'weighting tsukamoto'")
            w = np.asarray([groups[n] for n in groups], dtype=float)
            if weighting == "tsukamoto":
                z = [_num(term_inverse(terms[n], groups[n])) for n in groups]
            else:
                z = [_num(term_membership(terms[n], groups[n], r.inputs, r.values))
                     for n in groups]
            if len(w) == 0:
                value = np.nan
            else:
                value = _num(dz.WEIGHTED[dfz.kind](w[None, :], np.asarray(z)[None, :]))
        if o.lock_previous and np.isnan(value):
            value = previous
        if np.isnan(value) and not np.isnan(o.default):
            value = o.default
        if o.lock_range:
            value = float(np.clip(value, o.minimum, o.maximum))
        return float(value)


def _term(var: ir.InputVariable | ir.OutputVariable, name: str | None, where: Any) -> ir.Term:
    # fuzzylite looks terms up in a {name: term} dict: with duplicate names the last one wins
    for t in reversed(var.terms):
        if t.name == name:
            return t
    raise FzError(f"variable '{var.name}' has no term '{name}'", getattr(where, "span", None))


def evaluate(system: ir.System, X: Any) -> np.ndarray:
    """Evaluate ``X`` with the reference interpreter (rows in sequence from no previous state)."""
    return ReferenceEvaluator(system).evaluate(X)
