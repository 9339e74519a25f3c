"""C expressions for the pieces of fuzzy inference: terms, hedges, norms, formulas.

Each function returns a C expression (a string) whose operands are plain locals or literals,
so an operand may be repeated without evaluating anything twice. The equations are those of
:mod:`fuzzydsl.semantics` (see there for the maths); constants that only depend on term
parameters (``2 sd^2``, ``10 / w`` ...) are folded here, in double precision, exactly as the
NumPy kernels compute them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import replace

import numpy as np

from fuzzydsl.backends.c.literals import Real
from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import CONSTANTS, FUNCTIONS, power_hedge

HELPERS: tuple[str, ...] = (
    "min", "max", "clip", "fire", "triangle", "trapezoid", "rectangle", "semi_ellipse", "bell",
    "cosine", "gaussian", "gaussian_product", "s_shape", "z_shape", "pi_shape", "s_curve",
    "z_curve", "logistic", "sigmoid", "sigmoid_difference", "sigmoid_product", "spike", "arc",
    "binary", "concave", "ramp", "lerp", "interp", "mod", "round", "eq",
    # exact integration (fuzzydsl.backends.c.exact)
    "qroots", "sort_reals", "exact_off", "exact_y", "exact_branch", "exact_cuts", "exact_cell",
    "exact_join",
    "exact_quad", "exact_centroid", "exact_bisector", "exact_maxima",
)


def _div(a: float, b: float) -> float:
    """IEEE double division (inf/NaN instead of ZeroDivisionError), as NumPy computes it."""
    with np.errstate(all="ignore"):
        return float(np.float64(a) / np.float64(b))


def held(term: ir.Term, is_float: bool) -> ir.Term:
    """``term`` with its parameters and height as the header holds them: rounded to binary32
    for float. Constants folded from them (a discrete term's slopes, ``e - s``, ``2 sd^2``)
    must come from these, not from the doubles: next to each other at a large magnitude
    (breakpoints 60.475 and 60.50234) their difference differs by 1e-4 relative, and the
    folded slope would not join the rounded points the header interpolates between."""
    if not is_float:
        return term
    with np.errstate(over="ignore"):
        return replace(term, params=tuple(float(np.float32(v)) for v in term.params),
                       height=float(np.float32(term.height)))


class Exprs:
    """Builds C expressions for one header; records which helpers they call in ``used``.

    ``helper(name)`` gives the C name of a helper; ``fast`` selects min/max without NaN checks,
    valid only where the caller has proven both operands are never NaN.
    """

    def __init__(self, real: Real, helper: Callable[[str], str]) -> None:
        self.real = real
        self._helper = helper
        self.used: set[str] = set()
        #: ``static const`` arrays the expressions refer to: (C name, literals)
        self.tables: list[tuple[str, list[str]]] = []

    # ------------------------------------------------------------ basics

    def lit(self, x: float) -> str:
        return self.real.lit(x)

    def h(self, name: str) -> str:
        """Call name of helper ``name`` (marks it used)."""
        self.used.add(name)
        if name == "pi_shape":
            self.used.update(("s_curve", "z_curve"))
        if name in ("s_shape",):
            self.used.add("s_curve")
        if name in ("z_shape",):
            self.used.add("z_curve")
        if name in ("sigmoid_difference", "sigmoid_product"):
            self.used.add("logistic")
        return self._helper(name)

    def fn(self, name: str) -> str:
        return self.real.fn(name)

    def min(self, a: str, b: str, fast: bool = False) -> str:
        return f"({b} < {a} ? {b} : {a})" if fast else f"{self.h('min')}({a}, {b})"

    def max(self, a: str, b: str, fast: bool = False) -> str:
        return f"({b} > {a} ? {b} : {a})" if fast else f"{self.h('max')}({a}, {b})"

    # ------------------------------------------------------------ norms

    def tnorm(self, kind: str, a: str, b: str, fast: bool = False) -> str:
        """t-norm ``kind`` of locals ``a``, ``b`` (:mod:`fuzzydsl.semantics.norms`)."""
        one, zero, two = self.lit(1.0), self.lit(0.0), self.lit(2.0)
        if kind == "minimum":
            return self.min(a, b, fast)
        if kind == "algebraic_product":
            return f"({a} * {b})"
        if kind == "bounded_difference":
            return self.max(zero, f"({a} + {b} - {one})", fast)
        if kind == "drastic_product":
            return f"({self.max(a, b, fast)} == {one} ? {self.min(a, b, fast)} : {zero})"
        if kind == "einstein_product":
            return f"(({a} * {b}) / ({two} - (({a} + {b}) - {a} * {b})))"
        if kind == "hamacher_product":
            return f"(({a} + {b}) != {zero} ? ({a} * {b}) / (({a} + {b}) - {a} * {b}) : {zero})"
        if kind == "nilpotent_minimum":
            return f"(({a} + {b}) > {one} ? {self.min(a, b, fast)} : {zero})"
        raise FzError(f"unknown t-norm {kind!r}")

    def snorm(self, kind: str, a: str, b: str, fast: bool = False) -> str:
        """s-norm ``kind`` of locals ``a``, ``b`` (:mod:`fuzzydsl.semantics.norms`)."""
        one, zero, two = self.lit(1.0), self.lit(0.0), self.lit(2.0)
        if kind == "maximum":
            return self.max(a, b, fast)
        if kind == "algebraic_sum":
            return f"(({a} + {b}) - {a} * {b})"
        if kind == "bounded_sum":
            return self.min(one, f"({a} + {b})", fast)
        if kind == "drastic_sum":
            return f"({self.min(a, b, fast)} == {zero} ? {self.max(a, b, fast)} : {one})"
        if kind == "einstein_sum":
            return f"(({a} + {b}) / ({one} + {a} * {b}))"
        if kind == "hamacher_sum":
            if self.real.is_float:
                # the same function as (a(1-b) + b(1-a)) / ((1-a) + a(1-b)): the reference's
                # a + b - 2ab and 1 - ab cancel as ab nears 1, which binary32 rounds by ~1e-7
                # each (a = 1, b = 0.9998: 1 + 2.7e-4 where the value is 1), and the
                # complement 1 - (1-a)(1-b)/(...) cancels as the value nears 0 (a = 0,
                # b = 2.6e-12: 0, and "last" picked another rule); sums of non-negative
                # products for degrees in [0, 1] cancel nowhere. Double keeps the
                # reference's (fuzzylite's) quotient, operation for operation
                na, nb = f"({one} - {a})", f"({one} - {b})"
                den = f"({na} + {a} * {nb})"
                return f"({den} != {zero} ? ({a} * {nb} + {b} * {na}) / {den} : {one})"
            return (f"(({a} * {b}) != {one} ? (({a} + {b}) - {two} * ({a} * {b})) "
                    f"/ ({one} - {a} * {b}) : {one})")
        if kind == "nilpotent_maximum":
            return f"(({a} + {b}) < {one} ? {self.max(a, b, fast)} : {one})"
        if kind == "normalized_sum":
            return f"(({a} + {b}) / {self.max(one, f'({a} + {b})', fast)})"
        if kind == "unbounded_sum":
            return f"({a} + {b})"
        raise FzError(f"unknown s-norm {kind!r}")

    # ------------------------------------------------------------ hedges

    def hedge(self, kind: str, y: str) -> str:
        """Hedge ``kind`` of local ``y`` (:mod:`fuzzydsl.semantics.hedges`)."""
        one, two, half = self.lit(1.0), self.lit(2.0), self.lit(0.5)
        sqrt = self.fn("sqrt")
        if kind == "not":
            return f"({one} - {y})"
        if kind == "very":
            return f"({y} * {y})"
        if kind == "somewhat":
            return f"{sqrt}({y})"
        if kind == "extremely":
            return (f"({y} <= {half} ? {two} * ({y} * {y}) : "
                    f"{one} - {two} * (({one} - {y}) * ({one} - {y})))")
        if kind == "seldom":
            return (f"({y} <= {half} ? {sqrt}({half} * {y}) : "
                    f"{one} - {sqrt}({half} * ({one} - {y})))")
        if kind == "any":
            return one
        exponent = power_hedge(kind)
        if exponent is not None:  # Octave's rule-code powers
            return f"{self.fn('pow')}({y}, {self.lit(exponent)})"
        raise FzError(f"unknown hedge {kind!r}")

    # ------------------------------------------------------------ terms

    def shape(self, term: ir.Term, x: str) -> str:
        """Membership of a shape term (one that depends on the point only) at local ``x``."""
        term = held(term, self.real.is_float)
        k, p, hgt = term.kind, [float(v) for v in term.params], float(term.height)
        L = self.lit
        h = L(hgt)
        if k == "triangle":
            return f"{self.h(k)}({x}, {L(p[0])}, {L(p[1])}, {L(p[2])}, {h})"
        if k == "trapezoid":
            return f"{self.h(k)}({x}, {L(p[0])}, {L(p[1])}, {L(p[2])}, {L(p[3])}, {h})"
        if k == "rectangle":
            s = p[1] if p[1] < p[0] else p[0]  # Python's min/max, as the kernel
            e = p[1] if p[1] > p[0] else p[0]
            return f"{self.h(k)}({x}, {L(s)}, {L(e)}, {h})"
        if k == "semi_ellipse":
            s = p[1] if p[1] < p[0] else p[0]
            e = p[1] if p[1] > p[0] else p[0]
            r = (e - s) / 2
            c = s + r
            return f"{self.h(k)}({x}, {L(s)}, {L(e)}, {L(r)}, {L(c)}, {h})"
        if k == "bell":
            return f"{self.h(k)}({x}, {L(p[0])}, {L(p[1])}, {L(2.0 * p[2])}, {h})"
        if k == "cosine":
            c, w = p
            lo, hi = c - 0.5 * w, c + 0.5 * w
            kk = _div(2.0, w) * np.pi
            return f"{self.h(k)}({x}, {L(lo)}, {L(hi)}, {L(c)}, {L(kk)}, {h})"
        if k == "gaussian":
            return f"{self.h(k)}({x}, {L(p[0])}, {L(2.0 * p[1] ** 2)}, {h})"
        if k == "gaussian_product":
            return (f"{self.h(k)}({x}, {L(p[0])}, {L(2.0 * p[1] ** 2)}, {L(p[2])}, "
                    f"{L(2.0 * p[3] ** 2)}, {h})")
        if k in ("pi_shape", "sigmoid_difference", "sigmoid_product"):
            return f"{self.h(k)}({x}, {L(p[0])}, {L(p[1])}, {L(p[2])}, {L(p[3])}, {h})"
        if k == "spike":
            return f"{self.h(k)}({x}, {L(p[0])}, {L(_div(10.0, p[1]))}, {h})"
        if k == "arc":
            r = p[1] - p[0]
            c = p[0] + r
            return f"{self.h(k)}({x}, {L(p[0])}, {L(p[1])}, {L(r)}, {L(c)}, {h})"
        if k in ("binary", "concave", "ramp", "sigmoid", "s_shape", "z_shape"):
            return f"{self.h(k)}({x}, {L(p[0])}, {L(p[1])}, {h})"
        if k == "discrete":
            return self._discrete(p, hgt, x)
        raise FzError(f"term kind {k!r} is not a shape", term.span)

    def _discrete(self, p: list[float], height: float, x: str) -> str:
        """``h * interp(x; xs, ys)`` (``numpy.interp``) over ``static const`` tables of the
        points and slopes, which live in flash."""
        xs, ys = p[0::2], p[1::2]
        L = self.lit
        n = len(xs)
        if n == 0:
            raise FzError("a discrete term needs at least one point")
        if n == 1:
            return f"({L(height)} * {L(ys[0])})"  # numpy.interp: the one value, even for NaN
        slopes = [_div(ys[j + 1] - ys[j], xs[j + 1] - xs[j]) for j in range(n - 1)]
        k = len(self.tables) // 3
        names = []
        for what, values in (("x", xs), ("y", ys), ("s", slopes)):
            name = self._helper(f"d{k}_{what}")
            self.tables.append((name, [L(v) for v in values]))
            names.append(name)
        self.used.update(("interp", "lerp"))
        call = f"{self._helper('interp')}({x}, {names[0]}, {names[1]}, {names[2]}, {n})"
        return f"({L(height)} * {call})"

    def inverse(self, term: ir.Term, y: str) -> str:
        """Tsukamoto value of a monotonic term at degree ``y`` (a local)."""
        term = held(term, self.real.is_float)
        k, p, hgt = term.kind, [float(v) for v in term.params], float(term.height)
        L = self.lit
        sqrt = self.fn("sqrt")
        if k == "arc":
            s, e = p
            r = e - s
            c = s + r
            sign = -1.0 if s < e else 1.0
            return (f"({L(c)} + {L(sign)} * {sqrt}({L(r * r)} - (({y} * {L(r)} / {L(hgt)}) "
                    f"* ({y} * {L(r)} / {L(hgt)}))))")
        if k == "concave":
            i, e = p
            return f"({L(hgt * (i - e))} / {y} + {L(2 * e)} - {L(i)})"
        if k == "ramp":
            s, e = p
            return f"({L(s)} + {L(e - s)} * {y} / {L(hgt)})"
        if k == "sigmoid":
            i, s = p
            return f"({L(i)} + {self.fn('log')}({L(hgt)} / {y} - {L(1.0)}) / {L(-s)})"
        if k in ("s_shape", "z_shape"):
            s, e = p
            lo = f"{sqrt}({y} / {L(2 * hgt)})"
            hi = f"{sqrt}(({L(hgt)} - {y}) / {L(2 * hgt)})"
            if k == "s_shape":
                a, b = f"{L(s)} + {L(e - s)} * {lo}", f"{L(e)} - {L(e - s)} * {hi}"
            else:
                a, b = f"{L(e)} - {L(e - s)} * {lo}", f"{L(s)} + {L(e - s)} * {hi}"
            return f"({y} <= {L(hgt / 2.0)} ? {a} : {b})"
        raise FzError(f"term kind {k!r} has no Tsukamoto inverse", term.span)

    def linear(self, term: ir.Term, inputs: list[str]) -> str:
        """``sum_i c_i v_i + k`` over the (locked) input values."""
        n = len(inputs)
        c = [float(v) for v in term.params]
        if len(c) not in (n, n + 1):
            raise FzError(
                f"linear term '{term.name}' has {len(c)} coefficients, expected {n} or {n + 1}",
                term.span)
        acc = f"{self.lit(c[0])} * {inputs[0]}" if n else self.lit(0.0)
        for ci, vi in zip(c[1:n], inputs[1:], strict=True):
            acc = f"{acc} + {self.lit(ci)} * {vi}"
        k = c[n] if len(c) > n else 0.0
        return f"({acc} + {self.lit(k)})"

    # ------------------------------------------------------------ formulas

    def formula(self, e: ir.Expr, env: Mapping[str, str], term: ir.Term) -> str:
        """A ``function`` term's formula; ``env`` maps names (``x``, variables) to C locals."""
        L = self.lit
        one, zero = L(1.0), L(0.0)

        def go(n: ir.Expr) -> str:
            if isinstance(n, ir.Num):
                return L(n.value)
            if isinstance(n, ir.Name):
                if n.name in env:
                    return env[n.name]
                if n.name in CONSTANTS:
                    return L(CONSTANTS[n.name])
                raise FzError(f"function term '{term.name}' names unknown '{n.name}'",
                              n.span or term.span)
            if isinstance(n, ir.Unary):
                a = go(n.operand)
                if n.op == "-":
                    return f"(-{a})"
                if n.op == "+":
                    return f"({a})"
                if n.op == "!":
                    return f"({a} == {zero} ? {one} : {zero})"
            if isinstance(n, ir.Binary):
                a, b = go(n.left), go(n.right)
                if n.op in "+-*/" and len(n.op) == 1:
                    return f"({a} {n.op} {b})"
                if n.op == "%":
                    return f"{self.h('mod')}({a}, {b})"
                if n.op == "^":
                    return f"{self.fn('pow')}({a}, {b})"
                if n.op == "and":
                    return f"(({a} != {zero} && {b} != {zero}) ? {one} : {zero})"
                if n.op == "or":
                    return f"(({a} != {zero} || {b} != {zero}) ? {one} : {zero})"
            if isinstance(n, ir.Call):
                if n.fn not in FUNCTIONS or FUNCTIONS[n.fn] != len(n.args):
                    raise FzError(f"unknown function {n.fn}/{len(n.args)}", n.span or term.span)
                args = [go(a) for a in n.args]
                return self._call(n.fn, args)
            raise FzError(f"unsupported expression in function term '{term.name}'", term.span)

        return go(e)

    def _call(self, fn: str, a: list[str]) -> str:
        one, zero = self.lit(1.0), self.lit(0.0)
        if fn in ("abs", "fabs"):
            return f"{self.fn('fabs')}({a[0]})"
        if fn == "round":
            return f"{self.h('round')}({a[0]})"
        if fn == "not":
            return f"({a[0]} == {zero} ? {one} : {zero})"
        if fn in ("atan2", "fmod", "pow", "hypot"):
            return f"{self.fn(fn)}({a[0]}, {a[1]})"
        if fn == "max":
            return f"({a[1]} > {a[0]} ? {a[1]} : {a[0]})"
        if fn == "min":
            return f"({a[1]} < {a[0]} ? {a[1]} : {a[0]})"
        if fn == "eq":
            return f"{self.h('eq')}({a[0]}, {a[1]})"
        if fn == "neq":
            return f"({one} - {self.h('eq')}({a[0]}, {a[1]}))"
        if fn == "lt":
            return f"({a[0]} < {a[1]} ? {one} : {zero})"
        if fn == "gt":
            return f"({a[0]} > {a[1]} ? {one} : {zero})"
        if fn == "le":
            return f"(({a[0]} <= {a[1]} || (isnan({a[0]}) && isnan({a[1]}))) ? {one} : {zero})"
        if fn == "ge":
            return f"(({a[0]} >= {a[1]} || (isnan({a[0]}) && isnan({a[1]}))) ? {one} : {zero})"
        if fn == "and":
            return f"(({a[0]} != {zero} && {a[1]} != {zero}) ? {one} : {zero})"
        if fn == "or":
            return f"(({a[0]} != {zero} || {a[1]} != {zero}) ? {one} : {zero})"
        return f"{self.fn(fn)}({a[0]})"
