"""Building frozen dataclasses from YAML data, with errors that name the file, line and key.

A schema is an ordinary frozen dataclass whose fields are ``float``, ``int``, ``bool``, ``str``,
``tuple[float, ...]``/``tuple[float, float, float]``, another schema dataclass or
``tuple[Schema, ...]``. Field ``metadata`` may hold numeric constraints (``gt``, ``ge``, ``le``,
``lt``) and ``length`` for tuples; a field with a default is optional. A class may define
``_checks(self) -> list[tuple[str, str]]`` returning ``(field name, problem)`` pairs for
constraints that involve several fields (the name may be a tuple: a path below the object).

Positions come from the YAML node tree (``yaml.compose``), kept in a ``{path: Span}`` map where a
path is a tuple of keys and list indices; ``--set`` overrides put their own span in that map.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from pathlib import Path as FsPath
from typing import Any, TypeVar

import yaml

from fuzzydsl.errors import FzError, FzErrors, Span

Path = tuple[str | int, ...]
T = TypeVar("T")


def dotted(path: Path) -> str:
    """``("geometry", "sections", 0, "length_mm")`` -> ``"geometry.sections.0.length_mm"``."""
    return ".".join(str(p) for p in path) if path else "<root>"


def load_yaml_with_spans(text: str, filename: str) -> tuple[Any, dict[Path, Span]]:
    """Parse YAML text into plain data plus the span of every value (and ``path + ("<key>",)``
    for the key of a mapping entry). Duplicate keys are an error (PyYAML would keep the last)."""
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        data = loader.construct_document(node) if node is not None else None
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        span = Span(filename, mark.line + 1, mark.column + 1) if mark else Span(filename)
        raise FzError(f"invalid YAML: {err.problem or err.context}", span) from None
    except yaml.YAMLError as err:
        raise FzError(f"invalid YAML: {err}", Span(filename)) from None
    finally:
        loader.dispose()
    spans: dict[Path, Span] = {}
    if node is not None:
        _collect_spans(node, (), filename, spans)
    return data, spans


def read_robot_yaml(path: str | FsPath) -> tuple[Any, dict[Path, Span]]:
    """The data and value spans of a robot YAML file; a clear error if there is none."""
    filename = str(path)
    try:
        text = FsPath(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FzError(f"robot file not found: {filename}", Span(filename)) from None
    return load_yaml_with_spans(text, filename)


def _span(node: yaml.Node, filename: str) -> Span:
    return Span(filename, node.start_mark.line + 1, node.start_mark.column + 1)


def _collect_spans(node: yaml.Node, path: Path, filename: str, spans: dict[Path, Span]) -> None:
    spans[path] = _span(node, filename)
    if isinstance(node, yaml.MappingNode):
        seen: set[str] = set()
        for key_node, value_node in node.value:
            key = str(key_node.value)
            if key in seen:
                raise FzError(
                    f"duplicate key '{dotted(path + (key,))}'", _span(key_node, filename)
                )
            seen.add(key)
            spans[path + (key, "<key>")] = _span(key_node, filename)
            _collect_spans(value_node, path + (key,), filename, spans)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _collect_spans(item, path + (i,), filename, spans)


def span_of(spans: Mapping[Path, Span], path: Path, source: str, key: bool = False) -> Span:
    """The span of ``path`` (its key if ``key``), else of the nearest enclosing value."""
    if key and path + ("<key>",) in spans:
        return spans[path + ("<key>",)]
    while path:
        if path in spans:
            return spans[path]
        path = path[:-1]
    return spans.get((), Span(source))


def _type_name(tp: Any) -> str:
    if tp is float:
        return "a number"
    if tp is int:
        return "an integer"
    if tp is bool:
        return "true or false"
    if tp is str:
        return "a string"
    if dataclasses.is_dataclass(tp):
        return "a mapping"
    return "a list"


def _describe(value: Any) -> str:
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, str):
        return f"the string {value!r}"
    return f"{type(value).__name__} {value!r}"


class _Builder:
    def __init__(self, spans: Mapping[Path, Span], source: str) -> None:
        self.spans = spans
        self.source = source
        self.errors: list[FzError] = []

    def fail(self, path: Path, message: str, key: bool = False, hint: str | None = None) -> None:
        where = span_of(self.spans, path, self.source, key=key)
        self.errors.append(FzError(message, where, hint))

    def build(self, cls: type[T], raw: Any, path: Path) -> T | None:
        if not isinstance(raw, dict):
            self.fail(path, f"'{dotted(path)}' must be a mapping, got {_describe(raw)}")
            return None
        hints = typing.get_type_hints(cls)
        fields = [f for f in dataclasses.fields(cls) if f.init and not f.metadata.get("internal")]
        names = {f.name for f in fields}
        for key in raw:
            if key not in names:
                close = [n for n in names if _similar(str(key), n)]
                hint = f"did you mean '{close[0]}'?" if close else (
                    "allowed keys: " + ", ".join(sorted(names)))
                self.fail(path + (str(key),), f"unknown key '{dotted(path + (str(key),))}'",
                          key=True, hint=hint)
        values: dict[str, Any] = {}
        ok = True
        for f in fields:
            sub = path + (f.name,)
            if f.name not in raw:
                if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                    self.fail(path, f"missing key '{dotted(sub)}'"
                              + (f" ({f.metadata['doc']})" if "doc" in f.metadata else ""))
                    ok = False
                continue
            value = self.convert(hints[f.name], raw[f.name], sub, f.metadata)
            if value is _BAD:
                ok = False
            else:
                values[f.name] = value
        if not ok:
            return None
        obj = cls(**values)
        checks = getattr(obj, "_checks", None)
        if checks is not None:
            for name, problem in checks():  # a field name, or a path below this object
                sub = path + (tuple(name) if isinstance(name, tuple) else (name,))
                self.fail(sub, f"'{dotted(sub)}' {problem}")
        return obj

    def convert(self, tp: Any, value: Any, path: Path, meta: Mapping[str, Any]) -> Any:
        origin = typing.get_origin(tp)
        if dataclasses.is_dataclass(tp):
            built = self.build(tp, value, path)
            return _BAD if built is None else built
        if origin is tuple:
            return self.convert_tuple(tp, value, path, meta)
        if origin in (typing.Union, types.UnionType):
            # only ``X | None`` (an optional section): null or an X
            args = [a for a in typing.get_args(tp) if a is not type(None)]
            if len(args) != 1:
                raise TypeError(f"unsupported schema type {tp}")
            return None if value is None else self.convert(args[0], value, path, meta)
        if tp is float:
            ok = isinstance(value, int | float) and not isinstance(value, bool)
            value = float(value) if ok else value
        elif tp is int:
            ok = isinstance(value, int) and not isinstance(value, bool)
        elif tp is bool or tp is str:
            ok = isinstance(value, tp)
        else:
            raise TypeError(f"unsupported schema type {tp}")
        if not ok:
            self.fail(path, f"'{dotted(path)}' must be {_type_name(tp)}, got {_describe(value)}")
            return _BAD
        if tp is float and not math.isfinite(value):  # .inf / .nan: no physical parameter
            self.fail(path, f"'{dotted(path)}' must be a finite number, got {value}")
            return _BAD
        if tp in (float, int) and not self.check_range(value, path, meta):
            return _BAD
        return value

    def convert_tuple(self, tp: Any, value: Any, path: Path, meta: Mapping[str, Any]) -> Any:
        args = typing.get_args(tp)
        if not isinstance(value, list):
            self.fail(path, f"'{dotted(path)}' must be a list, got {_describe(value)}")
            return _BAD
        if len(args) == 2 and args[1] is Ellipsis:
            item_types = [args[0]] * len(value)
            want = meta.get("length")
        else:
            item_types = list(args)
            want = len(args)
        if want is not None and len(value) != want:
            self.fail(path, f"'{dotted(path)}' must have {want} items, got {len(value)}")
            return _BAD
        item_meta = {k: v for k, v in meta.items() if k != "length"}
        items = [self.convert(t, v, path + (i,), item_meta)
                 for i, (t, v) in enumerate(zip(item_types, value, strict=True))]
        return _BAD if any(i is _BAD for i in items) else tuple(items)

    def check_range(self, value: float, path: Path, meta: Mapping[str, Any]) -> bool:
        tests = (("gt", lambda v, b: v > b, "greater than"),
                 ("ge", lambda v, b: v >= b, "at least"),
                 ("lt", lambda v, b: v < b, "less than"),
                 ("le", lambda v, b: v <= b, "at most"))
        for key, test, words in tests:
            if key in meta and not test(value, meta[key]):
                what = "negative" if key == "ge" and meta[key] == 0 and value < 0 else None
                msg = (f"'{dotted(path)}' must not be negative, got {value:g}" if what
                       else f"'{dotted(path)}' must be {words} {meta[key]:g}, got {value:g}")
                self.fail(path, msg)
                return False
        return True


_BAD = object()


def _similar(a: str, b: str) -> bool:
    """Cheap typo detector: same letters up to one edit, or one is a prefix of the other."""
    if a.startswith(b) or b.startswith(a):
        return True
    if abs(len(a) - len(b)) > 1:
        return False
    from difflib import SequenceMatcher

    return SequenceMatcher(None, a, b).ratio() > 0.85


def build(cls: type[T], raw: Any, spans: Mapping[Path, Span], source: str) -> T:
    """Build ``cls`` from ``raw``; all problems are raised together as one ``FzErrors``."""
    builder = _Builder(spans, source)
    obj = builder.build(cls, raw, ())
    if builder.errors:
        if len(builder.errors) == 1:
            raise builder.errors[0]
        raise FzErrors(builder.errors)
    assert obj is not None
    return obj
