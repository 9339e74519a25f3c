"""Sparse rule evaluation in NumPy: per row, only the rules whose every term is non-zero.

The rules come lowered by :mod:`fuzzydsl.passes.rule_index` (which also says where this
applies). Per signature group and position, a row's active leaves (hedged memberships > 0)
are enumerated, vectorised over rows; their combinations' keys are looked up among the group's
keys, and the matched entries' ``weight * T(leaves...)`` go by ``maximum`` into one degree per
(output, implication, term) slot. That is exactly what the dense path reduces a term's slots to
before the implication (:mod:`.outputs`), so the rest is each output's own code. Where a
group's rows activate more combinations than it has rules (terms with wide support, such as
Gaussians), the group is evaluated densely instead.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from fuzzydsl.passes.rule_index import RuleIndex
from fuzzydsl.semantics.hedges import HEDGES
from fuzzydsl.semantics.norms import TNORMS

Array = np.ndarray
_ROWS_PER_CHUNK_ELEMENTS = 1 << 18  # rows x combinations per enumeration step
_add_outer = np.add.outer


@dataclass
class _Group:
    """One signature group, as run: per position the leaf columns; keys; entries."""

    leaves: list[Array]  # per position: leaf indices (into the leaf table)
    strides: Array  # mixed-radix strides of the positions
    keys: Array  # sorted unique keys of the group's rules
    indptr: Array  # entries of key k: entry_slot/entry_weight[indptr[k]:indptr[k+1]]
    entry_slot: Array
    entry_weight: Array | None  # None when every weight is 1
    norm: Callable[[Array, Array], Array] | None  # conjunction (None: one position)
    n_rules: int
    # dense fallback: per position the leaf of every entry's rule
    dense_leaf: list[Array]
    dense_order: Array  # entries sorted by slot
    dense_starts: Array  # reduceat starts in that order
    dense_slots: Array  # the slot of each segment


def _entries(g: _Group, pos: Array) -> tuple[Array, Array | None]:
    """The entries (rule outputs) of the keys at ``pos`` of ``g.keys``, and, when a key holds
    more than one entry, which position each entry comes from (``None``: one each)."""
    start = g.indptr[pos]
    count = g.indptr[pos + 1] - start
    if int(count.max()) == 1:
        return start, None
    rep = np.repeat(np.arange(len(pos)), count)
    return start[rep] + np.arange(rep.size) - np.repeat(np.cumsum(count) - count, count), rep


class SparseRules:
    """Degrees per (output, implication, term) slot from the input memberships, sparsely."""

    def __init__(self, leaf_cols: Array, leaf_hedges: list[tuple[Callable, ...]],
                 groups: list[_Group], n_slots: int) -> None:
        self.leaf_cols = leaf_cols
        self.leaf_hedges = leaf_hedges
        self.hedged = [i for i, h in enumerate(leaf_hedges) if h]
        self.groups = groups
        self.n_slots = n_slots

    def leaves(self, mu: Array) -> Array:
        V = mu.take(self.leaf_cols, axis=1)
        for i in self.hedged:
            v = V[:, i]
            for h in self.leaf_hedges[i]:
                v = h(v)
            V[:, i] = v
        return V

    def degrees(self, mu: Array) -> Array:
        """``(N, n_slots)``: each slot's maximum rule degree (0 where no rule fires)."""
        V = self.leaves(mu)
        n = V.shape[0]
        G = np.zeros((n, self.n_slots))
        for g in self.groups:
            self._group(g, V, G)
        return G

    def _group(self, g: _Group, V: Array, G: Array) -> None:
        n = V.shape[0]
        if n == 1:
            self._one_row(g, V[0], G)
            return
        acts, counts = [], []
        for cols in g.leaves:
            A = V.take(cols, axis=1)
            on = A > 0.0
            acts.append((A, on))
            counts.append(int(np.add.reduce(on, axis=1).max()) if n else 0)
        combos = math.prod(counts)
        if combos == 0:
            return
        if combos >= g.n_rules:
            self._dense(g, V, G)
            return
        step = max(1, _ROWS_PER_CHUNK_ELEMENTS // combos)
        for a in range(0, n, step):
            self._enumerate(g, acts, counts, a, min(n, a + step), G)

    def _one_row(self, g: _Group, v: Array, G: Array) -> None:
        """One row (a control loop's call): the same as :meth:`_enumerate`, in fewer calls."""
        key = val = None
        for cols, stride in zip(g.leaves, g.strides, strict=True):
            a = v.take(cols)
            on = (a > 0.0).nonzero()[0]
            if not on.size:
                return
            if key is None:
                key, val = on * stride, a[on]
            else:
                key = _add_outer(key, on * stride).ravel()
                val = g.norm(val[:, None], a[on][None, :]).ravel()  # type: ignore[misc]
        if len(key) * 2 > g.n_rules:  # type: ignore[arg-type]
            self._dense(g, v[None, :], G)
            return
        pos = np.searchsorted(g.keys, key)
        np.minimum(pos, len(g.keys) - 1, out=pos)
        hit = (g.keys[pos] == key).nonzero()[0]
        if not hit.size:
            return
        pos = pos[hit]
        vals = val[hit]  # type: ignore[index]
        entries, rep = _entries(g, pos)
        if rep is not None:
            vals = vals[rep]
        if g.entry_weight is not None:
            vals = g.entry_weight[entries] * vals
        np.maximum.at(G[0], g.entry_slot[entries], vals)

    def _enumerate(self, g: _Group, acts: list[tuple[Array, Array]], counts: list[int],
                   a: int, b: int, G: Array) -> None:
        m = b - a
        key = val = ok = None
        for (A, on), k, stride in zip(acts, counts, g.strides, strict=True):
            A, on = A[a:b], on[a:b]
            if k == on.shape[1]:
                idx = np.broadcast_to(np.arange(k), (m, k))
                vals = A
                valid = on
            else:
                idx = np.argsort(~on, axis=1, kind="stable")[:, :k]
                vals = np.take_along_axis(A, idx, axis=1)
                valid = np.take_along_axis(on, idx, axis=1)
            if key is None:
                key, val, ok = idx * stride, vals, valid
                continue
            key = (key[:, :, None] + idx[:, None, :] * stride).reshape(m, -1)
            val = g.norm(val[:, :, None], vals[:, None, :]).reshape(m, -1)  # type: ignore[misc]
            ok = (ok[:, :, None] & valid[:, None, :]).reshape(m, -1)
        flat = ok.ravel().nonzero()[0]  # type: ignore[union-attr]
        if not flat.size:
            return
        width = key.shape[1]  # type: ignore[union-attr]
        keys = key.ravel()[flat]  # type: ignore[union-attr]
        pos = np.searchsorted(g.keys, keys)
        np.minimum(pos, len(g.keys) - 1, out=pos)
        hit = g.keys[pos] == keys
        if not hit.any():
            return
        pos, flat = pos[hit], flat[hit]
        rows = flat // width + a
        vals = val.ravel()[flat]  # type: ignore[union-attr]
        entries, rep = _entries(g, pos)
        if rep is not None:
            rows, vals = rows[rep], vals[rep]
        if g.entry_weight is not None:
            vals = g.entry_weight[entries] * vals
        np.maximum.at(G.reshape(-1), rows * self.n_slots + g.entry_slot[entries], vals)

    def _dense(self, g: _Group, V: Array, G: Array) -> None:
        d = V.take(g.dense_leaf[0], axis=1)
        for cols in g.dense_leaf[1:]:
            d = g.norm(d, V.take(cols, axis=1))  # type: ignore[misc]
        d = np.nan_to_num(d, nan=0.0)
        if g.entry_weight is not None:
            d = g.entry_weight * d
        seg = np.maximum.reduceat(d.take(g.dense_order, axis=1), g.dense_starts, axis=1)
        G[:, g.dense_slots] = np.maximum(G[:, g.dense_slots], seg)


def build(index: RuleIndex, column: Callable[[str, str], int]) -> SparseRules:
    """The runnable form of ``index``; ``column(input, term)`` is the membership column."""
    leaf_cols = np.asarray([column(v, t) for v, t, _ in index.leaves], dtype=np.intp)
    hedges = [tuple(HEDGES[h].raw for h in reversed(hs))  # type: ignore[attr-defined]
              for _, _, hs in index.leaves]
    groups = []
    for g in index.groups:
        order = np.argsort(g.entry_slot, kind="stable")
        s_sorted = g.entry_slot[order]
        starts = (np.flatnonzero(np.r_[True, s_sorted[1:] != s_sorted[:-1]]) if len(s_sorted)
                  else np.zeros(0, dtype=np.intp))
        groups.append(_Group(
            leaves=g.leaves, strides=g.strides, keys=g.keys, indptr=g.indptr,
            entry_slot=g.entry_slot,
            entry_weight=None if g.unit_weights else g.entry_weight,
            norm=TNORMS[g.conjunction].raw if g.conjunction else None,  # type: ignore
            n_rules=g.n_rules,
            dense_leaf=[g.leaves[j][g.entry_locals[:, j]] for j in range(len(g.leaves))],
            dense_order=order, dense_starts=starts, dense_slots=s_sorted[starts]))
    return SparseRules(leaf_cols, hedges, groups, len(index.slots))
