r"""Membership functions of linguistic terms, as vectorised NumPy kernels (fuzzylite 8 semantics).

Every kernel takes the point(s) ``x`` and the term's parameters in fuzzylite's order, then the
``height`` ``h``; parameters may be arrays that broadcast against ``x`` (a backend evaluates all
terms of one kind in one call). NaN ``x`` gives NaN membership (as fuzzylite); ``±inf`` follows
the equations (e.g. a triangle with ``c = inf`` is 1 for ``x = inf``). Degenerate shapes
(``a == b``, zero width) take the branch that is defined; the other branches are computed and
discarded, with floating-point warnings silenced (see :mod:`fuzzydsl.semantics._quiet`).

Where fuzzylite's code and its docstring disagree, the code wins (it produced the reference
data): ``concave`` is decreasing for ``i >= e``, ``nilpotent_maximum`` tests ``a + b < 1``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from fuzzydsl.semantics._quiet import quiet

try:  # np.interp's compiled core, without its Python checks (np.interp calls it for real
    # points, so the numbers are the same); a control loop's one row pays the wrapper more
    # than the work
    from numpy.core.multiarray import interp as _interp
except ImportError:  # pragma: no cover - NumPy 2 moved it
    try:
        from numpy._core.multiarray import interp as _interp
    except ImportError:
        def _interp(x: Any, xp: Any, fp: Any, left: None, right: None) -> Any:
            return np.interp(x, xp, fp, left, right)

Array = np.ndarray
AL = Any  # anything np.asarray accepts

_inf = np.inf
_nan = np.nan


def _nan_if_nan(x: Array, y: Array) -> Array:
    # fuzzylite multiplies by where(isnan(x), nan, 1): NaN in, NaN out, whatever the branch.
    return np.where(np.isnan(x), _nan, 1.0) * y


def _pymin(a: AL, b: AL) -> Array:
    """Python's ``min(a, b)`` element-wise (``b`` if ``b < a`` else ``a``; NaN-order sensitive)."""
    return np.where(np.less(b, a), b, a)


def _pymax(a: AL, b: AL) -> Array:
    """Python's ``max(a, b)`` element-wise (``b`` if ``b > a`` else ``a``)."""
    return np.where(np.greater(b, a), b, a)


# ---------------------------------------------------------------- basic


@quiet
def triangle(x: AL, a: AL, b: AL, c: AL, height: AL = 1.0) -> Array:
    r"""Triangle with vertices ``a <= b <= c`` (validation guarantees the order).

    .. math::
        \mu(x) = h \cdot \begin{cases}
          0 & x < a \lor x > c \\
          1 & x = b \lor (a = -\infty \land x < b) \lor (c = \infty \land x > b) \\
          (x - a) / (b - a) & a \le x < b \\
          (c - x) / (c - b) & b < x \le c
        \end{cases}

    Computed as :math:`\max(0, \mathrm{fmin}(1, \mathrm{fmin}(\frac{x-a}{b-a},
    \frac{c-x}{c-b})))` with ``x == b`` giving 1 and NaN ``x`` giving NaN: the same numbers
    as the cases above for ordered vertices (a flank's ratio outside that flank exceeds 1 or is
    NaN, which ``fmin`` skips), in half the steps.
    """
    x = np.asarray(x, dtype=float)
    y = np.fmin((x - a) / np.subtract(b, a), (c - x) / np.subtract(c, b))
    # fmin(NaN, 1) = 1 covers both flanks being NaN for a number x (a = -inf and c = inf)
    y = np.maximum(np.fmin(y, 1.0), 0.0)
    return height * _nan_if_nan(x, np.where(x == b, 1.0, y))


@quiet
def trapezoid(x: AL, a: AL, b: AL, c: AL, d: AL, height: AL = 1.0) -> Array:
    r"""Trapezoid with vertices ``a <= b <= c <= d`` (validation guarantees the order).

    .. math::
        \mu(x) = h \cdot \begin{cases}
          0 & x < a \lor x > d \\
          1 & b \le x \le c \lor (a = -\infty \land x < b) \lor (d = \infty \land x > c) \\
          (x - a) / (b - a) & a \le x < b \\
          (d - x) / (d - c) & c < x \le d
        \end{cases}

    Computed like :func:`triangle`, with ``b <= x <= c`` giving 1.
    """
    x = np.asarray(x, dtype=float)
    y = np.fmin((x - a) / np.subtract(b, a), (d - x) / np.subtract(d, c))
    y = np.maximum(np.fmin(y, 1.0), 0.0)
    return height * _nan_if_nan(x, np.where((b <= x) & (x <= c), 1.0, y))


@quiet
def rectangle(x: AL, start: AL, end: AL, height: AL = 1.0) -> Array:
    r"""Rectangle: :math:`\mu(x) = h` if :math:`\min(s,e) \le x \le \max(s,e)`, else 0."""
    x = np.asarray(x, dtype=float)
    s = _pymin(start, end)
    e = _pymax(start, end)
    return height * _nan_if_nan(x, (s <= x) & (x <= e))


@quiet
def discrete(x: AL, xs: AL, ys: AL, height: AL = 1.0) -> Array:
    r"""Piecewise-linear through the points ``(xs[i], ys[i])`` (``xs`` ascending).

    :math:`\mu(x) = h \cdot \mathrm{interp}(x; xs, ys)`, constant beyond the end points
    (``numpy.interp``).
    """
    return height * _interp(np.asarray(x, dtype=float), xs, ys, None, None)


@quiet
def semi_ellipse(x: AL, start: AL, end: AL, height: AL = 1.0) -> Array:
    r"""Upper half of an ellipse over ``[s, e]`` (``s = min``, ``e = max`` of the parameters).

    .. math:: \mu(x) = h \sqrt{r^2 - (x - c)^2} / r, \quad r = (e - s)/2,\ c = s + r,
        \ s \le x \le e;\ 0 \text{ elsewhere}
    """
    x = np.asarray(x, dtype=float)
    s = _pymin(start, end)
    e = _pymax(start, end)
    r = (e - s) / 2
    c = s + r
    body = np.where((x >= s) & (x <= e), np.sqrt(r**2 - np.square(x - c)) / r, 0)
    return height * _nan_if_nan(x, body)


# ---------------------------------------------------------------- extended


@quiet
def bell(
    x: AL, center: AL, width: AL, slope: AL, height: AL = 1.0
) -> Array:
    r"""Generalised bell: :math:`\mu(x) = h / (1 + |(x - c)/w|^{2s})`."""
    x = np.asarray(x, dtype=float)
    body = 1.0 / (1.0 + np.power(np.abs((x - center) / width), 2.0 * slope))
    return height * _nan_if_nan(x, body)


@quiet
def cosine(x: AL, center: AL, width: AL, height: AL = 1.0) -> Array:
    r"""Raised cosine of width ``w`` around ``c``.

    .. math:: \mu(x) = \tfrac{h}{2}\left(1 + \cos\left(\tfrac{2\pi}{w}(x - c)\right)\right)
        \text{ for } |x - c| \le w/2 \text{ (finite } x\text{)};\ 0 \text{ elsewhere}
    """
    x = np.asarray(x, dtype=float)
    within = (x >= center - 0.5 * width) & (x <= center + 0.5 * width)
    body = np.where(
        np.isfinite(x) & within, 0.5 * (1.0 + np.cos(2.0 / width * np.pi * (x - center))), 0.0
    )
    return height * _nan_if_nan(x, body)


@quiet
def gaussian(x: AL, mean: AL, sd: AL, height: AL = 1.0) -> Array:
    r"""Gaussian: :math:`\mu(x) = h \exp\left(-(x - m)^2 / (2\sigma^2)\right)`."""
    # NaN propagates through exp, so fuzzylite's NaN guard is not needed
    x = np.asarray(x, dtype=float)
    return height * np.exp(-np.square(x - mean) / (2.0 * np.square(sd)))


@quiet
def gaussian_product(
    x: AL,
    mean_a: AL,
    sd_a: AL,
    mean_b: AL,
    sd_b: AL,
    height: AL = 1.0,
) -> Array:
    r"""Two-sided Gaussian: left flank of the first below ``m_a``, right flank of the second above.

    .. math:: \mu(x) = h \cdot a(x) \cdot b(x),\quad
        a = G_{m_a,\sigma_a}(x) \text{ if } x < m_a \text{ else } 1,\quad
        b = G_{m_b,\sigma_b}(x) \text{ if } x > m_b \text{ else } 1
    """
    x = np.asarray(x, dtype=float)
    a = np.where(x < mean_a, gaussian.raw(x, mean_a, sd_a), 1.0)
    b = np.where(x > mean_b, gaussian.raw(x, mean_b, sd_b), 1.0)
    return height * np.where(np.isnan(x), _nan, 1.0) * a * b


@quiet
def pi_shape(
    x: AL, bottom_left: AL, top_left: AL, top_right: AL,
    bottom_right: AL, height: AL = 1.0,
) -> Array:
    r"""Pi shape: :math:`\mu(x) = h \cdot S_{a,b}(x) \cdot Z_{c,d}(x)` (see :func:`s_shape`)."""
    x = np.asarray(x, dtype=float)
    s = s_shape.raw(x, bottom_left, top_left)
    z = z_shape.raw(x, top_right, bottom_right)
    return height * np.where(np.isnan(x), _nan, 1.0) * s * z


@quiet
def sigmoid_difference(
    x: AL, left: AL, rising: AL, falling: AL, right: AL,
    height: AL = 1.0,
) -> Array:
    r"""Difference of sigmoids: :math:`\mu(x) = h\,|\mathrm{sig}_{l,r}(x) - \mathrm{sig}_{R,f}(x)|`
    with inflections ``left``/``right`` and slopes ``rising``/``falling``."""
    x = np.asarray(x, dtype=float)
    a = sigmoid.raw(x, left, rising)
    b = sigmoid.raw(x, right, falling)
    return height * np.where(np.isnan(x), _nan, 1.0) * np.abs(a - b)


@quiet
def sigmoid_product(
    x: AL, left: AL, rising: AL, falling: AL, right: AL,
    height: AL = 1.0,
) -> Array:
    r"""Product of sigmoids:
    :math:`\mu(x) = h\,\mathrm{sig}_{l,r}(x) \cdot \mathrm{sig}_{R,f}(x)`."""
    x = np.asarray(x, dtype=float)
    a = sigmoid.raw(x, left, rising)
    b = sigmoid.raw(x, right, falling)
    return height * np.where(np.isnan(x), _nan, 1.0) * (a * b)


@quiet
def spike(x: AL, center: AL, width: AL, height: AL = 1.0) -> Array:
    r"""Spike: :math:`\mu(x) = h \exp\left(-\left|\tfrac{10}{w}(x - c)\right|\right)`."""
    x = np.asarray(x, dtype=float)  # NaN propagates: no guard needed
    return height * np.exp(-np.abs(10.0 / np.asarray(width, dtype=float) * (x - center)))


# ---------------------------------------------------------------- edges (monotonic ones invert)


@quiet
def arc(x: AL, start: AL, end: AL, height: AL = 1.0) -> Array:
    r"""Quarter circle from ``s`` (membership 0) to ``e`` (membership ``h``), flat beyond ``e``.

    .. math:: \mu(x) = h \sqrt{r^2 - (x - e)^2} / |r|,\ r = e - s, \text{ for } x
        \text{ between } s \text{ and } e;\ h \text{ beyond } e;\ 0 \text{ before } s
    """
    x = np.asarray(x, dtype=float)
    s, e = start, end
    r = np.subtract(e, s)
    c = s + r
    left = np.greater(s, e)
    right = np.less(s, e)
    inside = (left & (c <= x) & (x <= s)) | (right & (s <= x) & (x <= c))
    beyond = (left & (x < e)) | (right & (x > e))
    body = np.where(inside, np.sqrt(r**2 - np.square(x - c)) / np.abs(r), beyond)
    return height * _nan_if_nan(x, body)


@quiet
def binary(x: AL, start: AL, direction: AL, height: AL = 1.0) -> Array:
    r"""Step: :math:`\mu(x) = h` if (``d > s`` and ``x >= s``) or (``d < s`` and ``x <= s``),
    else 0."""
    x = np.asarray(x, dtype=float)
    right = np.greater(direction, start) & (x >= start)
    left = np.less(direction, start) & (x <= start)
    return height * _nan_if_nan(x, np.where(right | left, 1.0, 0.0))


@quiet
def concave(x: AL, inflection: AL, end: AL, height: AL = 1.0) -> Array:
    r"""Concave edge reaching ``h`` at ``e``.

    .. math:: \mu(x) = h \cdot \begin{cases}
        (e - i)/(2e - i - x) & i \le e \land x < e \text{ (increasing)} \\
        (i - e)/(i - 2e + x) & i \ge e \land x > e \text{ (decreasing)} \\
        1 & \text{otherwise} \end{cases}
    """
    x = np.asarray(x, dtype=float)
    i, e = inflection, end
    increasing = np.less_equal(i, e) & (x < e)
    decreasing = np.greater_equal(i, e) & (x > e)
    body = np.where(
        increasing,
        (e - i) / (2.0 * e - i - x),
        np.where(decreasing, (i - e) / (i - 2.0 * e + x), 1.0),
    )
    return height * _nan_if_nan(x, body)


@quiet
def ramp(x: AL, start: AL, end: AL, height: AL = 1.0) -> Array:
    r"""Linear edge from 0 at ``s`` to ``h`` at ``e`` (NaN when ``s == e``: no direction).

    .. math:: \mu(x) = h \cdot \begin{cases}
        (x - s)/(e - s) & s < x < e \\ (s - x)/(s - e) & e < x < s \\
        1 & (s < e \land x \ge e) \lor (s > e \land x \le e) \\ 0 & \text{otherwise}
        \end{cases}
    """
    x = np.asarray(x, dtype=float)
    s, e = start, end
    increasing = np.less(s, e)
    decreasing = np.greater(s, e)
    body = np.where(
        increasing & (e > x) & (x > s),
        (x - s) / np.subtract(e, s),
        np.where(
            decreasing & (e < x) & (x < s),
            (s - x) / np.subtract(s, e),
            (increasing & (x >= e)) | (decreasing & (x <= e)),
        ),
    )
    return height * np.where(np.isnan(x) | (increasing == decreasing), _nan, 1.0) * body


@quiet
def sigmoid(x: AL, inflection: AL, slope: AL, height: AL = 1.0) -> Array:
    r"""Logistic: :math:`\mu(x) = h / (1 + \exp(-s(x - i)))`."""
    x = np.asarray(x, dtype=float)  # NaN propagates: no guard needed
    return height / (1.0 + np.exp(-np.asarray(slope, dtype=float) * (x - inflection)))


@quiet
def s_shape(x: AL, start: AL, end: AL, height: AL = 1.0) -> Array:
    r"""S-shaped spline from 0 at ``s`` to ``h`` at ``e``.

    .. math:: \mu(x) = h \cdot \begin{cases} 0 & x \le s \\
        2\left(\frac{x - s}{e - s}\right)^2 & s < x \le \frac{s + e}{2} \\
        1 - 2\left(\frac{x - e}{e - s}\right)^2 & \frac{s + e}{2} < x < e \\
        1 & x \ge e \end{cases}
    """
    x = np.asarray(x, dtype=float)
    s, e = start, end
    body = np.where(
        x <= s,
        0.0,
        np.where(
            x <= 0.5 * np.add(s, e),
            2.0 * np.square((x - s) / np.subtract(e, s)),
            np.where(x < e, 1.0 - 2.0 * np.square((x - e) / np.subtract(e, s)), 1.0),
        ),
    )
    return height * _nan_if_nan(x, body)


@quiet
def z_shape(x: AL, start: AL, end: AL, height: AL = 1.0) -> Array:
    r"""Z-shaped spline from ``h`` at ``s`` to 0 at ``e``.

    .. math:: \mu(x) = h \cdot \begin{cases} 1 & x \le s \\
        1 - 2\left(\frac{x - s}{e - s}\right)^2 & s < x < \frac{s + e}{2} \\
        2\left(\frac{x - e}{e - s}\right)^2 & \frac{s + e}{2} \le x < e \\
        0 & x \ge e \end{cases}
    """
    x = np.asarray(x, dtype=float)
    s, e = start, end
    body = np.where(
        x <= s,
        1.0,
        np.where(
            x < 0.5 * np.add(s, e),
            1.0 - 2.0 * np.square((x - s) / np.subtract(e, s)),
            np.where(x < e, 2.0 * np.square((x - e) / np.subtract(e, s)), 0.0),
        ),
    )
    return height * _nan_if_nan(x, body)


# ---------------------------------------------------------------- consequent-only terms


@quiet
def constant(x: AL, value: AL) -> Array:
    r"""Constant: :math:`\mu(x) = k` (shaped like ``x``; ``height`` does not apply)."""
    return np.full_like(np.asarray(x, dtype=float), value, dtype=float)


@quiet
def linear(coefficients: Sequence[float], inputs: AL) -> Array:
    r"""Linear in the input values: :math:`\mu = \sum_i c_i v_i + k`.

    ``coefficients``: one per input variable, optionally followed by the constant ``k``
    (0 when absent). ``inputs``: ``(N, n_inputs)`` current input values (after lock-range).
    Independent of the point ``x``; returns ``(N,)``.
    """
    v = np.atleast_2d(np.asarray(inputs, dtype=float))
    n = v.shape[1]
    c = np.asarray(coefficients[:n], dtype=float)[None, :]
    k = float(coefficients[n]) if len(coefficients) > n else 0.0
    return (c * v).sum(axis=1) + k


# ---------------------------------------------------------------- tables

#: kind -> kernel ``f(x, *params, height)`` for the terms whose membership depends only on ``x``
#: (``discrete`` takes ``xs, ys`` instead of flat params: use :func:`discrete_points`).
SHAPES: Mapping[str, Callable[..., Array]] = {
    "triangle": triangle,
    "trapezoid": trapezoid,
    "rectangle": rectangle,
    "semi_ellipse": semi_ellipse,
    "bell": bell,
    "cosine": cosine,
    "gaussian": gaussian,
    "gaussian_product": gaussian_product,
    "pi_shape": pi_shape,
    "sigmoid_difference": sigmoid_difference,
    "sigmoid_product": sigmoid_product,
    "spike": spike,
    "arc": arc,
    "binary": binary,
    "concave": concave,
    "ramp": ramp,
    "sigmoid": sigmoid,
    "s_shape": s_shape,
    "z_shape": z_shape,
}

#: kinds that are Takagi–Sugeno consequents (their "membership" is a crisp value)
TAKAGI_SUGENO_KINDS: frozenset[str] = frozenset({"constant", "linear", "function"})


def discrete_points(params: Sequence[float]) -> tuple[Array, Array]:
    """Split a discrete term's flat ``x1, y1, x2, y2, ...`` parameters into ``xs, ys``."""
    p = np.asarray(params, dtype=float)
    return p[0::2].copy(), p[1::2].copy()


# ---------------------------------------------------------------- IR terms


def term_membership(
    term: Any, x: AL, inputs: AL | None = None, env: Mapping[str, Any] | None = None
) -> Array:
    """Membership of the IR term ``term`` (an :class:`fuzzydsl.ir.Term`) at ``x``.

    ``inputs`` (``(N, n_inputs)``) feeds ``linear`` terms; ``env`` (variable name -> value)
    feeds ``function`` terms, with ``x`` bound to the point.
    """
    kind = term.kind
    if kind in SHAPES:
        return SHAPES[kind](x, *term.params, term.height)
    if kind == "discrete":
        xs, ys = discrete_points(term.params)
        return discrete(x, xs, ys, term.height)
    if kind == "constant":
        return constant(x, term.params[0])
    if kind == "linear":
        if inputs is None:
            raise ValueError("a linear term needs the input values")
        return linear(term.params, inputs)
    if kind == "function":
        from fuzzydsl.semantics.functions import evaluate

        scope = dict(env or {})
        scope["x"] = np.asarray(x, dtype=float)
        return evaluate(term.expr, scope)
    raise ValueError(f"unknown term kind {kind!r}")


# the inverses live in their own module; re-exported here for convenience
from fuzzydsl.semantics.inverses import INVERSES, term_inverse  # noqa: E402

__all__ = ["INVERSES", "SHAPES", "TAKAGI_SUGENO_KINDS", "discrete_points", "term_inverse",
           "term_membership"]
