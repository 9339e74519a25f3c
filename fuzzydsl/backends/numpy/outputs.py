"""Output variables: from the activations of their terms to a crisp value.

An output's activations are *slots*, fixed at compile time: one per (rule, consequent) that
concludes on it, in block order then rule order. At run time each slot has a degree column
(``(N, K)``) and, unless the block's activation is ``general``, a mask of the rows where it
triggered. Integral outputs sample ``S_k I(d_k, mu_k(x))`` on the grid; with ``maximum``
aggregation and ``minimum``/``algebraic_product`` implication the slots of a term are first
reduced to their maximum degree (exact: both norms are monotone and rounding is monotone), so
the grid work is one broadcast per term instead of one per rule. Weighted outputs group slots
by term and take the weighted average or sum.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fuzzydsl.backends.numpy import jit
from fuzzydsl.backends.numpy.centroid import AnalyticCentroid
from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir
from fuzzydsl.semantics import defuzzifiers as dz
from fuzzydsl.semantics import exact, functions
from fuzzydsl.semantics.kinds import infer_weighting, is_integral
from fuzzydsl.semantics.norms import SNORMS, TNORMS, unbounded_sum
from fuzzydsl.semantics.terms import INVERSES, SHAPES, discrete, discrete_points, term_membership

Array = np.ndarray
_CHUNK = 1 << 21  # elements per (rows, terms, grid) broadcast, to bound memory
_max_reduce = np.maximum.reduce  # the ufunc methods, without ndarray.max's Python wrapper
_sum_reduce = np.add.reduce
ANALYTIC_MIN_ROWS = 16  # below this, sampling the set costs fewer NumPy calls
_CACHE_ELEMENTS = 1 << 17  # rows x grid points per slice of a batch (1 MiB of float64)
_IMPLIED_ELEMENTS = 1 << 16  # up to this many rows x slots x points, implications at once
#: from this many rows on, sampled sets go through the compiled kernel (:mod:`.jit`) where it
#: applies: one row included (a set of K slots on a 1000-point grid is some 20 NumPy calls,
#: one kernel call). The kernel is loaded once per process (about a second with numba's
#: import; compiled once per machine, some ten seconds); ``FUZZYDSL_JIT=0`` turns it off.
JIT_MIN_ROWS = 1


@dataclass
class Slot:
    term: int  # index into the output's terms
    implication: str | None


@dataclass
class _ImplGroup:
    implication: Any
    slots: Array  # slot indices, sorted by term
    starts: Array  # reduceat starts
    terms: Array  # the term of each segment
    M: Array  # (1, segments, res) memberships of those terms
    unique: bool  # one slot per term (no reduction needed)
    identity: bool  # ... and the slots are all of them, in order


@dataclass
class OutputPlan:
    """Everything needed to defuzzify one output."""

    var: ir.OutputVariable
    index: int
    slots: list[Slot] = field(default_factory=list)
    integral: bool = True
    # integral
    x: Array | None = None
    x_col: Array | None = None
    M: Array | None = None  # (T, res) static memberships; rows of dynamic terms unused
    dynamic: set[int] = field(default_factory=set)
    aggregation: Any = None
    fast: bool = False
    analytic: AnalyticCentroid | None = None  # for batches (see .centroid)
    nonneg: bool = False  # slot degrees are known to be >= 0 (set by the evaluator)
    is_centroid: bool = False
    zero_start: bool = False  # S(0, I(d, mu)) == I(d, mu): the first slot needs no aggregation
    slot_terms: list[int] = field(default_factory=list)
    group_norm: Any = None  # joins the degrees of one term (aggregation, or a plain sum)
    impl_groups: list[_ImplGroup] = field(default_factory=list)
    M_slots: Array | None = None  # (K, res) the static membership of each slot's term
    slot_impls: list[tuple[Any, Array]] = field(default_factory=list)  # (I, its slots)
    defuzzify: Any = None
    sampled: jit.SampledIntegral | None = None  # the compiled batch path, where it applies
    exact_form: Any = None  # fuzzydsl.semantics.exact.ExactForm of an exact integral
    # weighted
    weighting: str = "automatic"
    group_terms: Array | None = None  # distinct terms in first-slot order
    group_of_slot: Array | None = None
    seg_order: Array | None = None
    seg_starts: Array | None = None
    const_z: Array | None = None  # z of constant terms (NaN elsewhere) if all constant
    # post-processing
    lock_previous: bool = False
    default: float = np.nan
    lock_range: bool = False
    has_post: bool = True

    @property
    def needs_order(self) -> bool:
        """Whether the order in which slots trigger changes the result (to the last bit):
        integral outputs aggregated by anything but ``maximum``."""
        return self.integral and not self.fast and self.var.aggregation != "maximum"

    def finish(self) -> None:
        """Precompute once the slots are known."""
        o = self.var
        self.slot_terms = [s.term for s in self.slots]
        self.group_norm = (SNORMS[o.aggregation] if o.aggregation else unbounded_sum).raw  # type: ignore
        if self.integral:
            self._finish_integral()
        else:
            self._finish_weighted()
        self.lock_previous = o.lock_previous
        self.default = o.default
        self.lock_range = o.lock_range
        self.has_post = o.lock_previous or o.lock_range or not np.isnan(o.default)

    # ------------------------------------------------------------ compile

    def _finish_integral(self) -> None:
        o = self.var
        d = o.defuzzifier
        assert d is not None
        if d.grid == "exact":
            # closed form; the sampled machinery below stays for captured sets (plots)
            self.defuzzify = dz.INTEGRAL[d.kind].raw  # type: ignore[attr-defined]
            self.is_centroid = d.kind == "centroid"
            self.exact_form = exact.lower(o, [str(s.implication) for s in self.slots])
            self.x = dz.grid(o.minimum, o.maximum)
        else:
            self.defuzzify = dz.integral(d.kind, d.grid).raw
            # the plain centroid has fast paths (a dot product, analytic, fused); the
            # trapezoid one not
            self.is_centroid = d.kind == "centroid" and d.grid != "trapezoid"
            self.x = dz.grid(o.minimum, o.maximum, d.resolution, d.grid)
        self.x_col = self.x[None, :]
        if self.slots and o.aggregation is None:
            raise FzError(f"output '{o.name}' has an integral defuzzifier but no aggregation",
                          o.span)
        for s in self.slots:
            if s.implication is None:
                raise FzError(f"a rule block concluding on '{o.name}' has no implication", o.span)
        self.aggregation = SNORMS[o.aggregation].raw if o.aggregation else None  # type: ignore
        T = len(o.terms)
        M = np.zeros((T, self.x.size))
        with np.errstate(all="ignore"):
            for t, term in enumerate(o.terms):
                if _is_static(term):
                    M[t] = term_membership(term, self.x)
                else:
                    self.dynamic.add(t)
        self.M = M
        self.M_slots = M[[s.term for s in self.slots]]  # rows of dynamic terms unused
        by: dict[str, list[int]] = {}
        for k, s in enumerate(self.slots):
            by.setdefault(s.implication or "", []).append(k)
        self.slot_impls = [(TNORMS[i].raw, np.asarray(ks, dtype=np.intp))  # type: ignore
                           for i, ks in by.items()]
        used = {s.term for s in self.slots}
        self.fast = (
            o.aggregation == "maximum"
            and all(s.implication in ("minimum", "algebraic_product") for s in self.slots)
            and not (used & self.dynamic)
            and bool(np.all(np.isfinite(M[sorted(used)]))) if used else o.aggregation == "maximum"
        )
        if self.fast and used:
            self.fast = bool(np.all(M[sorted(used)] >= 0.0))
        if self.fast:
            by_impl: dict[str, list[int]] = {}
            for k, s in enumerate(self.slots):
                by_impl.setdefault(s.implication or "", []).append(k)
            for impl, ks in by_impl.items():
                ks.sort(key=lambda k: self.slots[k].term)
                terms = [self.slots[k].term for k in ks]
                starts = [i for i in range(len(ks)) if i == 0 or terms[i] != terms[i - 1]]
                seg_terms = np.asarray([terms[i] for i in starts], dtype=np.intp)
                unique = len(starts) == len(ks)
                self.impl_groups.append(_ImplGroup(
                    TNORMS[impl].raw,  # type: ignore[attr-defined]
                    np.asarray(ks, dtype=np.intp),
                    np.asarray(starts, dtype=np.intp),
                    seg_terms,
                    M[seg_terms][None, :, :],
                    unique,
                    unique and ks == list(range(len(self.slots))),
                ))
            if self.is_centroid and len(by_impl) == 1:
                impl = next(iter(by_impl))
                self.analytic = AnalyticCentroid.build(self.x, M[self.impl_groups[0].terms], impl)

        if self.exact_form is not None:
            self.fast, self.analytic, self.impl_groups = False, None, []
        self.zero_start = self._zero_starts(used)
        self.sampled = self._sampled(used)

    def _sampled(self, used: set[int]) -> jit.SampledIntegral | None:
        """The compiled plan of this output's sampled set (:mod:`.jit`), or None where it does
        not apply: exact integrals, terms that depend on the inputs, norms it does not compile,
        or an analytic centroid (cheaper still)."""
        o = self.var
        d = o.defuzzifier
        if (self.exact_form is not None or not self.slots or (used & self.dynamic)
                or (self.fast and self.analytic is not None) or not jit.available()):
            return None
        kind = "centroid" if self.is_centroid else (
            "" if d.kind == "centroid" else d.kind)  # type: ignore[union-attr]
        if self.fast:
            # the fast path's per-term degrees (see _integral): I(d_t, M_t) joined by maximum
            # from 0 -- its clamp at 0 included; a term adds nothing where its membership is 0
            # (I(d, 0) <= 0 for both implications), so it runs over its support only
            terms, impls = [], []
            for g in self.impl_groups:
                terms += g.terms.tolist()
                impls += [_impl_name(g.implication)] * len(g.terms)
            if not jit.supports(impls, "maximum"):
                return None
            support = []
            for t in terms:
                nz = np.flatnonzero(self.M[t])  # type: ignore[index]
                support.append((int(nz[0]), int(nz[-1]) + 1) if nz.size else (0, 0))
            return jit.SampledIntegral(self.M, self.x, terms, impls, "maximum",  # type: ignore
                                       kind, self.defuzzify, support,
                                       self._zero_degree_is_void(used, "maximum"))
        impls = [str(s.implication) for s in self.slots]
        if not jit.supports(impls, o.aggregation):
            return None
        return jit.SampledIntegral(self.M, self.x, self.slot_terms, impls,  # type: ignore
                                   str(o.aggregation), kind, self.defuzzify, None,
                                   self._zero_degree_is_void(used, str(o.aggregation)))

    def _zero_degree_is_void(self, used: set[int], aggregation: str) -> bool:
        """Whether a slot of degree 0 leaves the set as it is, bit for bit, so that the kernel
        may skip it (on a row where a compact term is 0, most slots are): the conditions of
        :meth:`_zero_starts` (the set stays in [0, 1] from 0), and then for each implication
        ``I(0, m) == 0`` at every tabulated membership ``m`` of the used terms and
        ``S(v, 0) == v`` on a lattice of [0, 1] -- checked with the semantics' norms."""
        if not self.zero_start:
            return False
        agg = SNORMS[aggregation].raw  # type: ignore[attr-defined]
        m = np.unique(self.M[sorted(used)])  # type: ignore[index]
        v = np.concatenate([np.linspace(0.0, 1.0, 257), [5e-324, 1e-300, 1 - 2**-53]])
        with np.errstate(all="ignore"):
            for impl in {str(s.implication) for s in self.slots}:
                w = TNORMS[impl].raw(0.0, m)  # type: ignore[attr-defined]
                if not np.array_equal(w, np.zeros_like(m)):
                    return False
            return bool(np.array_equal(agg(v, np.zeros_like(v)), v))

    def _zero_starts(self, used: set[int]) -> bool:
        """Whether aggregating the first triggered slot into the empty set (all 0) gives the
        slot itself, bit for bit: degrees and memberships in [0, 1], each implication keeping
        [0, 1], and the aggregation's 0 an identity there -- checked on a lattice of [0, 1]
        with the semantics' own norms rather than assumed per norm."""
        if not self.nonneg or self.aggregation is None or (used & self.dynamic):
            return False
        M = self.M[sorted(used)]  # type: ignore[index]
        if M.size and not bool(np.all((M >= 0.0) & (M <= 1.0))):
            return False
        v = np.concatenate([np.linspace(0.0, 1.0, 257), [5e-324, 1e-300, 1 - 2**-53]])
        with np.errstate(all="ignore"):
            for impl in {s.implication for s in self.slots}:
                w = TNORMS[impl].raw(v[:, None], v[None, :])  # type: ignore[attr-defined,index]
                if not (np.all((w >= 0.0) & (w <= 1.0))
                        and np.array_equal(self.aggregation(np.zeros_like(w), w), w)):
                    return False
        return True

    def _finish_weighted(self) -> None:
        o = self.var
        d = o.defuzzifier
        assert d is not None
        self.defuzzify = dz.WEIGHTED[d.kind].raw  # type: ignore[attr-defined]
        used_terms = list(dict.fromkeys(s.term for s in self.slots))
        w = d.weighting or "automatic"
        if w == "automatic":
            inferred = infer_weighting([o.terms[t] for t in used_terms])
            if inferred is None:
                raise FzError(
                    f"cannot infer the weighting of output '{o.name}': its terms mix "
                    "Takagi-Sugeno (constant/linear/function) and Tsukamoto (monotonic) kinds",
                    o.span, hint="set 'weighting takagi_sugeno' or 'weighting tsukamoto'")
            w = inferred
        if w == "tsukamoto":
            for t in used_terms:
                if o.terms[t].kind not in INVERSES:
                    raise FzError(f"term '{o.terms[t].name}' of '{o.name}' is not monotonic, so "
                                  "it cannot be a Tsukamoto consequent", o.terms[t].span)
        self.weighting = w
        self.group_terms = np.asarray(used_terms, dtype=np.intp)
        pos = {t: i for i, t in enumerate(used_terms)}
        self.group_of_slot = np.asarray([pos[s.term] for s in self.slots], dtype=np.intp)
        order = sorted(range(len(self.slots)), key=lambda k: (pos[self.slots[k].term], k))
        self.seg_order = np.asarray(order, dtype=np.intp)
        seg = [pos[self.slots[k].term] for k in order]
        self.seg_starts = np.asarray(
            [i for i in range(len(seg)) if i == 0 or seg[i] != seg[i - 1]], dtype=np.intp)
        if w != "tsukamoto" and used_terms and all(o.terms[t].kind == "constant"
                                                   for t in used_terms):
            self.const_z = np.asarray([o.terms[t].params[0] for t in used_terms], dtype=float)

    # ------------------------------------------------------------ run

    def value(self, D: Array | None, mask: Array | None, X: Array,
              env: Mapping[str, Any], capture: dict[str, Any] | None = None,
              order: Array | None = None) -> Array:
        """Defuzzified values ``(N,)`` from slot degrees ``D`` ``(N, K)`` and trigger mask.

        ``order``: the order in which the slots triggered, when not slot order: ``(K,)`` or,
        per row, ``(N, K)`` (it matters to aggregations other than ``maximum``, whose rounding
        depends on the order). ``capture`` (if given) receives ``name -> (x, y)``: the sampled
        fuzzy set of an integral output, before defuzzification."""
        n = X.shape[0]
        if D is None or D.shape[1] == 0:
            if capture is not None and self.integral:
                capture[self.var.name] = (self.x, np.zeros((n, self.x.size)))  # type: ignore
            return np.full(n, np.nan)
        if self.exact_form is not None and capture is None:
            Dz = D if mask is None else np.where(mask, D, 0.0)  # untriggered: degree 0
            return exact.defuzzify(self.exact_form, self.var.defuzzifier.kind,  # type: ignore
                                   [s.term for s in self.slots],
                                   [str(s.implication) for s in self.slots],
                                   str(self.var.aggregation), Dz)
        if self.integral:
            if (self.sampled is not None and n >= JIT_MIN_ROWS and capture is None
                    and (order is None or order.ndim == 1)):
                return self._compiled(D, mask, order)
            step = max(1, _CACHE_ELEMENTS // self.x.size)  # type: ignore[union-attr]
            if n <= step or capture is not None or (self.analytic is not None and self.fast):
                return self._integral(D, mask, X, env, capture, order)
            # rows in slices whose (rows, grid) arrays stay in cache
            out = np.empty(n)
            for a in range(0, n, step):
                b = min(n, a + step)
                sub_env = {k: (v[a:b] if np.ndim(v) == 1 and len(v) == n else v)
                           for k, v in env.items()}
                out[a:b] = self._integral(
                    D[a:b], None if mask is None else mask[a:b], X[a:b], sub_env, None,
                    None if order is None or order.ndim == 1 else order[a:b])
            return out
        return self._weighted(D, mask, X, env)

    def _compiled(self, D: Array, mask: Array | None, order: Array | None) -> Array:
        """The sampled set and its defuzzification by :mod:`.jit` (the same values as
        :meth:`_integral`, sums to rounding)."""
        if not self.fast:
            return self.sampled(D, mask, order)  # type: ignore[misc]
        if mask is not None:
            D = np.where(mask, D, 0.0)
        parts = []
        for g in self.impl_groups:
            if g.identity:
                parts.append(D)
            elif g.unique:
                parts.append(D.take(g.slots, axis=1))
            else:
                parts.append(np.maximum.reduceat(D.take(g.slots, axis=1), g.starts, axis=1))
        Dt = parts[0] if len(parts) == 1 else np.concatenate(parts, axis=1)
        return self.sampled(Dt, None, None)  # type: ignore[misc]

    def _integral(self, D: Array, mask: Array | None, X: Array, env: Mapping[str, Any],
                  capture: dict[str, Any] | None, order: Array | None) -> Array:
        n = D.shape[0]
        res = self.x.size  # type: ignore[union-attr]
        if self.fast:
            if mask is not None:
                D = np.where(mask, D, 0.0)
            if self.analytic is not None and n >= ANALYTIC_MIN_ROWS and capture is None:
                g = self.impl_groups[0]
                return self.analytic(np.maximum.reduceat(D[:, g.slots], g.starts, axis=1))
            y = None
            for g in self.impl_groups:
                if g.identity:
                    Dt = D
                elif g.unique:
                    Dt = D.take(g.slots, axis=1)
                else:
                    Dt = np.maximum.reduceat(D.take(g.slots, axis=1), g.starts, axis=1)
                u = len(g.terms)
                step = max(1, _CHUNK // max(1, u * res))
                if n <= step:
                    yg = g.implication(Dt[:, :, None], g.M)
                    yg = yg[:, 0, :] if u == 1 else _max_reduce(yg, axis=1)
                else:
                    yg = np.empty((n, res))
                    for a in range(0, n, step):
                        part = g.implication(Dt[a:a + step, :, None], g.M)
                        yg[a:a + step] = part.max(axis=1)
                y = yg if y is None else np.maximum(y, yg)
            if not self.nonneg:
                y = np.maximum(y, 0.0)  # aggregation starts from 0
            if capture is not None:
                capture[self.var.name] = (self.x, y)
            if self.is_centroid:
                # one BLAS dot instead of a product and a sum: same value to rounding
                return (y @ self.x) / _sum_reduce(y, axis=1)
            return self.defuzzify(self.x, y)
        y = np.zeros((n, res))
        agg = self.aggregation
        dyn: dict[int, Array] = {}
        if self.dynamic:
            scope = {name: _col(v) for name, v in env.items()}
            for t in self.dynamic:
                dyn[t] = np.broadcast_to(
                    term_membership(self.var.terms[t], self.x_col, X, scope), (n, res))
        K = len(self.slots)
        if (order is None or order.ndim == 1) and not dyn and n * K * res <= _IMPLIED_ELEMENTS:
            # every slot's implication at once (elementwise, so the same values), then the
            # aggregation slot by slot in trigger order, as below
            V = self._implied(D)
            first = self.zero_start and mask is None
            for k in (range(K) if order is None else order):
                if first:  # S(0, v) == v (see _zero_starts)
                    y, first = V[:, k], False
                    continue
                new = agg(y, V[:, k])
                y = new if mask is None else np.where(mask[:, k:k + 1], new, y)
        elif order is None or order.ndim == 1:
            first = self.zero_start and mask is None
            for k in (range(K) if order is None else order):
                s = self.slots[k]
                mu = dyn[s.term] if s.term in dyn else self.M[s.term]  # type: ignore[index]
                v = TNORMS[s.implication].raw(D[:, k:k + 1], mu)  # type: ignore[attr-defined,index]
                if first:
                    y, first = np.broadcast_to(v, (n, res)), False
                    continue
                new = agg(y, v)
                y = new if mask is None else np.where(mask[:, k:k + 1], new, y)
        else:
            # rows trigger in different orders (highest/lowest): position j of every row lies
            # in the same block, so shares its implication
            rows = np.arange(n)
            terms = np.asarray([s.term for s in self.slots], dtype=np.intp)
            for j in range(order.shape[1]):
                cols = order[:, j]
                t = terms[cols]
                mu = self.M[t]  # type: ignore[index]
                for dt, full in dyn.items():
                    hit = t == dt
                    mu[hit] = full[hit]
                impl = self.slots[int(cols[0])].implication if n else None
                v = TNORMS[impl].raw(D[rows, cols][:, None], mu)  # type: ignore[attr-defined,index]
                new = agg(y, v)
                y = new if mask is None else np.where(mask[rows, cols][:, None], new, y)
        if capture is not None:
            capture[self.var.name] = (self.x, y)
        if self.is_centroid:
            return (y @ self.x) / _sum_reduce(y, axis=1)  # as the fast path, above
        return self.defuzzify(self.x, y)

    def _implied(self, D: Array) -> Array:
        """``I_k(D_k, M_{term(k)})`` of every slot, ``(N, K, res)``, one call per implication."""
        if len(self.slot_impls) == 1:
            return self.slot_impls[0][0](D[:, :, None], self.M_slots[None])  # type: ignore
        V = np.empty((D.shape[0], *self.M_slots.shape))  # type: ignore[union-attr]
        for impl, ks in self.slot_impls:
            V[:, ks] = impl(D[:, ks, None], self.M_slots[ks][None])  # type: ignore[index]
        return V

    def _weighted(self, D: Array, mask: Array | None, X: Array, env: Mapping[str, Any]) -> Array:
        agg = self.group_norm
        order, starts = self.seg_order, self.seg_starts
        G = len(self.group_terms)  # type: ignore[arg-type]
        if agg is unbounded_sum.raw and mask is None:  # type: ignore[attr-defined]
            W = np.add.reduceat(D[:, order], starts, axis=1) if D.shape[1] > G else D[:, order]
            present = None
        else:
            W = np.empty((D.shape[0], G))
            P = np.empty((D.shape[0], G), dtype=bool)
            for g in range(G):
                a = starts[g]  # type: ignore[index]
                b = starts[g + 1] if g + 1 < G else len(order)  # type: ignore[index,arg-type]
                acc = None
                seen = None
                for k in order[a:b]:  # type: ignore[index]
                    d = D[:, k]
                    if mask is None:
                        acc = d if acc is None else agg(acc, d)
                    else:
                        m = mask[:, k]
                        if acc is None:
                            acc, seen = np.where(m, d, 0.0), m
                        else:
                            acc = np.where(m, np.where(seen, agg(acc, d), d), acc)
                            seen = seen | m
                W[:, g] = acc
                P[:, g] = True if seen is None else seen
            present = None if mask is None else P
        Z = self._z(W, X, env)
        return self.defuzzify(W, Z, present)

    def _z(self, W: Array, X: Array, env: Mapping[str, Any]) -> Array:
        if self.const_z is not None:
            return np.broadcast_to(self.const_z, W.shape)
        Z = np.empty_like(W)
        for g, t in enumerate(self.group_terms):  # type: ignore[arg-type]
            term = self.var.terms[t]
            w = W[:, g]
            if self.weighting == "tsukamoto":
                z = INVERSES[term.kind].raw(w, *term.params, term.height)  # type: ignore
            elif term.kind in SHAPES:
                z = SHAPES[term.kind].raw(w, *term.params, term.height)  # type: ignore
            elif term.kind == "discrete":
                xs, ys = discrete_points(term.params)
                z = discrete.raw(w, xs, ys, term.height)  # type: ignore[attr-defined]
            else:
                z = term_membership(term, w, X, env)
            Z[:, g] = z
        return Z

    def post(self, v: Array, previous: float) -> Array:
        """lock_previous (NaN -> last value), then default, then lock_range."""
        if not self.has_post:
            return v
        if self.lock_previous:
            bad = np.isnan(v)
            if bad.any():
                idx = np.where(bad, -1, np.arange(v.size))
                np.maximum.accumulate(idx, out=idx)
                v = np.where(idx >= 0, v[np.maximum(idx, 0)], previous)
        if not np.isnan(self.default):
            v = np.where(np.isnan(v), self.default, v)
        if self.lock_range:
            v = np.clip(v, self.var.minimum, self.var.maximum)
        return v


def _impl_name(fn: Any) -> str:
    for name, norm in TNORMS.items():
        if norm.raw is fn:  # type: ignore[attr-defined]
            return name
    raise KeyError(fn)  # pragma: no cover - impl_groups hold TNORMS' kernels


def _is_static(term: ir.Term) -> bool:
    """Whether the term's membership depends only on the point (so can be tabulated)."""
    if term.kind == "linear":
        return False
    if term.kind == "function":
        return term.expr is not None and functions.names(term.expr) <= {"x", "pi", "e"}
    return True


def _col(v: Any) -> Any:
    a = np.asarray(v, dtype=float)
    return a[:, None] if a.ndim == 1 else a


def make(o: ir.OutputVariable, index: int) -> OutputPlan:
    """An (unfinished) plan for output ``o``; add slots, then call :meth:`OutputPlan.finish`."""
    if o.defuzzifier is None:
        raise FzError(f"output '{o.name}' has no defuzzifier", o.span)
    return OutputPlan(var=o, index=index, integral=is_integral(o))
