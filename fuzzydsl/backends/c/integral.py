"""The grid loop of an integral output: aggregate, imply and defuzzify in one pass.

For every grid point ``x_i`` the fuzzy set is :math:`y_i = S_k I(d_k, \\mu_k(x_i))` (``S`` the
aggregation starting from 0, ``I`` the implication, ``d_k`` the triggered degrees), then
centroid :math:`\\sum x_i y_i / \\sum y_i`, bisector, or smallest/largest/mean of maximum
(:mod:`fuzzydsl.semantics.defuzzifiers`).

Specialisation: the grid points are computed as NumPy computes them (bit for bit in double);
where implication is ``minimum``/``algebraic_product`` and aggregation ``maximum`` (Mamdani,
Larsen) and every term is finite on the grid, a term whose membership is 0 at a point adds
nothing there (:math:`\\max(y, I(d, 0)) = y` since :math:`y \\ge 0 \\ge I(d, 0)`), so the grid
is cut into runs with the same set of non-zero terms and each run's loop evaluates only
those; runs where no term is non-zero are skipped when the defuzzifier ignores zero samples
(all but the bisector). Min/max then need no NaN checks: degrees are never NaN (NaN -> 0 when
triggered) and the terms are finite.

The centroid's sums run in eight lanes joined pairwise, which is NumPy's pairwise ``sum``
for up to 128 points and within ``(n / 8) eps |x|`` of it beyond (the other sums are
sequential). Summing about the range's centre would be more accurate still, but would not
agree with the reference when degrees underflow (its products ``x * y`` round in the
subnormal range, and so do ours).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from fuzzydsl.backends.c.cexpr import held
from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import DEFAULT_RESOLUTION
from fuzzydsl.semantics.defuzzifiers import grid as sample_grid
from fuzzydsl.semantics.terms import term_membership

if TYPE_CHECKING:
    from fuzzydsl.backends.c.emit import _Emitter, _Out

#: implications I with I(d, 0) <= 0 and no NaN from finite operands
SPARSE_IMPLICATIONS = frozenset({"minimum", "algebraic_product"})
#: most loops one output may be cut into (beyond that, one loop over the whole grid)
MAX_RUNS = 24


def c_grid(minimum: float, maximum: float, res: int, kind: str, is_float: bool) -> np.ndarray:
    """The grid points exactly as the generated C computes them (float: in binary32)."""
    if not is_float:
        return sample_grid(minimum, maximum, res, kind)
    f = np.float32
    i = np.arange(res, dtype=np.float32)
    with np.errstate(all="ignore"):
        if kind == "midpoint":
            dx = f((maximum - minimum) / res)
            return (f(minimum) + (i + f(0.5)) * dx).astype(float)
        if res == 1:  # numpy.linspace(min, max, 1) is [min]
            return np.array([float(f(minimum))])
        step = f((maximum - minimum) / (res - 1))
        x = i * step + f(minimum)
        x[-1] = f(maximum)
        return x.astype(float)


def _nonzero(term: ir.Term, x: np.ndarray) -> np.ndarray:
    """Where the term may be non-zero at the C grid points (NaN counts; in float mode also
    at the neighbouring doubles, so that rounding cannot hide a non-zero value)."""
    with np.errstate(all="ignore"):
        out = np.zeros(x.shape, dtype=bool)
        for probe in (x, np.nextafter(x, -np.inf), np.nextafter(x, np.inf)):
            mu = np.asarray(term_membership(term, probe), dtype=float)
            out |= (mu != 0.0) | np.isnan(mu)
    return out


#: piecewise-linear kinds whose branch at each grid point is decided at compile time
PIECEWISE = frozenset({"triangle", "trapezoid", "rectangle"})
#: kinds whose value on the grid depends on more than the point (never tabulated)
DYNAMIC = frozenset({"linear", "function", "constant"})
#: ``tables`` option: which output terms are precomputed on the grid into ``static const``
#: arrays (flash) instead of being evaluated at every point of every call
TABLE_MODES: tuple[str, ...] = ("auto", "always", "never")


def tabulated(kind: str, mode: str) -> bool:
    """``auto``: the shapes that cost a transcendental call per point (all but the
    piecewise-linear ones, which are a multiply-add per point anyway)."""
    if kind in DYNAMIC or mode == "never":
        return False
    return mode == "always" or kind not in PIECEWISE


def _branches(term: ir.Term, x: np.ndarray, is_float: bool) -> np.ndarray:
    """Which branch of a piecewise-linear term applies at each C grid point: ``zero``,
    ``one``, ``rise`` or ``fall``, decided with the comparisons of the C helper in the C
    type (so the choice is the one the helper would make)."""
    t = np.float32 if is_float else np.float64
    xx = x.astype(t)
    p = [t(v) for v in term.params]
    out = np.full(x.shape, "zero", dtype=object)
    if term.kind == "rectangle":
        lo, hi = (p[1], p[0]) if p[1] < p[0] else (p[0], p[1])
        out[(lo <= xx) & (xx <= hi)] = "one"
        return out
    if term.kind == "triangle":
        a, b, c = p
        zero = (xx < a) | (xx > c)
        one = (xx == b) | ((a == -np.inf) & (xx < b)) | ((c == np.inf) & (xx > b))
        rise, fall = xx < b, xx > b
    else:
        a, b, c, d = p
        zero = (xx < a) | (xx > d)
        one = ((b <= xx) & (xx <= c)) | ((a == -np.inf) & (xx < b)) | ((d == np.inf) & (xx > c))
        rise, fall = xx < b, xx > c
    out[~zero & ~one & fall] = "fall"
    out[~zero & ~one & rise] = "rise"
    out[~zero & one] = "one"
    out[~zero & ~one & ~rise & ~fall] = "full"  # the helper's NaN branch: keep it exact
    return out


def _piece(em: _Emitter, term: ir.Term, branch: str, x: str) -> str:
    """Membership of a piecewise-linear term on one of its branches: ``h``, or
    ``h (x - a) / (b - a)`` with the division by a constant done as a multiplication by its
    reciprocal (within an ulp of the division)."""
    L = em.L
    term = held(term, em.real.is_float)
    h = float(term.height)
    p = [float(v) for v in term.params]
    if branch == "one":
        return L(h)
    if term.kind == "triangle":
        a, b, c = p
        d = c
        c = b
    else:
        a, b, c, d = p
    with np.errstate(all="ignore"):
        if branch == "rise":
            body = f"({x} - {L(a)}) * {L(float(np.float64(1.0) / np.float64(b - a)))}"
        else:
            body = f"({L(d)} - {x}) * {L(float(np.float64(1.0) / np.float64(d - c)))}"
    return body if h == 1.0 else f"{L(h)} * ({body})"


def _runs(keys: list[frozenset[tuple[str, str]]]
          ) -> list[tuple[int, int, frozenset[tuple[str, str]]]]:
    runs: list[tuple[int, int, frozenset[tuple[str, str]]]] = []
    start = 0
    for i in range(1, len(keys) + 1):
        if i == len(keys) or keys[i] != keys[start]:
            runs.append((start, i, keys[start]))
            start = i
    return runs


def emit_integral(em: _Emitter, o: _Out, v: str) -> None:
    """Emit the grid loop(s) of integral output ``o``, leaving its value in local ``v``."""
    var = o.var
    dfz = var.defuzzifier
    assert dfz is not None
    if not o.slots:
        em.emit(f"{v} = {em.L(math.nan)}; /* no rule can activate it */")
        return
    if var.aggregation is None:
        raise FzError(f"output '{var.name}' needs an aggregation", var.span)
    for s in o.slots:
        if s.implication is None:
            raise FzError(f"a rule block implying '{var.name}' has no implication", var.span)
    if dfz.grid == "exact":
        from fuzzydsl.backends.c.exact import emit_exact

        emit_exact(em, o, v)
        return
    res = DEFAULT_RESOLUTION if dfz.resolution is None else int(dfz.resolution)
    if res < 1:
        raise FzError(f"output '{var.name}': resolution must be at least 1", dfz.span)
    kind = dfz.grid or "midpoint"
    if kind == "trapezoid":  # Octave's trapz: same points as linspace, ends weighted 1/2
        if dfz.kind != "centroid":
            kind = "linspace"  # the maxima do not depend on the weights
        else:
            raise FzError(
                f"output '{var.name}': the C backend has no trapezoidal-rule centroid (Octave's "
                "grid trapezoid)", dfz.span,
                hint="evaluate with the NumPy backend, or use grid linspace (MATLAB's sums)")
    terms: dict[str, ir.Term] = {}
    for s in o.slots:
        terms.setdefault(s.term.name, s.term)

    xs = c_grid(var.minimum, var.maximum, res, kind, em.real.is_float)
    finite = bool(np.all(np.isfinite(xs))) and all(
        t.kind not in ("linear", "function") for t in terms.values())
    if finite:
        with np.errstate(all="ignore"):
            for t in terms.values():
                mu = term_membership(t, sample_grid(var.minimum, var.maximum, res, kind))
                finite = finite and bool(np.all(np.isfinite(mu)))
    fast = finite and var.aggregation == "maximum" and all(
        s.implication in SPARSE_IMPLICATIONS for s in o.slots)

    mode = em.tables
    # tables: the memberships of the terms and grid as the header holds them (binary32 for
    # float: parameters and range rounded first, see cexpr.held), rounded to its type
    lo, hi = (var.minimum, var.maximum) if not em.real.is_float else (
        float(np.float32(var.minimum)), float(np.float32(var.maximum)))
    grid_ref = sample_grid(lo, hi, res, kind)
    table_values: dict[str, np.ndarray] = {}
    for name, t in terms.items():
        if tabulated(t.kind, mode):
            with np.errstate(all="ignore"):
                mu_ref = term_membership(held(t, em.real.is_float), grid_ref)
                vals = np.broadcast_to(np.asarray(mu_ref, dtype=float)
                                       .reshape(-1), grid_ref.shape).copy()
            if em.real.is_float:
                with np.errstate(all="ignore"):
                    vals = vals.astype(np.float32).astype(float)
            table_values[name] = vals

    runs = [(0, res, frozenset((name, "full") for name in terms))]
    if fast:
        labels = {}
        for name, t in terms.items():
            if name in table_values:
                tv = table_values[name]
                labels[name] = np.where((tv != 0.0) | np.isnan(tv), "full", "zero")
            elif t.kind in PIECEWISE:
                labels[name] = _branches(t, xs, em.real.is_float)
            else:
                labels[name] = np.where(_nonzero(t, xs), "full", "zero")
        keys = [frozenset((name, str(lab[i])) for name, lab in labels.items()
                          if lab[i] != "zero") for i in range(res)]
        cut = _runs(keys)
        if len(cut) <= MAX_RUNS:
            runs = cut
        if dfz.kind != "bisector":
            runs = [r for r in runs if r[2]]

    R, L = em.R, em.L
    # a term that is 0 on every grid point is in no run: its triggered degrees and flags are
    # set and never read (-Wunused-but-set-variable); say so, as the counted activations do
    unread = set(terms) - {name for _, _, active in runs for name, _ in active}
    for sl in o.slots:
        if sl.term.name in unread:
            for ref in (sl.degree, sl.flag):
                if ref is not None and ref.isidentifier():
                    em.emit(f"(void){ref};")
    # tables: only the span of indices some run reads
    tables: dict[str, tuple[str, int]] = {}
    for name, vals in table_values.items():
        used = [(lo, hi) for lo, hi, active in runs if (name, "full") in active]
        if not used:
            continue
        first, last = min(lo for lo, _ in used), max(hi for _, hi in used)
        cname = em.names.helper(f"g{len(em.x.tables)}")
        em.x.tables.append((cname, [L(v) for v in vals[first:last]]))
        tables[name] = (cname, first)
    zero = L(0.0)
    # minimum implication, maximum aggregation: the slots of one term join exactly into
    # min(max_k d_k, mu) (the lattice identity max_k min(d_k, u) = min(max_k d_k, u)), so
    # the grid work is per term, not per rule; an untriggered slot counts as -inf
    joined: dict[str, str] = {}
    if fast and all(s.implication == "minimum" for s in o.slots):
        for name in terms:
            if name in unread:
                continue
            mine = [s for s in o.slots if s.term.name == name]
            if len(mine) < 2:
                continue
            acc_v = em.tmp("w")
            em.emit(f"{R} {acc_v} = {L(-math.inf)};")
            for s in mine:
                upd = f"if ({s.degree} > {acc_v}) {{ {acc_v} = {s.degree}; }}"
                em.emit(upd if s.flag is None else f"if ({s.flag}) {{ {upd} }}")
            joined[name] = acc_v
    i = em.tmp("i")
    acc = {
        "centroid": ["num", "den"],
        "bisector": ["tot", "cum", "best", "sx", "cnt", "bad"],
        "smallest_of_maximum": ["ym", "z", "bad"],
        "largest_of_maximum": ["ym", "z", "bad"],
        "mean_of_maximum": ["ym", "sx", "cnt", "bad"],
    }[dfz.kind]
    n = {name: em.tmp(name) for name in acc}
    em.emit("{")
    em.ind += 1
    if runs:  # no run when every term is 0 on the grid: the index would be unused
        em.emit(f"int {i};")
    if dfz.kind == "centroid":
        em.emit(f"{R} {n['num']}[8] = {{{zero}}};")
        em.emit(f"{R} {n['den']}[8] = {{{zero}}};")
    elif dfz.kind == "bisector":
        em.emit(f"{R} {n['tot']} = {zero};")
        em.emit(f"{R} {n['cum']} = {zero};")
        em.emit(f"{R} {n['best']} = {L(math.inf)};")
        em.emit(f"{R} {n['sx']}[8] = {{{zero}}};")
        em.emit(f"int {n['cnt']} = 0;")
        em.emit(f"int {n['bad']} = 0;")
    else:
        em.emit(f"{R} {n['ym']} = {L(-math.inf)};")
        if "z" in n:
            em.emit(f"{R} {n['z']} = {zero};")
        if "sx" in n:
            em.emit(f"{R} {n['sx']}[8] = {{{zero}}};")
            em.emit(f"int {n['cnt']} = 0;")
        em.emit(f"int {n['bad']} = 0;")

    def point(lo: int, hi: int) -> str:
        xi = em.tmp("x")
        ri = em.real.int_to_real(i)
        # adding a +0 minimum is exact to leave out (the products are never -0 here
        # unless the step is negative, and -0 and +0 then give the same sums)
        base = "" if var.minimum == 0.0 and math.copysign(1.0, var.minimum) > 0 \
            else f"{L(var.minimum)} + "
        if kind == "midpoint":
            dx = (var.maximum - var.minimum) / res
            em.emit(f"const {R} {xi} = {base}({ri} + {L(0.5)}) * {L(dx)};")
        elif res == 1:  # numpy.linspace(min, max, 1) is [min]
            em.emit(f"const {R} {xi} = {L(var.minimum)};")
        else:
            step = (var.maximum - var.minimum) / (res - 1)
            plain = f"{ri} * {L(step)}" + ("" if not base else f" + {L(var.minimum)}")
            if lo <= res - 1 < hi:  # numpy.linspace puts the end point exactly
                em.emit(f"const {R} {xi} = ({i} == {res - 1}) ? {L(var.maximum)} : {plain};")
            else:
                em.emit(f"const {R} {xi} = {plain};")
        return xi

    def loops(body: list[str]) -> None:
        for lo, hi, active in runs:
            if hi - lo == 1:
                em.emit(f"{i} = {lo};")
                em.emit("{")
            else:
                em.emit(f"for ({i} = {lo}; {i} < {hi}; ++{i}) {{")
            em.ind += 1
            xi = point(lo, hi)
            mus = {}
            for name, branch in sorted(active, key=lambda nb: list(terms).index(nb[0])):
                t = terms[name]
                if name in tables:
                    cname, first = tables[name]
                    expr = f"{cname}[{i} - {first}]" if first else f"{cname}[{i}]"
                elif branch == "full":
                    expr = em.term_value(t, xi)
                else:
                    expr = _piece(em, t, branch, xi)
                mus[name] = em.const("u", expr)
            slots = [s for s in o.slots if s.term.name in mus and s.term.name not in joined]
            y = em.tmp("y")
            if not slots and not (joined.keys() & mus.keys()):
                em.emit(f"const {R} {y} = {zero};")
            else:
                em.emit(f"{R} {y} = {zero};")
            agg = var.aggregation or ""
            for name in mus:
                if name in joined:
                    imp = em.x.tnorm("minimum", joined[name], mus[name], fast)
                    em.emit(f"{y} = {em.x.snorm(agg, y, imp, fast)};")
            for s in slots:
                imp = em.x.tnorm(s.implication or "", s.degree, mus[s.term.name], fast)
                upd = f"{y} = {em.x.snorm(agg, y, imp, fast)};"
                em.emit(upd if s.flag is None else f"if ({s.flag}) {{ {upd} }}")
            for line in body:
                em.emit(line.replace("@x", xi).replace("@y", y))
            em.ind -= 1
            em.emit("}")

    # the products x * y are those of the reference (so underflowing degrees round alike);
    # the sums are sequential where NumPy pairs them up: see the module docstring
    dx_ = "@x"
    plus_c = ""
    def joined_lanes(a: str) -> str:
        return (f"((({a}[0] + {a}[1]) + ({a}[2] + {a}[3])) + "
                f"(({a}[4] + {a}[5]) + ({a}[6] + {a}[7])))")

    # a new maximum (or best bisector point) restarts the sum of the x that tie with it
    if "sx" in n:
        q = em.tmp("q")
        restart = (f"{{ int {q}; for ({q} = 0; {q} < 8; ++{q}) {{ {n['sx']}[{q}] = {zero}; }} }} "
                   f"{n['sx']}[{i} & 7] = {dx_};")
        tie = f"{n['sx']}[{i} & 7] += {dx_};"
    if dfz.kind == "centroid":
        # sums in eight lanes by index, joined pairwise: NumPy's summation for up to 128
        # points (bit for bit when the count is a multiple of 8), a close one beyond
        loops([f"{n['num']}[{i} & 7] += {dx_} * @y;", f"{n['den']}[{i} & 7] += @y;"])
        em.emit(f"{v} = {plus_c}{joined_lanes(n['num'])} / {joined_lanes(n['den'])};")
    elif dfz.kind == "bisector":
        # pass 1: the total area (NaN samples count as 0, as nancumsum)
        loops([f"if (!isnan(@y)) {{ {n['tot']} += @y; }}"])
        a = em.tmp("r")
        loops([
            f"if (!isnan(@y)) {{ {n['cum']} += @y; }}",
            "{",
            f"    const {R} {a} = {em.real.fn('fabs')}({n['cum']} / {n['tot']} - {L(0.5)});",
            f"    if (isnan({a})) {{ {n['bad']} = 1; }}",
            f"    else if ({a} < {n['best']}) {{ {n['best']} = {a}; {restart} "
            f"{n['cnt']} = 1; }}",
            f"    else if ({a} == {n['best']}) {{ {tie} ++{n['cnt']}; }}",
            "}",
        ])
        em.emit(f"{v} = ({n['bad']} || {n['cnt']} == 0) ? {L(math.nan)} : "
                f"{plus_c}{joined_lanes(n['sx'])} / {em.real.int_to_real(n['cnt'])};")
    else:
        k = dfz.kind
        if k == "mean_of_maximum":
            on_new = f"{restart} {n['cnt']} = 1;"
            on_tie = f"{tie} ++{n['cnt']};"
        elif k == "smallest_of_maximum":
            on_new = f"{n['z']} = @x;"
            on_tie = f"if (@x < {n['z']}) {{ {n['z']} = @x; }}"
        else:
            on_new = f"{n['z']} = @x;"
            on_tie = f"if (@x > {n['z']}) {{ {n['z']} = @x; }}"
        loops([
            f"if (isnan(@y)) {{ {n['bad']} = 1; }}",
            f"else if (@y > {n['ym']}) {{ {n['ym']} = @y; {on_new} }}",
            f"else if (@y == {n['ym']}) {{ {on_tie} }}",
        ])
        ok = f"!{n['bad']} && {n['ym']} > {zero}"
        if k == "mean_of_maximum":
            em.emit(f"{v} = ({ok}) ? {plus_c}{joined_lanes(n['sx'])} / "
                    f"{em.real.int_to_real(n['cnt'])} : "
                    f"{L(math.nan)};")
        else:
            em.emit(f"{v} = ({ok}) ? {n['z']} : {L(math.nan)};")
    em.ind -= 1
    em.emit("}")
