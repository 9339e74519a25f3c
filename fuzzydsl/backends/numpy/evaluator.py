"""The NumPy evaluator: a System compiled into index arrays and tabulated memberships.

Compile time does everything that does not depend on the inputs: the membership of every
output term on its integration grid, the antecedent trees of all rules as a few vectorised
levels (:mod:`.antecedents`), the columns of each activation. A call then runs, over all rows
at once: clamp inputs -> membership table -> all rule degrees -> activation per block ->
defuzzify each output -> default / lock_previous / lock_range. Calls with fewer than 16 rows
(a control loop's one) take :mod:`.fused` when the system allows: every output in one stacked
computation, so that a call costs a few dozen NumPy calls whatever the number of outputs.

State (``lock_previous``, and ``function`` terms that read an output not yet computed in the
step) is explicit: :meth:`NumpyEvaluator.initial_state` is "no previous value" (NaN per
output), :meth:`NumpyEvaluator.step` maps ``(row, state)`` to ``(outputs, state)``, and
:meth:`NumpyEvaluator.evaluate` treats its rows as a time sequence starting from a given state
(the initial one by default). Systems with no state give the same rows whatever the order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import ACTIVATIONS
from fuzzydsl.passes import rule_index
from fuzzydsl.passes.tables import block_rules
from fuzzydsl.semantics import activation as act
from fuzzydsl.semantics import functions
from fuzzydsl.semantics._quiet import silenced
from fuzzydsl.semantics.hedges import HEDGES, apply_hedges
from fuzzydsl.semantics.norms import SNORMS, TNORMS

from . import memberships, outputs
from . import rules as R
from . import sparse as sparse_rules
from .antecedents import AntecedentBuilder, AntecedentPlan
from .fused import FusedOutputs

Array = np.ndarray
State = tuple[float, ...]
Part = R.Part
#: fewer rows than this per call go through :mod:`.fused` (sampled sets, as the general path
#: below the analytic centroid's threshold); from it on, the general path and its analytic
#: centroid
_FUSED_MAX_ROWS = outputs.ANALYTIC_MIN_ROWS
#: from this many rules on, systems that allow it are evaluated sparsely by default (below it
#: the dense path's few vectorised steps cost less than the sparse bookkeeping)
SPARSE_MIN_RULES = 256


@dataclass
class _Block:
    block: ir.RuleBlock
    rules: list[ir.Rule]
    enabled: Array
    weights: Array | None  # None when all weights are 1
    kind: str
    params: tuple[float, ...]
    comparison: str | None
    chained: bool
    root_cols: Array | None = None  # columns of the shared antecedent plan (not chained)
    all_roots: bool = False  # root_cols are all the plan's roots, in order
    all_enabled: bool = True
    acts_are_rules: bool = False  # one activation per rule, in rule order
    one_output: bool = False  # all activations conclude on one output, in order
    # activations: one per (rule, consequent on an enabled output)
    act_rule: Array = field(default_factory=lambda: np.zeros(0, dtype=np.intp))
    act_output: list[int] = field(default_factory=list)
    act_pos: list[int] = field(default_factory=list)  # position among the output's columns
    act_hedges: list[tuple[str, ...]] = field(default_factory=list)  # the consequent's hedges
    hedge_groups: list[tuple[Array, tuple[Any, ...]]] = field(default_factory=list)
    # per output index: the columns of this block's activation matrix for that output
    out_cols: dict[int, Array] = field(default_factory=dict)
    # a stretch of a general block that reads outputs: its own antecedent plan, whose extra
    # columns (after the membership table) are these (output, term) grouped degrees
    ante: AntecedentPlan | None = None
    out_props: list[tuple[int, int]] = field(default_factory=list)


class _Weights(list):
    """Stands for a block's rules where only their weights are read."""

    def __init__(self, rules: list) -> None:
        super().__init__(_W(w) for _, _, w, _ in rules)


@dataclass
class _W:
    weight: float


class NumpyEvaluator:
    """A compiled system. ``evaluate(X)`` maps ``(N, n_inputs)`` (or one row) to
    ``(N, n_outputs)`` float64; see the module docstring for state."""

    def __init__(self, system: ir.System, sparse: bool | None = None) -> None:
        """``sparse``: evaluate only the rules a row activates (:mod:`.sparse`); None (the
        default) does so for systems of at least :data:`SPARSE_MIN_RULES` rules where it
        applies, True wherever it applies, False never. :attr:`sparse` tells which was used,
        :attr:`dense_reason` why not."""
        self.system = system
        self._want_sparse = sparse
        self.input_names: tuple[str, ...] = system.input_names
        self.output_names: tuple[str, ...] = system.output_names
        self._n_in = len(system.inputs)
        self._n_out = len(system.outputs)
        self._compile()

    # ------------------------------------------------------------ compile

    def _compile(self) -> None:
        s = self.system
        lo = np.asarray([v.minimum for v in s.inputs], dtype=float)
        hi = np.asarray([v.maximum for v in s.inputs], dtype=float)
        lock = np.asarray([v.lock_range for v in s.inputs], dtype=bool)
        self._clip = (lock.nonzero()[0], lo[lock], hi[lock]) if lock.any() else None
        self._sparse: sparse_rules.SparseRules | None = None
        self.dense_reason: str | None = None
        if self._want_sparse is not False:
            conj = [(b, rule_index.conjunctive_rules(b)) for b in s.blocks if b.enabled]
            n_rules = sum(len(r) for _, r in conj)
            reason = None
            if self._want_sparse is None and n_rules < SPARSE_MIN_RULES:
                reason = f"fewer than {SPARSE_MIN_RULES} rules"
            reason = reason or self._sparse_state_reason() or rule_index.why_not(s, conj)
            self.dense_reason = reason
            if reason is None:
                self._compile_sparse(conj)
                return
        else:
            self.dense_reason = "dense evaluation asked for"

        # input terms read by rules (in first-use order), so the membership table is minimal
        used: list[tuple[str, str]] = []
        blocks: list[_Block] = []
        for b in s.blocks:
            rules = list(block_rules(b))
            a = b.activation or ir.Activation()
            if a.kind not in ACTIVATIONS:
                raise FzError(f"unknown activation method '{a.kind}'", a.span)
            if not b.enabled:
                continue
            for r in rules:
                R.collect_inputs(r.antecedent, s, used)
            chained = any(R.reads_output(r.antecedent, s) for r in rules)
            # a general block that reads outputs runs in stretches of rules that do not read
            # what an earlier rule of the same stretch wrote: each stretch is vectorised
            runs = R.runs(rules, s) if chained and a.kind == "general" else [rules]
            for run in runs:
                w = np.asarray([r.weight for r in run], dtype=float)
                blocks.append(_Block(
                    block=b, rules=run,
                    enabled=np.asarray([r.enabled for r in run], dtype=bool),
                    weights=None if np.all(w == 1.0) else w,
                    kind=a.kind, params=tuple(a.params), comparison=a.comparison,
                    chained=chained and a.kind != "general",
                ))
        self._mu = memberships.build(s, used)
        P = len(self._mu.index)
        builder = AntecedentBuilder(s, lambda v, t: self._mu.index[(v, t)], P)
        n_roots = 0
        for blk in blocks:
            if blk.chained:
                continue
            props = sorted({p for r in blk.rules for p in R.output_props(r.antecedent, s)})
            if props:
                blk.out_props = [(s.output_names.index(v), R.term_index(s.output(v), t))
                                 for v, t in props]
                col = {p: P + j for j, p in enumerate(props)}
                own = AntecedentBuilder(
                    s, lambda v, t, col=col: col[(v, t)] if (v, t) in col
                    else self._mu.index[(v, t)], P + len(props))
                for r in blk.rules:
                    own.add(r.antecedent, blk.block)
                blk.ante = own.build()
                continue
            for r in blk.rules:
                builder.add(r.antecedent, blk.block)
            blk.root_cols = np.arange(n_roots, n_roots + len(blk.rules), dtype=np.intp)
            n_roots += len(blk.rules)
        self._ante: AntecedentPlan | None = builder.build() if n_roots else None
        for blk in blocks:
            blk.all_roots = blk.root_cols is not None and len(blk.root_cols) == n_roots

        # outputs and their activation slots
        self._outs = [outputs.make(o, i) for i, o in enumerate(s.outputs)]
        out_index = {o.name: i for i, o in enumerate(s.outputs)}
        for blk in blocks:
            rule_of, out_of, chains = [], [], []
            for ri, r in enumerate(blk.rules):
                chain: tuple[str, ...] = ()
                for c in r.consequents:
                    o = s.output(c.variable)
                    if not o.enabled:
                        continue
                    # fuzzylite carries a consequent's hedged degree on to the next consequent
                    chain = chain + tuple(reversed(c.hedges))
                    t = R.term_index(o, c.term or "")
                    oi = out_index[o.name]
                    blk.out_cols.setdefault(oi, [])  # type: ignore[arg-type]
                    blk.act_pos.append(len(blk.out_cols[oi]))
                    blk.act_hedges.append(c.hedges)
                    blk.out_cols[oi].append(len(rule_of))  # type: ignore[attr-defined]
                    self._outs[oi].slots.append(outputs.Slot(t, blk.block.implication))
                    rule_of.append(ri)
                    out_of.append(oi)
                    chains.append(chain)
            blk.act_rule = np.asarray(rule_of, dtype=np.intp)
            blk.act_output = out_of
            by_chain: dict[tuple[str, ...], list[int]] = {}
            for k, ch in enumerate(chains):
                if ch:
                    by_chain.setdefault(ch, []).append(k)
            blk.hedge_groups = [
                (np.asarray(ks, dtype=np.intp),
                 tuple(HEDGES[h].raw for h in ch))  # type: ignore[attr-defined]
                for ch, ks in by_chain.items()
            ]
            blk.out_cols = {k: np.asarray(v, dtype=np.intp) for k, v in blk.out_cols.items()}
            blk.all_enabled = bool(blk.enabled.all())
            blk.acts_are_rules = np.array_equal(blk.act_rule, np.arange(len(blk.rules)))
            blk.one_output = len(blk.out_cols) == 1 and np.array_equal(
                next(iter(blk.out_cols.values())), np.arange(len(rule_of)))
        nonneg = R.degrees_in_unit_interval(
            s, [(blk.chained, blk.block, blk.rules) for blk in blocks])
        for op in self._outs:
            op.nonneg = nonneg
            op.finish()
        self._blocks = blocks
        self._initial = self.initial_state()
        self._enabled_out = [o.enabled for o in s.outputs]
        self._stateful = self._find_state()
        self._env_needed = self._mu.needs_env or any(
            t.kind in ("function",) for o in s.outputs for t in o.terms)
        # a few rows: all outputs in one stacked computation, when the system allows it
        self._fused = None if (self._env_needed or self._stateful or self._ante is None) \
            else FusedOutputs.build(blocks, self._outs, self._enabled_out)

    @property
    def sparse(self) -> bool:
        """Whether rules are evaluated sparsely (:mod:`.sparse`)."""
        return self._sparse is not None

    def _sparse_state_reason(self) -> str | None:
        s = self.system
        for v in s.inputs:
            for t in v.terms:
                if t.kind == "function":
                    return "function terms on inputs"
        for o in s.outputs:
            for t in o.terms:
                if t.kind in ("function", "linear"):
                    return "function or linear terms on outputs"
        return None

    def _compile_sparse(self, conj: list[tuple[ir.RuleBlock, list]]) -> None:
        """The sparse plan (:mod:`.sparse`): rules -> one degree per (output, implication,
        term) slot -> each output's own defuzzification of those slots."""
        s = self.system
        self._mu = memberships.build(s, rule_index.used_terms(conj))
        index = rule_index.lower(s, conj)
        self._outs = [outputs.make(o, i) for i, o in enumerate(s.outputs)]
        self._slot_cols: list[list[int]] = [[] for _ in s.outputs]
        for k, (oi, implication, term) in enumerate(index.slots):
            self._slot_cols[oi].append(k)
            self._outs[oi].slots.append(outputs.Slot(term, implication))
        self._sparse = sparse_rules.build(index, lambda v, t: self._mu.index[(v, t)])
        self._slot_cols_arr = [np.asarray(c, dtype=np.intp) for c in self._slot_cols]
        nonneg = R.degrees_in_unit_interval(s, [(False, b, _Weights(r)) for b, r in conj])
        for op in self._outs:
            op.nonneg = nonneg
            op.finish()
        self._blocks = []
        self._ante = None
        self._initial = self.initial_state()
        self._enabled_out = [o.enabled for o in s.outputs]
        self._stateful = False
        self._env_needed = False
        self._fused = None

    def _run_sparse(self, X: Array, mu: Array, prev: State,
                    capture: dict[str, Any] | None) -> tuple[Array, State]:
        n = X.shape[0]
        G = self._sparse.degrees(mu)  # type: ignore[union-attr]
        Y = np.empty((n, self._n_out))
        for i, op in enumerate(self._outs):
            if not self._enabled_out[i]:
                Y[:, i] = np.nan
                continue
            cols = self._slot_cols_arr[i]
            D = G.take(cols, axis=1) if len(cols) else None
            Y[:, i] = op.post(op.value(D, None, X, {}, capture, None), prev[i])
        return Y, (tuple(Y[-1].tolist()) if n else prev)

    def _find_state(self) -> bool:
        """Whether a row's result can depend on earlier rows beyond lock_previous."""
        s = self.system
        outs = list(s.output_names)
        for single in self._mu.singles:
            if single.term.kind == "function" and single.term.expr is not None:
                if functions.names(single.term.expr) & set(outs):
                    return True
        for i, o in enumerate(s.outputs):
            later = set(outs[i:])
            for t in o.terms:
                if t.kind == "function" and t.expr is not None:
                    if functions.names(t.expr) & later:
                        return True
        return False

    # ------------------------------------------------------------ public API

    def initial_state(self) -> State:
        """The state before the first step: no previous output values."""
        return (np.nan,) * self._n_out

    def evaluate(self, X: Any, state: State | None = None) -> Array:
        """Evaluate rows ``X`` (``(N, n_inputs)``, or one row) in sequence from ``state``
        (default: :meth:`initial_state`); returns ``(N, n_outputs)`` float64."""
        if type(X) is not np.ndarray or X.dtype != np.float64:
            X = np.asarray(X, dtype=float)
        if X.ndim == 1:
            X = X.reshape(1, -1)
        if X.ndim != 2 or X.shape[1] != self._n_in:
            raise FzError(f"expected inputs of shape (N, {self._n_in}) for "
                          f"{', '.join(self.input_names)}; got {X.shape}")
        if self._fused is not None and 0 < X.shape[0] < _FUSED_MAX_ROWS:
            return self._few(X)  # no state to carry: the fused path needs none
        prev = self._initial if state is None else state
        if self._stateful and X.shape[0] > 1:
            out = np.empty((X.shape[0], self._n_out))
            for i in range(X.shape[0]):
                out[i], prev = self._run(X[i:i + 1], prev)
            return out
        return self._run(X, prev)[0]

    def step(self, row: Any, state: State | None = None) -> tuple[Array, State]:
        """One evaluation: ``(outputs (n_outputs,), new_state)`` for one input row."""
        X = np.asarray(row, dtype=float).reshape(1, -1)
        if X.shape[1] != self._n_in:
            raise FzError(f"expected {self._n_in} input values, got {X.shape[1]}")
        Y, new = self._run(X, self._initial if state is None else state)
        return Y[0], new

    def __call__(self, X: Any) -> Array:
        return self.evaluate(X)

    # ------------------------------------------------------------ run

    def fuzzy_sets(self, X: Any, state: State | None = None) -> dict[str, tuple[Array, Array]]:
        """The aggregated fuzzy set of each integral output, sampled on its grid, for rows
        ``X``: ``name -> (x (res,), y (N, res))`` (for plots and checks of defuzzifiers)."""
        X = np.asarray(X, dtype=float)
        if X.ndim == 1:
            X = X.reshape(1, -1)
        capture: dict[str, Any] = {}
        self._run(X, self.initial_state() if state is None else state, capture)
        return capture

    def _few(self, X: Array) -> Array:
        """A few rows by :mod:`.fused`, as :meth:`_run` would give them."""
        with silenced():
            if self._clip is not None:
                X = X.copy()
                cols, lo, hi = self._clip
                X[:, cols] = np.clip(X[:, cols], lo, hi)
            return self._fused(self._ante.evaluate(self._mu.evaluate(X)))  # type: ignore

    def _run(self, X: Array, prev: State,
             capture: dict[str, Any] | None = None) -> tuple[Array, State]:
        n = X.shape[0]
        with silenced():
            if self._clip is not None:
                X = X.copy()
                cols, lo, hi = self._clip
                X[:, cols] = np.clip(X[:, cols], lo, hi)
            env: dict[str, Any] = {}
            if self._env_needed:
                env = {name: X[:, i] for i, name in enumerate(self.input_names)}
                for name, p in zip(self.output_names, prev, strict=True):
                    env[name] = np.full(n, p)
            mu = self._mu.evaluate(X, (lambda: env))
            if self._sparse is not None:
                return self._run_sparse(X, mu, prev, capture)
            roots = self._ante.evaluate(mu) if self._ante is not None else None
            if self._fused is not None and capture is None and 0 < n < _FUSED_MAX_ROWS:
                Y = self._fused(roots)  # type: ignore[arg-type]
                return Y, tuple(Y[-1].tolist())
            # per output: list of (degrees (N, k), mask (N, k) | None)
            fuzzy: list[list[Part]] = [[] for _ in range(self._n_out)]
            for blk in self._blocks:
                if blk.chained:
                    self._chained(blk, mu, X, env, fuzzy)
                    continue
                if blk.ante is not None:
                    extra = [self._grouped(oi, t, fuzzy, n) for oi, t in blk.out_props]
                    d = blk.ante.evaluate(np.concatenate([mu, np.column_stack(extra)], axis=1))
                else:
                    d = roots if blk.all_roots else roots.take(blk.root_cols, axis=1)  # type: ignore
                if blk.weights is not None:
                    d = blk.weights * d
                if blk.kind == "general":
                    mask = None if blk.all_enabled else np.broadcast_to(blk.enabled, d.shape)
                else:
                    mask, d = act.activate.raw(blk.kind, blk.params, blk.comparison, d,  # type: ignore
                                               blk.enabled)
                self._emit(blk, d, mask, fuzzy)
            if self._n_out == 1 and self._enabled_out[0] and len(fuzzy[0]) == 1:
                # the common case, without the general bookkeeping
                op = self._outs[0]
                D, M, order = fuzzy[0][0]
                v = op.post(op.value(D, M, X, env, capture, order), prev[0])
                return v.reshape(n, 1), ((float(v[-1]),) if n else prev)
            Y = np.empty((n, self._n_out))
            for i, op in enumerate(self._outs):
                if not self._enabled_out[i]:
                    Y[:, i] = np.nan
                    continue
                parts = fuzzy[i]
                order = None
                if not parts:
                    D, M = None, None
                elif len(parts) == 1:
                    D, M, order = parts[0]
                else:
                    D = np.concatenate([p[0] for p in parts], axis=1)
                    M = None if all(p[1] is None for p in parts) else np.concatenate(
                        [np.ones(p[0].shape, bool) if p[1] is None else p[1] for p in parts],
                        axis=1)
                    if any(p[2] is not None for p in parts):
                        order = R.join_orders(parts, n)
                v = op.value(D, M, X, env, capture, order)
                v = op.post(v, prev[i])
                Y[:, i] = v
                if self._env_needed:
                    env[op.var.name] = v
        new_state = tuple(Y[-1].tolist()) if n else prev
        return Y, new_state

    def _emit(self, blk: _Block, d: Array, mask: Array | None,
              fuzzy: list[list[Part]]) -> None:
        """Activation degrees of the block's consequents, added to their outputs."""
        if not blk.out_cols:
            return
        A = d if blk.acts_are_rules else d.take(blk.act_rule, axis=1)
        if blk.hedge_groups and A is d:
            # the hedges are applied in place, and d may be shared: the membership table itself
            # (read again by later blocks) or a read-only broadcast of constant leaves
            A = d.copy()
        for ks, hs in blk.hedge_groups:
            v = A[:, ks]
            for h in hs:
                v = h(v)
            A[:, ks] = v
        if not math.isfinite(np.add.reduce(A, axis=None)):  # NaN or ±inf somewhere: one pass
            A = np.nan_to_num(A, nan=0.0, neginf=0.0, posinf=1.0)
        Am = None if mask is None else (mask if blk.acts_are_rules else
                                        mask.take(blk.act_rule, axis=1))
        rank = R.rule_rank(blk.kind, d) if blk.kind in R.REORDERING else None
        for oi, cols in blk.out_cols.items():
            order = None
            if rank is not None and self._outs[oi].needs_order:
                order = R.slot_order(rank, blk.act_rule[cols])
            if blk.one_output:
                fuzzy[oi].append((A, Am, order))
            else:
                fuzzy[oi].append((A.take(cols, axis=1),
                                  None if Am is None else Am.take(cols, axis=1), order))

    # ------------------------------------------------------------ chained blocks

    def _chained(self, blk: _Block, mu: Array, X: Array, env: dict[str, Any],
                 fuzzy: list[list[Part]]) -> None:
        """A block whose rules read outputs: rule by rule (vectorised over rows), each rule
        seeing the activations triggered so far, as fuzzylite does."""
        n = X.shape[0]
        b = blk.block
        rules = blk.rules
        kind = blk.kind
        p = act.parameters(kind, blk.params, blk.comparison)

        def degree(r: int) -> Array:
            v = self._tree(rules[r].antecedent, b, mu, X, env, fuzzy)
            return rules[r].weight * np.broadcast_to(v, (n,))

        # this block's activations, in slot order, filled in as rules trigger (mask False
        # until then) so that later rules of the block see the earlier ones
        parts: dict[int, tuple[Array, Array]] = {}
        for oi, cols in blk.out_cols.items():
            parts[oi] = (np.zeros((n, len(cols))), np.zeros((n, len(cols)), dtype=bool))
            fuzzy[oi].append((*parts[oi], None))

        def trigger(r: int, d: Array, m: Array | None) -> None:
            if not blk.enabled[r]:
                return
            cur = d
            for k in np.nonzero(blk.act_rule == r)[0]:
                oi, pos, hedges = blk.act_output[k], blk.act_pos[k], blk.act_hedges[k]
                cur = apply_hedges(hedges, cur)
                D, M = parts[oi]
                val = np.nan_to_num(cur, nan=0.0, neginf=0.0, posinf=1.0)
                if m is None:
                    D[:, pos] = val
                    M[:, pos] = True
                else:
                    D[:, pos] = np.where(m, val, D[:, pos])
                    M[:, pos] |= m

        if kind in ("general", "first", "last", "threshold"):
            order = range(len(rules) - 1, -1, -1) if kind == "last" else range(len(rules))
            count = np.zeros(n, dtype=np.int64)
            for r in order:
                d = degree(r)
                if kind == "general":
                    m = None
                elif kind == "threshold":
                    m = act.COMPARATORS[p[0]](d, p[1])
                else:
                    m = (count < p[0]) & (d > 0.0) & (d >= p[1])
                    count = count + m
                trigger(r, d, m)
            return
        D = np.stack([degree(r) for r in range(len(rules))], axis=1)
        mask, D = act.activate.raw(kind, blk.params, blk.comparison, D,  # type: ignore
                                   np.ones(len(rules), bool))
        for r in range(len(rules)):
            trigger(r, D[:, r], mask[:, r])
        if kind in R.REORDERING:
            rank = R.rule_rank(kind, D)
            for oi, cols in blk.out_cols.items():
                if self._outs[oi].needs_order:
                    k = len(fuzzy[oi]) - 1
                    fuzzy[oi][k] = (*fuzzy[oi][k][:2], R.slot_order(rank, blk.act_rule[cols]))

    def _tree(self, node: ir.Antecedent, b: ir.RuleBlock, mu: Array, X: Array,
              env: dict[str, Any], fuzzy: list[list[Part]]) -> Array:
        s = self.system
        if isinstance(node, ir.Proposition):
            var = s.variable(node.variable)
            if not var.enabled:
                return np.zeros(1)
            if node.hedges and node.hedges[-1] == "any":
                return apply_hedges(node.hedges, np.nan)
            if isinstance(var, ir.InputVariable):
                y = mu[:, self._mu.index[(node.variable, node.term or "")]]
            else:
                oi = s.output_names.index(var.name)
                y = self._grouped(oi, R.term_index(var, node.term or ""), fuzzy, X.shape[0])
            return apply_hedges(node.hedges, y)
        f = (TNORMS[b.conjunction] if isinstance(node, ir.And)  # type: ignore[index]
             else SNORMS[b.disjunction])  # type: ignore[index]
        return f.raw(self._tree(node.left, b, mu, X, env, fuzzy),  # type: ignore[attr-defined]
                     self._tree(node.right, b, mu, X, env, fuzzy))

    def _grouped(self, oi: int, term: int, fuzzy: list[list[Part]],
                 n: int) -> Array:
        """The output's aggregated activation degree of ``term`` so far (0 if none):
        fuzzylite's ``grouped_terms``, the term's triggered degrees joined in order by the
        aggregation (a plain sum when there is none)."""
        op = self._outs[oi]
        agg = op.group_norm
        terms = op.slot_terms
        acc: Array | None = None
        seen: Array | None = None  # rows where some activation of the term triggered
        k = 0
        for D, M, _ in fuzzy[oi]:
            width = D.shape[1]
            for j in range(width):
                if terms[k + j] != term:
                    continue
                d = D[:, j]
                if M is None:
                    if seen is None:
                        acc = d if acc is None else agg(acc, d)
                    else:
                        acc = np.where(seen, agg(acc, d), d)
                        seen = None  # every row has seen one now
                else:
                    m = M[:, j]
                    if acc is None:
                        acc, seen = np.where(m, d, 0.0), m
                    elif seen is None:
                        acc = np.where(m, agg(acc, d), acc)
                    else:
                        acc = np.where(m, np.where(seen, agg(acc, d), d), acc)
                        seen = seen | m
            k += width
        return np.zeros(n) if acc is None else acc
