"""The FuzzyLite Language (``.fll``): import into the IR (:func:`loads`) and export (:func:`dumps`).

FLL is line based: a section header (``Engine:``, ``InputVariable:``, ``OutputVariable:``,
``RuleBlock:``) followed by ``key: value`` lines; ``#`` starts a comment. fuzzylite class names
(``SShape``, ``AlgebraicProduct``, ``WeightedAverage``) map to the IR's canonical snake-case
names; ``none`` means "not set". Every IR node gets a ``FILE:LINE:COL`` span, and malformed
input raises :class:`~fuzzydsl.errors.FzError` at the offending word.

Import normalises two things fuzzylite leaves implicit: a ``Linear`` term with one coefficient
per input gets its constant ``0`` appended (the IR always stores the constant), and the grid
of integral defuzzifiers is set to ``midpoint`` (fuzzylite's rule). The resolution stays
``None`` when the file gives none (fuzzylite's default, 1000).

Duplicate term names within a variable (``juggler.fll`` has nine ``out1mf``) are legal in
fuzzylite, whose rules then mean the *last* term of that name; the IR needs unique names, so
the earlier duplicates, which no rule can reach, are renamed ``NAME_1``, ``NAME_2``, ...
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from typing import Any

from fuzzydsl.errors import FzError, Span, warn
from fuzzydsl.interop import validated
from fuzzydsl.interop.fll_parse import Token, parse_formula, parse_number, parse_rule
from fuzzydsl.interop.fll_writer import dumps, fll_class
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import (
    ACTIVATIONS,
    COMPARISONS,
    DEFUZZIFIERS,
    INTEGRAL_DEFUZZIFIERS,
    SNORMS,
    TERM_ARITY,
    TERM_KINDS,
    TNORMS,
    WEIGHTINGS,
    canonical,
    is_identifier,
)

__all__ = ["loads", "dumps", "FLL_GRID"]

FLL_GRID = "midpoint"  # fuzzylite integrates with the midpoint rule
_SECTIONS = ("Engine", "InputVariable", "OutputVariable", "RuleBlock")
_KEYS: dict[str, tuple[str, ...]] = {
    "Engine": ("description",),
    "InputVariable": ("description", "enabled", "range", "lock-range", "term"),
    "OutputVariable": (
        "description", "enabled", "range", "lock-range", "aggregation", "defuzzifier",
        "default", "lock-previous", "term",
    ),
    "RuleBlock": (
        "description", "enabled", "conjunction", "disjunction", "implication", "activation",
        "rule",
    ),
}
_REPEATABLE = ("term", "rule")


@dataclass
class _Line:
    """One ``key: value`` line with the positions of its key and value."""

    key: str
    value: str
    file: str
    line: int
    key_col: int
    value_col: int

    def span(self, column: int | None = None) -> Span:
        return Span(self.file, self.line, self.value_col if column is None else column)


@dataclass
class _Section:
    kind: str
    head: _Line
    lines: list[_Line] = field(default_factory=list)


def loads(text: str, filename: str = "<string>") -> ir.System:
    """Parse FLL text into a validated :class:`fuzzydsl.ir.System`."""
    sections = _sections(text.removeprefix("\ufeff"), filename)
    engine = [s for s in sections if s.kind == "Engine"]
    if len(engine) > 1:
        raise FzError("a file holds one 'Engine:'", Span(filename, engine[1].head.line, 1))
    name = engine[0].head.value if engine else ""
    if not name:
        stem = re.sub(r"\W", "_", filename.replace("\\", "/").rsplit("/", 1)[-1].split(".")[0])
        name = stem if is_identifier(stem) else "engine"
    elif not is_identifier(name):
        raise FzError(
            f"engine name '{name}' is not an identifier", engine[0].head.span(),
            hint="use letters, digits and '_' only, not starting with a digit",
        )
    description = _description(engine[0]) if engine else ""
    inputs = [_input(s) for s in sections if s.kind == "InputVariable"]
    outputs = [_output(s) for s in sections if s.kind == "OutputVariable"]
    blocks = tuple(_block(s) for s in sections if s.kind == "RuleBlock")
    n_inputs = len(inputs)
    inputs = [replace(v, terms=_fix_linear(v.terms, n_inputs)) for v in inputs]
    outputs = [replace(v, terms=_fix_linear(v.terms, n_inputs)) for v in outputs]
    span = engine[0].head.span() if engine else Span(filename, 1, 1)
    system = ir.System(
        name, tuple(inputs), tuple(outputs), blocks, None, description, span=span
    )
    return validated(system)


# ---------------------------------------------------------------- lines and sections


def _sections(text: str, filename: str) -> list[_Section]:
    sections: list[_Section] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        content = raw.split("#", 1)[0]
        stripped = content.strip()
        if not stripped:
            continue
        key_col = len(content) - len(content.lstrip()) + 1
        if ":" not in stripped:
            raise FzError(
                f"expected 'key: value', found '{stripped}'", Span(filename, number, key_col)
            )
        key_part, value_part = content.split(":", 1)
        key = key_part.strip()
        value = value_part.strip()
        value_col = len(key_part) + 2 + (len(value_part) - len(value_part.lstrip()))
        line = _Line(key, value, filename, number, key_col, value_col)
        if key in _SECTIONS:
            sections.append(_Section(key, line))
            continue
        if not sections:
            raise FzError(
                f"'{key}' outside of a section", Span(filename, number, key_col),
                hint="a file starts with 'Engine: NAME'",
            )
        section = sections[-1]
        if key not in _KEYS[section.kind]:
            raise FzError(
                f"'{key}' is not a valid key of '{section.kind}'",
                Span(filename, number, key_col),
                hint="valid keys: " + ", ".join(_KEYS[section.kind]),
            )
        if key not in _REPEATABLE and any(x.key == key for x in section.lines):
            raise FzError(f"duplicate '{key}' in '{section.kind}'", Span(filename, number, key_col))
        section.lines.append(line)
    return sections


def _get(section: _Section, key: str) -> _Line | None:
    for line in section.lines:
        if line.key == key:
            return line
    return None


def _words(line: _Line) -> list[Token]:
    return [Token(m.group(), line.value_col + m.start()) for m in re.finditer(r"\S+", line.value)]


def _name(section: _Section) -> str:
    name = section.head.value
    if not is_identifier(name):
        what = "missing" if not name else f"'{name}' is not an identifier"
        raise FzError(
            f"{section.kind} name {what}", section.head.span(),
            hint="names use letters, digits and '_' only, not starting with a digit",
        )
    return name


def _description(section: _Section) -> str:
    line = _get(section, "description")
    return line.value if line else ""


def _boolean(section: _Section, key: str, default: bool) -> bool:
    line = _get(section, key)
    if line is None:
        return default
    if line.value not in ("true", "false"):
        raise FzError(f"'{key}' expects 'true' or 'false', found '{line.value}'", line.span())
    return line.value == "true"


def _number(tok: Token, line: _Line, what: str) -> float:
    value = parse_number(tok.text)
    if value is None:
        raise FzError(f"{what}: '{tok.text}' is not a number", line.span(tok.column))
    return value


def _integer(tok: Token, line: _Line, what: str) -> int:
    if not re.fullmatch(r"[+-]?\d+", tok.text):
        raise FzError(f"{what}: '{tok.text}' is not an integer", line.span(tok.column))
    return int(tok.text)


def _range(section: _Section) -> tuple[float, float]:
    line = _get(section, "range")
    if line is None:
        return -math.inf, math.inf  # fuzzylite's default range
    words = _words(line)
    if len(words) != 2:
        raise FzError(f"'range' expects two numbers, found {len(words)}", line.span())
    return _number(words[0], line, "range"), _number(words[1], line, "range")


# ---------------------------------------------------------------- variables and terms


def _input(section: _Section) -> ir.InputVariable:
    lo, hi = _range(section)
    return ir.InputVariable(
        _name(section), lo, hi,
        terms=_terms(section),
        lock_range=_boolean(section, "lock-range", False),
        enabled=_boolean(section, "enabled", True),
        description=_description(section),
        span=section.head.span(),
    )


def _terms(section: _Section) -> tuple[ir.Term, ...]:
    """The section's terms, earlier duplicates of a name renamed (see the module docstring)."""
    lines = [x for x in section.lines if x.key == "term"]
    terms = [_term(x) for x in lines]
    taken = {t.name for t in terms}
    last = {t.name: i for i, t in enumerate(terms)}
    for i, t in enumerate(terms):
        if last[t.name] != i:
            k = 1
            while f"{t.name}_{k}" in taken:
                k += 1
            taken.add(f"{t.name}_{k}")
            terms[i] = replace(t, name=f"{t.name}_{k}")
            warn(f"term '{t.name}' is defined again later: this one is imported as "
                 f"'{t.name}_{k}' (fuzzylite's rules name the last)", lines[i].span())
    return tuple(terms)


def _output(section: _Section) -> ir.OutputVariable:
    lo, hi = _range(section)
    default = math.nan
    if (line := _get(section, "default")) is not None:
        words = _words(line)
        if len(words) != 1:
            raise FzError("'default' expects one number", line.span())
        default = _number(words[0], line, "default")
    aggregation = None
    if (line := _get(section, "aggregation")) is not None:
        aggregation = _norm(line, SNORMS, "s-norm")
    defuzzifier = None
    if (line := _get(section, "defuzzifier")) is not None:
        defuzzifier = _defuzzifier(line)
    return ir.OutputVariable(
        _name(section), lo, hi,
        terms=_terms(section),
        defuzzifier=defuzzifier,
        aggregation=aggregation,
        default=default,
        lock_previous=_boolean(section, "lock-previous", False),
        lock_range=_boolean(section, "lock-range", False),
        enabled=_boolean(section, "enabled", True),
        description=_description(section),
        span=section.head.span(),
    )


def _class_hint(choices: tuple[str, ...]) -> str:
    return "one of: " + ", ".join(fll_class(c) for c in choices)


def _term(line: _Line) -> ir.Term:
    words = _words(line)
    if len(words) < 2:
        raise FzError("expected 'term: NAME Kind parameters...'", line.span())
    name_tok, kind_tok, *params = words
    if not is_identifier(name_tok.text):
        raise FzError(f"term name '{name_tok.text}' is not an identifier",
                      line.span(name_tok.column))
    kind = canonical(kind_tok.text, TERM_KINDS)
    if kind is None:
        raise FzError(
            f"unknown term class '{kind_tok.text}'", line.span(kind_tok.column),
            hint=_class_hint(TERM_KINDS),
        )
    span = line.span(name_tok.column)
    if kind == "function":
        start = kind_tok.column + len(kind_tok.text) - line.value_col
        formula = line.value[start:]
        column = line.value_col + start
        expr = parse_formula(formula, line.file, line.line, column)
        return ir.Term(name_tok.text, kind, (), 1.0, expr, span)
    values = [_number(t, line, f"term '{name_tok.text}'") for t in params]
    height = 1.0
    arity = TERM_ARITY[kind]
    if kind == "discrete":
        if len(values) % 2 == 1:
            height = values.pop()
        if not values:
            raise FzError(
                f"Discrete term '{name_tok.text}' needs at least one 'x y' pair",
                line.span(kind_tok.column),
            )
    elif kind == "linear":
        pass  # coefficient count checked once the inputs are known (_fix_linear)
    else:
        assert arity is not None
        with_height = kind != "constant"
        if len(values) == arity + 1 and with_height:
            height = values.pop()
        elif len(values) != arity:
            extra = f" (or {arity + 1} with height)" if with_height else ""
            raise FzError(
                f"{fll_class(kind)} term '{name_tok.text}' takes {arity} parameter(s){extra}, "
                f"got {len(values)}",
                line.span(kind_tok.column),
            )
    return ir.Term(name_tok.text, kind, tuple(values), height, None, span)


def _fix_linear(terms: tuple[ir.Term, ...], n_inputs: int) -> tuple[ir.Term, ...]:
    out = []
    for t in terms:
        if t.kind == "linear":
            if len(t.params) == n_inputs:
                t = replace(t, params=(*t.params, 0.0))
            elif len(t.params) != n_inputs + 1:
                raise FzError(
                    f"Linear term '{t.name}' needs {n_inputs} coefficient(s), one per input "
                    f"variable, plus an optional constant; got {len(t.params)}",
                    t.span,
                )
        out.append(t)
    return tuple(out)


# ---------------------------------------------------------------- operators


def _norm(line: _Line, choices: tuple[str, ...], what: str) -> str | None:
    if line.value in ("", "none"):
        return None
    name = canonical(line.value, choices)
    if name is None:
        raise FzError(f"unknown {what} '{line.value}'", line.span(), hint=_class_hint(choices))
    return name


def _defuzzifier(line: _Line) -> ir.Defuzzifier | None:
    words = _words(line)
    if not words or words[0].text == "none":
        if len(words) > 1:
            raise FzError("unexpected parameters after 'none'", line.span(words[1].column))
        return None
    kind = canonical(words[0].text, DEFUZZIFIERS)
    if kind is None:
        raise FzError(
            f"unknown defuzzifier '{words[0].text}'", line.span(),
            hint=_class_hint(DEFUZZIFIERS),
        )
    if len(words) > 2:
        raise FzError(
            f"{words[0].text} takes at most one parameter, got {len(words) - 1}",
            line.span(words[2].column),
        )
    span = line.span()
    if kind in INTEGRAL_DEFUZZIFIERS:
        resolution = None
        if len(words) == 2:
            resolution = _integer(words[1], line, "defuzzifier resolution")
        return ir.Defuzzifier(kind, resolution, FLL_GRID, None, span)
    weighting = None
    if len(words) == 2:
        weighting = canonical(words[1].text, WEIGHTINGS)
        if weighting is None:
            raise FzError(
                f"unknown weighting '{words[1].text}'", line.span(words[1].column),
                hint=_class_hint(WEIGHTINGS),
            )
    return ir.Defuzzifier(kind, None, None, weighting, span)


def _activation(line: _Line) -> ir.Activation | None:
    words = _words(line)
    if not words or words[0].text == "none":
        return None
    kind = canonical(words[0].text, ACTIVATIONS)
    if kind is None:
        raise FzError(
            f"unknown activation '{words[0].text}'", line.span(),
            hint=_class_hint(ACTIVATIONS),
        )
    params = words[1:]
    expected = {"first": 2, "last": 2, "highest": 1, "lowest": 1, "threshold": 2}.get(kind, 0)
    if params and len(params) != expected:
        usage = {
            "first": "First RULES THRESHOLD", "last": "Last RULES THRESHOLD",
            "highest": "Highest RULES", "lowest": "Lowest RULES",
            "threshold": "Threshold COMPARATOR VALUE",
        }.get(kind, f"{fll_class(kind)} (no parameters)")
        raise FzError(
            f"{fll_class(kind)} takes {expected} parameter(s), got {len(params)}",
            line.span(params[0].column), hint=f"usage: {usage}",
        )
    span = line.span()
    if not params and kind == "threshold":  # fuzzylite's defaults, made explicit for the IR
        return ir.Activation(kind, (0.0,), ">", span)
    if not params:
        return ir.Activation(kind, (), None, span)
    if kind == "threshold":
        comparison = params[0].text
        if comparison not in COMPARISONS:
            raise FzError(
                f"unknown comparison '{comparison}'", line.span(params[0].column),
                hint="one of: " + " ".join(COMPARISONS),
            )
        return ir.Activation(kind, (_number(params[1], line, "threshold"),), comparison, span)
    values: list[float] = [float(_integer(params[0], line, "number of rules"))]
    if len(params) == 2:
        values.append(_number(params[1], line, "activation threshold"))
    return ir.Activation(kind, tuple(values), None, span)


def _block(section: _Section) -> ir.RuleBlock:
    name = section.head.value
    if name and not is_identifier(name):
        raise FzError(f"RuleBlock name '{name}' is not an identifier", section.head.span())
    ops: dict[str, Any] = {}
    for key, choices, what in (
        ("conjunction", TNORMS, "t-norm"),
        ("disjunction", SNORMS, "s-norm"),
        ("implication", TNORMS, "t-norm"),
    ):
        line = _get(section, key)
        ops[key] = _norm(line, choices, what) if line is not None else None
    line = _get(section, "activation")
    activation = _activation(line) if line is not None else None
    rules = tuple(
        parse_rule(x.value, x.file, x.line, x.value_col)
        for x in section.lines
        if x.key == "rule"
    )
    return ir.RuleBlock(
        name, rules, ops["conjunction"], ops["disjunction"], ops["implication"], activation,
        _boolean(section, "enabled", True), _description(section), section.head.span(),
    )
