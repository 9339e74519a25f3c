r"""Hedges: functions applied to a membership degree (fuzzylite 8).

Hedges in a proposition are written outermost first (``not very small`` is
``not(very(small(x))))``); :func:`apply_hedges` applies them innermost first. ``any`` ignores its
argument and gives 1; a proposition whose last hedge is ``any`` has no term. ``pow_K``/``root_K``
are powers (:func:`power`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from fuzzydsl.ir.names import power_hedge
from fuzzydsl.semantics._quiet import quiet

Array = np.ndarray


@quiet
def not_(y: Any) -> Array:
    r""":math:`h(y) = 1 - y`."""
    return 1 - np.asarray(y, dtype=float)


@quiet
def very(y: Any) -> Array:
    r""":math:`h(y) = y^2`."""
    return np.asarray(y, dtype=float) ** 2


@quiet
def somewhat(y: Any) -> Array:
    r""":math:`h(y) = \sqrt{y}`."""
    return np.sqrt(np.asarray(y, dtype=float))


@quiet
def extremely(y: Any) -> Array:
    r""":math:`h(y) = 2y^2` if :math:`y \le 0.5`, else :math:`1 - 2(1 - y)^2`."""
    y = np.asarray(y, dtype=float)
    return np.where(y <= 0.5, 2 * y**2, 1 - 2 * (1 - y) ** 2)


@quiet
def seldom(y: Any) -> Array:
    r""":math:`h(y) = \sqrt{y/2}` if :math:`y \le 0.5`, else :math:`1 - \sqrt{(1 - y)/2}`."""
    y = np.asarray(y, dtype=float)
    return np.where(y <= 0.5, np.sqrt(0.5 * y), 1 - np.sqrt(0.5 * (1 - y)))


@quiet
def any_(y: Any) -> Array:
    r""":math:`h(y) = 1` (whatever ``y``, NaN included)."""
    return np.full_like(np.asarray(y, dtype=float), 1.0)


def power(exponent: float) -> Callable[[Any], Array]:
    r"""The power hedge :math:`h(y) = y^k` (``pow_K``; ``root_K`` is :math:`k = 1/K`), as Octave's
    fuzzy-logic-toolkit applies rule codes (``2.3``: term 2 to the power 3)."""

    @quiet
    def hedge(y: Any) -> Array:
        return np.asarray(y, dtype=float) ** exponent

    return hedge


class _Hedges(dict):  # type: ignore[type-arg]
    """The named hedges, and power hedges made on first use from their name."""

    def __missing__(self, name: str) -> Callable[[Any], Array]:
        exponent = power_hedge(name)
        if exponent is None:
            raise KeyError(name)
        self[name] = fn = power(exponent)
        return fn


HEDGES: Mapping[str, Callable[[Any], Array]] = _Hedges({
    "not": not_,
    "very": very,
    "somewhat": somewhat,
    "extremely": extremely,
    "seldom": seldom,
    "any": any_,
})


def without_double_negations(hedges: Sequence[str]) -> tuple[str, ...]:
    """``hedges`` (outermost first) without adjacent pairs of ``not``: ``not(not(y))`` is ``y``
    in the reals (and for NaN and +-inf), but ``1 - (1 - y)`` keeps nothing of a small ``y``
    in the precision of ``1`` (0 in binary32 for y below 3e-8). The float C header evaluates
    this chain; the reference, NumPy and double C compute the hedges as written, whose
    rounding they share with fuzzylite (they differ from it below 1.1e-16, where double's
    ``1 - (1 - y)`` is 0: conditioning names such outputs)."""
    out: list[str] = []
    for name in reversed(hedges):  # innermost first
        if name == "not" and out[-1:] == ["not"]:
            out.pop()
        else:
            out.append(name)
    return tuple(reversed(out))


def apply_hedges(hedges: Sequence[str], y: Any) -> Array:
    """Apply ``hedges`` (listed outermost first) to ``y``: ``h1(h2(...hn(y)))``."""
    out = np.asarray(y, dtype=float)
    for name in reversed(hedges):
        out = HEDGES[name](out)
    return out
