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
    num, den = em.tmp("num"), em.tmp("den")
    em.emit(f"{R} {num} = {zero};")
    em.emit(f"{R} {den} = {zero};")
    g1, g2 = (L(g) for g in exact.GL2)
    for piece in form.pieces:
        live = exact.active(form, piece, terms, aggregation=agg, implications=aimps)
        if not live:
            continue
        h = piece.hi - piece.lo
        calls: list[tuple[str, str, str]] = []
        for a in live:
            c0, c1, c2 = piece.coef[terms[a]]
            if c1 == 0.0 and c2 == 0.0:
                continue  # constant: meets its degree nowhere inside
            d = acts[a][2]
            if aimps[a] == "minimum":
                calls.append((f"{L(c0)} - {d}", L(c1), L(c2)))
            elif aimps[a] == "bounded_difference":
                calls.append((f"{L(c0)} - ({L(1.0)} - {d})", L(c1), L(c2)))
        if agg == "maximum":
            for i, a in enumerate(live):
                for b in live[i + 1:]:
                    if terms[a] == terms[b] and aimps[a] == aimps[b]:
                        continue
                    ca, cb = piece.coef[terms[a]], piece.coef[terms[b]]
                    for al_a, be_a in _c_branches(em, aimps[a], acts[a][2]):
                        for al_b, be_b in _c_branches(em, aimps[b], acts[b][2]):
                            e = _combine(em, al_a, be_a, ca, al_b, be_b, cb)
                            if e is not None:
                                calls.append(e)
        em.emit(f"{{ /* piece [{piece.lo!r}, {piece.hi!r}] */")
        em.ind += 1
        lo = L(piece.lo)

        def y_lines(t: str, y: str, piece: exact.Piece = piece,
                    live: list[int] = live) -> None:
            em.emit(f"{R} {y} = {zero};")
            for a in live:
                mu = _poly(em, piece.coef[terms[a]], t)
                val = _implied(em, aimps[a], acts[a][2], mu)
                if agg == "maximum":
                    tv = em.tmp("v")
                    em.emit(f"const {R} {tv} = {val};")
                    em.emit(f"if ({tv} > {y}) {{ {y} = {tv}; }}")
                else:
                    em.emit(f"{y} += {val};")

        if not calls:
            w = L(h)
            t1, t2 = em.tmp("t"), em.tmp("t")
            em.emit(f"const {R} {t1} = {L(exact.GL2[0] * h)};")
            em.emit(f"const {R} {t2} = {L(exact.GL2[1] * h)};")
            y1, y2 = em.tmp("y"), em.tmp("y")
            y_lines(t1, y1)
            y_lines(t2, y2)
            em.emit(f"{den} += {w} * ({y1} + {y2});")
            em.emit(f"{num} += {w} * (({lo} + {t1}) * {y1} + ({lo} + {t2}) * {y2});")
        else:
            roots, sort = em.x.h("qroots"), em.x.h("sort_reals")
            cut, nc, k = em.tmp("cut"), em.tmp("nc"), em.tmp("k")
            em.emit(f"{R} {cut}[{2 * len(calls)}];")
            em.emit(f"int {nc} = 0;")
            em.emit(f"int {k};")
            for e0, e1, e2 in calls:
                em.emit(f"{nc} = {roots}({e0}, {e1}, {e2}, {L(h)}, {cut}, {nc});")
            em.emit(f"{sort}({cut}, {nc});")
            em.emit(f"for ({k} = 0; {k} <= {nc}; ++{k}) {{")
            em.ind += 1
            u0, u1, w = em.tmp("u"), em.tmp("u"), em.tmp("h")
            em.emit(f"const {R} {u0} = ({k} == 0) ? {zero} : {cut}[{k} - 1];")
            em.emit(f"const {R} {u1} = ({k} == {nc}) ? {L(h)} : {cut}[{k}];")
            em.emit(f"const {R} {w} = {u1} - {u0};")
            t1, t2 = em.tmp("t"), em.tmp("t")
            em.emit(f"const {R} {t1} = {u0} + {g1} * {w};")
            em.emit(f"const {R} {t2} = {u0} + {g2} * {w};")
            y1, y2 = em.tmp("y"), em.tmp("y")
            y_lines(t1, y1)
            y_lines(t2, y2)
            em.emit(f"{den} += {w} * ({y1} + {y2});")
            em.emit(f"{num} += {w} * (({lo} + {t1}) * {y1} + ({lo} + {t2}) * {y2});")
            em.ind -= 1
            em.emit("}")
        em.ind -= 1
        em.emit("}")
    em.emit(f"{v} = ({den} > {zero}) ? {num} / {den} : {L(math.nan)};")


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
