"""Read and write systems in every supported format, chosen by file extension.

The registry :data:`FORMATS` maps an extension to a :class:`Format`: the dotted paths of a
reader ``f(text, filename) -> System`` (which validates what it returns) and of a writer
``f(system) -> str``. Modules are imported only when used. Adding a format is one entry.

``load(path, resolution=N, grid=G)`` overrides the integration of every integral defuzzifier
after reading (for ``.fis``/``.fcl``, which do not carry it; it applies to any format).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from fuzzydsl.errors import FzError, Span
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import GRIDS, INTEGRAL_DEFUZZIFIERS

__all__ = ["FORMATS", "Format", "load", "save", "loads", "dumps", "format_for", "with_integration",
           "validated"]


@dataclass(frozen=True)
class Format:
    """A file format: a human name and ``"module:function"`` paths of its reader and writer."""

    name: str
    reader: str | None
    writer: str | None


FORMATS: dict[str, Format] = {
    ".fz": Format("fuzzydsl", "fuzzydsl.lang.parser:parse", "fuzzydsl.lang.printer:to_text"),
    ".json": Format("fuzzydsl IR JSON", "fuzzydsl.interop:_read_json",
                    "fuzzydsl.ir.serialize:dumps"),
    ".fll": Format("FuzzyLite Language", "fuzzydsl.interop.fll:loads",
                   "fuzzydsl.interop.fll:dumps"),
    ".fis": Format("MATLAB FIS", "fuzzydsl.interop.fis:loads", "fuzzydsl.interop.fis:dumps"),
    ".fcl": Format("IEC 61131-7 FCL", "fuzzydsl.interop.fcl:loads",
                   "fuzzydsl.interop.fcl:dumps"),
}


def format_for(path: str | Path) -> tuple[str, Format]:
    """The extension and :class:`Format` of a path; unknown extensions raise FzError."""
    ext = Path(path).suffix.lower()
    fmt = FORMATS.get(ext)
    if fmt is None:
        shown = ext or "no extension"
        raise FzError(
            f"unknown file format ({shown})", Span(str(path)),
            hint="known extensions: " + ", ".join(FORMATS),
        )
    return ext, fmt


def _resolve(target: str | None, fmt: Format, ext: str, what: str) -> Callable[..., Any]:
    if target is None:
        raise FzError(f"{fmt.name} ({ext}) files cannot be {what}")
    module_name, func_name = target.split(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as err:
        if err.name != module_name:
            raise
        raise FzError(f"{fmt.name} ({ext}) support is not available ({module_name})") from None
    func = getattr(module, func_name, None)
    if func is None:
        raise FzError(f"{fmt.name} ({ext}) support is incomplete: no {target}")
    return func  # type: ignore[no-any-return]


def loads(text: str, ext: str, filename: str = "<string>") -> ir.System:
    """Read ``text`` in the format of extension ``ext`` (e.g. ``".fll"``)."""
    fmt = FORMATS.get(ext.lower())
    if fmt is None:
        raise FzError(f"unknown file format ({ext})", Span(filename),
                      hint="known extensions: " + ", ".join(FORMATS))
    return _resolve(fmt.reader, fmt, ext, "read")(text, filename)  # type: ignore[no-any-return]


def dumps(system: ir.System, ext: str) -> str:
    """The system as text in the format of extension ``ext``."""
    fmt = FORMATS.get(ext.lower())
    if fmt is None:
        raise FzError(
            f"unknown file format ({ext})", hint="known extensions: " + ", ".join(FORMATS)
        )
    return _resolve(fmt.writer, fmt, ext, "written")(system)  # type: ignore[no-any-return]


def load(path: str | Path, resolution: int | str | None = None, grid: str | None = None,
         dialect: str | None = None) -> ir.System:
    """Read a system from ``path`` (format by extension), then apply the integration override.

    ``resolution`` (>= 1) and ``grid`` (``midpoint``, ``linspace``, ``trapezoid``), when given,
    replace those of every integral defuzzifier (centroid, bisector, smallest/largest/mean of
    maximum); ``resolution="exact"`` integrates in closed form instead
    (:mod:`fuzzydsl.semantics.exact`). ``dialect`` chooses whose semantics a ``.fis`` file is
    read with (:data:`fuzzydsl.interop.fis.DIALECTS`: matlab, octave, fuzzylite); other formats
    have one.
    """
    ext, fmt = format_for(path)
    _check_integration(resolution, grid)
    if dialect is not None:
        from fuzzydsl.interop.fis import DIALECTS

        if dialect not in DIALECTS:
            raise FzError(f"unknown dialect '{dialect}'", hint="one of: " + ", ".join(DIALECTS))
        if ext != ".fis":
            raise FzError(f"a dialect applies to .fis files only, not {ext}", Span(str(path)))
    try:
        text = Path(path).read_text(encoding="utf-8-sig")  # tolerate a byte-order mark
    except OSError as err:
        raise FzError(f"cannot read file: {err.strerror or err}", Span(str(path))) from None
    except UnicodeDecodeError as err:
        raise FzError(f"file is not UTF-8 text ({err.reason})", Span(str(path))) from None
    reader = _resolve(fmt.reader, fmt, ext, "read")
    extra = {"dialect": dialect} if dialect is not None else {}
    system: ir.System = reader(text, str(path), **extra)
    return with_integration(system, resolution, grid)


def save(system: ir.System, path: str | Path) -> None:
    """Write ``system`` to ``path`` in the format given by its extension."""
    ext, fmt = format_for(path)
    text = _resolve(fmt.writer, fmt, ext, "written")(system)
    try:
        Path(path).write_text(text, encoding="utf-8")
    except OSError as err:
        raise FzError(f"cannot write file: {err.strerror or err}", Span(str(path))) from None


def _check_integration(resolution: int | str | None, grid: str | None) -> None:
    if resolution == "exact":
        return
    if resolution is not None and (isinstance(resolution, bool) or not isinstance(resolution, int)
                                   or resolution < 1):
        raise FzError(f"resolution must be a positive integer, got {resolution!r}")
    if grid is not None and grid not in GRIDS:
        raise FzError(f"unknown grid '{grid}'", hint="one of: " + ", ".join(GRIDS))


def with_integration(
    system: ir.System, resolution: int | str | None = None, grid: str | None = None
) -> ir.System:
    """The system with ``resolution``/``grid`` (where not None) set on every integral
    defuzzifier; other defuzzifiers are left alone."""
    _check_integration(resolution, grid)
    if resolution == "exact":  # closed form: no resolution, the "exact" grid
        resolution, grid = None, "exact"
    if resolution is None and grid is None:
        return system
    outputs = []
    for v in system.outputs:
        d = v.defuzzifier
        if d is not None and d.kind in INTEGRAL_DEFUZZIFIERS:
            d = replace(
                d,
                resolution=(None if grid == "exact" else
                            d.resolution if resolution is None else resolution),
                grid=d.grid if grid is None else grid,
            )
            v = replace(v, defuzzifier=d)
        outputs.append(v)
    return replace(system, outputs=tuple(outputs))


def _read_json(text: str, filename: str) -> ir.System:
    """Read IR JSON and validate it (JSON may be written by hand or by other tools)."""
    from fuzzydsl.ir.serialize import loads as json_loads

    return validated(json_loads(text, filename))


def validated(system: ir.System) -> ir.System:
    """Run the semantic validator (:mod:`fuzzydsl.passes.validate`) when it is installed; it
    raises FzError on problems. Readers call this before returning."""
    try:
        from fuzzydsl.passes.validate import validate
    except ModuleNotFoundError as err:
        if err.name != "fuzzydsl.passes.validate":
            raise
        return system
    validate(system)
    return system
