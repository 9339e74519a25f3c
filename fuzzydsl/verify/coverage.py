"""Numeric checks: coverage gaps of an input's terms, and incompleteness of the rule base.

* coverage_gap: a stretch of an input's range where every term's membership is below ``eps``
  (found on a dense grid through every term breakpoint, the minimum then refined);
* incomplete: a point of the input box where no rule concluding an output has an activation
  ``w * A(x)`` of ``eps`` or more, found by minimising ``F(x) = max_r w_r A_r(x)`` over the
  box (:mod:`fuzzydsl.verify.search`); outputs concluded by the same rules share one finding.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np

from fuzzydsl import settings
from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir
from fuzzydsl.verify.findings import Finding
from fuzzydsl.verify.firing import (
    finite_range,
    indexed_rules_concluding,
    max_activation,
    membership,
    term_breakpoints,
)
from fuzzydsl.verify.search import minimise_box, region


def _fmt(v: float) -> str:
    return f"{v:.6g}"


def coverage_findings(system: ir.System, eps: float) -> Iterator[Finding]:
    """One coverage_gap finding per maximal stretch of an input where all terms are < eps."""
    for var in system.inputs:
        if not var.enabled or not var.terms:
            continue
        if any(t.kind not in _SHAPE_KINDS for t in var.terms):
            continue  # formula terms depend on other variables: no 1-D coverage
        lo, hi = finite_range(var)
        pts = [p for t in var.terms for p in term_breakpoints(t) if lo <= p <= hi]
        x = np.unique(np.concatenate([np.linspace(lo, hi, settings.COVERAGE_GRID), pts]))

        def top(z: np.ndarray, var: ir.InputVariable = var) -> np.ndarray:
            m = np.stack([membership(t, z) for t in var.terms])
            return np.max(np.nan_to_num(m, nan=0.0), axis=0)

        m = top(x)
        bad = m < eps
        i = 0
        while i < len(x):
            if not bad[i]:
                i += 1
                continue
            j = i
            while j + 1 < len(x) and bad[j + 1]:
                j += 1
            k = i + int(np.argmin(m[i : j + 1]))
            wx, wm = float(x[k]), float(m[k])
            a, b = x[max(i - 1, 0)], x[min(j + 1, len(x) - 1)]
            if b > a:
                from scipy.optimize import minimize_scalar  # only when a gap is found

                res = minimize_scalar(
                    lambda z: float(top(np.array([z]))[0]), bounds=(a, b), method="bounded"
                )
                if float(res.fun) < wm:
                    wx, wm = float(res.x), float(res.fun)
            where = f"at {_fmt(x[i])}" if i == j else f"on [{_fmt(x[i])}, {_fmt(x[j])}]"
            yield Finding(
                "coverage_gap",
                f"no term of {var.name} reaches {_fmt(eps)} {where} "
                f"(largest membership {_fmt(wm)})",
                var.span,
                target=var.name,
                witness=((var.name, wx),),
                value=wm,
            )
            i = j + 1


def content(node: object) -> object:
    """A node's data without its spans (hashable), so that moved text compares equal."""
    if isinstance(node, tuple):
        return tuple(content(x) for x in node)
    if hasattr(node, "__dataclass_fields__") and not isinstance(node, type):
        return (type(node).__name__, *(content(getattr(node, f)) for f in ir.node_fields(node)))
    return node


def incompleteness_findings(
    system: ir.System, eps: float, budget: int, seed: int, notes: list[str] | None = None,
    cache: dict | None = None,
) -> Iterator[Finding]:
    """One incomplete finding per group of outputs (same concluding rules) with a hole; a
    group that cannot be evaluated (rules reading outputs, formula terms) adds to ``notes``.

    ``cache`` (a dict kept by the caller, e.g. ``fuzzydsl watch``) remembers each group's
    search by what it depends on (the inputs, the group's rules and block operators, eps,
    budget, seed), so an edit elsewhere does not repeat it; results are the same as without."""
    if not system.inputs:
        return
    groups: dict[tuple[tuple[int, int], ...], list[ir.OutputVariable]] = {}
    rulesets: dict[tuple[tuple[int, int], ...], list] = {}
    for out in system.outputs:
        if not out.enabled:
            continue
        indexed = indexed_rules_concluding(system, out.name)
        if not indexed:
            continue  # unused_variable reports it
        key = tuple(pos for pos, _ in indexed)  # outputs concluded by the same rules
        groups.setdefault(key, []).append(out)
        rulesets[key] = [br for _, br in indexed]
    box = [finite_range(v) for v in system.inputs]
    lo = np.array([b[0] for b in box])
    hi = np.array([b[1] for b in box])
    bps = [[p for t in v.terms for p in term_breakpoints(t)] for v in system.inputs]
    inputs_key = content(system.inputs) if cache is not None else None
    for key, outs in groups.items():
        names = [o.name for o in outs]
        memo = None
        if cache is not None:
            memo = (inputs_key, eps, budget, seed, tuple(
                (content(b.conjunction), content(b.disjunction), content(b.activation),
                 content(r)) for b, r in rulesets[key]))
            if memo in cache:
                res, reg = cache[memo]
                if res is not None and reg is not None:
                    yield _incomplete(system, outs, names, res, reg, lo, hi, eps)
                continue
        try:
            f = max_activation(system, rulesets[key])
        except FzError as err:
            if notes is not None:
                notes.append(f"incompleteness of {', '.join(names)} not checked: {err.message}")
            continue
        res = minimise_box(
            f, lo, hi, bps, budget, seed, threshold=eps, starts=settings.REFINE_STARTS, floor=0.0
        )
        if res.value >= eps:
            if cache is not None:
                cache[memo] = (None, None)
            continue
        reg = region(f, res.x, lo, hi, eps)
        if cache is not None:
            cache[memo] = (res, reg)
        yield _incomplete(system, outs, names, res, reg, lo, hi, eps)


def _incomplete(system: ir.System, outs: list[ir.OutputVariable], names: list[str], res: Any,
                reg: Any, lo: np.ndarray, hi: np.ndarray, eps: float) -> Finding:
    narrowed = [
        f"{v.name} = {_fmt(a)} only" if a == b else f"{v.name} in [{_fmt(a)}, {_fmt(b)}]"
        for v, (a, b), v_lo, v_hi in zip(system.inputs, reg, lo, hi, strict=True)
        if a > v_lo or b < v_hi
    ]
    around = ("; the hole spans " + ", ".join(narrowed) + " (others held)") if narrowed else (
        "; every input can vary alone without leaving the hole"
    )
    how = (
        f"{res.seeds_below} of {res.seeds} grid points"
        if res.exhaustive
        else f"{res.seeds_below} of {res.seeds} sampled points"
    )
    return Finding(
        "incomplete",
        f"no rule concluding {', '.join(names)} fires above {_fmt(eps)}: largest activation "
        f"{_fmt(res.value)} at the witness ({how} below){around}",
        outs[0].span,
        target=names[0],
        also=tuple(names[1:]),
        witness=tuple((v.name, float(x)) for v, x in zip(system.inputs, res.x, strict=True)),
        value=res.value,
    )


_SHAPE_KINDS = frozenset(
    {
        "triangle", "trapezoid", "rectangle", "discrete", "semi_ellipse", "bell", "cosine",
        "gaussian", "gaussian_product", "pi_shape", "sigmoid_difference", "sigmoid_product",
        "spike", "arc", "binary", "concave", "ramp", "sigmoid", "s_shape", "z_shape",
    }
)
