"""Backends: turn a System into something that evaluates it.

``compile(system, target="numpy")`` gives a :class:`fuzzydsl.backends.numpy.NumpyEvaluator`;
``target="c"`` hands over to :mod:`fuzzydsl.backends.c` (imported only then). Both expose
``input_names``, ``output_names`` and ``evaluate(X)`` (``(N, n_inputs)`` -> ``(N, n_outputs)``).
"""

from __future__ import annotations

import importlib
from typing import Any

from fuzzydsl.errors import FzError
from fuzzydsl.gc_pause import gc_paused
from fuzzydsl.ir import nodes as ir

TARGETS: tuple[str, ...] = ("numpy", "c")


def compile(system: ir.System, target: str = "numpy", **options: Any) -> Any:  # noqa: A001
    """Compile ``system`` for ``target`` (``"numpy"`` or ``"c"``); ``options`` go to the target."""
    if target == "numpy":
        unknown = sorted(set(options) - {"sparse"})
        if unknown:
            raise FzError(f"the numpy target takes no options but 'sparse' (got "
                          f"{', '.join(unknown)})")
        from fuzzydsl.backends.numpy import compile as _numpy

        with gc_paused():  # a big rule base is many small objects that all live on
            return _numpy(system, **options)
    if target == "c":
        module = importlib.import_module("fuzzydsl.backends.c")
        return module.compile(system, **options)
    raise FzError(f"unknown target '{target}'", hint="targets: " + ", ".join(TARGETS))
