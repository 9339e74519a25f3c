"""Which outputs binary32 cannot reproduce to 1e-5 of their range, whatever the arithmetic.

Two classes, both properties of the semantics rather than of an implementation: the output
is a *discontinuous* function of the membership degrees (an operator or selection that jumps
when a degree crosses an edge or another degree), or it is *ill-conditioned* in them (a
Tsukamoto inverse whose derivative is unbounded as the degree reaches the term's height).
binary32 rounds every degree by up to 6e-8 relative; near those points the rounding decides
a different branch (any size of error) or is amplified to ~sqrt(6e-8) ~ 2.4e-4 of the term's
span. Computing more carefully in float does not help: the degree itself is off. The float C
header states these outputs (fuzzydsl.backends.c).

Naming an output is a property of the system; whether a given row is near such a point is a
property of the row: :func:`degree_sensitivity` evaluates the reference with every degree
moved by a few binary32 rounding units and reports how far each output moves. The float
fuzzer exempts only the named outputs on the rows where that is more than its tolerance;
elsewhere they are held to it like any other output.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzydsl.ir import nodes as ir
from fuzzydsl.passes.tables import block_rules
from fuzzydsl.semantics.kinds import is_integral
from fuzzydsl.semantics.reference import ReferenceEvaluator

#: norms with a jump: drastic ones at a degree of exactly 1, nilpotent ones at a + b = 1
DISCONTINUOUS_NORMS = frozenset(
    {"drastic_product", "drastic_sum", "nilpotent_minimum", "nilpotent_maximum"})
#: activations that select rules by comparing degrees (ties, thresholds)
SELECTING_ACTIVATIONS = frozenset({"highest", "lowest", "threshold", "first", "last"})
#: defuzzifiers that pick a point of the maximum plateau (ties between clipped terms)
MAXIMA_DEFUZZIFIERS = frozenset(
    {"smallest_of_maximum", "largest_of_maximum", "mean_of_maximum"})
#: the bisector picks the grid point where the cumulative area is closest to half the
#: total: two points straddling half tie (a plateau of an odd number of points: 6/13 and
#: 7/13), and the last bits of the sums decide
STRADDLING_DEFUZZIFIERS = frozenset({"bisector"})
#: Tsukamoto inverses with an unbounded derivative as the degree reaches the height
#: (log(h/w - 1), sqrt(h - w), sqrt(1 - w^2))
SINGULAR_INVERSES = frozenset({"sigmoid", "s_shape", "z_shape", "arc"})
#: a "not" cancels: binary32 holds a degree within 2^-25 of 1 as 1 (and rounds 1 - d to a
#: multiple of 2^-24 below 1), so "not" of it is 0 or off by up to 6e-8 absolute, any
#: relative error of a small degree ("not not" of 4e-11 is 0 in binary32); a weighted
#: output whose weights are all such degrees, or a centroid of such a set, jumps to NaN
CANCELLING_NOT = ("not of a degree near 1 (binary32 holds a degree within 2^-25 of 1 as 1: "
                  "1 - d is 0 or off by 6e-8, all of a small degree)")


def _has_not(a: ir.Antecedent) -> bool:
    if isinstance(a, ir.Proposition):
        # "not any" is a constant 0: nothing to cancel
        return "not" in a.hedges and a.hedges[-1:] != ("any",)
    return _has_not(a.left) or _has_not(a.right)


def _antecedent_ops(a: ir.Antecedent, out: set[str]) -> None:
    if isinstance(a, ir.And | ir.Or):
        out.add("and" if isinstance(a, ir.And) else "or")
        _antecedent_ops(a.left, out)
        _antecedent_ops(a.right, out)


def float_ill_conditioned(system: ir.System) -> dict[str, str]:
    """``{output name: reason}`` for the outputs whose float evaluation may differ from
    double by more than 1e-5 of the range because of the two classes above."""
    reasons: dict[str, list[str]] = {}

    def note(name: str, why: str) -> None:
        if why not in reasons.setdefault(name, []):
            reasons[name].append(why)

    by_name = {o.name: o for o in system.outputs}
    for b in system.blocks:
        if not b.enabled:
            continue
        rules = [r for r in block_rules(b) if r.enabled]
        ops: set[str] = set()
        for r in rules:
            _antecedent_ops(r.antecedent, ops)
        jumps = []
        if "and" in ops and b.conjunction in DISCONTINUOUS_NORMS:
            jumps.append(f"conjunction {b.conjunction}")
        if "or" in ops and b.disjunction in DISCONTINUOUS_NORMS:
            jumps.append(f"disjunction {b.disjunction}")
        if b.activation is not None and b.activation.kind in SELECTING_ACTIVATIONS:
            jumps.append(f"activation {b.activation.kind} (a degree at its threshold or tied)")
        for r in rules:
            for c in r.consequents:
                o = by_name.get(c.variable)
                if o is None:
                    continue
                for j in jumps:
                    note(o.name, j)
                if _has_not(r.antecedent) or any("not" in k.hedges for k in r.consequents):
                    # consequents carry the hedged degree on: every output of the rule
                    note(o.name, CANCELLING_NOT)
                if is_integral(o) and b.implication in DISCONTINUOUS_NORMS:
                    note(o.name, f"implication {b.implication}")
    for o in system.outputs:
        if not o.enabled or o.defuzzifier is None:
            continue
        if is_integral(o):
            if o.aggregation in DISCONTINUOUS_NORMS:
                note(o.name, f"aggregation {o.aggregation}")
            if o.defuzzifier.kind in MAXIMA_DEFUZZIFIERS:
                note(o.name, f"{o.defuzzifier.kind} (ties between clipped terms)")
            if o.defuzzifier.kind in STRADDLING_DEFUZZIFIERS and o.defuzzifier.grid != "exact":
                note(o.name, f"{o.defuzzifier.kind} (two grid points straddling half the "
                     "area tie)")
        elif o.defuzzifier.weighting != "takagi_sugeno":
            singular = sorted({t.kind for t in o.terms if t.kind in SINGULAR_INVERSES})
            if singular:
                note(o.name, "Tsukamoto inverse of " + "/".join(singular)
                     + " (unbounded slope as the degree reaches the height)")
    return {o.name: "; ".join(reasons[o.name]) for o in system.outputs if o.name in reasons}


#: how far the probe moves each degree, relative: 8 binary32 units in the last place, more
#: than float's own error of a membership, a norm or a hedge on it
DEGREE_REL = 2.0 ** -20
#: binary32's smallest normal number: smaller degrees lose precision, below 1.4e-45 vanish
FLOAT_NORMAL = float(np.finfo(np.float32).tiny)


class _Nudged(ReferenceEvaluator):
    """The reference evaluator with every antecedent degree (memberships before, between and
    after their hedges, normed), every activation degree and every output membership on the
    integration grid multiplied by ``1 + rel * sign``, signs per ``mode``: all up, all down,
    or drawn per degree; degrees in [0, 1] stay there (a jump at 1 is reached). Mode
    ``flush``: degrees and values of the aggregated set on the grid below ``tiny``
    (binary32's normal range by default) become 0 instead (a jump at 0).

    Modes ``snap``, ``snap_left``, ``snap_right``: degrees as they are, but the values of the
    aggregated set within ``rel`` of its maximum all become that maximum, or only the first
    or the last of those not equal to it does and the others fall to just below it: the
    extremes of where the maxima methods land when rounding reorders or equates
    near-maximal values (binary32 holds a plateau of an einstein sum near 1, whose double
    values fall by 4e-9 per point, as equal values, and the largest of maximum moves to the
    plateau's other end). Modes ``lean_left``, ``lean_right``: the aggregated set tilted by
    ``rel`` from one end to the other (a bisector's tie)."""

    def __init__(self, system: ir.System, rel: float, mode: str, seed: int = 0,
                 tiny: float = FLOAT_NORMAL) -> None:
        super().__init__(system)
        self._rel, self._mode, self._tiny = rel, mode, tiny
        self._rng = np.random.default_rng(seed)

    def _nudge(self, d: float) -> float:
        if not np.isfinite(d) or d == 0.0 or self._mode.startswith(("snap", "lean")):
            return d
        if self._mode == "flush":
            return 0.0 if abs(d) < self._tiny else d
        sign = {"up": 1.0, "down": -1.0}.get(self._mode) or float(self._rng.choice((-1, 1)))
        moved = d * (1.0 + sign * self._rel)
        return float(np.clip(moved, 0.0, 1.0)) if 0.0 <= d <= 1.0 else moved

    def _degree(self, node: ir.Antecedent, block: ir.RuleBlock, r: Any) -> float:
        return self._nudge(super()._degree(node, block, r))

    def _hedged(self, hedges: tuple[str, ...], y: float) -> float:
        # between two hedges too: binary32 rounds "not not m" of m = 4e-11 to 0 (1 - m is 1),
        # a degree moved up to 1 before the outer "not" is that rounding
        for k, name in enumerate(reversed(hedges)):
            y = super()._hedged((name,), y if k == 0 else self._nudge(y))
        return y

    def _membership(self, term: ir.Term, var: ir.InputVariable, r: Any) -> float:
        # before the hedges too: "not" of a membership 6e-8 below 1 is all rounding (binary32
        # may hold it as 1, and "lowest" then picks another rule), and binary32 loses a
        # spike's exp(-118) even where "somewhat" of it (1e-26) would be a normal number
        return self._nudge(super()._membership(term, var, r))

    def _trigger(self, rule: ir.Rule, degree: float, block: ir.RuleBlock, r: Any) -> None:
        super()._trigger(rule, self._nudge(degree), block, r)

    def _on_grid(self, term: ir.Term, x: np.ndarray, r: Any) -> np.ndarray:
        # the grid memberships too: near-ties between them decide the maxima methods
        return self._nudge_all(np.asarray(super()._on_grid(term, x, r), dtype=float))

    def _nudge_all(self, mu: np.ndarray) -> np.ndarray:
        """:meth:`_nudge` of every element (one sign drawn per element in mode random)."""
        if not mu.size or self._mode.startswith(("snap", "lean")):
            return mu
        if self._mode == "flush":
            return np.where(np.abs(mu) < self._tiny, 0.0, mu)
        sign = {"up": 1.0, "down": -1.0}.get(self._mode)
        signs = (np.full(mu.shape, sign) if sign is not None
                 else self._rng.choice((-1.0, 1.0), size=mu.shape))
        with np.errstate(invalid="ignore", over="ignore"):
            moved = mu * (1.0 + signs * self._rel)
            moved = np.where((mu >= 0.0) & (mu <= 1.0), np.clip(moved, 0.0, 1.0), moved)
        return np.where(np.isfinite(mu) & (mu != 0.0), moved, mu)

    def _aggregated(self, y: np.ndarray) -> np.ndarray:
        # the joined values are rounded too, and a flat norm (a sum norm near 1 compresses
        # its inputs' differences) leaves values a few units apart that binary32 may hold
        # equal or in either order: the maxima methods may then pick any of them
        y = np.asarray(y, dtype=float)
        if not y.size or not np.all(np.isfinite(y)):
            return y
        if self._mode == "flush":
            return np.where(np.abs(y) < self._tiny, 0.0, y)
        if self._mode.startswith("lean"):
            # more weight to one side, by rel from end to end: moves the cumulative area
            # by ~rel, which decides a bisector between two points that straddle half
            tilt = np.linspace(1.0, -1.0, y.size) * (1 if self._mode == "lean_left" else -1)
            return y * (1.0 + self._rel * tilt)
        top = float(np.max(y))
        if not self._mode.startswith("snap") or not top > 0.0:
            return y
        near = y >= top * (1.0 - self._rel)
        if self._mode == "snap":
            return np.where(near, top, y)
        # the first or the last near-maximal point alone at the top, the others just below:
        # not one tied with the maximum in double (a clipped plateau: min(d, 1) is d in
        # binary32 too, its points stay tied), and nothing moves when all are such ties
        free = np.flatnonzero(near & (y != top))
        if not free.size:
            return y
        y = np.where(near, top * (1.0 - self._rel), y)
        y[free[0 if self._mode == "snap_left" else -1]] = top
        return y


def degree_sensitivity(system: ir.System, X: Any, rel: float = DEGREE_REL,
                       draws: int = 4, tiny: float = FLOAT_NORMAL) -> np.ndarray:
    """``(N, n_outputs)``: the largest change of each output of the reference evaluation of
    rows ``X`` when every degree moves by ``rel`` (all up, all down, and ``draws`` random sign
    patterns), those below ``tiny`` become 0, or the aggregated set's values within ``rel`` of
    its maximum are tied or ordered either way, or the set leans by ``rel`` to one side, as a
    fraction of the larger of
    the output's range and its value; ``inf`` where a number becomes NaN or back. Large where
    the row is near a jump or a singular slope of the output in the degrees (the outputs
    :func:`float_ill_conditioned` names), ~``rel`` times a modest factor elsewhere. With
    ``rel`` ~ 2^-44 and ``tiny`` double's smallest normal number it finds the rows where even
    double's last bits decide (two libm ``exp`` one ulp apart, ``(1 + x) - x`` next to 1 under
    a drastic norm)."""
    X = np.asarray(X, dtype=float)
    base = ReferenceEvaluator(system).evaluate(X)
    width = np.array([max(o.maximum - o.minimum, 1e-300) for o in system.outputs])
    modes = [("up", 0), ("down", 0), ("flush", 0), ("snap", 0), ("snap_left", 0),
             ("snap_right", 0), ("lean_left", 0), ("lean_right", 0)] + [
        ("random", k) for k in range(draws)]
    worst = np.zeros_like(base)
    with np.errstate(invalid="ignore", over="ignore"):
        scale = np.maximum(width, np.abs(base))
        for mode, seed in modes:
            y = _Nudged(system, rel, mode, seed, tiny).evaluate(X)
            d = np.where(y == base, 0.0, np.abs(y - base) / scale)
            d = np.where(np.isnan(y) != np.isnan(base), np.inf,
                         np.where(np.isnan(y) & np.isnan(base), 0.0, d))
            worst = np.maximum(worst, np.nan_to_num(d, nan=np.inf))
    return worst
