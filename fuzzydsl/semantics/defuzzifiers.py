r"""Defuzzifiers (fuzzylite 8): integral ones over a sampled fuzzy set, weighted ones over terms.

Integral defuzzifiers take the sample points ``x`` (``(res,)``, from :func:`grid`) and the
fuzzy set sampled there, ``y`` (``(N, res)``, one row per evaluation), and return ``(N,)``.
A row with no positive membership (nothing fired) gives NaN. Ties are exact comparisons, as in
fuzzylite; sums use the same NumPy reductions as fuzzylite so results match to the last bit.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzydsl.ir.names import DEFAULT_RESOLUTION
from fuzzydsl.semantics._quiet import quiet

Array = np.ndarray


def grid(
    minimum: float, maximum: float, resolution: int | None = None, kind: str | None = None
) -> Array:
    r"""Sample points of an output range.

    ``midpoint`` (fuzzylite, the default): :math:`x_i = \min + (i + \tfrac12)\,dx`,
    :math:`dx = (\max - \min)/\mathit{res}`, :math:`i = 0 \ldots \mathit{res} - 1`.
    ``linspace`` (MATLAB): ``res`` points from ``min`` to ``max``, both included.
    ``trapezoid`` (Octave's fuzzy-logic-toolkit): the ``linspace`` points, integrated by the
    trapezoidal rule (see :func:`integral`).
    ``resolution`` defaults to 1000.
    """
    res = DEFAULT_RESOLUTION if resolution is None else int(resolution)
    if kind in (None, "midpoint"):
        return minimum + (np.arange(res) + 0.5) * ((maximum - minimum) / res)
    if kind in ("linspace", "trapezoid"):
        return np.linspace(minimum, maximum, res)
    raise ValueError(f"unknown grid {kind!r}")


@quiet
def centroid(x: Array, y: Array) -> Array:
    r"""Centre of gravity: :math:`\sum_i x_i y_i / \sum_i y_i`."""
    y = np.atleast_2d(y)
    return (x * y).sum(axis=1) / y.sum(axis=1)


def _nanmean_where(mask: Array, x: Array) -> Array:
    # identical to np.nanmean(np.where(mask, x, nan), axis=1), without the all-NaN warning
    return np.where(mask, x, 0.0).sum(axis=1) / mask.sum(axis=1)


@quiet
def bisector(x: Array, y: Array) -> Array:
    r"""Bisector: the ``x_i`` where the cumulative area is closest to half the total,
    :math:`\arg\min_i |A_i / A_{n} - \tfrac12|`, :math:`A_i = \sum_{j \le i} y_j`
    (the mean of the ``x_i`` when several tie)."""
    y = np.atleast_2d(y)
    area = np.nancumsum(y, axis=1)
    area = np.abs((area / area[:, [-1]]) - 0.5)
    index = area == area.min(axis=1, keepdims=True)
    return _nanmean_where(index, x)


def _maxima(y: Array) -> Array:
    y = np.atleast_2d(y)
    return (y > 0) & (y == y.max(axis=1, keepdims=True))


@quiet
def smallest_of_maximum(x: Array, y: Array) -> Array:
    r"""Smallest ``x_i`` where ``y_i`` is the (positive) maximum."""
    mask = _maxima(y)
    return np.where(mask.any(axis=1), np.where(mask, x, np.inf).min(axis=1), np.nan)


@quiet
def largest_of_maximum(x: Array, y: Array) -> Array:
    r"""Largest ``x_i`` where ``y_i`` is the (positive) maximum."""
    mask = _maxima(y)
    return np.where(mask.any(axis=1), np.where(mask, x, -np.inf).max(axis=1), np.nan)


@quiet
def mean_of_maximum(x: Array, y: Array) -> Array:
    r"""Mean of the ``x_i`` where ``y_i`` is the (positive) maximum."""
    return _nanmean_where(_maxima(y), x)


@quiet
def trapezoid_centroid(x: Array, y: Array) -> Array:
    r"""Centroid by the trapezoidal rule, Octave's ``trapz(x, x.*y) / trapz(x, y)``: the
    sums of :func:`centroid` with the two end points weighted by 1/2 (equal spacing)."""
    y = np.atleast_2d(y)
    w = np.ones(x.shape[-1])
    w[0] = w[-1] = 0.5
    if w.size == 1:
        w[0] = 1.0
    return (x * w * y).sum(axis=1) / (w * y).sum(axis=1)


def integral(kind: str, grid_kind: str | None) -> Any:
    """The integral defuzzifier ``kind`` on grid ``grid_kind``: the trapezoid grid changes
    only the centroid (the maxima are the same points; a bisector on it is refused by the
    readers that make it, :mod:`fuzzydsl.interop.fis`)."""
    if grid_kind == "trapezoid":
        if kind == "centroid":
            return trapezoid_centroid
        if kind == "bisector":
            raise ValueError("the bisector has no trapezoid-grid form")
    return INTEGRAL[kind]


INTEGRAL = {
    "centroid": centroid,
    "bisector": bisector,
    "smallest_of_maximum": smallest_of_maximum,
    "largest_of_maximum": largest_of_maximum,
    "mean_of_maximum": mean_of_maximum,
}


def _sequential_sum(a: Array) -> Array:
    # fuzzylite adds term by term in order; cumsum is sequential (np.sum may pair up)
    if a.shape[1] == 0:
        return np.zeros(a.shape[0])
    return np.cumsum(a, axis=1)[:, -1]


def _weighted_parts(w: Any, z: Any, present: Any) -> tuple[Array, Array, Array]:
    """``sum w z`` and ``sum w`` over the activated terms of each row, and which rows have none."""
    w = np.atleast_2d(np.asarray(w, dtype=float))
    z = np.atleast_2d(np.asarray(z, dtype=float))
    if present is None:
        present = np.ones(w.shape, dtype=bool)
    present = np.broadcast_to(present, w.shape)
    num = _sequential_sum(np.where(present, w * z, 0.0))
    den = _sequential_sum(np.where(present, w, 0.0))
    return num, den, ~present.any(axis=1)


@quiet
def weighted_average(w: Any, z: Any, present: Any = None) -> Array:
    r"""Weighted average :math:`\sum_t w_t z_t / \sum_t w_t` over the activated terms ``t``.

    ``w``, ``z``: ``(N, T)`` grouped activation degrees and term values (``z_t = \mu_t(w_t)``
    for Takagi–Sugeno, the inverse for Tsukamoto). ``present``: ``(N, T)`` which terms were
    activated (absent ones are left out, not counted as zero); NaN where none is.
    """
    num, den, none = _weighted_parts(w, z, present)
    return np.where(none, np.nan, num / den)


@quiet
def weighted_sum(w: Any, z: Any, present: Any = None) -> Array:
    r"""Weighted sum :math:`\sum_t w_t z_t`, computed as fuzzylite does,
    :math:`(\sum w_t z_t / \sum w_t) \cdot \sum w_t`, so that all-zero weights give NaN."""
    num, den, none = _weighted_parts(w, z, present)
    return np.where(none, np.nan, (num / den) * den)


WEIGHTED = {"weighted_average": weighted_average, "weighted_sum": weighted_sum}
