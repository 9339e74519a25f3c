"""Which outputs binary32 cannot reproduce to 1e-5 of their range, whatever the arithmetic.

Two classes, both properties of the semantics rather than of an implementation: the output
is a *discontinuous* function of the membership degrees (an operator or selection that jumps
when a degree crosses an edge or another degree), or it is *ill-conditioned* in them (a
Tsukamoto inverse whose derivative is unbounded as the degree reaches the term's height).
binary32 rounds every degree by up to 6e-8 relative; near those points the rounding decides
a different branch (any size of error) or is amplified to ~sqrt(6e-8) ~ 2.4e-4 of the term's
span. Computing more carefully in float does not help: the degree itself is off. The float C
header states these outputs (fuzzydsl.backends.c), and the float fuzzer exempts exactly them.
"""

from __future__ import annotations

from fuzzydsl.ir import nodes as ir
from fuzzydsl.passes.tables import block_rules
from fuzzydsl.semantics.kinds import is_integral

#: norms with a jump: drastic ones at a degree of exactly 1, nilpotent ones at a + b = 1
DISCONTINUOUS_NORMS = frozenset(
    {"drastic_product", "drastic_sum", "nilpotent_minimum", "nilpotent_maximum"})
#: activations that select rules by comparing degrees (ties, thresholds)
SELECTING_ACTIVATIONS = frozenset({"highest", "lowest", "threshold"})
#: defuzzifiers that pick a point of the maximum plateau (ties between clipped terms)
MAXIMA_DEFUZZIFIERS = frozenset(
    {"smallest_of_maximum", "largest_of_maximum", "mean_of_maximum"})
#: Tsukamoto inverses with an unbounded derivative as the degree reaches the height
#: (log(h/w - 1), sqrt(h - w), sqrt(1 - w^2))
SINGULAR_INVERSES = frozenset({"sigmoid", "s_shape", "z_shape", "arc"})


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
            jumps.append(f"activation {b.activation.kind} (ties between degrees)")
        for r in rules:
            for c in r.consequents:
                o = by_name.get(c.variable)
                if o is None:
                    continue
                for j in jumps:
                    note(o.name, j)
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
        elif o.defuzzifier.weighting != "takagi_sugeno":
            singular = sorted({t.kind for t in o.terms if t.kind in SINGULAR_INVERSES})
            if singular:
                note(o.name, "Tsukamoto inverse of " + "/".join(singular)
                     + " (unbounded slope as the degree reaches the height)")
    return {o.name: "; ".join(reasons[o.name]) for o in system.outputs if o.name in reasons}
