r"""Declared properties (``property ...`` in ``.fz``) checked with Hypothesis.

For an output ``f`` and a point ``x`` of the input box (other inputs free unless said):

* ``odd y in a, b [about m]``: :math:`f(\bar x) - c = -(f(x) - c)`, where :math:`\bar x` mirrors
  each listed input about ``m`` (default: its range centre), :math:`\bar x_i = 2m_i - x_i`, and
  ``c`` is the centre of the output's range (0 for a symmetric range, which gives the plain
  :math:`f(-x) = -f(x)`). Inputs are drawn where both ``x_i`` and its mirror are in range.
* ``even y in a [about m]``: :math:`f(\bar x) = f(x)`.
* ``monotone increasing|decreasing y in a [over [lo, hi]]``: for ``u < v`` in ``[lo, hi]``
  (default: the range; an interval reaching past the range is tested as written),
  :math:`f(x|_{a=u}) \le f(x|_{a=v})` (resp. ``>=``).
* ``bounded y in [lo, hi]``: :math:`lo \le f(x) \le hi` (NaN -- no rule fired -- fails).
* ``lipschitz y L [in a, b]``: :math:`|f(x) - f(x')| \le L \|x - x'\|_\infty` for ``x'`` differing
  from ``x`` only in the listed inputs (default: all).

Equalities and inequalities allow ``PROPERTY_RTOL * (output max - output min)`` (settings).
NaN outputs: for odd/even both sides must be NaN or neither; monotone and Lipschitz pairs with
a NaN side are not comparable and are skipped. A failure is shrunk by Hypothesis to a minimal
counterexample (``hypothesis.find``, derandomised: the same file always gives the same result).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from hypothesis import HealthCheck, Phase, find
from hypothesis import settings as hsettings
from hypothesis import strategies as st
from hypothesis.errors import NoSuchExample

from fuzzydsl import settings
from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir
from fuzzydsl.verify.firing import finite_range, term_breakpoints

Evaluate = Callable[[np.ndarray], np.ndarray]  # (n, inputs) -> (n, outputs)


@dataclass(frozen=True)
class Counterexample:
    """The points compared and the outputs there, and why they break the property."""

    points: tuple[dict[str, float], ...]
    outputs: tuple[float, ...]
    reason: str


@dataclass(frozen=True)
class PropertyResult:
    """Outcome of one property: ``counterexample`` is None when it held on every example."""

    prop: ir.Property
    examples: int
    counterexample: Counterexample | None = None

    @property
    def ok(self) -> bool:
        return self.counterexample is None

    def render(self) -> str:
        """``FILE:LINE:COL: PASS|FAIL: property ...`` plus the counterexample."""
        where = f"{self.prop.span}: " if self.prop.span is not None else ""
        head = f"{where}{'ok' if self.ok else 'FAIL'}: property {describe(self.prop)}"
        if self.ok:
            return f"{head} ({self.examples} examples)"
        ce = self.counterexample
        assert ce is not None
        lines = [f"{head}: {ce.reason}"]
        for pt, y in zip(ce.points, ce.outputs, strict=True):
            args = ", ".join(f"{k}={_fmt(v)}" for k, v in pt.items())
            lines.append(f"    {self.prop.output}({args}) = {_fmt(y)}")
        return "\n".join(lines)


def _fmt(v: float) -> str:
    return repr(float(v)) if math.isfinite(v) else str(v)


def describe(p: ir.Property) -> str:
    """The property as written in ``.fz`` (canonical form)."""
    text = p.kind
    if p.direction:
        text += f" {p.direction}"
    text += f" {p.output}"
    if p.kind == "bounded":
        return text + f" in [{p.args[0]:g}, {p.args[1]:g}]"
    if p.kind == "lipschitz":
        text += f" {p.args[0]:g}"
    if p.inputs:
        text += " in " + ", ".join(p.inputs)
    if p.kind in ("odd", "even") and p.args:
        text += f" about {p.args[0]:g}"
    if p.kind == "monotone" and p.args:
        text += f" over [{p.args[0]:g}, {p.args[1]:g}]"
    return text


# ---------------------------------------------------------------- strategies over the box


def _value(lo: float, hi: float, special: list[float]) -> st.SearchStrategy[float]:
    inside = sorted({v for v in special if lo <= v <= hi} | {lo, hi, (lo + hi) / 2})
    if hi <= lo:
        return st.just(lo)
    return st.one_of(st.sampled_from(inside), st.floats(lo, hi, allow_nan=False))


class _Box:
    def __init__(self, system: ir.System) -> None:
        self.names = system.input_names
        self.ranges = [finite_range(v) for v in system.inputs]
        self.special = [[p for t in v.terms for p in term_breakpoints(t)] for v in system.inputs]

    def index(self, name: str, prop: ir.Property) -> int:
        if name not in self.names:
            raise FzError(f"property names {name!r}, which is not an input", prop.span)
        return self.names.index(name)

    def point(
        self, overrides: dict[int, st.SearchStrategy[float]] | None = None
    ) -> st.SearchStrategy[np.ndarray]:
        overrides = overrides or {}
        parts = [
            overrides.get(i, _value(lo, hi, sp))
            for i, ((lo, hi), sp) in enumerate(zip(self.ranges, self.special, strict=True))
        ]
        return st.tuples(*parts).map(lambda t: np.array(t, dtype=float))

    def as_dict(self, x: np.ndarray) -> dict[str, float]:
        return {n: float(v) for n, v in zip(self.names, x, strict=True)}


# ---------------------------------------------------------------- the checks


def check_property(
    system: ir.System,
    prop: ir.Property,
    evaluate: Evaluate,
    max_examples: int = settings.DEFAULT_MAX_EXAMPLES,
) -> PropertyResult:
    """Search for a counterexample of ``prop`` with Hypothesis (see the module docstring)."""
    try:
        k = system.output_names.index(prop.output)
    except ValueError:
        raise FzError(
            f"property names {prop.output!r}, which is not an output", prop.span
        ) from None
    out = system.outputs[k]
    width = out.maximum - out.minimum if math.isfinite(out.maximum - out.minimum) else 1.0
    tol = settings.PROPERTY_RTOL * width + settings.PROPERTY_ATOL
    box = _Box(system)
    case = _CASES.get(prop.kind)
    if case is None:
        raise FzError(f"unknown property kind {prop.kind!r}", prop.span)
    strategy, violation = case(system, prop, box, tol)
    calls = [0]

    def f(points: list[np.ndarray]) -> np.ndarray:
        calls[0] += 1
        return np.asarray(evaluate(np.stack(points)), float)[:, k]

    def failed(example: tuple) -> bool:
        points = example_points(example)
        return violation(f(points), example) is not None

    example_points = _points_of(prop.kind)
    profile = hsettings(
        max_examples=max_examples,
        derandomize=True,
        database=None,
        deadline=None,
        phases=(Phase.generate, Phase.shrink),
        suppress_health_check=list(HealthCheck),
    )
    try:
        ce = find(strategy, failed, settings=profile)
    except NoSuchExample:
        return PropertyResult(prop, calls[0])
    points = example_points(ce)
    ys = f(points)
    reason = violation(ys, ce) or "fails"
    return PropertyResult(
        prop,
        calls[0],
        Counterexample(tuple(box.as_dict(p) for p in points), tuple(float(y) for y in ys), reason),
    )


def _points_of(kind: str) -> Callable[[tuple], list[np.ndarray]]:
    if kind == "bounded":
        return lambda ex: [ex[0]]
    return lambda ex: [ex[0], ex[1]]


def _mirror_case(system: ir.System, prop: ir.Property, box: _Box, tol: float):  # noqa: ANN202
    idx = [box.index(n, prop) for n in prop.inputs] or list(range(len(box.names)))
    out = system.output(prop.output)
    c = (out.minimum + out.maximum) / 2 if math.isfinite(out.maximum - out.minimum) else 0.0
    overrides = {}
    centres = {}
    for i in idx:
        lo, hi = box.ranges[i]
        m = prop.args[0] if prop.args else (lo + hi) / 2
        a, b = max(lo, 2 * m - hi), min(hi, 2 * m - lo)
        if a > b:
            raise FzError(
                f"input {box.names[i]} has no value whose mirror about {m:g} is in its range",
                prop.span,
            )
        centres[i] = m
        overrides[i] = _value(a, b, box.special[i] + [2 * m - p for p in box.special[i]])
    odd = prop.kind == "odd"

    def pair(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        xm = x.copy()
        for i in idx:
            xm[i] = 2 * centres[i] - x[i]
        return (x, xm)

    def violation(ys: np.ndarray, ex: tuple) -> str | None:
        y, ym = ys
        if math.isnan(y) or math.isnan(ym):
            return None if math.isnan(y) and math.isnan(ym) else "defined on one side only"
        want = 2 * c - y if odd else y
        if abs(ym - want) > tol:
            return (
                f"at the mirrored point {prop.output} should be {_fmt(want)}"
                f" ({'odd' if odd else 'even'}), but is {_fmt(ym)}"
            )
        return None

    return box.point(overrides).map(pair), violation


def _monotone_case(system: ir.System, prop: ir.Property, box: _Box, tol: float):  # noqa: ANN202
    if len(prop.inputs) != 1:
        raise FzError("a monotone property names exactly one input", prop.span)
    i = box.index(prop.inputs[0], prop)
    lo, hi = box.ranges[i]
    if prop.args:
        # as written, also past the input's range (inputs are not clamped there unless
        # lock_range; `check` warns about such an interval)
        lo, hi = prop.args[0], prop.args[1]
        if not (math.isfinite(lo) and math.isfinite(hi)):
            lo, hi = max(lo, box.ranges[i][0]), min(hi, box.ranges[i][1])
    if lo > hi:
        raise FzError("the monotone interval is empty", prop.span)
    v = _value(lo, hi, box.special[i])
    up = prop.direction != "decreasing"

    def pair(t: tuple) -> tuple[np.ndarray, np.ndarray]:
        x, u, w = t
        u, w = min(u, w), max(u, w)
        a, b = x.copy(), x.copy()
        a[i], b[i] = u, w
        return (a, b)

    def violation(ys: np.ndarray, ex: tuple) -> str | None:
        ya, yb = ys
        if math.isnan(ya) or math.isnan(yb):
            return None
        if up and ya > yb + tol:
            return f"decreases by {_fmt(ya - yb)} as {prop.inputs[0]} increases"
        if not up and yb > ya + tol:
            return f"increases by {_fmt(yb - ya)} as {prop.inputs[0]} increases"
        return None

    return st.tuples(box.point(), v, v).map(pair), violation


def _bounded_case(system: ir.System, prop: ir.Property, box: _Box, tol: float):  # noqa: ANN202
    if len(prop.args) != 2:
        raise FzError("a bounded property needs a range [lo, hi]", prop.span)
    lo, hi = prop.args

    def violation(ys: np.ndarray, ex: tuple) -> str | None:
        (y,) = ys
        if math.isnan(y):
            return "undefined (no rule fired)"
        if y < lo - tol or y > hi + tol:
            return f"outside [{lo:g}, {hi:g}]"
        return None

    return box.point().map(lambda x: (x,)), violation


def _lipschitz_case(system: ir.System, prop: ir.Property, box: _Box, tol: float):  # noqa: ANN202
    if len(prop.args) != 1 or not prop.args[0] >= 0:
        raise FzError("a lipschitz property needs one bound L >= 0", prop.span)
    L = prop.args[0]
    idx = [box.index(n, prop) for n in prop.inputs] or list(range(len(box.names)))
    widths = np.array([box.ranges[i][1] - box.ranges[i][0] for i in idx])
    # Steep slopes show on close pairs: the second point is a small, shrinkable offset.
    scale = st.sampled_from([1e-4, 1e-3, 1e-2, 1e-1, 1.0])
    offset = st.tuples(*[st.floats(-1.0, 1.0) for _ in idx])

    def pair(t: tuple) -> tuple[np.ndarray, np.ndarray]:
        x, s, d = t
        y = x.copy()
        for j, i in enumerate(idx):
            lo, hi = box.ranges[i]
            y[i] = min(max(x[i] + s * d[j] * widths[j], lo), hi)
        return (x, y)

    def violation(ys: np.ndarray, ex: tuple) -> str | None:
        ya, yb = ys
        if math.isnan(ya) or math.isnan(yb):
            return None
        dist = float(np.max(np.abs(ex[0] - ex[1]))) if len(ex[0]) else 0.0
        if abs(ya - yb) > L * dist + tol:
            slope = abs(ya - yb) / dist if dist > 0 else math.inf
            return f"slope {_fmt(slope)} exceeds {L:g}"
        return None

    return st.tuples(box.point(), scale, offset).map(pair), violation


_CASES = {
    "odd": _mirror_case,
    "even": _mirror_case,
    "monotone": _monotone_case,
    "bounded": _bounded_case,
    "lipschitz": _lipschitz_case,
}


def check_properties(
    system: ir.System,
    evaluate: Evaluate | None = None,
    max_examples: int = settings.DEFAULT_MAX_EXAMPLES,
    backend: str = "numpy",
) -> list[PropertyResult]:
    """Check every declared property of ``system`` on ``evaluate`` (default: the system
    compiled for ``backend``, see :func:`evaluator`)."""
    if not system.properties:
        return []
    if evaluate is None:
        evaluate = evaluator(system, backend)
    return [check_property(system, p, evaluate, max_examples) for p in system.properties]


BACKENDS: tuple[str, ...] = ("numpy", "reference", "c")


def evaluator(system: ir.System, backend: str = "numpy") -> Evaluate:
    """``X (n, inputs) -> Y (n, outputs)``: ``"reference"`` (the row-at-a-time definition in
    :mod:`fuzzydsl.semantics.reference`) or a compiled backend (``"numpy"``, ``"c"``). Each
    call starts from no previous state, so ``lock_previous`` outputs see only their default."""
    if backend == "reference":
        from fuzzydsl.semantics.reference import ReferenceEvaluator

        ref = ReferenceEvaluator(system)
        # one row at a time from the initial state: points are independent, not a sequence
        return lambda X: np.stack([ref.evaluate(row[None])[0] for row in np.atleast_2d(X)])
    if backend not in BACKENDS:
        raise FzError(f"unknown backend {backend!r}", hint="one of " + ", ".join(BACKENDS))
    import fuzzydsl

    compiled = fuzzydsl.compile(system, target=backend)
    if any(o.lock_previous for o in system.outputs):
        # rows of one call form a time sequence; evaluate each point on its own
        return lambda X: np.stack(
            [np.asarray(compiled.evaluate(row[None]), float)[0] for row in np.atleast_2d(X)]
        )
    return lambda X: np.asarray(compiled.evaluate(np.atleast_2d(X)), float)
