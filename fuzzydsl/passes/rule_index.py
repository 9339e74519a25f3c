"""Rules lowered for sparse evaluation, shared by the NumPy and C backends.

A rule ``if x1 is a1 and ... and xm is am`` whose conjunction has an absorbing zero
(``T(0, v) = T(v, 0) = 0``: every t-norm) has degree 0 wherever one of its terms is 0, and with
``maximum`` aggregation and a ``minimum``/``algebraic_product`` implication a degree of 0 adds
nothing to the output's fuzzy set. So a point needs only the rules built from its *active*
terms: with compact-support terms on a strong partition, two per input, 2^m rules whatever the
size of the table (64 of 15,552 for six inputs).

:func:`lower` groups the rules by *signature* (the inputs their propositions name, in order,
and the conjunction). In a group, each position has its leaves (distinct hedged terms) and
each rule a mixed-radix *key* over their local indices; keys are sorted, and each key lists
its *entries*: (slot, weight) for every consequent of its rules, a slot being one (output,
implication, term). A backend enumerates a point's active leaves per position, looks their
combinations up among the keys and joins ``weight * T(leaves...)`` into each entry's slot
by ``maximum``: the degree the dense path reduces a term's slots to before the implication.

:func:`why_not` says where this does not apply: disjunctions, ``not`` and other hedges that
map 0 to non-zero, ``any``, rules reading outputs, activation methods other than ``general``,
aggregations other than ``maximum``, other implications, consequent hedges, weighted
(Takagi-Sugeno/Tsukamoto) outputs, non-static output terms, negative or non-finite weights.
"""

from __future__ import annotations

import functools
import math
import operator
from dataclasses import dataclass
from typing import Any

import numpy as np

from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.table_rows import TableRows
from fuzzydsl.semantics.hedges import apply_hedges
from fuzzydsl.semantics.kinds import is_integral
from fuzzydsl.semantics.norms import TNORMS

_PROBE = (0.0, 0.25, 0.5, 1.0)


def term_index(var: ir.InputVariable | ir.OutputVariable, name: str) -> int:
    """The last term of that name (fuzzylite's {name: term} look-up)."""
    for i in range(len(var.terms) - 1, -1, -1):
        if var.terms[i].name == name:
            return i
    raise KeyError(f"variable '{var.name}' has no term '{name}'")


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
    out = BlockRules()
    for item in block.items:
        if isinstance(item, ir.Rule):
            out.append((_conjuncts(item.antecedent),
                        [(c.variable, c.term, c.hedges) for c in item.consequents],
                        item.weight, item.enabled))
            continue
        start = len(out)
        out += table_rules(item)
        out.tables.append((start, len(out), item))
    return out


class BlockRules(list):  # type: ignore[type-arg]
    """:func:`conjunctive_rules`' list, which also says which runs of it are the rows of a
    table (``tables``: start, stop, table), so that :func:`lower` can read those from the
    table's columns."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: list[tuple[int, int, ir.RuleTable]] = []


def table_rules(table: ir.RuleTable) -> list[tuple[list[Prop], list[Prop], float, bool]]:
    """The rules of a table's rows as :func:`conjunctive_rules` gives them, read from its
    columns: one proposition per distinct cell of a column, shared by the rows naming it."""
    rows = table.rows
    n_in = rows.n_inputs
    heads = (*table.inputs, *("",) * max(0, n_in - len(table.inputs)), *table.outputs,
             *("",) * len(rows.columns))  # (cells past the header: as under labels)
    props = [[(c.variable or h, c.term, c.hedges) for c in cells]
             for h, cells in zip(heads, rows.vocab, strict=False)]
    shapes = rows.shapes
    out: list[tuple[list[Prop], list[Prop], float, bool]] = []
    # as row_rule: cells past the header are not part of the rule
    pin = list(zip(props[:n_in], rows.columns[:n_in], strict=True))[:len(table.inputs)]
    pout = list(zip(props[n_in:], rows.columns[n_in:], strict=True))[:len(table.outputs)]
    for i, w in enumerate(rows.weights):
        n_i, n_o = (len(pin), len(pout)) if shapes is None else shapes[i]
        ante = [p[c[i]] for p, c in pin[:n_i] if c[i] >= 0]
        cons = [p[c[i]] for p, c in pout[:n_o] if c[i] >= 0]
        if ante and cons:
            out.append((ante, cons, w, True))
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


def why_not(system: ir.System, blocks: list[tuple[ir.RuleBlock, list]] | None = None,
            consequents: bool = True) -> str | None:
    """Why the system cannot be evaluated sparsely, or None if it can. ``blocks``: the
    enabled blocks with their :func:`conjunctive_rules`, if already known; without
    ``consequents`` only the antecedents are checked (for the rules' degrees alone)."""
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
            for var, term, hedges in (cons if consequents else ()):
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
                t = o.terms[term_index(o, term or "")]
                if t.kind in ("linear", "function"):
                    return f"output term '{t.name}' of '{o.name}' is not static"
    return None


def used_terms(blocks: list[tuple[ir.RuleBlock, list]]) -> list[tuple[str, str]]:
    """The (input, term) pairs the rules read, in first-use order."""
    seen: dict[tuple[str, str], None] = {}
    for _, rules in blocks:
        for props, _, _, _ in rules:
            for var, term, _ in props:
                seen.setdefault((var, term or ""), None)
    return list(seen)


@dataclass
class IndexGroup:
    """The rules of one signature (see the module docstring)."""

    variables: tuple[str, ...]  # the input of each position
    conjunction: str | None  # None: one position
    leaves: list[np.ndarray]  # per position: leaf ids (into RuleIndex.leaves) by local index
    strides: np.ndarray  # mixed-radix strides of the positions (int64)
    keys: np.ndarray  # sorted unique keys (int64)
    indptr: np.ndarray  # entries of keys[k]: indptr[k]:indptr[k+1]
    entry_slot: np.ndarray  # (entries,) slot ids
    entry_weight: np.ndarray  # (entries,) rule weights
    entry_locals: np.ndarray  # (entries, positions) local leaf index of each entry's rule
    n_rules: int

    @property
    def unit_weights(self) -> bool:
        return bool(np.all(self.entry_weight == 1.0))

    @property
    def size(self) -> int:
        """Number of possible keys (the product of the positions' leaf counts)."""
        return int(math.prod(len(v) for v in self.leaves))


@dataclass
class RuleIndex:
    """Enabled rules of some blocks, lowered: leaves, slots and signature groups."""

    leaves: list[tuple[str, str, tuple[str, ...]]]  # (input, term, hedges)
    slots: list[tuple[int, str, int]]  # (output index, implication, term index)
    groups: list[IndexGroup]


def lower(system: ir.System, blocks: list[tuple[ir.RuleBlock, list]],
          one_slot: bool = False) -> RuleIndex:
    """Lower the enabled rules of ``blocks`` (each with its :func:`conjunctive_rules`; the
    system must pass :func:`why_not`). Rules on a disabled input never fire and are left
    out, as are disabled rules and consequents on disabled outputs. With ``one_slot`` every
    rule goes to one slot, whatever it concludes (the maximum of the rules' degrees)."""
    enabled_in = {v.name: v.enabled for v in system.inputs}
    all_enabled = all(enabled_in.values())  # then no rule's inputs need looking at
    outs = {o.name: (i, o) for i, o in enumerate(system.outputs)}
    leaf_index: dict[Prop, int] = {}
    leaves: list[tuple[str, str, tuple[str, ...]]] = []
    slot_index: dict[tuple[int, str, int], int] = {}
    slot_of: dict[tuple[str, str | None, str], int] = {}
    # signature -> (per position: leaf -> local index; members; per position: id(prop) ->
    # local index). Table rows share their propositions' objects (one per distinct cell of a
    # column), so the look-ups by id spare hashing the same tuples row after row; the objects
    # live in ``blocks`` throughout.
    sigs: dict[tuple[tuple[str, ...], str | None],
               tuple[list[dict[int, int]], list[tuple[list[int], list[tuple[int, float]]]],
                     list[dict[int, int]]]] = {}
    first = operator.itemgetter(0)
    for b, rules in blocks:
        impl = b.implication or ""
        slot_by_id: dict[int, int] = {}  # id(consequent) -> slot (-1: a disabled output)

        def slot_of_prop(c: Prop, impl: str = impl) -> int:
            var, term, _ = c
            skey = (var, term, impl)
            if skey not in slot_of:
                oi, o = outs[var]
                if o.enabled:
                    key = (oi, impl, term_index(o, term or ""))
                    slot_of[skey] = slot_index.setdefault(key, len(slot_index))
                else:
                    slot_of[skey] = -1
            return slot_of[skey]

        def leaf_of(p: Prop) -> int:
            leaf = leaf_index.get(p)
            if leaf is None:
                leaf = leaf_index[p] = len(leaves)
                leaves.append((p[0], p[1] or "", p[2]))
            return leaf

        runs = getattr(rules, "tables", [])
        todo = [(0, len(rules), None)] if not runs else [
            piece for k, (start, stop, t) in enumerate(runs)
            for piece in ((runs[k - 1][1] if k else 0, start, None), (start, stop, t))
        ] + [(runs[-1][1], len(rules), None)]
        for start, stop, table in todo:
            if table is not None and not one_slot and _lower_table(
                    table, b, sigs, slot_of_prop, leaf_of, enabled_in, all_enabled,
                    rules[start:stop]):
                continue
            for props, cons, weight, enabled in rules[start:stop]:
                if not enabled or not (all_enabled or all(enabled_in[v] for v, _, _ in props)):
                    continue
                entries = [] if not one_slot else [(0, weight)]
                for c in (cons if not one_slot else ()):
                    slot = slot_by_id.get(id(c))
                    if slot is None:
                        slot = slot_by_id[id(c)] = slot_of_prop(c)
                    if slot >= 0:
                        entries.append((slot, weight))
                if not entries:
                    continue
                sig = (tuple(map(first, props)), b.conjunction if len(props) > 1 else None)
                group = sigs.get(sig)
                if group is None:
                    group = sigs[sig] = ([{} for _ in props], [], [{} for _ in props])
                local = [seen.get(id(p), -1) for seen, p in zip(group[2], props, strict=True)]
                if -1 in local:
                    for k, p in enumerate(props):
                        if local[k] < 0:
                            pm = group[0][k]
                            local[k] = group[2][k][id(p)] = pm.setdefault(leaf_of(p), len(pm))
                group[1].append((local, entries))
    groups = [_group(sig, pos_maps, members) for sig, (pos_maps, members, _) in sigs.items()]
    slots = [(-1, "", -1)] if one_slot else sorted(slot_index, key=slot_index.__getitem__)
    return RuleIndex(leaves, slots, groups)


def _first_use(codes: np.ndarray) -> np.ndarray:
    """The distinct values of ``codes`` in the order they first appear."""
    values, first_at = np.unique(codes, return_index=True)
    return values[np.argsort(first_at, kind="stable")]


def _lower_table(table: ir.RuleTable, b: ir.RuleBlock, sigs: dict, slot_of_prop: Any,
                 leaf_of: Any, enabled_in: dict[str, bool], all_enabled: bool,
                 rules: list) -> bool:
    """What :func:`lower`'s loop does with ``rules`` (the table's rows as
    :func:`table_rules` gives them), from the table's columns with NumPy: slots, leaves,
    groups and local indices are made in the same order (first use, row by row). False (and
    nothing done) for a table of irregular rows, which the loop takes."""
    rows = table.rows
    n_in, n_out = len(table.inputs), len(table.outputs)
    if (not isinstance(rows, TableRows) or rows.shapes is not None or rows.n_inputs != n_in
            or len(rows.columns) != n_in + n_out or not len(rows) or not n_in or not n_out):
        return False
    C = np.asarray(rows.columns, dtype=np.int64)  # (columns, rows)
    Ins, Outs = C[:n_in], C[n_in:]
    heads = (*table.inputs, *table.outputs)
    props = [[(c.variable or h, c.term, c.hedges) for c in cells]
             for h, cells in zip(heads, rows.vocab, strict=True)]
    keep = (Ins >= 0).any(axis=0) & (Outs >= 0).any(axis=0)  # the rows table_rules gives
    if int(keep.sum()) != len(rules):  # pragma: no cover - the two read the same rows
        return False
    if not all_enabled:
        for j in range(n_in):
            off = np.asarray([not enabled_in[p[0]] for p in props[j]] + [False])
            keep &= ~off[Ins[j]]  # (index -1: the appended False)
    kept = np.flatnonzero(keep)
    if not kept.size:
        return True
    Ins, Outs = Ins[:, kept], Outs[:, kept]
    weights = np.asarray(rows.weights, dtype=float)[kept]
    # slots, made in the order the loop meets them: row by row, consequent by consequent
    S = np.full(Outs.shape, -1, dtype=np.int64)
    firsts = []
    for j in range(n_out):
        used = Outs[j] >= 0
        values, first_at = np.unique(Outs[j][used], return_index=True)
        firsts += [(int(np.flatnonzero(used)[f]) * n_out + j, j, int(v))
                   for v, f in zip(values, first_at, strict=True)]
    slot_lut = [np.full(len(props[n_in + j]) + 1, -1, dtype=np.int64) for j in range(n_out)]
    for _, j, k in sorted(firsts):
        slot_lut[j][k] = slot_of_prop(props[n_in + j][k])
    for j in range(n_out):
        S[j] = slot_lut[j][Outs[j]]
    fires = (S >= 0).any(axis=0)
    Ins, S, weights = Ins[:, fires], S[:, fires], weights[fires]
    if not weights.size:
        return True
    # leaves, in first use (row by row, position by position); equal propositions of two
    # columns are one leaf
    code_of: dict[Prop, int] = {}
    codes = [np.asarray([code_of.setdefault(p, len(code_of)) for p in col] + [-1])
             for col in props[:n_in]]
    P = np.stack([codes[j][Ins[j]] for j in range(n_in)])  # (positions, rules), -1: '/'
    on = P >= 0
    flat = P.T[on.T]  # row-major
    leaf_by_code = np.full(len(code_of), -1, dtype=np.int64)
    by_code = list(code_of)
    for code in _first_use(flat):
        leaf_by_code[code] = leaf_of(by_code[code])
    var_code: dict[str, int] = {}
    V = np.stack([np.asarray([var_code.setdefault(p[0], len(var_code)) for p in col] + [-1])[
        Ins[j]] for j, col in enumerate(props[:n_in])])
    var_names = list(var_code)
    sig_rows, sig_first, sig_of_row = np.unique(V.T, axis=0, return_index=True,
                                                return_inverse=True)
    sig_of_row = sig_of_row.reshape(-1)
    for u in np.argsort(sig_first, kind="stable"):
        members = np.flatnonzero(sig_of_row == u)
        positions = np.flatnonzero(sig_rows[u] >= 0)
        names = tuple(var_names[int(sig_rows[u][j])] for j in positions)
        sig = (names, b.conjunction if len(names) > 1 else None)
        group = sigs.get(sig)
        if group is None:
            group = sigs[sig] = ([{} for _ in names], [], [{} for _ in names])
        local = np.empty((len(members), len(positions)), dtype=np.int64)
        for k, j in enumerate(positions):
            L = leaf_by_code[P[j, members]]
            pm = group[0][k]
            for leaf in _first_use(L):
                pm.setdefault(int(leaf), len(pm))
            lut = np.full(int(L.max()) + 1, -1, dtype=np.int64)
            for leaf, v in pm.items():
                if leaf < lut.size:
                    lut[leaf] = v
            local[:, k] = lut[L]
        Sg = S[:, members].T  # (rules, consequents)
        ok = Sg >= 0
        group[1].append(_Chunk(local, ok.sum(axis=1), Sg[ok],
                               np.repeat(weights[members], ok.sum(axis=1))))
    return True


@dataclass
class _Chunk:
    """Rules of one group lowered together: local indices, entry counts, entries."""

    local: np.ndarray  # (rules, positions)
    counts: np.ndarray  # (rules,)
    slots: np.ndarray  # (entries,) in rule order, then consequent order
    weights: np.ndarray  # (entries,)


def _parts(members: list) -> list[_Chunk]:
    """The members of a group (single rules and chunks, in rule order) as chunks."""
    out: list[_Chunk] = []
    singles: list[tuple[list[int], list[tuple[int, float]]]] = []

    def flush() -> None:
        if singles:
            out.append(_Chunk(
                np.asarray([m[0] for m in singles], dtype=np.int64).reshape(len(singles), -1),
                np.asarray([len(m[1]) for m in singles], dtype=np.int64),
                np.asarray([s for m in singles for s, _ in m[1]], dtype=np.int64),
                np.asarray([w for m in singles for _, w in m[1]], dtype=float)))
            singles.clear()

    for m in members:
        if isinstance(m, _Chunk):
            flush()
            out.append(m)
        else:
            singles.append(m)
    flush()
    return out


def _group(sig: tuple[tuple[str, ...], str | None], pos_maps: list[dict[int, int]],
           members: list) -> IndexGroup:
    sizes = [len(pm) for pm in pos_maps]
    strides = np.ones(len(sizes), dtype=np.int64)
    for j in range(len(sizes) - 2, -1, -1):
        strides[j] = strides[j + 1] * sizes[j + 1]
    parts = _parts(members)
    local = np.concatenate([c.local for c in parts]).reshape(-1, len(sizes))
    counts_all = np.concatenate([c.counts for c in parts])
    slots_all = np.concatenate([c.slots for c in parts]).astype(np.intp)
    weights_all = np.concatenate([c.weights for c in parts]).astype(float)
    n = len(local)
    keys = local @ strides
    order = np.argsort(keys, kind="stable")
    counts = counts_all[order]
    ukeys, first = np.unique(keys[order], return_index=True)
    # entries in key order (rules of one key in rule order, then consequent order)
    entry_start = np.cumsum(counts_all) - counts_all
    rep = np.repeat(order, counts)
    within = np.arange(rep.size) - np.repeat(np.cumsum(counts) - counts, counts)
    eidx = entry_start[rep] + within
    rule_start = np.concatenate([[0], np.cumsum(counts)])
    indptr = np.append(rule_start[first], rule_start[-1]).astype(np.intp)
    return IndexGroup(
        variables=sig[0], conjunction=sig[1],
        leaves=[np.asarray(sorted(pm, key=pm.__getitem__), dtype=np.intp) for pm in pos_maps],
        strides=strides, keys=ukeys, indptr=indptr, entry_slot=slots_all[eidx],
        entry_weight=weights_all[eidx], entry_locals=local[rep], n_rules=n,
    )
