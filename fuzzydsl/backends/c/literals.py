"""Exact C literals and math-function names for the two real types of the C backend.

``double``: ``repr`` of a Python float is the shortest string that reads back as the same
double, so the literal is exact. ``float``: the value is first rounded to binary32 and printed
with the shortest string that reads back as that binary32 (plus the ``f`` suffix), so float
code never holds a double constant (``-Wdouble-promotion`` clean) and never a constant out of
float's range (those become ``INFINITY`` or ``0``, as the rounding would).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fuzzydsl.errors import FzError

REALS: tuple[str, ...] = ("double", "float")

# libm functions the generated code may call (double name; float adds ``f``).
MATH_FUNCTIONS: tuple[str, ...] = (
    "fabs", "acos", "asin", "atan", "ceil", "cos", "cosh", "exp", "floor", "log", "log10",
    "round", "sin", "sinh", "sqrt", "tan", "tanh", "log1p", "expm1", "acosh", "asinh", "atanh",
    "atan2", "fmod", "pow", "hypot", "nearbyint", "frexp", "ldexp",
)


@dataclass(frozen=True)
class Real:
    """How to spell numbers and math calls for one C real type (``double`` or ``float``)."""

    ctype: str
    typedef: str  # the header's typedef name, e.g. ``tipper_real``

    def __post_init__(self) -> None:
        if self.ctype not in REALS:
            raise FzError(f"unknown C real type {self.ctype!r}", hint="use double or float")

    @property
    def is_float(self) -> bool:
        return self.ctype == "float"

    def fn(self, name: str) -> str:
        """The libm function for this type: ``exp`` or ``expf``."""
        if name not in MATH_FUNCTIONS:
            raise ValueError(f"not a supported math function: {name}")
        return name + "f" if self.is_float else name

    def lit(self, value: float) -> str:
        """An exact literal for ``value``; negative values and specials are parenthesised."""
        x = float(value)
        if self.is_float:
            x = float(np.float32(x))
        if math.isnan(x):
            return f"(({self.typedef})NAN)"
        if math.isinf(x):
            return f"(({self.typedef})INFINITY)" if x > 0 else f"(-({self.typedef})INFINITY)"
        text = str(np.float32(x)) if self.is_float else repr(x)
        if not any(c in text for c in ".en"):
            text += ".0"
        if self.is_float:
            text += "f"
        return f"({text})" if text.startswith("-") else text

    def int_to_real(self, expr: str) -> str:
        """An explicit conversion of an integer expression (``-Wconversion`` clean)."""
        return f"(({self.typedef})({expr}))"
