"""The NumPy backend: :class:`NumpyEvaluator` (vectorised over rows, cheap per call)."""

from __future__ import annotations

from fuzzydsl.backends.numpy.evaluator import NumpyEvaluator
from fuzzydsl.ir import nodes as ir

__all__ = ["NumpyEvaluator", "compile"]


def compile(system: ir.System, sparse: bool | None = None) -> NumpyEvaluator:  # noqa: A001
    """Compile ``system`` into a :class:`NumpyEvaluator` (``sparse``: see there)."""
    return NumpyEvaluator(system, sparse=sparse)
