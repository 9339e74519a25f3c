"""The line-level syntax of ``.fis`` files, for :mod:`fuzzydsl.interop.fis`: sections,
``key=value`` lines with their places, quoted names, numbers and ranges."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from fuzzydsl.errors import FzError, Span
from fuzzydsl.interop.fll_parse import parse_number
from fuzzydsl.ir.names import is_identifier

__all__ = ["Line", "Section", "split_sections", "unquote", "system_values", "detect_dialect",
           "identifier", "number", "integer", "value_range", "SYSTEM_KEYS"]

SYSTEM_KEYS = ("Name", "Type", "Version", "NumInputs", "NumOutputs", "NumRules", "AndMethod",
               "OrMethod", "ImpMethod", "AggMethod", "DefuzzMethod",
               "DisableStructuralChecks")  # newer MATLAB writes it; it changes no result
_SECTION = re.compile(r"\[(System|Input(\d+)|Output(\d+)|Rules)\]\Z")
_BLOCK_COMMENT = re.compile(r"#\s*RuleBlock\b\s*(?P<name>.*)\Z")


@dataclass
class Line:
    """One ``key=value`` line of a section."""

    key: str
    value: str
    file: str
    line: int
    value_col: int

    def span(self, column: int | None = None) -> Span:
        return Span(self.file, self.line, self.value_col if column is None else column)


@dataclass
class Section:
    kind: str  # System, Input, Output, Rules
    index: int
    head: Span
    lines: list[Line] = field(default_factory=list)



# ---------------------------------------------------------------- lines and sections


def split_sections(text: str, filename: str) -> tuple[list[Section], bool]:
    sections: list[Section] = []
    mentions_fuzzylite = False
    for number, raw in enumerate(text.splitlines(), start=1):
        stripped = raw.strip()
        col = len(raw) - len(raw.lstrip()) + 1
        if not stripped:
            continue
        if stripped[0] in "%#" or stripped.startswith("//"):
            low = stripped.lower()
            # fuzzylite's exporter header, or ours for that dialect
            if "generated with fuzzylite" in low or "fuzzylite dialect" in low:
                mentions_fuzzylite = True
            m = _BLOCK_COMMENT.match(stripped)
            if m and sections and sections[-1].kind == "Rules":
                sections[-1].lines.append(Line("#block", m.group("name").strip(), filename,
                                                number, col))
            continue
        m = _SECTION.match(stripped)
        if m:
            kind = re.sub(r"\d+", "", m.group(1))
            index = int(m.group(2) or m.group(3) or 0)
            sections.append(Section(kind, index, Span(filename, number, col)))
            continue
        if stripped.startswith("["):
            raise FzError(f"unknown section {stripped}", Span(filename, number, col),
                          hint="sections: [System], [InputN], [OutputN], [Rules]")
        if not sections:
            raise FzError("line outside any section", Span(filename, number, col),
                          hint="a .fis file starts with [System]")
        if sections[-1].kind == "Rules":
            sections[-1].lines.append(Line("", stripped, filename, number, col))
            continue
        key, eq, value = stripped.partition("=")
        if not eq:
            raise FzError(f"expected 'key=value', found '{stripped}'", Span(filename, number, col))
        value_col = col + len(key) + 1 + (len(value) - len(value.lstrip()))
        sections[-1].lines.append(Line(key.strip(), value.strip(), filename, number, value_col))
    return sections, mentions_fuzzylite


def unquote(line: Line) -> str:
    v = line.value
    if len(v) >= 2 and v[0] == "'" and v[-1] == "'":
        return v[1:-1]
    return v


def system_values(sec: Section) -> dict[str, Line]:
    values: dict[str, Line] = {}
    for line in sec.lines:
        if line.key not in SYSTEM_KEYS:
            raise FzError(f"unknown [System] key '{line.key}'", line.span(),
                          hint="known keys: " + ", ".join(SYSTEM_KEYS))
        if line.key in values:
            raise FzError(f"'{line.key}' given twice in [System]", line.span())
        values[line.key] = line
    return values


def detect_dialect(sysd: dict[str, Line], mentions_fuzzylite: bool) -> str:
    if mentions_fuzzylite:
        return "fuzzylite"
    if "Version" in sysd:
        v = parse_number(unquote(sysd["Version"]))
        if v is None:
            raise FzError(f"'Version' is not a number: {sysd['Version'].value}",
                          sysd["Version"].span())
        if v >= 4.0:  # MATLAB writes 2.0 or 3.0, Octave 1.0/2.0; fuzzylite its own (4..8)
            return "fuzzylite"
    return "matlab"


def identifier(raw: str, span: Span, what: str) -> str:
    """``raw`` as an IR identifier: other characters become ``_`` (as fuzzylite's validName)."""
    name = re.sub(r"[^A-Za-z0-9_]", "_", raw.strip())
    if name and name[0].isdigit():
        name = "_" + name
    if not is_identifier(name):
        raise FzError(f"{what} name '{raw}' cannot be made an identifier", span)
    return name


def number(text: str, span: Span, what: str) -> float:
    value = parse_number(text.strip())
    if value is None:
        raise FzError(f"{what}: '{text.strip()}' is not a number", span)
    return value


def integer(line: Line) -> int:
    value = number(unquote(line), line.span(), line.key)
    if not value.is_integer() or value < 0:
        raise FzError(f"'{line.key}' must be a non-negative integer, got {line.value}",
                      line.span())
    return int(value)


def value_range(line: Line) -> tuple[float, float]:
    v = line.value
    if not (v.startswith("[") and v.endswith("]")):
        raise FzError(f"expected 'Range=[min max]', found '{v}'", line.span())
    parts = v[1:-1].replace(",", " ").split()
    if len(parts) != 2:
        raise FzError(f"a range has two numbers, found '{v}'", line.span())
    lo, hi = (number(p, line.span(), "range") for p in parts)
    if not lo <= hi:
        raise FzError(f"range minimum {lo} is above its maximum {hi}", line.span())
    return lo, hi


