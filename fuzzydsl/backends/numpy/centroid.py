r"""The centroid of a max-min (or non-overlapping max-product) fuzzy set without sampling it.

For an output aggregated with ``maximum`` whose terms ``t`` are clipped at degrees ``d_t``
(``minimum`` implication), the sampled set is :math:`y_i = \max_t \min(d_t, M_{ti})` with
``M`` the tabulated term memberships on the grid. Inclusion–exclusion turns the maximum into
minima, and minima of minima separate degrees from memberships:

.. math::
    \sum_i y_i = \sum_{S \ne \emptyset} (-1)^{|S|+1} \sum_i \min(d_S, m_{Si}),\qquad
    d_S = \min_{t \in S} d_t,\ m_{Si} = \min_{t \in S} M_{ti},

and the same with weights ``x_i``. Only subsets whose terms overlap somewhere (``m_S > 0``) count
(for the usual partitions: each term and each pair of neighbours). For one subset,
:math:`\sum_i \min(d, m_i) = \sum_{m_i < d} m_i + d \cdot \#\{m_i \ge d\}`: with ``m`` sorted once
at compile time and prefix sums (in extended precision), that is a binary search per row. So a
batch costs ``O(N \log \mathit{res})`` per subset instead of
``O(N \cdot T \cdot \mathit{res})``. With ``algebraic_product`` implication and no overlaps,
:math:`\sum_i d_t M_{ti} = d_t \sum_i M_{ti}`; where at most two terms overlap (a strong
partition, or two ramps), a pair's :math:`\sum_i \min(d_s M_{si}, d_t M_{ti})` takes
:math:`d_s M_{si}` exactly where :math:`r_i = M_{si}/M_{ti} \le d_t/d_s`: with ``r`` sorted
once, a binary search per row again. Triples under product do not separate (not applicable).

The result equals the sampled centroid up to rounding (relative 1e-15 or so), not bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

Array = np.ndarray
MAX_SUBSETS = 64


@dataclass
class _Subset:
    members: Array  # columns of the per-term degree matrix
    sign: float
    m: Array  # sorted positive values of the pointwise minimum
    p0: Array  # p0[k] = sum of the k smallest m
    px: Array  # px[k] = sum of their x
    pxm: Array  # pxm[k] = sum of their x * m
    count: int
    x_total: float
    # a pair under product: prefix sums of the second term's m and x*m in the same order
    q0: Array | None = None
    qx: Array | None = None


class AnalyticCentroid:
    """Centroid of ``max_t I(d_t, M_t)`` from per-term degrees, for ``I`` min (or product
    without overlaps). Build with :meth:`build`, which returns None when not applicable."""

    def __init__(self, subsets: list[_Subset], product: bool) -> None:
        self.subsets = subsets
        self.product = product
        if product:
            single = [s for s in subsets if s.q0 is None]
            self.pairs = [s for s in subsets if s.q0 is not None]
            self.sum_m = np.asarray([s.p0[-1] for s in single])
            self.sum_xm = np.asarray([s.pxm[-1] for s in single])
            self.cols = np.asarray([int(s.members[0]) for s in single], dtype=np.intp)

    @classmethod
    def build(cls, x: Array, M: Array, implication: str) -> AnalyticCentroid | None:
        """``M``: ``(U, res)`` memberships of the terms in degree-column order."""
        if implication not in ("minimum", "algebraic_product"):
            return None
        if not (np.all(np.isfinite(M)) and np.all(M >= 0.0)):
            return None
        u = M.shape[0]
        found: list[tuple[tuple[int, ...], Array]] = []

        def grow(members: tuple[int, ...], m: Array) -> bool:
            found.append((members, m))
            if len(found) > MAX_SUBSETS:
                return False
            for t in range(members[-1] + 1, u):
                mm = np.minimum(m, M[t])
                if np.any(mm > 0.0) and not grow((*members, t), mm):
                    return False
            return True

        for t in range(u):
            if np.any(M[t] > 0.0) and not grow((t,), M[t]):
                return None
        if not found:
            return None  # every term is 0 on the grid: nothing to integrate (sampling gives NaN)
        product = implication == "algebraic_product"
        if product and any(len(members) > 2 for members, _ in found):
            return None  # a max of three overlapping products does not separate
        ld = np.longdouble

        def prefix(v: Array, ld: type = ld) -> Array:
            return np.concatenate([[0.0], np.cumsum(v.astype(ld)).astype(float)])

        subsets = []
        for members, m in found:
            if product and len(members) == 2:
                s_, t_ = M[members[0]], M[members[1]]
                keep = (s_ > 0.0) & (t_ > 0.0)
                r = s_[keep] / t_[keep]
                order = np.argsort(r, kind="stable")
                ms, mt, xs = s_[keep][order], t_[keep][order], x[keep][order]
                subsets.append(_Subset(
                    members=np.asarray(members, dtype=np.intp), sign=-1.0,
                    m=r[order], p0=prefix(ms), px=prefix(xs), pxm=prefix(xs.astype(ld) * ms),
                    count=int(ms.size), x_total=0.0,
                    q0=prefix(mt), qx=prefix(xs.astype(ld) * mt)))
                continue
            keep = m > 0.0
            order = np.argsort(m[keep], kind="stable")
            ms = m[keep][order]
            xs = x[keep][order]
            subsets.append(_Subset(
                members=np.asarray(members, dtype=np.intp),
                sign=1.0 if len(members) % 2 else -1.0,
                m=ms, p0=prefix(ms), px=prefix(xs), pxm=prefix(xs.astype(ld) * ms),
                count=int(ms.size), x_total=float(prefix(xs)[-1]),
            ))
        return cls(subsets, product)

    def __call__(self, D: Array) -> Array:
        """Centroids ``(N,)`` from per-term degrees ``D`` ``(N, U)`` (negative counts as 0)."""
        D = np.maximum(D, 0.0)
        if self.product:
            d = D[:, self.cols]
            sy, sxy = d @ self.sum_m, d @ self.sum_xm
            for s in self.pairs:
                a, b = D[:, s.members[0]], D[:, s.members[1]]
                # points with r_i <= b / a take a * M_s, the others b * M_t (0/0: no overlap)
                with np.errstate(divide="ignore", invalid="ignore"):
                    q = np.where(a > 0.0, b / np.where(a > 0.0, a, 1.0), np.inf)
                k = np.searchsorted(s.m, q, side="right")
                sy = sy - (a * s.p0[k] + b * (s.q0[-1] - s.q0[k]))  # type: ignore[index]
                sxy = sxy - (a * s.pxm[k] + b * (s.qx[-1] - s.qx[k]))  # type: ignore[index]
            return sxy / sy
        sy = 0.0
        sxy = 0.0
        for s in self.subsets:
            mem = s.members
            d = D[:, mem[0]] if mem.size == 1 else D[:, mem].min(axis=1)
            k = np.searchsorted(s.m, d, side="left")
            rest = s.count - k
            y = s.p0[k] + d * rest
            xy = s.pxm[k] + d * (s.x_total - s.px[k])
            if s.sign > 0:
                sy = sy + y
                sxy = sxy + xy
            else:
                sy = sy - y
                sxy = sxy - xy
        return np.asarray(sxy) / sy
