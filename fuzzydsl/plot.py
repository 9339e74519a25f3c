"""Seeing a rule base: term plots, control surfaces and a rule view (matplotlib, Agg).

* :func:`terms_figure`: every variable's terms over its range (MATLAB's ``plotmf``). Takagi–
  Sugeno outputs show their constants as stems; ``linear``/``function`` terms are listed by
  formula, since they have no shape over the output's axis.
* :func:`surface_figure`: one output over two inputs, the other inputs held at stated values
  (default: their range centre), like MATLAB's ``gensurf``; :func:`surface_grid` gives the numbers.
* :func:`rules_figure`: for one input point, each rule's firing degree and clipped consequent,
  the aggregated set of every output with the defuzzified value marked (MATLAB's rule viewer).

Every number comes from the compiled NumPy evaluator or the reference interpreter
(:mod:`fuzzydsl.semantics.reference`): nothing here re-implements the semantics.
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fuzzydsl.errors import FzError, Span
from fuzzydsl.ir import nodes as ir

#: Points per axis of a term plot and of a surface.
TERM_POINTS = 301
SURFACE_POINTS = 31
#: Most rules drawn in the rule view (the strongest first).
MAX_RULES = 24
_SHAPELESS = frozenset({"linear", "function"})


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _xlim(ax: Any, lo: float, hi: float) -> None:
    if math.isfinite(lo) and math.isfinite(hi) and hi > lo:  # a point range: let mpl choose
        ax.set_xlim(lo, hi)


def _figure(rows: int, cols: int, width: float, height: float) -> tuple[Any, Any]:
    from matplotlib.figure import Figure

    # constrained layout is the tidiest but costs seconds on large grids of panels
    small = rows * cols <= 12
    fig = Figure(figsize=(width, height), layout="constrained" if small else None)
    axes = fig.subplots(rows, cols, squeeze=False)
    if not small:
        fig.subplots_adjust(left=0.06, right=0.98, top=1 - 0.8 / height, bottom=0.3 / height,
                            hspace=0.75, wspace=0.25)
    return fig, axes


def _axis(v: ir.InputVariable | ir.OutputVariable) -> np.ndarray:
    from fuzzydsl.verify.firing import finite_range

    lo, hi = finite_range(v) if isinstance(v, ir.InputVariable) else (v.minimum, v.maximum)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        lo, hi = -1.0, 1.0
    if hi <= lo:
        lo, hi = lo - 0.5, lo + 0.5
    x = np.linspace(lo, hi, TERM_POINTS)
    extra = [p for t in v.terms for p in t.params if math.isfinite(p) and lo <= p <= hi]
    return np.unique(np.concatenate([x, np.asarray(extra, float)]))


def _variables(system: ir.System, names: Sequence[str] | None
               ) -> list[ir.InputVariable | ir.OutputVariable]:
    every = [*system.inputs, *system.outputs]
    if not names:
        return every
    by_name = {v.name: v for v in every}
    out = []
    for n in names:
        if n not in by_name:
            from fuzzydsl.passes.validate import suggest

            raise FzError(f"'{n}' is not a variable of system '{system.name}'",
                          Span("<command line>"),
                          suggest(n, list(by_name)) or "variables: " + ", ".join(by_name))
        out.append(by_name[n])
    return out


def draw_terms(ax: Any, v: ir.InputVariable | ir.OutputVariable) -> None:
    """The terms of one variable on ``ax``."""
    from fuzzydsl.semantics.terms import term_membership

    x = _axis(v)
    listed: list[str] = []
    for t in v.terms:
        if t.kind in _SHAPELESS:
            listed.append(t.name)
            continue
        if t.kind == "constant":
            c = t.params[0]
            ax.vlines([c], 0, 1, lw=2)
            ax.annotate(t.name, (c, 1.0), ha="center", va="bottom", fontsize=7)
            continue
        with np.errstate(all="ignore"):
            mu = np.asarray(term_membership(t, x), float)
        (line,) = ax.plot(x, np.broadcast_to(mu, x.shape), lw=1.2)
        finite = np.isfinite(mu) & (mu > 0)
        if finite.any():
            k = int(np.argmax(np.where(finite, mu, -np.inf)))
            at = (x[k] - x[0]) / (x[-1] - x[0]) if x[-1] > x[0] else 0.5
            ha = "left" if at < 0.05 else "right" if at > 0.95 else "center"
            ax.annotate(t.name, (x[k], min(float(mu[k]), 1.0)), ha=ha, va="bottom",
                        fontsize=7, color=line.get_color())
    kind = "input" if isinstance(v, ir.InputVariable) else "output"
    title = f"{kind} {v.name}"
    if listed:
        title += f"  (no shape: {', '.join(listed)})"
    ax.set_title(title, fontsize=8)
    ax.set_xlim(x[0], x[-1])
    ax.set_ylim(-0.02, 1.12)
    ax.tick_params(labelsize=7)


def terms_figure(system: ir.System, variables: Sequence[str] | None = None,
                 width: float = 7.0) -> Any:
    """A figure with one panel per variable (all, or those named), terms over the range."""
    vs = _variables(system, variables)
    cols = 1 if len(vs) < 3 else 2 if len(vs) <= 8 else 3
    rows = max(1, math.ceil(len(vs) / cols))
    fig, axes = _figure(rows, cols, width if cols < 3 else width * 1.3, 1.5 * rows + 0.5)
    for k, ax in enumerate(axes.ravel()):
        if k < len(vs):
            draw_terms(ax, vs[k])
        else:
            ax.set_visible(False)
    fig.suptitle(f"system {system.name}", fontsize=9)
    return fig


# ---------------------------------------------------------------- control surface


def _held_point(system: ir.System, held: Mapping[str, float]) -> np.ndarray:
    from fuzzydsl.verify.firing import finite_range

    names = system.input_names
    for n in held:
        if n not in names:
            raise FzError(f"'{n}' is not an input of system '{system.name}'",
                          Span("<command line>"), "inputs: " + ", ".join(names))
    point = []
    for v in system.inputs:
        lo, hi = finite_range(v)
        point.append(float(held[v.name]) if v.name in held else (lo + hi) / 2)
    return np.asarray(point, float)


@dataclass(frozen=True)
class Surface:
    """One output over a grid of two inputs: ``z[i, j]`` at ``(x[j], y[i])``."""

    x_name: str
    y_name: str
    output: str
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    held: dict[str, float]


def surface_grid(system: ir.System, x_name: str, y_name: str, output: str,
                 held: Mapping[str, float] | None = None, points: int = SURFACE_POINTS
                 ) -> Surface:
    """The output ``output`` over the ``points`` x ``points`` grid of inputs ``x_name`` and
    ``y_name`` (their ranges), every other input held at ``held`` (default: range centre).
    Each point is evaluated on its own (no ``lock_previous`` carry-over)."""
    from fuzzydsl.verify.firing import finite_range
    from fuzzydsl.verify.properties import evaluator

    names = system.input_names
    for n in (x_name, y_name):
        if n not in names:
            raise FzError(f"'{n}' is not an input of system '{system.name}'",
                          Span("<command line>"), "inputs: " + ", ".join(names))
    if x_name == y_name:
        raise FzError("a surface needs two different inputs", Span("<command line>"))
    if output not in system.output_names:
        raise FzError(f"'{output}' is not an output of system '{system.name}'",
                      Span("<command line>"), "outputs: " + ", ".join(system.output_names))
    held = dict(held or {})
    base = _held_point(system, held)
    i, j = names.index(x_name), names.index(y_name)
    xs = np.linspace(*finite_range(system.inputs[i]), points)
    ys = np.linspace(*finite_range(system.inputs[j]), points)
    gx, gy = np.meshgrid(xs, ys)
    X = np.tile(base, (gx.size, 1))
    X[:, i], X[:, j] = gx.ravel(), gy.ravel()
    with np.errstate(all="ignore"):
        Y = np.asarray(evaluator(system, "numpy")(X), float)
    z = Y[:, system.output_names.index(output)].reshape(gx.shape)
    shown = {n: float(base[k]) for k, n in enumerate(names) if k not in (i, j)}
    return Surface(x_name, y_name, output, xs, ys, z, shown)


def surface_figure(system: ir.System, x_name: str, y_name: str, output: str,
                   held: Mapping[str, float] | None = None, points: int = SURFACE_POINTS
                   ) -> Any:
    """A 3-D surface and a filled contour of :func:`surface_grid`."""
    from matplotlib.figure import Figure

    s = surface_grid(system, x_name, y_name, output, held, points)
    fig = Figure(figsize=(8.0, 3.6), layout="constrained")
    gx, gy = np.meshgrid(s.x, s.y)
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax3.plot_surface(gx, gy, np.ma.masked_invalid(s.z), cmap="viridis", linewidth=0)
    ax3.set_xlabel(x_name, fontsize=8)
    ax3.set_ylabel(y_name, fontsize=8)
    ax3.set_zlabel(output, fontsize=8)
    ax3.tick_params(labelsize=6)
    ax = fig.add_subplot(1, 2, 2)
    cs = ax.contourf(gx, gy, np.ma.masked_invalid(s.z), levels=15, cmap="viridis")
    fig.colorbar(cs, ax=ax, shrink=0.8).ax.tick_params(labelsize=6)
    ax.set_xlabel(x_name, fontsize=8)
    ax.set_ylabel(y_name, fontsize=8)
    ax.tick_params(labelsize=7)
    held_text = ", ".join(f"{k}={v:g}" for k, v in s.held.items())
    fig.suptitle(f"{output}({x_name}, {y_name})" + (f" with {held_text}" if held_text else ""),
                 fontsize=9)
    return fig


# ---------------------------------------------------------------- rule view


@dataclass(frozen=True)
class FiredRule:
    """One rule at the viewed point: where it is, its degree, what it concluded."""

    rule: ir.Rule
    block: str
    degree: float
    conclusions: tuple[tuple[str, ir.Term, float], ...]  # (output, term, degree passed on)


@dataclass(frozen=True)
class RuleView:
    """The inference of one input row, step by step."""

    point: dict[str, float]
    rules: tuple[FiredRule, ...]
    outputs: dict[str, float]
    aggregated: dict[str, tuple[np.ndarray, np.ndarray]]  # integral outputs: grid, set
    weighted: dict[str, tuple[tuple[str, float, float], ...]]  # (term, z, w)
    note: dict[str, str]


def rule_view(system: ir.System, values: Mapping[str, float]) -> RuleView:
    """Evaluate one row with the reference interpreter, recording every rule's degree and
    every output's activations (see :mod:`fuzzydsl.semantics.reference`)."""
    from fuzzydsl.semantics import defuzzifiers as dz
    from fuzzydsl.semantics.kinds import is_integral
    from fuzzydsl.semantics.norms import SNORMS, TNORMS
    from fuzzydsl.semantics.reference import ReferenceEvaluator
    from fuzzydsl.semantics.terms import term_inverse, term_membership

    names = system.input_names
    missing = [n for n in names if n not in values]
    unknown = [n for n in values if n not in names]
    if unknown:
        raise FzError(f"'{unknown[0]}' is not an input of system '{system.name}'",
                      Span("<command line>"), "inputs: " + ", ".join(names))
    if missing:
        raise FzError("the rule view needs a value for every input; missing: "
                      + ", ".join(missing), Span("<command line>"))
    records: list[FiredRule] = []
    rows: list[Any] = []

    class _Tracer(ReferenceEvaluator):
        """The reference interpreter, recording each rule's degree and what it appended."""

        def _activate(self, block: ir.RuleBlock, rules: list[ir.Rule], r: Any) -> None:
            rows[:] = [r]
            self._fired: dict[int, list[tuple[str, Any]]] = {}
            degrees = [rule.weight * self._degree(rule.antecedent, block, r) for rule in rules]
            super()._activate(block, rules, r)
            for rule, d in zip(rules, degrees, strict=True):
                concl = []
                got = self._fired.get(id(rule), [])
                for c in rule.consequents:
                    term = next((t for t in system.output(c.variable).terms
                                 if t.name == c.term), None)
                    match = next((a for o, a in got if o == c.variable
                                  and a.term.name == c.term), None)
                    if term is not None:
                        concl.append((c.variable, term, match.degree if match else 0.0))
                records.append(FiredRule(rule, block.name, float(d), tuple(concl)))

        def _trigger(self, rule: ir.Rule, degree: float, block: ir.RuleBlock, r: Any) -> None:
            before = {o: len(acts) for o, acts in r.fuzzy.items()}
            super()._trigger(rule, degree, block, r)
            self._fired[id(rule)] = [(o, a) for o, acts in r.fuzzy.items()
                                     for a in acts[before[o]:]]

    tracer = _Tracer(system)
    x = np.asarray([[float(values[n]) for n in names]])
    y, _ = tracer.step(x[0], tracer.initial_state())
    outputs = dict(zip(system.output_names, (float(v) for v in y), strict=True))
    aggregated: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    weighted: dict[str, tuple[tuple[str, float, float], ...]] = {}
    note: dict[str, str] = {}
    r = rows[0] if rows else None
    for o in system.outputs:
        acts = r.fuzzy.get(o.name, []) if r is not None else []
        d = o.defuzzifier
        if d is None:
            continue
        if is_integral(o):
            grid = dz.grid(o.minimum, o.maximum, d.resolution, d.grid)
            mu = np.zeros_like(grid)
            if acts and o.aggregation is not None:
                agg = SNORMS[o.aggregation]
                for a in acts:
                    if a.implication is not None:
                        mu = agg(mu, TNORMS[a.implication](a.degree, term_membership(
                            a.term, grid, x, r.values)))
            aggregated[o.name] = (grid, np.asarray(mu, float))
            note[o.name] = (f"{d.kind} sampled at {len(grid)} points "
                            f"({d.grid or 'midpoint'} grid)")
        else:
            terms = {a.term.name: a.term for a in acts}
            items = []
            for name, w in tracer._grouped(o, r).items():  # the interpreter's own grouping
                term = terms[name]
                with np.errstate(all="ignore"):
                    if d.weighting == "tsukamoto":
                        z = float(np.asarray(term_inverse(term, w)))
                    else:
                        z = float(np.asarray(term_membership(term, w, x, r.values)).ravel()[0])
                items.append((name, z, float(w)))
            weighted[o.name] = tuple(items)
            note[o.name] = f"{d.kind} of the rule outputs (exact)"
    point = {n: float(values[n]) for n in names}
    return RuleView(point, tuple(records), outputs, aggregated, weighted, note)


def rules_figure(system: ir.System, values: Mapping[str, float],
                 max_rules: int = MAX_RULES) -> Any:
    """Rule view of one row: a row per rule (strongest ``max_rules``), its firing degree and
    each clipped consequent, then each output's aggregated set with the value marked."""
    from fuzzydsl.semantics.terms import term_membership

    view = rule_view(system, values)
    shown = sorted(range(len(view.rules)), key=lambda k: -view.rules[k].degree)[:max_rules]
    shown.sort()
    outs = [o for o in system.outputs if o.defuzzifier is not None]
    cols = 1 + len(outs)
    rows = len(shown) + 1
    fig, axes = _figure(rows, cols, 2.0 + 2.2 * len(outs), 0.55 * rows + 1.4)
    for row, k in enumerate(shown):
        fr = view.rules[k]
        ax = axes[row, 0]
        ax.barh([0], [fr.degree], color="tab:orange")
        ax.set_xlim(0, 1)
        ax.set_yticks([])
        ax.set_xticks([])
        where = f"L{fr.rule.span.line}" if fr.rule.span and fr.rule.span.line else f"#{k + 1}"
        ax.set_ylabel(where, fontsize=6, rotation=0, ha="right", va="center")
        ax.text(1.0, 0, f"{fr.degree:.3g}", fontsize=6, ha="right", va="center")
        for c, o in enumerate(outs, start=1):
            a = axes[row, c]
            a.set_xticks([])
            a.set_yticks([])
            a.set_ylim(0, 1.05)
            x = np.linspace(o.minimum, o.maximum, 101)
            for out_name, term, got in fr.conclusions:
                if out_name != o.name:
                    continue
                if term.kind in _SHAPELESS or term.kind == "constant":
                    what = (f"{term.name} = {term.params[0]:g}" if term.kind == "constant"
                            else f"{term.name} ({term.kind})")
                    a.text(0.5, 0.5, f"{what}: w={got:.3g}", fontsize=6, ha="center",
                           va="center", transform=a.transAxes)
                    continue
                with np.errstate(all="ignore"):
                    mu = np.broadcast_to(np.asarray(term_membership(term, x), float), x.shape)
                a.plot(x, mu, lw=0.6, color="0.6")
                a.fill_between(x, 0, np.minimum(mu, got), color="tab:blue", alpha=0.6)
            _xlim(a, o.minimum, o.maximum)
    axes[0, 0].set_title("firing degree", fontsize=7)
    for c, o in enumerate(outs, start=1):
        axes[0, c].set_title(o.name, fontsize=7)
        a = axes[rows - 1, c]
        if o.name in view.aggregated:
            grid, mu = view.aggregated[o.name]
            a.fill_between(grid, 0, mu, color="tab:blue", alpha=0.7)
            a.set_ylim(0, 1.05)
        else:
            items = view.weighted.get(o.name, ())
            if items:
                a.bar([z for _, z, _ in items], [w for _, _, w in items],
                      width=(o.maximum - o.minimum) / 60 or 0.05, color="tab:blue")
        value = view.outputs[o.name]
        if math.isfinite(value):
            a.axvline(value, color="tab:red", lw=1.5)
        _xlim(a, o.minimum, o.maximum)
        a.set_title(f"{o.name} = {value:.4g}", fontsize=7)
        a.set_xlabel(view.note.get(o.name, ""), fontsize=6)
        a.tick_params(labelsize=6)
    axes[rows - 1, 0].axis("off")
    hidden = len(view.rules) - len(shown)
    text = ", ".join(f"{k}={v:g}" for k, v in view.point.items())
    if len(text) > 110:
        text = text[:107] + "..."
    axes[rows - 1, 0].text(0, 0.5, f"{len(view.rules)} rules"
                           + (f" ({hidden} weakest not shown)" if hidden else ""),
                           fontsize=6, va="center")
    fig.suptitle(f"{system.name} at {text}", fontsize=8)
    return fig


# ---------------------------------------------------------------- output


def save_figure(fig: Any, path: str | Path, dpi: int = 100) -> Path:
    """Write ``fig`` to ``path`` (``.png`` or ``.svg``, by extension)."""
    p = Path(path)
    fmt = p.suffix.lower().lstrip(".")
    if fmt not in ("png", "svg"):
        raise FzError(f"cannot write a plot as '{p.suffix or p.name}'", Span(str(p)),
                      hint="give an output file ending in .png or .svg")
    fig.savefig(p, format=fmt, dpi=dpi)
    return p


def figure_bytes(system: ir.System, fmt: str = "png", dpi: int = 80) -> bytes:
    """The term plot of ``system`` as PNG or SVG bytes (the notebook representation)."""
    buf = io.BytesIO()
    terms_figure(system).savefig(buf, format=fmt, dpi=dpi)
    return buf.getvalue()
