"""Syntax errors inside ``table { ... }``, worded for tables (rows, cells, ``with``).

The grammar reads tables like everything else; only the message differs, since a reader of a
table thinks in cells and rows, not in terminals. Anything else falls through to
:mod:`fuzzydsl.lang.syntax_errors`.
"""

from __future__ import annotations

import re

from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from fuzzydsl.errors import FzError, Span
from fuzzydsl.lang.syntax_errors import source_context
from fuzzydsl.lang.tables import CELL_HINT

_TABLE_OPEN = re.compile(r"(?<![A-Za-z0-9_])table\s*\{")
_LAST_WORD = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)\s*$")


def _code(text: str, start: int, end: int) -> str:
    """``text[start:end]`` with comments blanked out."""
    return re.sub(r"#[^\n]*", lambda m: " " * len(m.group()), text[start:end])


def _in_table(text: str, pos: int) -> bool:
    code = _code(text, 0, pos)
    opened = None
    for m in _TABLE_OPEN.finditer(code):
        opened = m.end()
    return opened is not None and "}" not in code[opened:]


def _position(text: str, pos: int) -> tuple[int, int]:
    line = text.count("\n", 0, pos) + 1
    return line, pos - (text.rfind("\n", 0, pos) + 1) + 1


def table_syntax_error(err: UnexpectedInput, text: str, filename: str) -> FzError | None:
    """The error for ``err`` if it lies inside a rule table, else None."""
    if isinstance(err, UnexpectedToken):
        if err.token.type == "$END":
            return None
        pos = err.token.start_pos
    elif isinstance(err, UnexpectedCharacters):
        pos = err.pos_in_stream
    else:  # pragma: no cover - Lark's LALR raises only the two above
        return None
    if pos is None or not _in_table(text, pos):
        return None
    line_start = text.rfind("\n", 0, pos) + 1
    before = _code(text, line_start, pos)
    word = _LAST_WORD.search(before)
    hint: str | None = None
    if word is not None and word.group(1) == "with":
        message = "expected a number after 'with'"
        at_end = text[pos] in "\n}#" if pos < len(text) else True
        if at_end:
            pos = line_start + word.start(1)
    elif isinstance(err, UnexpectedToken) and err.token.type in ("WEIGHT", "NUMBER", "NAN",
                                                                  "INF"):
        message = f"unexpected {str(err.token)!r} in a table cell"
        hint = CELL_HINT
    elif isinstance(err, UnexpectedCharacters):
        char = text[pos]
        if char.isdigit() or char in ".+-":
            found = re.match(r"[+-]?[0-9.][A-Za-z0-9_.]*", text[pos:])
            message = f"unexpected {(found.group() if found else char)!r} in a table cell"
            hint = CELL_HINT
        elif char == '"':
            return None
        else:
            message = f"unexpected {char!r} in a rule table"
            hint = "cells are separated by '|', inputs from outputs by '=>'"
    else:
        return None
    line, column = _position(text, pos)
    return FzError(message, Span(filename, line, column), hint, source_context(text, line, column))
