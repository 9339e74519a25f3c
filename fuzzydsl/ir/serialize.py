"""IR <-> JSON. Every node becomes an object tagged with ``"node"``; special floats are tagged.

No numpy, no backend: the JSON is the stable contract between tools.
"""

from __future__ import annotations

import json
import math
from dataclasses import fields
from typing import Any

from fuzzydsl.errors import FzError, Span
from fuzzydsl.ir import nodes
from fuzzydsl.ir.table_rows import TableRows

FORMAT_VERSION = 1
_TYPES: dict[str, type] = {t.__name__: t for t in nodes.NODE_TYPES}


def to_data(node: Any) -> Any:
    """A JSON-ready structure for an IR node (spans kept, under ``"span"``)."""
    if isinstance(node, bool) or node is None or isinstance(node, (int, str)):
        return node
    if isinstance(node, float):
        if math.isnan(node):
            return {"float": "nan"}
        if math.isinf(node):
            return {"float": "inf" if node > 0 else "-inf"}
        return node
    if isinstance(node, (tuple, TableRows)):  # a table's rows as the list of its rows
        return [to_data(x) for x in node]
    if type(node).__name__ in _TYPES:
        out: dict[str, Any] = {"node": type(node).__name__}
        for f in fields(node):
            value = getattr(node, f.name)
            if f.name == "span" and value is None:
                continue
            out[f.name] = to_data(value)
        return out
    raise TypeError(f"not an IR value: {node!r}")


def from_data(data: Any, where: str = "<json>") -> Any:
    """Rebuild IR nodes from :func:`to_data` output; malformed data raises :class:`FzError`."""
    if isinstance(data, list):
        return tuple(from_data(x, where) for x in data)
    if isinstance(data, dict):
        if "float" in data and len(data) == 1:
            try:
                return float(data["float"])
            except (TypeError, ValueError):
                raise FzError(f"bad float value {data['float']!r}", Span(where)) from None
        kind = data.get("node")
        cls = _TYPES.get(kind) if isinstance(kind, str) else None
        if cls is None:
            raise FzError(f"unknown IR node type {kind!r}", Span(where))
        names = {f.name for f in fields(cls)}
        extra = set(data) - names - {"node"}
        if extra:
            raise FzError(f"{kind}: unknown field(s) {sorted(extra)}", Span(where))
        kwargs = {k: from_data(v, where) for k, v in data.items() if k != "node"}
        try:
            return cls(**kwargs)
        except (TypeError, ValueError) as err:
            raise FzError(f"{kind}: {err}", Span(where)) from None
    return data


def dumps(system: nodes.System, indent: int | None = 1) -> str:
    """The system as JSON text."""
    payload = {"fuzzydsl_ir": FORMAT_VERSION, "system": to_data(system)}
    return json.dumps(payload, indent=indent, allow_nan=False)


def loads(text: str, where: str = "<json>") -> nodes.System:
    """Parse JSON text produced by :func:`dumps`."""
    try:
        payload = json.loads(text)
    except json.JSONDecodeError as err:
        raise FzError(f"invalid JSON: {err.msg}", Span(where, err.lineno, err.colno)) from None
    if not isinstance(payload, dict) or payload.get("fuzzydsl_ir") != FORMAT_VERSION:
        raise FzError(
            f"not a fuzzydsl IR file (expected \"fuzzydsl_ir\": {FORMAT_VERSION})", Span(where)
        )
    system = from_data(payload.get("system"), where)
    if not isinstance(system, nodes.System):
        raise FzError("the \"system\" entry is not a System node", Span(where))
    return system
