"""Sparse rule evaluation: per row, only the rules whose every antecedent term is non-zero.

A rule ``if x1 is a1 and ... and xm is am`` whose conjunction has an absorbing zero
(``T(0, v) = T(v, 0) = 0``: every t-norm) has degree 0 wherever one of its terms is 0, and with
``maximum`` aggregation and a ``minimum``/``algebraic_product`` implication a degree of 0
adds nothing to the output's fuzzy set. So a row needs only the rules built from its *active*
terms: with compact-support terms on a strong partition, two per input, 2^m rules whatever the
size of the table (64 of 15,552 for six inputs).

Rules are grouped by *signature* (the inputs their propositions name, in order). Per group and
per position, a row's active leaves (hedged term memberships > 0) are enumerated; their
combinations are mixed-radix keys looked up among the group's rule keys, and the matched
rules' degrees (the conjunction folded left to right, times the weight) go, by ``maximum``,
into one degree per (output, implication, term). That is exactly what the dense path reduces
its slots to before the implication (:mod:`.outputs`), so the rest is the output's own code.
Where a group's rows activate more combinations than it has rules, the group is evaluated
densely instead (terms with wide support, e.g. Gaussians).

It does not apply (:func:`why_not` says why) to disjunctions, ``not`` and other hedges that
map 0 to non-zero, ``any``, rules reading outputs, activation methods other than ``general``,
aggregations other than ``maximum``, other implications, consequent hedges, weighted
(Takagi-Sugeno/Tsukamoto) outputs, and non-static output terms; the evaluator then runs dense.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from fuzzydsl.ir import nodes as ir
from fuzzydsl.semantics.hedges import HEDGES, apply_hedges
from fuzzydsl.semantics.kinds import is_integral
from fuzzydsl.semantics.norms import TNORMS

from . import rules as R

Array = np.ndarray
_PROBE = (0.0, 0.25, 0.5, 1.0)
_ROWS_PER_CHUNK_ELEMENTS = 1 << 18  # rows x combinations per enumeration step
_add_outer = np.add.outer


#: a proposition as (variable, term, hedges)
Prop = tuple[str, "str | None", tuple[str, ...]]


def _conjuncts(node: ir.Antecedent) -> list[Prop] | None:
    """The propositions of an and-only antecedent, left to right (None if it has an or)."""
    out: list[Prop] = []
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, ir.Proposition):
            out.append((n.variable, n.term, n.hedges))
        elif isinstance(n, ir.Or):
            return None
        else:
            stack.append(n.right)
            stack.append(n.left)
    return out


def conjunctive_rules(block: ir.RuleBlock
                      ) -> list[tuple[list[Prop] | None, list[Prop], float, bool]]:
    """The block's rules as (and-ed propositions or None, consequents, weight, enabled), in
    order; table rows are read directly (the rules :func:`row_rule` would build)."""
    out: list[tuple[list[Prop] | None, list[Prop], float, bool]] = []
    for item in block.items:
        if isinstance(item, ir.Rule):
            out.append((_conjuncts(item.antecedent),
                        [(c.variable, c.term, c.hedges) for c in item.consequents],
                        item.weight, item.enabled))
            continue
        heads_in, heads_out = item.inputs, item.outputs
        for row in item.rows:
            props = [(c.variable or h, c.term, c.hedges)
                     for h, c in zip(heads_in, row.inputs, strict=False) if c is not None]
            cons = [(c.variable or h, c.term, c.hedges)
                    for h, c in zip(heads_out, row.outputs, strict=False) if c is not None]
            if props and cons:
                out.append((props, cons, row.weight, True))
    return out


@functools.cache
def absorbing(norm: str) -> bool:
    """Whether ``T(0, v) = T(v, 0) = 0`` for the t-norm (checked on its implementation)."""
    f = TNORMS[norm].raw  # type: ignore[attr-defined]
    with np.errstate(all="ignore"):
        v = np.asarray(_PROBE)
        z = np.zeros_like(v)
        return bool(np.all(f(z, v) == 0.0) and np.all(f(v, z) == 0.0))


@functools.cache
def _zero_preserving(hedges: tuple[str, ...]) -> bool:
    with np.errstate(all="ignore"):
        return float(apply_hedges(hedges, 0.0)) == 0.0


def why_not(system: ir.System, blocks: list[tuple[ir.RuleBlock, list]] | None = None
            ) -> str | None:
    """Why the system cannot be evaluated sparsely, or None if it can. ``blocks``: the
    enabled blocks with their :func:`conjunctive_rules`, if already known."""
    outs = {o.name: o for o in system.outputs}
    inputs = set(system.input_names)
    if blocks is None:
        blocks = [(b, conjunctive_rules(b)) for b in system.blocks if b.enabled]
    checked: set[tuple[str, str | None, str]] = set()
    for b, rules in blocks:
        a = b.activation or ir.Activation()
        if a.kind != "general":
            return f"activation '{a.kind}'"
        for props, cons, weight, _ in rules:
            if props is None:
                return "a rule with 'or'"
            if not (math.isfinite(weight) and weight >= 0.0):
                return "a negative or non-finite rule weight"
            if len(props) > 1 and (b.conjunction is None or not absorbing(b.conjunction)):
                return f"conjunction '{b.conjunction}' without an absorbing zero"
            for var, _, hedges in props:
                if var not in inputs:
                    return "a rule reading an output"
                if hedges and (hedges[-1] == "any" or not _zero_preserving(hedges)):
                    return f"hedges '{' '.join(hedges)}' that map 0 to non-zero"
            for var, term, hedges in cons:
                o = outs[var]
                if not o.enabled:
                    continue
                if hedges:
                    return "a consequent with hedges"
                key = (var, term, b.implication or "")
                if key in checked:
                    continue
                checked.add(key)
                if b.implication not in ("minimum", "algebraic_product"):
                    return f"implication '{b.implication}'"
                if not is_integral(o) or o.aggregation != "maximum":
                    return f"output '{o.name}' is not integral with maximum aggregation"
                t = o.terms[R.term_index(o, term or "")]
                if t.kind in ("linear", "function"):
                    return f"output term '{t.name}' of '{o.name}' is not static"
    return None


@dataclass
class _Group:
    """Rules of one signature: per position, the leaf columns; keys; the (slot, weight) lists."""

    leaves: list[Array]  # per position: leaf indices (into the leaf table)
    strides: Array  # mixed-radix strides of the positions
    keys: Array  # sorted unique keys of the group's rules
    indptr: Array  # entries of key k: entry_slot/entry_weight[indptr[k]:indptr[k+1]]
    entry_slot: Array
    entry_weight: Array | None  # None when every weight is 1
    norm: Callable[[Array, Array], Array] | None  # conjunction (None: one position)
    n_rules: int
    # dense fallback: per position the leaf of every entry's rule, flattened per entry
    dense_leaf: list[Array]
    dense_order: Array  # entries sorted by slot
    dense_starts: Array  # reduceat starts in that order
    dense_slots: Array  # the slot of each segment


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
        start = g.indptr[pos]
        count = g.indptr[pos + 1] - start
        if int(count.max()) == 1:
            entries = start
        else:
            rep = np.repeat(np.arange(len(pos)), count)
            entries = start[rep] + np.arange(rep.size) - np.repeat(np.cumsum(count) - count,
                                                                   count)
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
        start = g.indptr[pos]
        count = g.indptr[pos + 1] - start
        if int(count.max()) == 1:
            entries = start
        else:
            rep = np.repeat(np.arange(len(pos)), count)
            offset = np.arange(rep.size) - np.repeat(np.cumsum(count) - count, count)
            entries = start[rep] + offset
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


def used_terms(blocks: list[tuple[ir.RuleBlock, list]]) -> list[tuple[str, str]]:
    """The (input, term) pairs the rules read, in first-use order."""
    seen: dict[tuple[str, str], None] = {}
    for _, rules in blocks:
        for props, _, _, _ in rules:
            for var, term, _ in props:
                seen.setdefault((var, term or ""), None)
    return list(seen)


def build(system: ir.System, blocks: list[tuple[ir.RuleBlock, list]],
          column: Callable[[str, str], int],
          slot_of: Callable[[int, str, int], int]) -> SparseRules:
    """Compile the enabled rules (``blocks``: the enabled blocks with their
    :func:`conjunctive_rules`; the system must pass :func:`why_not`).

    ``column(input, term)``: the membership-table column; ``slot_of(output, implication,
    term)``: the slot a consequent's degree goes to.
    """
    enabled_in = {v.name: v.enabled for v in system.inputs}
    outs = {o.name: (i, o) for i, o in enumerate(system.outputs)}
    leaf_index: dict[tuple[str, str | None, tuple[str, ...]], int] = {}
    leaf_cols: list[int] = []
    leaf_hedges: list[tuple[Callable, ...]] = []
    slots: dict[tuple[str, str | None, str], int] = {}
    # (variables, conjunction) -> (per position: leaf -> local index, rules as (locals, entries))
    sigs: dict[tuple[tuple[str, ...], str | None],
               tuple[list[dict[int, int]], list[tuple[list[int], list[tuple[int, float]]]]]] = {}
    for b, rules in blocks:
        impl = b.implication or ""
        for props, cons, weight, enabled in rules:
            if not enabled or not all(enabled_in[v] for v, _, _ in props):
                continue  # a disabled input's membership is 0: the rule never fires
            entries = []
            for var, term, _ in cons:
                skey = (var, term, impl)
                if skey not in slots:
                    oi, o = outs[var]
                    slots[skey] = (slot_of(oi, impl, R.term_index(o, term or ""))
                                   if o.enabled else -1)
                if slots[skey] >= 0:
                    entries.append((slots[skey], weight))
            if not entries:
                continue
            leaves = []
            for p in props:
                leaf = leaf_index.get(p)
                if leaf is None:
                    leaf = leaf_index[p] = len(leaf_cols)
                    leaf_cols.append(column(p[0], p[1] or ""))
                    leaf_hedges.append(tuple(HEDGES[h].raw  # type: ignore[attr-defined]
                                             for h in reversed(p[2])))
                leaves.append(leaf)
            sig = (tuple(p[0] for p in props), b.conjunction if len(props) > 1 else None)
            group = sigs.get(sig)
            if group is None:
                group = sigs[sig] = ([{} for _ in props], [])
            local = [pm.setdefault(leaf, len(pm)) for pm, leaf in zip(group[0], leaves,
                                                                       strict=True)]
            group[1].append((local, entries))
    groups = [_group(pos_maps, members, sig[1]) for sig, (pos_maps, members) in sigs.items()]
    n_slots = 1 + max((v for v in slots.values()), default=-1)
    return SparseRules(np.asarray(leaf_cols, dtype=np.intp), leaf_hedges, groups, n_slots)


def _group(pos_maps: list[dict[int, int]],
           members: list[tuple[list[int], list[tuple[int, float]]]], norm: str | None) -> _Group:
    sizes = [len(pm) for pm in pos_maps]
    strides = np.ones(len(sizes), dtype=np.int64)
    for j in range(len(sizes) - 2, -1, -1):
        strides[j] = strides[j + 1] * sizes[j + 1]
    local = np.asarray([m[0] for m in members], dtype=np.int64).reshape(len(members), -1)
    keys = local @ strides
    order = np.argsort(keys, kind="stable")
    counts = np.asarray([len(m[1]) for m in members], dtype=np.int64)
    sorted_keys = keys[order]
    ukeys, first = np.unique(sorted_keys, return_index=True)
    # entries in key order (rules of one key in rule order, then consequent order)
    e_slot = np.concatenate([np.asarray([s for s, _ in members[i][1]], dtype=np.intp)
                             for i in order])
    e_weight = np.concatenate([np.asarray([w for _, w in members[i][1]]) for i in order])
    rule_start = np.concatenate([[0], np.cumsum(counts[order])])
    indptr = np.append(rule_start[first], rule_start[-1]).astype(np.intp)
    leaves = [np.asarray(sorted(pm, key=pm.__getitem__), dtype=np.intp) for pm in pos_maps]
    # per entry, per position, the leaf of its rule (for the dense fallback)
    rule_of_entry = np.repeat(order, counts[order])
    dense_leaf = [leaves[j][local[rule_of_entry, j]] for j in range(len(sizes))]
    slot_order = np.argsort(e_slot, kind="stable")
    s_sorted = e_slot[slot_order]
    starts = np.flatnonzero(np.r_[True, s_sorted[1:] != s_sorted[:-1]]) if len(s_sorted) \
        else np.zeros(0, dtype=np.intp)
    return _Group(
        leaves=leaves, strides=strides, keys=ukeys, indptr=indptr, entry_slot=e_slot,
        entry_weight=None if np.all(e_weight == 1.0) else e_weight,
        norm=TNORMS[norm].raw if norm else None,  # type: ignore[attr-defined]
        n_rules=len(members), dense_leaf=dense_leaf, dense_order=slot_order,
        dense_starts=starts, dense_slots=s_sorted[starts],
    )
