r"""Exact (closed-form) integral defuzzification: ``defuzzify centroid exact``.

The sampled defuzzifiers approximate integrals of the aggregated set
:math:`y(x) = S_k I(d_k, \mu_k(x))` on a grid. Here they are computed without sampling,
for the terms whose membership is a polynomial of degree <= 2 between fixed breakpoints
(:data:`PIECEWISE_POLYNOMIAL`: triangle, trapezoid, rectangle, ramp, s/z-shape, Π-shape with
non-overlapping flanks, binary, constant, discrete) and for

* implication ``minimum`` (clip), ``algebraic_product`` (scale), ``bounded_difference``;
* aggregation ``maximum`` or ``unbounded_sum``.

The lowered form (:func:`lower`, shared by the NumPy backend and the C emitter) cuts the
output range at every breakpoint of every term into *pieces*; on a piece each term is a
quadratic ``c0 + c1 t + c2 t^2`` in the local coordinate ``t = x - lo``. At run time each
piece is cut further where the aggregated set changes formula: where a clipped term meets its
degree (``mu_k = d_k``; ``mu_k = 1 - d_k`` for the bounded difference) and, for ``maximum``,
where two implied sets cross (every pair of their branches). Those points are roots of
quadratics (closed form, :func:`quadratic_roots`). Between consecutive cut points ``y`` is a
single polynomial of degree <= 2, so the two-point Gauss–Legendre rule integrates ``y`` and
``x y`` (degree <= 3) exactly: the only error is floating-point rounding (relative ~1e-15 of
the range for the centroid). Cut points that are not real changes of formula are harmless.

Bisector: the point where the cumulative area is half the total, solved inside its sub-interval
by bisection on the exact local integral (to the last bit of the sub-interval). Maxima:
the maximum of each sub-interval's quadratic (ends or vertex); the smallest/largest point where
it is attained, and for the mean the measure-weighted mean of the maximal set (the mean of its
points when it has no length). Within ``1e-12`` of the maximum counts as maximal.

Terms with no closed form here (Gaussian, bell, sigmoid, cosine, spike, semi-ellipse... and a
Π-shape whose flanks overlap) are replaced by a piecewise-quadratic interpolant, built once
at lowering by adaptive bisection until it is within :data:`QUADRATURE_TOL` (times the term's
height) of the term at 17 points of every piece; pieces where the term stays below that are
0. Everything above then holds for the interpolant, so the one error is that of the
memberships, ``eps`` = :data:`QUADRATURE_TOL` x height (checked at those points, not proven
between them). Since ``I`` and ``maximum`` are 1-Lipschitz in ``mu`` (a sum: K-Lipschitz for K
activations), ``|y~ - y| <= K eps`` and the centroid moves by at most

    |c~ - c| = |int (x - c) (y~ - y) dx| / int y~ <= K eps (hi - lo)^2 / int y~

(:func:`centroid_bound`), i.e. ``K eps (hi - lo) / mean(y~)`` of the range: about 1e-8 of it
for a set of mean height 0.1. The bisector and the maxima are those of the interpolant (no
bound in ``x``: a flat top may move anywhere along it). A term the interpolant cannot follow
in :data:`MAX_APPROX_PIECES` pieces (a jump, an unbounded slope) is refused.

Outside these conditions (algebraic/bounded sums; function and Takagi-Sugeno terms; infinite
ranges) :func:`lower` raises :class:`FzError` saying why: use a resolution.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir
from fuzzydsl.semantics.terms import discrete_points, term_membership

Array = np.ndarray

#: term kinds with polynomial pieces of degree <= 2, and that degree
PIECEWISE_POLYNOMIAL: dict[str, int] = {
    "triangle": 1, "trapezoid": 1, "rectangle": 0, "ramp": 1, "binary": 0, "constant": 0,
    "discrete": 1, "s_shape": 2, "z_shape": 2, "pi_shape": 2,
}
EXACT_IMPLICATIONS = ("minimum", "algebraic_product", "bounded_difference")
EXACT_AGGREGATIONS = ("maximum", "unbounded_sum")
#: two-point Gauss-Legendre nodes on [0, 1] (weights 1/2 each): exact for degree <= 3
GL2 = (0.5 - 0.5 / math.sqrt(3.0), 0.5 + 0.5 / math.sqrt(3.0))
#: relative tolerance of "equal to the maximum" for the maxima defuzzifiers
MAX_TOL = 1e-12
#: largest error (times the term's height) of the interpolant of a term with no closed form
QUADRATURE_TOL = 1e-8
#: most pieces one term's interpolant may have
MAX_APPROX_PIECES = 4096
#: kinds that are no function of the output's x alone (no integral to approximate)
NOT_APPROXIMABLE = frozenset({"constant", "linear", "function"})


def breakpoints(term: ir.Term) -> list[float]:
    """Where the term's formula changes (may lie outside the output range)."""
    k, p = term.kind, [float(v) for v in term.params]
    if k in ("triangle", "trapezoid", "rectangle", "ramp"):
        return p
    if k in ("s_shape", "z_shape"):
        return [p[0], 0.5 * (p[0] + p[1]), p[1]]
    if k == "pi_shape":
        bl, tl, tr, br = p
        return [bl, 0.5 * (bl + tl), tl, tr, 0.5 * (tr + br), br]
    if k == "binary":
        return [p[0]]
    if k == "discrete":
        return [float(v) for v in discrete_points(term.params)[0]]
    return []


@dataclass(frozen=True)
class Piece:
    """``[lo, hi]`` of the output range with each term's quadratic in ``t = x - lo``.

    ``coef[j]`` = ``(c0, c1, c2)`` of term ``j`` (the output's term order); ``zero[j]``: the
    term is 0 on the whole piece.
    """

    lo: float
    hi: float
    coef: tuple[tuple[float, float, float], ...]
    zero: tuple[bool, ...]


@dataclass(frozen=True)
class ExactForm:
    """The lowered form of an output for exact integration."""

    minimum: float
    maximum: float
    pieces: tuple[Piece, ...]
    terms: tuple[str, ...]
    #: the largest membership error of the pieces (0: closed form; see the module docstring)
    tolerance: float = 0.0


def _why_not(o: ir.OutputVariable, implications: Sequence[str]) -> str | None:
    if not (math.isfinite(o.minimum) and math.isfinite(o.maximum) and o.minimum < o.maximum):
        return "its range is not finite and increasing"
    if o.aggregation not in EXACT_AGGREGATIONS:
        return (f"aggregation '{o.aggregation}' (exact integration supports "
                f"{', '.join(EXACT_AGGREGATIONS)})")
    for imp in implications:
        if imp not in EXACT_IMPLICATIONS:
            return (f"implication '{imp}' (exact integration supports "
                    f"{', '.join(EXACT_IMPLICATIONS)})")
    for t in o.terms:
        if t.kind in NOT_APPROXIMABLE and not closed_form(t):
            return f"term '{t.name}' is a {t.kind} term, not a fuzzy set of the output"
        if not all(math.isfinite(float(v)) or t.kind in ("triangle", "trapezoid")
                   for v in t.params):
            return f"term '{t.name}' has infinite parameters"
    return None


def closed_form(term: ir.Term) -> bool:
    """Whether the term is a polynomial of degree <= 2 between its breakpoints."""
    if term.kind not in PIECEWISE_POLYNOMIAL:
        return False
    return not (term.kind == "pi_shape" and float(term.params[1]) > float(term.params[2]))


def _membership(term: ir.Term, x: Array) -> Array:
    with np.errstate(all="ignore"):
        mu = np.asarray(term_membership(term, x), dtype=float)
    return np.broadcast_to(mu, x.shape).copy()


def _interpolants(term: ir.Term, a: Array, b: Array) -> tuple[Array, Array, Array]:
    """Per piece ``[a_i, b_i]``: the quadratic through the term at a quarter, half and three
    quarters (``(n, 3)`` coefficients in ``t = x - a_i``), its largest error at 17 points of
    the piece (ends included; inf where the term is not finite) and the term's largest
    magnitude there."""
    h = (b - a)[:, None]
    ts = np.array([0.25, 0.5, 0.75])[None, :] * h
    mu = _membership(term, a[:, None] + ts)
    d1 = (mu[:, 1] - mu[:, 0]) / (ts[:, 1] - ts[:, 0])
    d2 = (mu[:, 2] - mu[:, 1]) / (ts[:, 2] - ts[:, 1])
    c2 = (d2 - d1) / (ts[:, 2] - ts[:, 0])
    c1 = d1 - c2 * (ts[:, 0] + ts[:, 1])
    c0 = mu[:, 0] - c1 * ts[:, 0] - c2 * ts[:, 0] ** 2
    check = np.linspace(0.0, 1.0, 17)[None, :] * h
    want = _membership(term, a[:, None] + check)
    with np.errstate(all="ignore"):
        err = np.abs(c0[:, None] + check * (c1[:, None] + check * c2[:, None]) - want)
        err = np.where(np.isfinite(want) & np.isfinite(err), err, np.inf).max(axis=1)
        big = np.abs(want).max(axis=1)
    return np.stack([c0, c1, c2], axis=1), err, big


def approximate(term: ir.Term, lo: float, hi: float
                ) -> list[tuple[float, float, tuple[float, float, float]]]:
    """A piecewise-quadratic interpolant of a term with no closed form on ``[lo, hi]``:
    ``(a, b, (c0, c1, c2))`` pieces (``t = x - a``) within ``QUADRATURE_TOL x height`` of it at
    17 points of each piece, 0 where the term and the quadratic stay below half that. Starts
    from 64 equal pieces cut also at every parameter inside the range (centres, ends), then
    halves the pieces that are not yet close enough, all of one round at once."""
    eps = QUADRATURE_TOL * max(abs(float(term.height)), 1e-300)
    cuts = set(np.linspace(lo, hi, 65).tolist())
    cuts.update(float(v) for v in term.params if lo < float(v) < hi)
    edges = np.array(sorted(cuts))
    a, b = edges[:-1], edges[1:]
    done: list[tuple[float, float, tuple[float, float, float]]] = []
    while a.size:
        c, err, big = _interpolants(term, a, b)
        ok = err <= eps
        w = b - a
        zero = ok & (big <= 0.5 * eps) & (
            np.abs(c[:, 0]) + np.abs(c[:, 1]) * w + np.abs(c[:, 2]) * w * w <= 0.5 * eps)
        for i in np.flatnonzero(ok):
            coef = (0.0, 0.0, 0.0) if zero[i] else tuple(float(v) for v in c[i])
            done.append((float(a[i]), float(b[i]), coef))  # type: ignore[arg-type]
        a, b = a[~ok], b[~ok]
        m = 0.5 * (a + b)
        stuck = ~((a < m) & (m < b))
        if np.any(stuck) or len(done) + 2 * a.size > MAX_APPROX_PIECES:
            where = float(a[np.argmax(stuck)]) if np.any(stuck) else float(a[0])
            raise FzError(f"term '{term.name}' ({term.kind}) has no piecewise-quadratic "
                          f"interpolant within {QUADRATURE_TOL:g} of its height in "
                          f"{MAX_APPROX_PIECES} pieces (near x = {where!r})", term.span,
                          hint="use a resolution instead of 'exact'")
        a, b = np.concatenate([a, m]), np.concatenate([m, b])
    done.sort(key=lambda p: p[0])
    return done


def _pieces_of(approx: list[tuple[float, float, tuple[float, float, float]]], lo: Array,
               hi: Array) -> Array:
    """The interpolant on each ``[lo_i, hi_i]`` (each inside one of its pieces) in
    ``t = x - lo_i`` (``(n, 3)``)."""
    starts = np.array([p[0] for p in approx])
    ends = np.array([p[1] for p in approx])
    coef = np.array([p[2] for p in approx], dtype=float).reshape(-1, 3)
    k = np.maximum(np.searchsorted(starts, lo, side="right") - 1, 0)
    assert np.all((starts[k] <= lo) & (hi <= ends[k]))
    s = lo - starts[k]
    c0, c1, c2 = coef[k, 0], coef[k, 1], coef[k, 2]
    # c0 + c1 u + c2 u^2 in t = u - s
    return np.stack([c0 + s * (c1 + s * c2), c1 + 2.0 * c2 * s, c2], axis=1)


def centroid_bound(form: ExactForm, area: Array, activations: int = 1) -> Array:
    """The stated bound on the error of the exact centroid (in x) from the interpolated
    terms: ``activations x tolerance x (hi - lo)^2 / area`` (0 for a closed form; pass the
    number of activations for a sum, 1 for maximum)."""
    with np.errstate(all="ignore"):
        w = form.maximum - form.minimum
        return np.where(form.tolerance > 0.0,
                        activations * form.tolerance * w * w / np.asarray(area, dtype=float),
                        0.0)


def _fit(term: ir.Term, lo: Array, hi: Array) -> Array:
    """The closed-form term's quadratic on each ``[lo_i, hi_i]`` in ``t = x - lo_i``
    (``(n, 3)``), interpolated at interior points (so a jump at an end does not matter),
    checked at two more."""
    deg = PIECEWISE_POLYNOMIAL[term.kind]
    h = (hi - lo)[:, None]
    ts = np.array([0.25, 0.5, 0.75])[None, :] * h
    mu = _membership(term, lo[:, None] + ts)
    if not np.all(np.isfinite(mu)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(mu), axis=1))[0])
        raise FzError(f"term '{term.name}' is not finite on [{lo[bad]!r}, {hi[bad]!r}]",
                      term.span)
    zero = np.zeros(len(lo))
    if deg == 0:
        c = np.stack([mu[:, 1], zero, zero], axis=1)
    elif deg == 1:
        c1 = (mu[:, 2] - mu[:, 0]) / (ts[:, 2] - ts[:, 0])
        c = np.stack([mu[:, 1] - c1 * ts[:, 1], c1, zero], axis=1)
    else:
        # Newton form through the three points, expanded
        d1 = (mu[:, 1] - mu[:, 0]) / (ts[:, 1] - ts[:, 0])
        d2 = (mu[:, 2] - mu[:, 1]) / (ts[:, 2] - ts[:, 1])
        c2 = (d2 - d1) / (ts[:, 2] - ts[:, 0])
        c1 = d1 - c2 * (ts[:, 0] + ts[:, 1])
        c0 = mu[:, 0] - c1 * ts[:, 0] - c2 * ts[:, 0] ** 2
        c = np.stack([c0, c1, c2], axis=1)
    check = np.array([0.1, 0.9])[None, :] * h
    want = _membership(term, lo[:, None] + check)
    got = c[:, :1] + check * (c[:, 1:2] + check * c[:, 2:3])
    scale = 1.0 + np.max(np.abs(mu), axis=1, keepdims=True)
    bad = ~np.all(np.abs(got - want) <= 1e-9 * scale, axis=1)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise FzError(f"term '{term.name}' is not a polynomial of degree {deg} on "
                      f"[{lo[i]!r}, {hi[i]!r}]", term.span)
    return c


def lower(o: ir.OutputVariable, implications: Sequence[str]) -> ExactForm:
    """The pieces of output ``o`` for exact integration (``implications``: those of the rule
    blocks that conclude on it); terms with no closed form by their interpolant. Raises
    :class:`FzError` where neither applies."""
    why = _why_not(o, implications)
    if why is not None:
        raise FzError(f"output '{o.name}' cannot be integrated exactly: {why}",
                      (o.defuzzifier.span if o.defuzzifier else None) or o.span,
                      hint="use a resolution instead of 'exact'")
    lo, hi = float(o.minimum), float(o.maximum)
    cuts = {lo, hi}
    approx = {}
    tol = 0.0
    for j, t in enumerate(o.terms):
        if closed_form(t):
            cuts.update(b for b in breakpoints(t) if lo < b < hi)
        else:
            approx[j] = approximate(t, lo, hi)
            cuts.update(p[0] for p in approx[j])
            tol = max(tol, QUADRATURE_TOL * abs(float(t.height)))
    edges = np.array(sorted(cuts))
    a, b = edges[:-1], edges[1:]
    a, b = a[b > a], b[b > a]
    per_term = [_pieces_of(approx[j], a, b) if j in approx else _fit(t, a, b)
                for j, t in enumerate(o.terms)]
    pieces = []
    for i in range(len(a)):
        coef = tuple((float(c[i, 0]), float(c[i, 1]), float(c[i, 2])) for c in per_term)
        zero = tuple(c == (0.0, 0.0, 0.0) for c in coef)
        pieces.append(Piece(float(a[i]), float(b[i]), coef, zero))
    return ExactForm(lo, hi, tuple(pieces), tuple(t.name for t in o.terms), tol)


# ------------------------------------------------------------------ run time (NumPy)


def quadratic_roots(c0: Array, c1: Array, c2: Array, h: float) -> tuple[Array, Array]:
    """The roots of ``c0 + c1 t + c2 t^2`` strictly inside ``(0, h)``, NaN where none (two
    per row; a linear or constant polynomial has at most one). Cancellation-free form."""
    with np.errstate(all="ignore"):
        c0, c1, c2 = np.broadcast_arrays(*(np.asarray(c, dtype=float) for c in (c0, c1, c2)))
        lin = c2 == 0.0
        r_lin = np.where(c1 != 0.0, -c0 / c1, np.nan)
        disc = c1 * c1 - 4.0 * c2 * c0
        sq = np.sqrt(np.where(disc >= 0.0, disc, np.nan))
        q = -0.5 * (c1 + np.where(c1 >= 0.0, sq, -sq))
        r1 = np.where(lin, r_lin, q / c2)
        r2 = np.where(lin, np.nan, np.where(q != 0.0, c0 / q, np.nan))
        ok1 = (r1 > 0.0) & (r1 < h)
        ok2 = (r2 > 0.0) & (r2 < h)
    return np.where(ok1, r1, np.nan), np.where(ok2, r2, np.nan)


def _branches(imp: str, d: Array) -> list[tuple[Array, Array]]:
    """The implied set ``I(d, mu)`` as branches ``alpha + beta mu`` (it is one of them)."""
    if imp == "minimum":
        return [(d, np.zeros_like(d)), (np.zeros_like(d), np.ones_like(d))]
    if imp == "algebraic_product":
        return [(np.zeros_like(d), d)]
    return [(d - 1.0, np.ones_like(d))]  # bounded_difference: max(0, d + mu - 1)


def _implied(imp: str, d: Array, mu: Array) -> Array:
    if imp == "minimum":
        return np.minimum(d, mu)
    if imp == "algebraic_product":
        return d * mu
    return np.maximum(0.0, d + mu - 1.0)


def active(form: ExactForm, piece: Piece, terms: Sequence[int], aggregation: str,
           implications: Sequence[str]) -> list[int]:
    """Activations (indices into ``terms``) that can change ``y`` on the piece: all, except
    for ``maximum`` with ``minimum``/``algebraic_product``, where a term that is 0 on the piece
    gives ``I(d, 0) <= 0`` and changes nothing (the aggregation starts from 0)."""
    skip = aggregation == "maximum"
    return [a for a, t in enumerate(terms)
            if not (skip and piece.zero[t] and implications[a] != "bounded_difference")]


def _chunk_cut_points(coef: Array, h: Array, implications: Sequence[str],
                      aggregation: str, same: Sequence[Sequence[bool]], D: Array) -> Array:
    """``(N, P, K)`` candidate points ``t`` in ``(0, h)`` of P pieces where ``y`` may change
    formula (NaN: none), unsorted. ``coef``: ``(P, A, 3)`` the activations' quadratics;
    ``same[a][b]``: activations of the same term and implication (they never cross)."""
    n, na = D.shape
    shape = (n, len(h))
    polys: list[tuple[Array, Array, Array]] = []
    for a in range(na):
        c0, c1, c2 = (coef[None, :, a, k] for k in range(3))
        d = D[:, a:a + 1]
        if implications[a] == "minimum":
            polys.append((c0 - d, c1, c2))
        elif implications[a] == "bounded_difference":
            polys.append((c0 - (1.0 - d), c1, c2))
    if aggregation == "maximum":
        for a in range(na):
            for b in range(a + 1, na):
                if same[a][b]:
                    continue
                ca, cb = coef[None, :, a, :], coef[None, :, b, :]
                for al_a, be_a in _branches(implications[a], D[:, a:a + 1]):
                    for al_b, be_b in _branches(implications[b], D[:, b:b + 1]):
                        polys.append((al_a - al_b + be_a * ca[..., 0] - be_b * cb[..., 0],
                                      be_a * ca[..., 1] - be_b * cb[..., 1],
                                      be_a * ca[..., 2] - be_b * cb[..., 2]))
    if not polys:
        return np.empty(shape + (0,))
    e0, e1, e2 = (np.stack([np.broadcast_to(p[k], shape) for p in polys], axis=2)
                  for k in range(3))
    r1, r2 = quadratic_roots(e0, e1, e2, h[None, :, None])
    return np.concatenate([r1, r2], axis=2)


def _chunk_y(coef: Array, implications: Sequence[str], aggregation: str, D: Array,
             t: Array) -> Array:
    """The aggregated set at local points ``t`` (``(N, P, ...)``) of P pieces."""
    y = np.zeros(t.shape)
    ext = (None, slice(None)) + (None,) * (t.ndim - 2)
    dext = (slice(None),) + (None,) * (t.ndim - 1)
    for a in range(D.shape[1]):
        c0, c1, c2 = (coef[:, a, k][ext] for k in range(3))
        mu = c0 + t * (c1 + t * c2)
        v = _implied(implications[a], D[:, a][dext], mu)
        y = np.maximum(y, v) if aggregation == "maximum" else y + v
    return y


@dataclass
class Cells:
    """Every row's sub-intervals ``[x0, x1]`` (``(N, S)``, global x; those of positive width
    in increasing order, zero-width padding where a row has fewer than another) and the set
    there: ``area``, ``moment`` (of ``x``) and the quadratic of ``y`` in
    ``s = x - x0`` (``q0, q1, q2``)."""

    x0: Array
    x1: Array
    area: Array
    moment: Array
    q: tuple[Array, Array, Array]


#: about how many floats one chunk of pieces may hold while it is cut and integrated
CHUNK_FLOATS = 1 << 21


def cells(form: ExactForm, terms: Sequence[int], implications: Sequence[str],
          aggregation: str, D: Array) -> Cells:
    """Cut every piece at its run-time points and integrate each sub-interval exactly.

    ``terms[a]``: the output term index of activation ``a`` (column ``a`` of ``D``, its
    triggered degree: 0 when not triggered). Pieces are handled a chunk at a time, all rows
    and all pieces of the chunk at once; the sub-intervals of zero width are left out."""
    D = np.atleast_2d(np.asarray(D, dtype=float))
    n, na = D.shape
    live = [pc for pc in form.pieces if active(form, pc, terms, aggregation, implications)]
    if not live or na == 0:
        z = np.zeros((n, 0))
        return Cells(z, z, z, z, (z, z, z))
    coef_all = np.array([[pc.coef[t] for t in terms] for pc in live], dtype=float)
    lo_all = np.array([pc.lo for pc in live])
    h_all = np.array([pc.hi - pc.lo for pc in live])
    same = [[terms[a] == terms[b] and implications[a] == implications[b] for b in range(na)]
            for a in range(na)]
    n_cut = sum(2 for i in implications if i in ("minimum", "bounded_difference"))
    if aggregation == "maximum":
        n_cut += 8 * na * na
    step = max(1, CHUNK_FLOATS // max(1, n * (n_cut + 2) * 4))
    parts: dict[str, list[Array]] = {k: [] for k in ("x0", "x1", "area", "moment",
                                                     "q0", "q1", "q2")}
    for start in range(0, len(live), step):
        sl = slice(start, start + step)
        coef, lo, h = coef_all[sl], lo_all[sl], h_all[sl]
        cuts = _chunk_cut_points(coef, h, implications, aggregation, same, D)
        hh = np.broadcast_to(h[None, :, None], cuts.shape)
        cuts = np.sort(np.where(np.isnan(cuts), hh, cuts), axis=2)
        p = len(h)
        edges = np.concatenate([np.zeros((n, p, 1)), cuts,
                                np.broadcast_to(h[None, :, None], (n, p, 1))], axis=2)
        u0, u1 = edges[..., :-1], edges[..., 1:]
        w = u1 - u0
        # keep the sub-intervals of positive width (their order kept), padded per chunk
        order = np.argsort(w <= 0.0, axis=2, kind="stable")
        m = max(1, int((w > 0.0).sum(axis=2).max()))
        order = order[..., :m]
        u0 = np.take_along_axis(u0, order, axis=2)
        u1 = np.take_along_axis(u1, order, axis=2)
        w = u1 - u0
        nodes = np.stack([u0 + g * w for g in GL2], axis=-1)
        yv = _chunk_y(coef, implications, aggregation, D, nodes)
        area = 0.5 * w * yv.sum(axis=-1)
        moment = 0.5 * w * ((lo[None, :, None, None] + nodes) * yv).sum(axis=-1)
        # the quadratic of y on each cell from three interior points (max/bisector)
        s3 = np.stack([0.25 * w, 0.5 * w, 0.75 * w], axis=-1)
        y3 = _chunk_y(coef, implications, aggregation, D, u0[..., None] + s3)
        with np.errstate(all="ignore"):
            qw = np.where(w > 0, w, 1.0)
            q2 = 8.0 * (y3[..., 0] - 2.0 * y3[..., 1] + y3[..., 2]) / (qw * qw)
            q1 = 2.0 * (y3[..., 2] - y3[..., 0]) / qw - q2 * qw
            q0 = y3[..., 1] - q1 * 0.5 * qw - q2 * 0.25 * qw * qw
        x0 = lo[None, :, None] + u0
        x1 = lo[None, :, None] + u1
        for k, v in (("x0", x0), ("x1", x1), ("area", area), ("moment", moment),
                     ("q0", q0), ("q1", q1), ("q2", q2)):
            parts[k].append(v.reshape(n, -1))
    cat = {k: np.concatenate(v, axis=1) for k, v in parts.items()}
    return Cells(cat["x0"], cat["x1"], cat["area"], cat["moment"],
                 (cat["q0"], cat["q1"], cat["q2"]))


def centroid(c: Cells) -> Array:
    r""":math:`\int x y / \int y` (NaN where the set is empty)."""
    with np.errstate(all="ignore"):
        den = c.area.sum(axis=1)
        return np.where(den > 0.0, c.moment.sum(axis=1) / den, np.nan)


def bisector(c: Cells) -> Array:
    """The x where the area to its left is half the total."""
    n = c.area.shape[0]
    out = np.full(n, np.nan)
    for r in range(n):
        tot = c.area[r].sum()
        if not tot > 0.0:
            continue
        cum = np.cumsum(c.area[r])
        k = int(np.searchsorted(cum, 0.5 * tot))
        k = min(k, len(cum) - 1)
        need = 0.5 * tot - (cum[k] - c.area[r, k])
        q0, q1, q2 = c.q[0][r, k], c.q[1][r, k], c.q[2][r, k]
        lo, hi = 0.0, c.x1[r, k] - c.x0[r, k]
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if not lo < mid < hi:
                break
            part = mid * (q0 + mid * (q1 / 2.0 + mid * q2 / 3.0))
            if part < need:
                lo = mid
            else:
                hi = mid
        out[r] = c.x0[r, k] + 0.5 * (lo + hi)
    return out


def _maxima(c: Cells) -> tuple[Array, Array, Array, Array]:
    """Per row: the maximum and, per cell, the start/end of the maximal set there and its
    length (a point: start == end)."""
    q0, q1, q2 = c.q
    w = c.x1 - c.x0
    with np.errstate(all="ignore"):
        cand = [np.zeros_like(w), w]
        v = np.where(q2 < 0.0, -q1 / (2.0 * q2), np.nan)
        cand.append(np.where((v > 0) & (v < w), v, np.nan))
        vals = [q0 + s * (q1 + s * q2) for s in cand]
        stack = np.stack(vals, axis=-1)
        stack = np.where(w[..., None] > 0, stack, -np.inf)
        cell_max = np.nanmax(np.where(np.isnan(stack), -np.inf, stack), axis=-1)
        top = cell_max.max(axis=1, initial=-np.inf)
        tol = MAX_TOL * np.maximum(np.abs(top), 1e-300)
        hit = cell_max >= (top - tol)[:, None]
        flat = hit & (np.abs(q1) * w + np.abs(q2) * w * w <= tol[:, None])
        # where a non-flat cell attains the top: the first candidate that does
        at = np.full(w.shape, np.nan)
        for s, val in zip(cand, vals, strict=True):
            at = np.where(np.isnan(at) & (val >= (top - tol)[:, None]), s, at)
        start = np.where(flat, c.x0, c.x0 + at)
        end = np.where(flat, c.x1, c.x0 + at)
        start = np.where(hit, start, np.nan)
        end = np.where(hit, end, np.nan)
    return top, start, end, np.where(hit & flat, w, 0.0)


def smallest_of_maximum(c: Cells) -> Array:
    top, start, _, _ = _maxima(c)
    with np.errstate(all="ignore"):
        v = np.nanmin(np.where(np.isnan(start), np.inf, start), axis=1, initial=np.inf)
    return np.where(top > 0.0, v, np.nan)


def largest_of_maximum(c: Cells) -> Array:
    top, _, end, _ = _maxima(c)
    with np.errstate(all="ignore"):
        v = np.nanmax(np.where(np.isnan(end), -np.inf, end), axis=1, initial=-np.inf)
    return np.where(top > 0.0, v, np.nan)


def mean_of_maximum(c: Cells) -> Array:
    top, start, end, length = _maxima(c)
    with np.errstate(all="ignore"):
        tot = length.sum(axis=1)
        mid = 0.5 * (np.nan_to_num(start) + np.nan_to_num(end))
        weighted = (length * mid).sum(axis=1) / tot
        # isolated maxima: each point once (one at a cell boundary ends two cells)
        points = np.array([np.mean(np.unique(m[~np.isnan(m)])) if np.any(~np.isnan(m))
                           else np.nan for m in np.where(np.isnan(start), np.nan, mid)])
        v = np.where(tot > 0.0, weighted, points)
    return np.where(top > 0.0, v, np.nan)


EXACT = {
    "centroid": centroid,
    "bisector": bisector,
    "smallest_of_maximum": smallest_of_maximum,
    "largest_of_maximum": largest_of_maximum,
    "mean_of_maximum": mean_of_maximum,
}


def defuzzify(form: ExactForm, kind: str, terms: Sequence[int], implications: Sequence[str],
              aggregation: str, D: Array) -> Array:
    """The exact value of defuzzifier ``kind`` per row of ``D`` (``(N, A)`` triggered
    degrees, 0 where not triggered)."""
    D = np.atleast_2d(np.asarray(D, dtype=float))
    if aggregation == "maximum":
        # max_k I(d_k, mu) = I(max_k d_k, mu) for these implications (all non-decreasing in
        # d): one activation per (term, implication), fewer cut points, the same set
        keys = list(dict.fromkeys(zip(terms, implications, strict=True)))
        if len(keys) < len(terms):
            J = np.zeros((D.shape[0], len(keys)))
            for col, key in enumerate(zip(terms, implications, strict=True)):
                j = keys.index(key)
                J[:, j] = np.maximum(J[:, j], D[:, col])
            terms, implications, D = [k[0] for k in keys], [k[1] for k in keys], J
    return EXACT[kind](cells(form, terms, implications, aggregation, D))
