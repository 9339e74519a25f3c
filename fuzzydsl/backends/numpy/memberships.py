"""The membership table of input terms: every (input, term) that a rule reads, one column each.

Terms of the same kind are evaluated in one kernel call with parameter vectors (one entry per
column), so a system with many triangles costs one triangle call per evaluation (S- and
Z-shapes share one, :func:`.kernels.prepare_splines`). Terms whose
membership needs more than the point (``discrete`` points, ``linear`` inputs, ``function``
formulas) are evaluated one by one.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fuzzydsl.ir import nodes as ir
from fuzzydsl.semantics.terms import SHAPES, discrete, discrete_points, term_membership

from .kernels import family, prepare, prepare_splines

Array = np.ndarray


@dataclass
class _ShapeGroup:
    kernel: Callable[[Array], Array]  # prepared: parameters bound (see .kernels)
    inputs: Array  # input column per table column
    column: int | None  # the one input column when all are the same (a view, no gather)


@dataclass
class _Single:
    term: ir.Term
    input: int
    points: tuple[Array, Array] | None = None  # a discrete term's (xs, ys), split once


@dataclass
class MembershipPlan:
    """Columns ``[shape groups..., singles...]``; ``index[(input, term)]`` gives the column."""

    groups: list[_ShapeGroup] = field(default_factory=list)
    singles: list[_Single] = field(default_factory=list)
    index: dict[tuple[str, str], int] = field(default_factory=dict)
    needs_env: bool = False

    def evaluate(self, X: Array, env: Callable[[], Mapping[str, Any]] | None = None) -> Array:
        """Memberships ``(N, P)`` of the (clamped) inputs ``X`` ``(N, n_inputs)``."""
        parts = []
        for g in self.groups:
            c = g.column
            x = X[:, c:c + 1] if c is not None else X.take(g.inputs, axis=1)
            parts.append(g.kernel(x))
        if self.singles:
            scope = env() if env is not None else {}
            for s in self.singles:
                x = X[:, s.input]
                if s.points is not None:  # discrete, with its points split once
                    y = discrete.raw(x, *s.points, s.term.height)
                else:
                    y = np.broadcast_to(term_membership(s.term, x, X, scope), (X.shape[0],))
                parts.append(y[:, None])
        if not parts:
            return np.empty((X.shape[0], 0))
        return parts[0] if len(parts) == 1 else np.concatenate(parts, axis=1)


def build(system: ir.System, used: list[tuple[str, str]]) -> MembershipPlan:
    """Plan the membership table for the ``(input, term)`` pairs in ``used`` (first use order)."""
    plan = MembershipPlan()
    inputs = {v.name: i for i, v in enumerate(system.inputs)}
    by_kind: dict[str, list[tuple[str, str, ir.Term]]] = {}
    singles: list[tuple[str, str, ir.Term]] = []
    for var, name in dict.fromkeys(used):
        term = _term(system.input(var), name)
        if term.kind in SHAPES:
            by_kind.setdefault(family(term.kind, term.params), []).append((var, name, term))
        else:
            singles.append((var, name, term))
    col = 0
    for kind, members in by_kind.items():
        n = len(members[0][2].params)
        # parameters as (1, P) rows: for one row of inputs the kernels' operands then have
        # one shape, which NumPy handles faster than a broadcast (same values)
        params = tuple(
            np.asarray([[m[2].params[k] for m in members]], dtype=float) for k in range(n)
        ) + (np.asarray([[m[2].height for m in members]], dtype=float),)
        cols = np.asarray([inputs[m[0]] for m in members], dtype=np.intp)
        is_z = np.asarray([[m[2].kind == "z_shape" for m in members]])
        plan.groups.append(_ShapeGroup(
            prepare_splines(is_z, *params) if kind == "spline" else prepare(kind, *params),
            cols,
            int(cols[0]) if np.all(cols == cols[0]) else None,
        ))
        for m in members:
            plan.index[(m[0], m[1])] = col
            col += 1
    for var, name, term in singles:
        points = discrete_points(term.params) if term.kind == "discrete" else None
        plan.singles.append(_Single(term, inputs[var], points))
        plan.index[(var, name)] = col
        col += 1
        if term.kind == "function":
            plan.needs_env = True
    return plan


def _term(var: ir.InputVariable | ir.OutputVariable, name: str) -> ir.Term:
    # fuzzylite resolves a term name through a {name: term} dict: the last duplicate wins
    for t in reversed(var.terms):
        if t.name == name:
            return t
    raise KeyError(f"{var.name}.{name}")
