"""Rule activation degrees as vectorised functions of the input point, for the numeric checks.

Built from the one definition of terms, hedges and norms (:mod:`fuzzydsl.semantics`): the
activation of a rule at ``x`` is ``w * A(x)`` with ``A`` its antecedent combined with the
block's conjunction/disjunction, as fuzzylite's ``Rule.activate``.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir
from fuzzydsl.passes.tables import block_rules
from fuzzydsl.verify.antecedents import read_atoms

Fn = Callable[[np.ndarray], np.ndarray]


def _raw(fn: Callable) -> Callable:
    # the semantics kernels are wrapped in np.errstate; inside one `silenced()` block per call
    # the bare kernel (``.raw``) is many times cheaper
    return getattr(fn, "raw", fn)


def _kernel(term: ir.Term) -> Callable[[np.ndarray], np.ndarray]:
    """``x -> membership`` of an input term (an FzError for kinds that are not shapes)."""
    from fuzzydsl.semantics import terms as T

    if term.kind == "discrete":
        xs, ys = T.discrete_points(term.params)
        k = _raw(T.discrete)
        return lambda x: np.asarray(k(x, xs, ys, term.height), float)
    kernel = T.SHAPES.get(term.kind)
    if kernel is None:
        raise FzError(
            f"the linter cannot evaluate term {term.name} of kind {term.kind} on an input",
            term.span,
        )
    k, params, h = _raw(kernel), term.params, term.height
    return lambda x: np.broadcast_to(np.asarray(k(x, *params, h), float), x.shape)


def membership(term: ir.Term, x: np.ndarray) -> np.ndarray:
    """The membership of ``x`` (a 1-D array) in an input term."""
    from fuzzydsl.semantics._quiet import silenced

    with silenced():
        return _kernel(term)(x)


def term_breakpoints(term: ir.Term) -> list[float]:
    """The parameters of a term that are places on its variable's axis (kinks, centres, and
    for bell/gaussian shapes the centre +- one and two widths), for seeding searches."""
    p = [float(v) for v in term.params]
    if term.kind == "discrete":
        return p[0::2]
    if term.kind in ("bell", "gaussian", "cosine", "spike"):
        c, w = p[0], abs(p[1])
        return [c - 2 * w, c - w, c, c + w, c + 2 * w]
    if term.kind == "gaussian_product":
        return [p[0] - 2 * abs(p[1]), p[0], p[2], p[2] + 2 * abs(p[3])]
    if term.kind == "sigmoid":
        return [p[0]]
    if term.kind == "binary":
        return [p[0]]
    return [v for v in p if math.isfinite(v)]


def finite_range(var: ir.InputVariable) -> tuple[float, float]:
    """The input's range, with infinite ends replaced by the extent of its terms' breakpoints
    (or +-1 beyond the other end) so that searches have a box."""
    lo, hi = float(var.minimum), float(var.maximum)
    if math.isfinite(lo) and math.isfinite(hi):
        return lo, hi
    pts = [v for t in var.terms for v in term_breakpoints(t) if math.isfinite(v)]
    if not math.isfinite(lo):
        lo = min(pts) - 1.0 if pts else (hi - 1.0 if math.isfinite(hi) else -1.0)
    if not math.isfinite(hi):
        hi = max(pts) + 1.0 if pts else lo + 1.0
    return lo, hi


Mu = dict[tuple[str, "str | None"], np.ndarray]


def _compile(block: ir.RuleBlock, a: ir.Antecedent) -> Callable[[Mu], np.ndarray]:
    """The antecedent as a closure over the memberships ``mu[(variable, term)]``."""
    from fuzzydsl.semantics.hedges import HEDGES
    from fuzzydsl.semantics.norms import snorm, tnorm

    if isinstance(a, ir.Proposition):
        key = (a.variable, a.term)
        hedges = [_raw(HEDGES[h]) for h in reversed(a.hedges)]  # innermost first

        def prop(mu: Mu) -> np.ndarray:
            y = mu[key]
            for h in hedges:
                y = np.asarray(h(y), float)
            return y

        return prop
    left, right = _compile(block, a.left), _compile(block, a.right)
    if isinstance(a, ir.And):
        norm = _raw(tnorm(block.conjunction or "minimum"))
    else:
        norm = _raw(snorm(block.disjunction or "maximum"))
    return lambda mu: np.asarray(norm(left(mu), right(mu)), float)


def rules_concluding(system: ir.System, output: str) -> list[tuple[ir.RuleBlock, ir.Rule]]:
    """The enabled rules (of enabled blocks) with a consequent on ``output``."""
    return [br for _, br in indexed_rules_concluding(system, output)]


def indexed_rules_concluding(
    system: ir.System, output: str
) -> list[tuple[tuple[int, int], tuple[ir.RuleBlock, ir.Rule]]]:
    """Like :func:`rules_concluding`, each rule with its (block, rule) position."""
    return [
        ((b, i), (block, rule))
        for b, block in enumerate(system.blocks)
        if block.enabled
        for i, rule in enumerate(block_rules(block))
        if rule.enabled and any(c.variable == output for c in rule.consequents)
    ]


_ZERO = ir.Term("_zero", "constant", (0.0,))


def _sparse_max_activation(system: ir.System,
                           rules: list[tuple[ir.RuleBlock, ir.Rule]]) -> Fn | None:
    """:func:`max_activation` by sparse evaluation, or None where it does not apply."""
    from dataclasses import replace

    from fuzzydsl.backends.numpy.sparse import build
    from fuzzydsl.passes import rule_index
    from fuzzydsl.semantics._quiet import silenced

    by_block: dict[int, tuple[ir.RuleBlock, list[ir.Rule]]] = {}
    for block, rule in rules:
        by_block.setdefault(id(block), (block, []))[1].append(rule)
    blocks = [(b, rule_index.conjunctive_rules(replace(b, items=tuple(rs))))
              for b, rs in by_block.values()]
    if not blocks or rule_index.why_not(system, blocks, consequents=False) is not None:
        return None
    try:
        used = rule_index.used_terms(blocks)
        column = {key: k for k, key in enumerate(used)}
        plan = build(rule_index.lower(system, blocks, one_slot=True),
                     lambda v, t: column[(v, t)])
        kernels = []
        for v, t in used:
            i = system.input_names.index(v)
            var = system.inputs[i]
            kernels.append((i, _zero if not var.enabled else _kernel(
                next(term for term in reversed(var.terms) if term.name == t))))
    except (FzError, KeyError, StopIteration):
        return None

    def f(X: np.ndarray) -> np.ndarray:
        with silenced():
            if not kernels:
                return np.zeros(len(X))
            mu = np.column_stack([k(X[:, i]) for i, k in kernels])
            return plan.degrees(mu)[:, 0]

    return f


def _zero(x: np.ndarray) -> np.ndarray:
    return np.zeros(len(x))


def max_activation(system: ir.System, rules: list[tuple[ir.RuleBlock, ir.Rule]]) -> Fn:
    """``F(X)[k] = max over the rules of w_r * A_r(X[k])`` (0 when there are no rules); ``X`` has
    one column per input, in declaration order. Each membership a rule reads is computed once
    per call and shared by the rules; where the rules allow it
    (:mod:`fuzzydsl.passes.rule_index`), only the rules a point activates are evaluated."""
    sparse = _sparse_max_activation(system, rules)
    if sparse is not None:
        return sparse
    needed: dict[tuple[str, str | None], tuple[int, ir.Term | None]] = {}
    # (a disabled input's propositions are 0, `x is any` is 1, whatever the point)
    for _, rule in rules:
        for p in read_atoms(rule.antecedent):
            if p.variable not in system.input_names:
                raise FzError(
                    f"a rule reads output {p.variable}, whose value depends on earlier rule "
                    "blocks",
                    p.span,
                )
            i = system.input_names.index(p.variable)
            # fuzzylite looks terms up by name, the last of equal names winning
            term = None if p.term is None else next(
                t for t in reversed(system.inputs[i].terms) if t.name == p.term
            )
            if not system.inputs[i].enabled:
                term = _ZERO  # a disabled input gives 0 membership (fuzzylite)
            needed[(p.variable, p.term)] = (i, term)

    from fuzzydsl.semantics._quiet import silenced

    kernels = {
        key: (i, None if t is None else _zero if t is _ZERO else _kernel(t))
        for key, (i, t) in needed.items()
    }
    compiled = [(rule.weight, _compile(block, rule.antecedent)) for block, rule in rules]

    def f(X: np.ndarray) -> np.ndarray:
        with silenced():
            mu = {
                key: np.ones(len(X)) if k is None else k(X[:, i])
                for key, (i, k) in kernels.items()
            }
            out = np.zeros(len(X))
            for w, antecedent in compiled:
                out = np.fmax(out, np.nan_to_num(w * antecedent(mu), nan=0.0))
        return out

    return f
