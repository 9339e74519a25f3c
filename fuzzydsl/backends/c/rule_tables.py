"""Table-driven rules in C: ``static const`` index tables and a loop, not a statement per rule.

A big block of conjunctive rules (:mod:`fuzzydsl.passes.rule_index`: and-only, absorbing
conjunction, outputs aggregated by ``maximum`` with ``minimum``/``algebraic_product``
implication) becomes, per signature group:

* per position, the leaf memberships in a small local array and the *active* ones (> 0)
  collected with their local indices (NaN is not > 0: an untriggered degree, as NaN -> 0);
* one nested loop per position over the active leaves only, carrying the mixed-radix key and
  the conjunction folded left to right (the sparsity of the NumPy backend, same order);
* at the innermost level the key is looked up: directly in a ``key -> slot`` table where each
  key has at most one entry and the key space is not much larger than the table, else by
  binary search among the sorted keys, then the key's entries (slot, weight);
* each slot (output, implication, term) keeps the maximum ``weight * degree``, and becomes
  one activation of its output: the integral loop then works per term, not per rule.

Blocks this does not apply to, and small ones (``auto``: fewer than :data:`MIN_RULES` rules,
where straight-line code is faster and no larger), are emitted unrolled as before.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir
from fuzzydsl.passes import rule_index

if TYPE_CHECKING:
    from fuzzydsl.backends.c.emit import _Emitter

#: ``rule_tables`` option: when rule blocks are emitted as tables and a loop
MODES: tuple[str, ...] = ("auto", "always", "never")
#: ``auto``: blocks with at least this many rules are table-driven
MIN_RULES = 64
_PER_LINE = 16


def check_mode(mode: str) -> None:
    if mode not in MODES:
        raise FzError(f"unknown rule_tables mode {mode!r}", hint="auto, always or never")


def _ctype(largest: int) -> str:
    if largest <= 0xFF:
        return "unsigned char"
    if largest <= 0xFFFF:
        return "unsigned short"
    return "unsigned long"


def _table(em: _Emitter, stem: str, ctype: str, values: list[str]) -> str:
    name = em.names.helper(f"rt{len(em.index_tables)}_{stem}")
    rows = [", ".join(values[i:i + _PER_LINE]) for i in range(0, len(values), _PER_LINE)]
    em.index_tables.append({"name": name, "ctype": ctype, "n": len(values), "rows": rows})
    return name


def emit_table_block(em: _Emitter, block: ir.RuleBlock) -> bool:
    """Emit ``block`` (activation ``general``) as tables and a loop if it qualifies; False
    when it is left to the unrolled form."""
    mode = em.rule_tables
    if mode == "never":
        return False
    conj = rule_index.conjunctive_rules(block)
    if mode == "auto" and len(conj) < MIN_RULES:
        return False
    if rule_index.why_not(em.s, [(block, conj)]) is not None:
        return False
    for o in em.outs.values():
        if o.track_groups:
            # a rule reads this output's grouped degrees, or it is weighted: it needs every
            # activation as it happens
            if any(c[0] == o.var.name for _, cons, _, _ in conj for c in cons):
                return False
    index = rule_index.lower(em.s, [(block, conj)])
    em.emit(f"/* {len(conj)} rules as index tables and a loop */")
    R, L = em.R, em.L
    zero = L(0.0)
    g = em.tmp("gs")
    n_slots = len(index.slots)
    em.emit(f"{R} {g}[{max(1, n_slots) + 1}];")  # the last one takes keys with no rule
    em.emit("{")
    em.ind += 1
    em.emit("size_t q;")
    em.emit(f"for (q = 0; q < {n_slots + 1}; ++q) {{ {g}[q] = {zero}; }}")
    em.ind -= 1
    em.emit("}")
    leaf_values = [_leaf(em, v, t, h) for v, t, h in index.leaves]
    for group in index.groups:
        _group(em, group, leaf_values, g, n_slots)
    from fuzzydsl.backends.c.emit import _Slot

    for k, (oi, implication, term) in enumerate(index.slots):
        o = em.outs[em.s.outputs[oi].name]
        o.slots.append(_Slot(o.var.terms[term], em.const("gd", f"{g}[{k}]"), implication, None))
        o.triggered_static = True
    return True




def _leaf(em: _Emitter, variable: str, term: str, hedges: tuple[str, ...]) -> str:
    var = em.s.input(variable)
    i = em.s.inputs.index(var)
    t = var.terms[rule_index.term_index(var, term)]
    y = em.input_membership(i, t)
    for h in reversed(em.hedge_chain(hedges)):
        y = em.const("t", em.x.hedge(h, y))
    return y


def _group(em: _Emitter, group: rule_index.IndexGroup, leaf_values: list[str], g: str,
           n_slots: int) -> None:
    R, L = em.R, em.L
    zero = L(0.0)
    m = len(group.leaves)
    em.emit(f"/* {group.n_rules} rules over {', '.join(group.variables)} */")
    em.emit("{")
    em.ind += 1
    act, val, cnt = [], [], []
    for leaves in group.leaves:
        n = len(leaves)
        lv, a, v, c = em.tmp("lv"), em.tmp("ai"), em.tmp("av"), em.tmp("ac")
        em.emit(f"const {R} {lv}[{n}] = {{{', '.join(leaf_values[k] for k in leaves)}}};")
        em.emit(f"size_t {a}[{n}];")
        em.emit(f"{R} {v}[{n}];")
        em.emit(f"size_t {c} = 0;")
        em.emit("{")
        em.emit("    size_t q;")
        em.emit(f"    for (q = 0; q < {n}; ++q) {{")
        em.emit(f"        if ({lv}[q] > {zero}) {{ {a}[{c}] = q; {v}[{c}] = {lv}[q]; ++{c}; }}")
        em.emit("    }")
        em.emit("}")
        act.append(a)
        val.append(v)
        cnt.append(c)
    lookup = _lookup_code(em, group, g, n_slots)
    idx = [em.tmp("i") for _ in range(m)]
    em.emit(f"size_t {', '.join(idx)};")
    keys, degs = [], []
    for j in range(m):
        stride = int(group.strides[j])
        em.emit(f"for ({idx[j]} = 0; {idx[j]} < {cnt[j]}; ++{idx[j]}) {{")
        em.ind += 1
        k, d = em.tmp("k"), em.tmp("d")
        term = f"{act[j]}[{idx[j]}]" + (f" * {stride}u" if stride != 1 else "")
        em.emit(f"const size_t {k} = {term if j == 0 else f'{keys[-1]} + {term}'};")
        if j == 0:
            em.emit(f"const {R} {d} = {val[j]}[{idx[j]}];")
        else:
            norm = em.x.tnorm(group.conjunction or "minimum", degs[-1], f"{val[j]}[{idx[j]}]",
                              True)
            em.emit(f"const {R} {d} = {norm};")
        keys.append(k)
        degs.append(d)
    lookup(keys[-1], degs[-1])
    for _ in range(m):
        em.ind -= 1
        em.emit("}")
    em.ind -= 1
    em.emit("}")


def _lookup_code(em: _Emitter, group: rule_index.IndexGroup, g: str, n_slots: int
                 ) -> Callable[[str, str], None]:
    """A function emitting, for key local ``k`` and degree local ``d``, the slot updates."""
    R, L = em.R, em.L
    keys = group.keys
    counts = np.diff(group.indptr)
    single = bool(counts.max() == 1) if len(counts) else True
    size = group.size
    weights = None if group.unit_weights else group.entry_weight
    wt = None
    if single and size <= max(1024, 4 * len(keys)):
        slot_of_key = np.full(size, n_slots, dtype=np.int64)
        slot_of_key[keys] = group.entry_slot[group.indptr[:-1]]
        st = _table(em, "slot", _ctype(n_slots), [str(int(s)) for s in slot_of_key])
        if weights is not None:
            w_of_key = np.zeros(size)
            w_of_key[keys] = weights[group.indptr[:-1]]
            wt = _table(em, "weight", R, [L(float(w)) for w in w_of_key])

        def direct(k: str, d: str) -> None:
            s, v = em.tmp("s"), em.tmp("v")
            em.emit(f"const size_t {s} = {st}[{k}];")
            em.emit(f"const {R} {v} = {f'{wt}[{k}] * {d}' if wt else d};")
            em.emit(f"if ({v} > {g}[{s}]) {{ {g}[{s}] = {v}; }}")
        return direct
    kt = _table(em, "key", _ctype(int(keys.max()) if len(keys) else 0),
                [f"{int(x)}u" for x in keys])
    pt = _table(em, "first", _ctype(int(group.indptr[-1])),
                [f"{int(x)}u" for x in group.indptr])
    et = _table(em, "slot", _ctype(n_slots), [str(int(s)) for s in group.entry_slot])
    if weights is not None:
        wt = _table(em, "weight", R, [L(float(w)) for w in weights])
    n_keys = len(keys)

    def search(k: str, d: str) -> None:
        lo, hi, e = em.tmp("lo"), em.tmp("hi"), em.tmp("e")
        em.emit(f"size_t {lo} = 0, {hi} = {n_keys};")
        em.emit(f"while ({lo} < {hi}) {{")
        em.emit(f"    const size_t mid = {lo} + ({hi} - {lo}) / 2u;")
        em.emit(f"    if ({kt}[mid] < {k}) {{ {lo} = mid + 1u; }} else {{ {hi} = mid; }}")
        em.emit("}")
        em.emit(f"if ({lo} < {n_keys} && {kt}[{lo}] == {k}) {{")
        em.emit(f"    size_t {e};")
        em.emit(f"    for ({e} = {pt}[{lo}]; {e} < {pt}[{lo} + 1u]; ++{e}) {{")
        em.emit(f"        const size_t s = {et}[{e}];")
        em.emit(f"        const {R} v = {f'{wt}[{e}] * {d}' if wt else d};")
        em.emit(f"        if (v > {g}[s]) {{ {g}[s] = v; }}")
        em.emit("    }")
        em.emit("}")
    return search
