"""Exact (closed-form) centroid of an integral output, emitted from the shared lowered form.

:func:`fuzzydsl.semantics.exact.lower` cuts the output range into pieces on which every term
is a quadratic in ``t = x - lo``; this module writes, per piece, the run-time cut points
(roots of quadratics, the ``qroots`` helper), sorts them, and integrates ``y`` and ``x y`` on
each sub-interval with the two-point Gauss-Legendre rule, as the NumPy backend does.

For ``maximum`` aggregation the activations of one term (and implication) are joined first:
``max_k I(d_k, mu) = I(max_k d_k, mu)`` for the supported implications (all are
non-decreasing in ``d``), which leaves fewer cut points and the same set.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from fuzzydsl.errors import FzError
from fuzzydsl.semantics import exact

if TYPE_CHECKING:
    from fuzzydsl.backends.c.emit import _Emitter, _Out


def _poly(em: _Emitter, c: tuple[float, float, float], t: str) -> str:
    L = em.L
    c0, c1, c2 = c
    if c2 != 0.0:
        return f"({L(c0)} + {t} * ({L(c1)} + {t} * {L(c2)}))"
    if c1 != 0.0:
        return f"({L(c0)} + {L(c1)} * {t})"
    return L(c0)


def _implied(em: _Emitter, imp: str, d: str, mu: str) -> str:
    if imp == "minimum":
        return f"({d} < {mu} ? {d} : {mu})"
    if imp == "algebraic_product":
        return f"{d} * {mu}"
    v = f"{d} + {mu} - {em.L(1.0)}"
    return f"(({v}) > {em.L(0.0)} ? ({v}) : {em.L(0.0)})"


def emit_exact(em: _Emitter, o: _Out, v: str) -> None:
    """The exact centroid of output ``o`` into local ``v``."""
    var = o.var
    dfz = var.defuzzifier
    assert dfz is not None
    if dfz.kind != "centroid":
        raise FzError(f"output '{var.name}': the C backend integrates only the centroid exactly "
                      f"(not the {dfz.kind})", dfz.span or var.span,
                      hint="use a resolution for this output, or the NumPy backend")
    agg = str(var.aggregation)
    imps = [str(s.implication) for s in o.slots]
    form = exact.lower(var, imps)
    R, L = em.R, em.L
    zero = L(0.0)
    index = {t.name: j for j, t in enumerate(var.terms)}
    # activations: (term index, implication, degree local)
    acts: list[tuple[int, str, str]] = []
    if agg == "maximum":
        joined: dict[tuple[int, str], str] = {}
        for s in o.slots:
            key = (index[s.term.name], str(s.implication))
            if key not in joined:
                joined[key] = em.tmp("w")
                em.emit(f"{R} {joined[key]} = {zero};")
            w = joined[key]
            upd = f"if ({s.degree} > {w}) {{ {w} = {s.degree}; }}"
            em.emit(upd if s.flag is None else f"if ({s.flag}) {{ {upd} }}")
        acts = [(t, imp, w) for (t, imp), w in joined.items()]
    else:
        for s in o.slots:
            d = s.degree
            if s.flag is not None:
                d = em.const("w", f"{s.flag} ? {s.degree} : {zero}")
            acts.append((index[s.term.name], str(s.implication), d))
    terms = [a[0] for a in acts]
    aimps = [a[1] for a in acts]
    pieces = [pc for pc in form.pieces
              if exact.active(form, pc, terms, aggregation=agg, implications=aimps)]
    if not pieces:
        em.emit(f"{v} = {L(math.nan)}; /* no term is non-zero on the range */")
        return
    na = len(acts)
    # the cut points one piece can have: two per quadratic (clips; pairs of branches)
    per = [2 if imp in ("minimum", "bounded_difference") else 0 for imp in aimps]
    n_cut = sum(per)
    if agg == "maximum":
        nb = [2 if imp == "minimum" else 1 for imp in aimps]
        n_cut += sum(2 * nb[a] * nb[b] for a in range(na) for b in range(a + 1, na))
    code = {"minimum": 0.0, "algebraic_product": 1.0, "bounded_difference": 2.0}
    lo_t = _table(em, "lo", [L(pc.lo) for pc in pieces])
    h_t = _table(em, "h", [L(pc.hi - pc.lo) for pc in pieces])
    c_t = _table(em, "c", [L(c) for pc in pieces for t in terms for c in pc.coef[t]])
    i_t = _table(em, "imp", [L(code[i]) for i in aimps])
    for helper in ("qroots", "sort_reals", "exact_y", "exact_branch", "exact_off"):
        em.x.h(helper)
    fn = em.x.h("exact_centroid")
    dv, cut = em.tmp("dv"), em.tmp("cut")
    em.emit(f"{R} {cut}[{max(n_cut, 1)}];")
    em.emit(f"const {R} {dv}[{na}] = {{{', '.join(a[2] for a in acts)}}};")
    em.emit(f"{v} = {fn}({len(pieces)}, {lo_t}, {h_t}, {c_t}, {na}, {i_t}, "
            f"{0 if agg == 'maximum' else 1}, {dv}, {cut});")


def _table(em: _Emitter, stem: str, literals: list[str]) -> str:
    """A ``static const`` table of these literals: an existing one when equal (outputs with
    the same terms share their pieces)."""
    for name, lits in em.x.tables:
        if lits == literals:
            return name
    name = em.names.helper(f"g{len(em.x.tables)}_{stem}")
    em.x.tables.append((name, literals))
    return name


def _c_branches(em: _Emitter, imp: str, d: str) -> list[tuple[str | None, str | None]]:
    """``alpha + beta mu`` branches of ``I(d, mu)`` as C expressions (None: 0; beta ``"1"``
    is the literal one)."""
    if imp == "minimum":
        return [(d, None), (None, "1")]
    if imp == "algebraic_product":
        return [(None, d)]
    return [(f"({d} - {em.L(1.0)})", "1")]


def _combine(em: _Emitter, al_a: str | None, be_a: str | None, ca: tuple[float, float, float],
             al_b: str | None, be_b: str | None, cb: tuple[float, float, float]
             ) -> tuple[str, str, str] | None:
    """C coefficients of ``(al_a + be_a mu_a) - (al_b + be_b mu_b)``, None when it is a
    constant (no root to find)."""
    L = em.L

    def scaled(be: str | None, c: float) -> str | None:
        if be is None or c == 0.0:
            return None
        return L(c) if be == "1" else f"{be} * {L(c)}"

    def diff(x: str | None, y: str | None) -> str | None:
        if x is None and y is None:
            return None
        if y is None:
            return f"({x})"
        if x is None:
            return f"(-({y}))"
        return f"(({x}) - ({y}))"

    e1 = diff(scaled(be_a, ca[1]), scaled(be_b, cb[1]))
    e2 = diff(scaled(be_a, ca[2]), scaled(be_b, cb[2]))
    if e1 is None and e2 is None:
        return None
    parts = [x for x in (al_a and f"({al_a})", al_b and f"(-({al_b}))",
                         scaled(be_a, ca[0]),
                         (lambda q: q and f"(-({q}))")(scaled(be_b, cb[0]))) if x]
    e0 = " + ".join(parts) if parts else L(0.0)
    return e0, e1 or L(0.0), e2 or L(0.0)
