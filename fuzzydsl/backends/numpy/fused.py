r"""A few rows at a time: every Mamdani output of the system in one stacked computation.

For a handful of rows (a control loop calls with one) a NumPy call costs far more than the
arithmetic it does, so the evaluator's per-output and per-block steps are what a call costs.
When every output that rules conclude on is integral with ``maximum`` aggregation and
``minimum``/``algebraic_product`` implication on static terms (:attr:`OutputPlan.fast`), and no
rule reads an output, the outputs are fused at compile time, per grid size:

* one gather ``S = source[:, perm]`` of all activation degrees, laid out by (output,
  implication, term) — ``source`` is the antecedent roots themselves when every block is
  ``general`` without consequent hedges (weights and disabled rules become per-slot vectors),
  else the blocks' activations side by side;
* :math:`d_{g} = \max_{k \in g} S_k` per segment ``g`` (one output's slots of one term and
  implication; exact, as in :mod:`.outputs`), then :math:`Y_{g i} = I(d_g, M_{g i})` for all
  segments at once and :math:`y_{o i} = \max_{g \in o} Y_{g i}` per output, ``(N, O, res)``;
* the centroid of every output at once, :math:`\sum_i x_{oi} y_{oi} / \sum_i y_{oi}` (the
  numerators as dot products, as the general path, in one ``matmul``; the denominators
  pairwise, as the semantics), other defuzzifiers one output at a time;
* default and lock_range as row vectors over the outputs.

The values are those of the general path up to the rounding of the centroid's numerator (a
``matmul`` per output against the general path's BLAS dot), far inside 1e-12.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from fuzzydsl.semantics import activation as act
from fuzzydsl.semantics.norms import TNORMS

from .outputs import OutputPlan, _impl_name

if TYPE_CHECKING:  # pragma: no cover
    from .evaluator import _Block

Array = np.ndarray
_add_reduce = np.add.reduce
_max_reduceat = np.maximum.reduceat
_max_reduce = np.maximum.reduce


@dataclass
class _Stack:
    """Fused outputs sharing a grid size."""

    cols: Array  # their columns in the result
    lo: int  # their slots are S[:, lo:hi]
    hi: int
    starts: Array | None  # reduceat starts of the segments in S[:, lo:hi] (None: one slot each)
    impls: list[tuple[Callable[[Array, Array], Array], Array | None]]  # (I, segments or all)
    M: Array  # (1, G, res) memberships of the segments' terms
    width: int  # segments per output (padded)
    gidx: Array | None  # (O, res) the one term positive at each point (disjoint supports)
    M_one: Array | None  # (1, O, res) its membership
    XX: Array  # (C, res, 1) the centroid outputs' grids
    nonneg: bool
    centroid: Array | None  # stack positions defuzzified by the centroid (None: all)
    others: list[tuple[int, Callable[[Array, Array], Array], Array]]  # (position, f, x)


class FusedOutputs:
    """The evaluation from rule degrees to outputs, for systems that qualify (:meth:`build`)."""

    def __init__(self, blocks: list[_Block], simple: bool, perm: Array, weights: Array | None,
                 enabled: Array | None, stacks: list[_Stack], n_out: int,
                 post_default: Array | None,
                 post_range: tuple[Array, Array] | None) -> None:
        self.blocks = blocks
        self.simple = simple
        self.perm = perm
        self.weights = weights
        self.enabled = enabled
        self.stacks = stacks
        self.n_out = n_out
        self.post_default = post_default
        self.post_range = post_range
        self.zeros = np.zeros((1, perm.size))
        # one stack of centroids, all outputs in order: its values are the result
        self.whole = len(stacks) == 1 and stacks[0].centroid is None and np.array_equal(
            stacks[0].cols, np.arange(n_out))

    # ------------------------------------------------------------ compile

    @classmethod
    def build(cls, blocks: list[_Block], outs: list[OutputPlan],
              enabled_out: list[bool]) -> FusedOutputs | None:
        """The fused plan, or None when some block or output needs the general path."""
        if not blocks or any(b.chained or b.ante is not None or b.root_cols is None
                             for b in blocks):
            return None
        if any(op.lock_previous for op, en in zip(outs, enabled_out, strict=True) if en):
            return None  # a sequence over rows: left to the general path
        for op, en in zip(outs, enabled_out, strict=True):
            if en and op.slots and not (op.integral and op.fast and op.impl_groups):
                return None
        simple = all(b.kind == "general" and not b.hedge_groups for b in blocks)
        # where each output's slots come from: (column of the source, rule weight, enabled)
        src: list[list[tuple[int, float, bool]]] = [[] for _ in outs]
        offset = 0
        for b in blocks:
            for k, oi in enumerate(b.act_output):
                r = int(b.act_rule[k])
                if simple:
                    w = 1.0 if b.weights is None else float(b.weights[r])
                    src[oi].append((int(b.root_cols[r]), w, bool(b.enabled[r])))
                else:
                    src[oi].append((offset + k, 1.0, True))
            offset += len(b.act_output)
        fused = [i for i, op in enumerate(outs) if enabled_out[i] and op.slots]
        for i in fused:
            if len(src[i]) != len(outs[i].slots):  # pragma: no cover - a broken invariant
                return None
        by_res: dict[int, list[int]] = {}
        for i in fused:
            by_res.setdefault(outs[i].x.size, []).append(i)  # type: ignore[union-attr]
        perm: list[int] = []
        wts: list[float] = []
        ens: list[bool] = []
        stacks = []
        for ois in by_res.values():
            lo = len(perm)
            seg_starts: list[int] = []
            seg_impl: list[str] = []
            seg_M: list[Array] = []
            width = max(sum(len(g.terms) for g in outs[oi].impl_groups) for oi in ois)
            for oi in ois:
                n_seg = 0
                for g in outs[oi].impl_groups:
                    impl = _impl_name(g.implication)
                    bounds = [*g.starts.tolist(), len(g.slots)]
                    for s in range(len(g.terms)):
                        seg_starts.append(len(perm) - lo)
                        seg_impl.append(impl)
                        seg_M.append(g.M[0, s])
                        for k in g.slots[bounds[s]:bounds[s + 1]]:
                            c, w, e = src[oi][int(k)]
                            perm.append(c)
                            wts.append(w)
                            ens.append(e)
                        n_seg += 1
                # pad every output to the same number of segments (so the maximum over them is
                # a reduction over one axis of (N, O, width, res)) with a zero membership:
                # I(d, 0) <= 0 changes neither a maximum of non-negative values nor the final
                # max(y, 0); its degree is any slot of the output, here the last one
                for _ in range(n_seg, width):
                    seg_starts.append(len(perm) - lo)
                    seg_impl.append(seg_impl[-1])
                    seg_M.append(np.zeros_like(seg_M[-1]))
                    perm.append(perm[-1])
                    wts.append(wts[-1])
                    ens.append(ens[-1])
            hi = len(perm)
            kinds = list(dict.fromkeys(seg_impl))
            impls = [(TNORMS[k].raw,  # type: ignore[attr-defined]
                      None if len(kinds) == 1 else
                      np.asarray([j for j, x in enumerate(seg_impl) if x == k], dtype=np.intp))
                     for k in kinds]
            cent = [j for j, oi in enumerate(ois) if outs[oi].is_centroid]
            cent_all = len(cent) == len(ois)
            # terms whose supports on the grid do not overlap (at most one positive membership
            # per point, as the N/P terms of a sign controller): the maximum over the terms is
            # the one positive term's value, so y = I(d[term at x], M[term at x]) by a gather
            # (where none is positive, I(d, 0) <= 0 as the maximum over all of them)
            Mst = np.stack(seg_M).reshape(len(ois), width, -1)
            pos = Mst > 0.0
            gidx = m_one = None
            if len(kinds) == 1 and bool((pos.sum(axis=1) <= 1).all()):
                first = pos.argmax(axis=1)  # (O, res): the positive term, else the first
                gidx = np.arange(len(ois))[:, None] * width + first
                m_one = np.take_along_axis(Mst, first[:, None, :], axis=1)[:, 0, :][None]
            stacks.append(_Stack(
                cols=np.asarray(ois, dtype=np.intp), lo=lo, hi=hi,
                starts=None if len(seg_starts) == hi - lo else np.asarray(seg_starts, np.intp),
                impls=impls,
                M=np.stack(seg_M)[None, :, :],
                width=width,
                gidx=gidx,
                M_one=m_one,
                XX=np.asarray([outs[oi].x for j, oi in enumerate(ois) if j in cent]).reshape(
                    len(cent), outs[ois[0]].x.size, 1),  # type: ignore[union-attr]
                nonneg=outs[ois[0]].nonneg,
                centroid=None if cent_all else np.asarray(cent, dtype=np.intp),
                others=[(j, outs[oi].defuzzify, outs[oi].x) for j, oi in enumerate(ois)
                        if not outs[oi].is_centroid],
            ))
        w_arr = np.asarray(wts, dtype=float)
        e_arr = np.asarray(ens, dtype=bool)
        # post-processing (default, then lock_range) as row vectors; a disabled output keeps
        # NaN (default NaN, no range)
        default = np.full(len(outs), np.nan)
        lo_b = np.full(len(outs), -np.inf)
        hi_b = np.full(len(outs), np.inf)
        for i, op in enumerate(outs):
            if enabled_out[i]:
                default[i] = op.default
                if op.lock_range:
                    lo_b[i], hi_b[i] = op.var.minimum, op.var.maximum
        # row vectors (1, K): for one row, operands of one shape (cheaper than a broadcast)
        return cls(
            blocks, simple, np.asarray(perm, dtype=np.intp),
            None if np.all(w_arr == 1.0) else w_arr[None, :],
            None if e_arr.all() else e_arr[None, :],
            stacks, len(outs),
            None if np.all(np.isnan(default)) else default[None, :],
            None if np.all(np.isinf(lo_b)) and np.all(np.isinf(hi_b))
            else (lo_b[None, :], hi_b[None, :]),
        )

    # ------------------------------------------------------------ run

    def __call__(self, roots: Array) -> Array:
        """Outputs ``(N, n_outputs)`` from the roots of the shared antecedent plan (errors
        silenced by the caller)."""
        n = roots.shape[0]
        if self.simple:
            S = roots.take(self.perm, axis=1)
            if self.weights is not None:
                S = self.weights * S
        else:
            S = np.concatenate([self._acts(b, roots) for b in self.blocks], axis=1).take(
                self.perm, axis=1)
        if not math.isfinite(_add_reduce(S, axis=None)):  # NaN or ±inf somewhere: one pass
            S = np.nan_to_num(S, nan=0.0, neginf=0.0, posinf=1.0)
        if self.enabled is not None:
            S = np.where(self.enabled, S, self.zeros)
        Y = None if self.whole else np.full((n, self.n_out), np.nan)  # NaN: disabled, no rule
        for st in self.stacks:
            D = S[:, st.lo:st.hi]
            if st.starts is not None:
                D = _max_reduceat(D, st.starts, axis=1)
            if st.gidx is not None:
                y = st.impls[0][0](D.take(st.gidx, axis=1), st.M_one)
            else:
                if len(st.impls) == 1:
                    y = st.impls[0][0](D[:, :, None], st.M)
                else:
                    y = np.empty((n, *st.M.shape[1:]))
                    for impl, segs in st.impls:
                        y[:, segs] = impl(D[:, segs, None], st.M[:, segs])
                w = st.width
                if w == 2:  # strided views: cheaper than a reduction over a short axis
                    y = np.maximum(y[:, 0::2], y[:, 1::2])
                elif w > 2:
                    y = _max_reduce(y.reshape(n, -1, w, y.shape[2]), axis=2)
            if not st.nonneg:
                y = np.maximum(y, 0.0)  # aggregation starts from 0
            # sum_i x_i y_i of every output in one matrix product (a dot product per output,
            # as the general path's y @ x), sum_i y_i pairwise (as the semantics)
            if st.centroid is None:
                v = np.matmul(y[:, :, None, :], st.XX)[:, :, 0, 0] / _add_reduce(y, axis=2)
                if Y is None:
                    Y = v
                else:
                    Y[:, st.cols] = v
            elif st.centroid.size:
                yc = y[:, st.centroid]
                Y[:, st.cols[st.centroid]] = (  # type: ignore[index]
                    np.matmul(yc[:, :, None, :], st.XX)[:, :, 0, 0] / _add_reduce(yc, axis=2))
            for j, f, x in st.others:
                Y[:, st.cols[j]] = f(x, y[:, j])  # type: ignore[index]
        if self.post_default is not None:
            Y = np.where(np.isnan(Y), self.post_default, Y)
        if self.post_range is not None:
            Y = np.clip(Y, *self.post_range)
        return Y

    @staticmethod
    def _acts(b: _Block, roots: Array) -> Array:
        """A block's activation degrees ``(N, acts)``, 0 where not triggered (as the general
        path's ``_emit`` then the fast integral: hedges, then the trigger mask)."""
        d = roots if b.all_roots else roots.take(b.root_cols, axis=1)  # type: ignore[arg-type]
        if b.weights is not None:
            d = b.weights * d
        if b.kind == "general":
            mask = None if b.all_enabled else np.broadcast_to(b.enabled, d.shape)
        else:
            mask, d = act.activate.raw(b.kind, b.params, b.comparison, d,  # type: ignore
                                       b.enabled)
        A = d.take(b.act_rule, axis=1)  # a copy: the hedges below write into it
        for ks, hs in b.hedge_groups:
            v = A[:, ks]
            for h in hs:
                v = h(v)
            A[:, ks] = v
        if mask is not None:
            A = np.where(mask.take(b.act_rule, axis=1), A, 0.0)
        return A

