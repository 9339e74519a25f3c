"""fuzzydsl: a declarative fuzzy-rule language and its compiler.

The pipeline is text -> IR -> backend:

* :func:`parse` / :func:`load` read ``.fz`` (and ``.fll``, ``.fis``, ``.fcl``, ``.json``) into the
  IR (:mod:`fuzzydsl.ir`);
* :func:`compile` turns the IR into an evaluator (``target="numpy"`` or ``target="c"``);
* :func:`to_text` prints the IR back as canonical ``.fz``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from fuzzydsl.errors import FzError, Span

if TYPE_CHECKING:
    from fuzzydsl.ir import System

__version__ = "0.1.0"
__all__ = ["FzError", "Span", "parse", "load", "save", "compile", "to_text", "__version__"]


def parse(text: str, filename: str = "<string>") -> System:
    """Parse ``.fz`` text into a validated :class:`fuzzydsl.ir.System`."""
    from fuzzydsl.lang.parser import parse as _parse

    return _parse(text, filename)


def to_text(system: System) -> str:
    """Print a system as canonical ``.fz`` text (``parse(to_text(s)) == s``)."""
    from fuzzydsl.lang.printer import to_text as _to_text

    return _to_text(system)


def load(path: str, resolution: int | str | None = None, grid: str | None = None,
         dialect: str | None = None) -> System:
    """Read a system from a file, by extension: ``.fz``, ``.fll``, ``.fis``, ``.fcl``, ``.json``.

    ``resolution``/``grid`` override the integration of formats that do not carry it;
    ``resolution="exact"`` integrates in closed form (``defuzzify centroid exact``).
    ``dialect`` (``.fis`` only): ``"matlab"`` (the default), ``"octave"`` (Octave's
    fuzzy-logic-toolkit) or ``"fuzzylite"`` semantics.
    """
    from fuzzydsl.interop import load as _load

    return _load(path, resolution=resolution, grid=grid, dialect=dialect)


def save(system: System, path: str) -> None:
    """Write a system to a file in the format given by its extension."""
    from fuzzydsl.interop import save as _save

    _save(system, path)


def compile(system: System, target: str = "numpy", **options: Any) -> Any:  # noqa: A001
    """Compile a system into an evaluator with ``input_names``, ``output_names``, ``evaluate(X)``.

    ``target``: ``"numpy"`` (vectorised NumPy) or ``"c"`` (generated C99, built and loaded).
    """
    from fuzzydsl.backends import compile as _compile

    return _compile(system, target=target, **options)
