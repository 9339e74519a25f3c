r"""Membership kernels in fewer NumPy calls, equal bit for bit to the semantics' kernels.

:func:`prepare` extends :func:`fuzzydsl.semantics.prepared.prepare` (which binds parameters
once) with forms of the S- and Z-shaped splines that need about half the calls, and
:func:`prepare_splines` evaluates S- and Z-shapes together: at a control loop's one row per
call, a kernel costs its number of NumPy calls, not its arithmetic.

The spline kernels test ``x <= s``, then the half-way point ``m = (s + e)/2``, then ``e``, and
multiply by a NaN guard at the end. With finite parameters the same cases can be tested so that
a NaN ``x`` (false in every comparison) falls into a polynomial branch, which is NaN already:

.. math::
    S(x) = \begin{cases} 0 & x \le s \\ 2u^2 & \lnot(x > m) \\ 1 & x \ge e \\
        1 - 2v^2 & \text{else} \end{cases}\qquad
    Z(x) = \begin{cases} 1 & x \le s \\ 1 - 2u^2 & \lnot(x \ge m) \\ 0 & x \ge e \\
        2v^2 & \text{else} \end{cases}

with :math:`u = (x - s)/(e - s)`, :math:`v = (x - e)/(e - s)` computed as the semantics do.
For a non-NaN ``x`` each case is the semantics' case; only finite ``s``, ``e`` (so finite
``m``) are taken this way, others use the semantics' kernel.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from fuzzydsl.semantics.prepared import prepare as _prepare

Array = np.ndarray
Kernel = Callable[[Array], Array]
_where = np.where
_square = np.square
_exp = np.exp
_abs = np.abs


def family(kind: str, params: tuple[float, ...]) -> str:
    """The group a term's kernel joins: ``"spline"`` for S- and Z-shapes with finite
    parameters (one :func:`prepare_splines` call evaluates both kinds), ``"concave:up"`` /
    ``"concave:down"`` for finite concave edges that rise / fall (each a two-case kernel,
    :func:`_concave`), else its kind."""
    if kind in ("s_shape", "z_shape") and _finite(params) and \
            math.isfinite(0.5 * (params[0] + params[1])):
        return "spline"
    if kind == "concave" and _finite(params) and math.isfinite(2.0 * params[1] - params[0]) \
            and math.isfinite(params[0] - 2.0 * params[1]) and params[0] != params[1]:
        return "concave:up" if params[0] < params[1] else "concave:down"
    return kind


def _finite(params: tuple[float, ...]) -> bool:
    return all(math.isfinite(p) for p in params)


def prepare_splines(is_z: Array, s: Array, e: Array, h: Array) -> Kernel:
    r"""S-shapes and Z-shapes in one kernel (``is_z`` per column), equal bit for bit to
    their kernels. The Z case reads as the S case with per-column constants:
    :math:`x \ge m \iff x > m^-` (the float below ``m``), the branches are
    :math:`a + b \cdot 2w^2` with ``(a, b) = (1, -1)`` for :math:`1 - 2w^2` (exactly
    ``1 - t``, as ``1 + (-t)``) and ``(0, 1)`` for :math:`2w^2` (``0 + 1 t == t``).

    Parameters are kept as ``(1, P)`` rows and ``2t`` is computed as ``t + t`` (exact): for
    one row of inputs every call is then between arrays of one shape, without broadcasting
    or Python scalars, which costs NumPy about half as much."""
    shape = (1, -1) if np.ndim(s) == 1 else np.shape(s)  # vectors as rows, scalars stay
    is_z = np.asarray(is_z, dtype=bool).reshape(shape)
    s, e, h = (np.broadcast_to(np.asarray(v, dtype=float), np.shape(is_z)).reshape(shape)
               for v in (s, e, h))
    mid = 0.5 * np.add(s, e)
    span = np.subtract(e, s)
    cut = np.where(is_z, np.nextafter(mid, -np.inf), mid)
    below = np.where(is_z, 1.0, 0.0)
    above = np.where(is_z, 0.0, 1.0)
    one = np.ones_like(s)
    if is_z.all():
        def f(x: Array) -> Array:
            u = _square((x - s) / span)
            v = _square((x - e) / span)
            return _where(x <= s, below, _where(x > cut, _where(x >= e, above, v + v),
                                                one - (u + u)))
    elif not is_z.any():
        def f(x: Array) -> Array:
            u = _square((x - s) / span)
            v = _square((x - e) / span)
            return _where(x <= s, below, _where(x > cut, _where(x >= e, above, one - (v + v)),
                                                u + u))
    else:
        a_lo, b_lo = np.where(is_z, 1.0, 0.0), np.where(is_z, -1.0, 1.0)
        a_hi, b_hi = np.where(is_z, 0.0, 1.0), np.where(is_z, 1.0, -1.0)

        def f(x: Array) -> Array:
            u = _square((x - s) / span)
            v = _square((x - e) / span)
            return _where(x <= s, below, _where(x > cut, _where(x >= e, above,
                                                                a_hi + b_hi * (v + v)),
                                                a_lo + b_lo * (u + u)))
    if np.all(h == 1.0):
        return f  # 1.0 * y == y, NaN included
    return lambda x: h * f(x)


def prepare(kind: str, *params_and_height: Any) -> Kernel:
    """``f(x) == SHAPES[kind](x, *params, height)`` bit for bit; parameters may be vectors
    (one per column of ``x``). ``kind`` may be a :func:`family` name. Call ``f`` with
    floating-point errors silenced."""
    if kind in ("s_shape", "z_shape"):
        s, e, h = (np.asarray(p, dtype=float) for p in params_and_height)
        if np.all(np.isfinite(s)) and np.all(np.isfinite(e)) and \
                np.all(np.isfinite(0.5 * np.add(s, e))):
            return prepare_splines(np.full(s.shape, kind == "z_shape"), s, e, h)
    *params, height = (_row(p) for p in params_and_height)
    if kind in ("concave:up", "concave:down"):
        return _scaled(_concave(kind == "concave:up", *params), height)
    if kind == "rectangle":
        return _rectangle(*params, height)
    if all(bool(np.all(np.isfinite(p))) for p in params):
        if kind == "pi_shape" and bool(np.all(np.isfinite(0.5 * (params[0] + params[1])))) \
                and bool(np.all(np.isfinite(0.5 * (params[2] + params[3])))):
            return _pi_shape(*params, height)
        if kind == "gaussian_product":
            return _gaussian_product(*params, height)
        if kind in ("sigmoid_difference", "sigmoid_product"):
            return _sigmoid_pair(kind == "sigmoid_difference", *params, height)
    return _prepare(kind.split(":")[0], *params_and_height)


def _row(v: Any) -> Array:
    # vectors as (1, P) rows (see prepare_splines), scalars stay
    a = np.asarray(v, dtype=float)
    return a.reshape(1, -1) if a.ndim == 1 else a


def _twice(x: Array) -> Array:
    # the points for both halves of a (1, 2P) parameter row: one column serves both, P columns
    # (terms of several inputs in one group) are repeated
    return x if x.shape[-1] == 1 else np.concatenate([x, x], axis=-1)


def _scaled(f: Kernel, h: Array) -> Kernel:
    if np.all(h == 1.0):
        return f  # 1.0 * y == y, NaN and the sign of zero included
    return lambda x: h * f(x)


def _concave(up: bool, i: Array, e: Array) -> Kernel:
    r"""Concave edges that all rise (``i < e``) or all fall (``i > e``), finite. The semantics
    compute :math:`(e - i)/(2e - i - x)` for ``x < e`` (rising), :math:`(i - e)/(i - 2e + x)`
    for ``x > e`` (falling), else 1, times a NaN guard. With one direction per kernel that is
    one comparison: for rising edges ``x >= e`` gives 1 and every other ``x`` (NaN included,
    which the quotient keeps NaN) the quotient; ``2e - i`` is the semantics' ``2.0 * e - i``
    evaluated once (they subtract ``x`` from it, left to right)."""
    if up:
        num, c = e - i, 2.0 * e - i

        def f(x: Array) -> Array:
            return _where(x >= e, 1.0, num / (c - x))
    else:
        num, c = i - e, i - 2.0 * e

        def f(x: Array) -> Array:
            return _where(x <= e, 1.0, num / (c + x))
    return f


def _rectangle(start: Array, end: Array, h: Array) -> Kernel:
    r"""``h`` on ``[min(s, e), max(s, e)]`` (the ends ordered once, as the semantics' Python-like
    min and max), else 0, NaN for NaN: ``h * (guard * inside)`` is ``h * 1.0`` or ``h * 0.0``
    for a number."""
    lo = np.where(np.less(end, start), end, start)
    hi = np.where(np.greater(end, start), end, start)
    h_one = bool(np.all(h == 1.0))

    def f(x: Array) -> Array:
        y = _where((lo <= x) & (x <= hi), 1.0, _where(x != x, np.nan, 0.0))
        return y if h_one else h * y
    return f


def _pi_shape(a: Array, b: Array, c: Array, d: Array, h: Array) -> Kernel:
    r"""``h * guard * S_{a,b}(x) * Z_{c,d}(x)``: both splines in one :func:`prepare_splines`
    call (finite parameters), then the product in the semantics' order ``(h S) Z``; the NaN
    guard is 1 for a number and the splines are NaN already for NaN."""
    p = np.size(a)
    both = prepare_splines(np.r_[np.zeros(p, bool), np.ones(p, bool)],
                           np.r_[np.ravel(a), np.ravel(c)], np.r_[np.ravel(b), np.ravel(d)],
                           np.ones(2 * p))
    h_one = bool(np.all(h == 1.0))

    def f(x: Array) -> Array:
        y = both(_twice(x))
        s, z = y[:, :p], y[:, p:]
        return s * z if h_one else (h * s) * z
    return f


def _gaussian_product(ma: Array, sa: Array, mb: Array, sb: Array, h: Array) -> Kernel:
    r"""Both flanks' Gaussians in one ``exp`` (the prepared Gaussian of
    :mod:`fuzzydsl.semantics.prepared`, equal to the semantics'), each kept on its side:
    ``x >= m_a`` is the semantics' ``not x < m_a`` for a number, and a NaN ``x`` gives a NaN
    Gaussian, so the NaN guard is not needed; then ``(h a) b`` as the semantics multiply."""
    p = np.size(ma)
    mean = np.concatenate([ma, mb], axis=-1)
    neg_two_var = -(2.0 * np.square(np.concatenate([sa, sb], axis=-1)))
    h_one = bool(np.all(h == 1.0))

    def f(x: Array) -> Array:
        g = _exp(_square(_twice(x) - mean) / neg_two_var)
        a = _where(x >= ma, 1.0, g[:, :p])
        b = _where(x <= mb, 1.0, g[:, p:])
        return a * b if h_one else (h * a) * b
    return f


def _sigmoid_pair(difference: bool, left: Array, rising: Array, falling: Array, right: Array,
                  h: Array) -> Kernel:
    r"""Both sigmoids in one call, :math:`1/(1 + \exp(-s (x - i)))` with ``-s`` negated once
    (exact), then :math:`|a - b|` or :math:`a b`, times ``h``; NaN ``x`` is NaN through
    ``exp``, so the NaN guard is not needed."""
    p = np.size(left)
    infl = np.concatenate([left, right], axis=-1)
    neg_slope = -np.concatenate([rising, falling], axis=-1)
    h_one = bool(np.all(h == 1.0))

    def f(x: Array) -> Array:
        z = 1.0 / (1.0 + _exp(neg_slope * (_twice(x) - infl)))
        a, b = z[:, :p], z[:, p:]
        y = _abs(a - b) if difference else a * b
        return y if h_one else h * y
    return f
