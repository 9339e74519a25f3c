"""The one Transformer that turns the Lark tree of a ``.fz`` file into the IR.

It only builds: aliases become canonical names (MATLAB term kinds are converted to fuzzylite's
kind and parameter order), spans are attached, and anything the IR cannot hold (a setting given
twice, a bad escape) is collected in :attr:`FzTransformer.problems` rather than raised, because
Lark wraps exceptions raised in callbacks. Meaning is checked later by
:func:`fuzzydsl.passes.validate.validate`.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace
from typing import Any

from lark import Token, Transformer_NonRecursive, v_args
from lark.tree import Meta

from fuzzydsl.errors import FzError, Span
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import (
    ACTIVATIONS,
    DEFUZZIFIER_ALIASES,
    DEFUZZIFIERS,
    GRIDS,
    MATLAB_TERMS,
    NORM_ALIASES,
    SNORMS,
    SYSTEM_KINDS,
    TERM_ALIASES,
    TERM_KINDS,
    TNORMS,
    WEIGHTINGS,
    canonical,
)
from fuzzydsl.lang import tables
from fuzzydsl.lang.literals import unquote

#: The keyword a setting is written with, where it differs from its IR name.
SETTING_KEYWORDS: dict[str, str] = {
    "aggregation": "aggregate", "defuzzifier": "defuzzify", "conjunction": "and",
    "disjunction": "or", "lint_epsilon": "lint epsilon", "args": "the interval or value",
}


@dataclass(frozen=True)
class _Setting:
    """One ``key value`` line inside a block, before it is placed on its node."""

    key: str
    value: Any
    span: Span


@dataclass(frozen=True)
class _Paren:
    """A parenthesised expression: kept until its parent is built, so ``-(2)`` stays a
    :class:`~fuzzydsl.ir.nodes.Unary` while ``-2`` folds to ``Num(-2)``."""

    expr: ir.Expr


@dataclass(frozen=True)
class _Uses:
    """``uses A, B``: the term sets a declaration takes its first terms from."""

    names: tuple[str, ...]
    span: Span


@dataclass(frozen=True)
class _Row:
    """One line of a table: its cell, bar and arrow tokens, and the ``with`` weight."""

    tokens: tuple[Token, ...]
    weight: _Setting | None
    span: Span


_GAP = " \t\f\r"  # the blanks a ROWS token may hold around its lines (as in fz.lark)


_Line = tuple[str, int, int]
"""One line of a ROWS token: its text, line and column."""


def _un(x: Any) -> Any:
    return x.expr if isinstance(x, _Paren) else x


def canonical_norm(name: str, choices: tuple[str, ...]) -> str | None:
    """``none`` -> None; a known norm (alias) -> its canonical name; else the name as written
    (validation reports it)."""
    if name.lower() == "none":
        return None
    return canonical(name, choices, NORM_ALIASES) or name


def canonical_term(name: str, params: tuple[float, ...]) -> tuple[str, tuple[float, ...]]:
    """The canonical kind and fuzzylite-ordered parameters of ``name(params)``.

    MATLAB names are converted with the permutation of :data:`MATLAB_TERMS` when the count
    matches; with a wrong count the kind is converted and the parameters kept as written, so
    validation reports the count against the canonical kind.
    """
    key = name.lower()
    if key in MATLAB_TERMS:
        kind, perm = MATLAB_TERMS[key]
        if len(params) == len(perm):
            params = tuple(params[i] for i in perm)
        return kind, params
    return canonical(name, TERM_KINDS, TERM_ALIASES) or name, params


@v_args(meta=True)
class FzTransformer(Transformer_NonRecursive):
    """Builds an :class:`fuzzydsl.ir.nodes.System` from the tree of ``fz.lark``."""

    def __init__(self, filename: str, text: str = "") -> None:
        super().__init__()
        self.filename = filename
        self.text = text  # the source, to locate what the tree does not (an empty table)
        self.problems: list[FzError] = []
        # (owner span, setting) -> source line, for what the IR does not locate (settings,
        # closing braces); used by `fuzzydsl fmt` to keep comments in place.
        self.anchors: dict[tuple[Span, str], Span] = {}
        self.uses_at: dict[int, Span] = {}  # id(first variable of a declaration) -> `uses`
    # ------------------------------------------------------------ helpers
    def _span(self, meta: Meta | Token) -> Span:
        line = getattr(meta, "line", None)
        column = getattr(meta, "column", None)
        if line is None or column is None:
            return Span(self.filename)
        return Span(self.filename, int(line), int(column))

    def _problem(self, message: str, where: Meta | Token | Span, hint: str | None = None) -> None:
        span = where if isinstance(where, Span) else self._span(where)
        self.problems.append(FzError(message, span, hint))

    def _settings(self, items: list[Any], what: str) -> dict[str, _Setting]:
        """Index the settings of a block by key, reporting any key given twice."""
        seen: dict[str, _Setting] = {}
        for item in items:
            if isinstance(item, _Setting):
                if item.key in seen:
                    written = SETTING_KEYWORDS.get(item.key, item.key)
                    self._problem(f"'{written}' is set twice in {what}", item.span,
                                  hint=f"first set at line {seen[item.key].span.line}")
                seen[item.key] = item
        return seen

    def _anchor(self, owner: Span, items: list[Any], meta: Meta) -> None:
        for item in items:
            if isinstance(item, _Setting) and item.span.line > 0:
                self.anchors[(owner, item.key)] = item.span
        end = getattr(meta, "end_line", None)
        if isinstance(end, int):
            self.anchors[(owner, "}")] = Span(self.filename, end, 1)

    def _string(self, tok: Token) -> str:
        try:
            return unquote(str(tok), self._span(tok))
        except FzError as err:
            self.problems.append(err)
            return ""

    # ------------------------------------------------------------ literals
    def pos_number(self, meta: Meta, c: list[Token]) -> float:
        return float(c[0])

    def neg_number(self, meta: Meta, c: list[Token]) -> float:
        return -float(c[0])

    def nan(self, meta: Meta, c: list[Token]) -> float:
        return math.nan

    def inf(self, meta: Meta, c: list[Token]) -> float:
        return math.inf

    def neg_inf(self, meta: Meta, c: list[Token]) -> float:
        return -math.inf

    def range(self, meta: Meta, c: list[float]) -> tuple[float, float]:
        return (c[0], c[1])

    # ------------------------------------------------------------ settings
    def _bool(self, tok: Token) -> bool:
        return str(tok) == "true"

    def description(self, meta: Meta, c: list[Token]) -> _Setting:
        return _Setting("description", self._string(c[0]), self._span(meta))

    def enabled(self, meta: Meta, c: list[Token]) -> _Setting:
        return _Setting("enabled", self._bool(c[0]), self._span(meta))

    def lock_range(self, meta: Meta, c: list[Token]) -> _Setting:
        return _Setting("lock_range", self._bool(c[0]), self._span(meta))

    def lock_previous(self, meta: Meta, c: list[Token]) -> _Setting:
        return _Setting("lock_previous", self._bool(c[0]), self._span(meta))

    def sys_kind(self, meta: Meta, c: list[Token]) -> _Setting:
        name = str(c[0])
        return _Setting("kind", canonical(name, SYSTEM_KINDS) or name, self._span(meta))

    def lint_epsilon(self, meta: Meta, c: list[Any]) -> _Setting:
        return _Setting("lint_epsilon", float(c[0]), self._span(meta))

    def aggregate(self, meta: Meta, c: list[Token]) -> _Setting:
        return _Setting("aggregation", canonical_norm(str(c[0]), SNORMS), self._span(meta))

    def default(self, meta: Meta, c: list[float]) -> _Setting:
        return _Setting("default", c[0], self._span(meta))

    def conjunction(self, meta: Meta, c: list[Token]) -> _Setting:
        return _Setting("conjunction", canonical_norm(str(c[0]), TNORMS), self._span(meta))

    def disjunction(self, meta: Meta, c: list[Token]) -> _Setting:
        return _Setting("disjunction", canonical_norm(str(c[0]), SNORMS), self._span(meta))

    def implication(self, meta: Meta, c: list[Token]) -> _Setting:
        return _Setting("implication", canonical_norm(str(c[0]), TNORMS), self._span(meta))

    def resolution(self, meta: Meta, c: list[float]) -> _Setting:
        value = c[0]
        if not (math.isfinite(value) and value.is_integer()):
            self._problem(f"resolution must be a whole number, got {value!r}", meta)
            return _Setting("resolution", None, self._span(meta))
        return _Setting("resolution", int(value), self._span(meta))

    def grid(self, meta: Meta, c: list[Token]) -> _Setting:
        name = str(c[0])
        return _Setting("grid", canonical(name, GRIDS) or name, self._span(meta))

    def exact(self, meta: Meta, c: list[Token]) -> _Setting:
        return _Setting("grid", "exact", self._span(meta))

    def weighting(self, meta: Meta, c: list[Token]) -> _Setting:
        name = str(c[0])
        return _Setting("weighting", canonical(name, WEIGHTINGS) or name, self._span(meta))

    def defuzzify(self, meta: Meta, c: list[Any]) -> _Setting:
        name = str(c[0])
        span = self._span(meta)
        if name.lower() == "none":
            return _Setting("defuzzifier", None, span)
        opts = self._settings(c[1:], "the defuzzifier")
        kind = canonical(name, DEFUZZIFIERS, DEFUZZIFIER_ALIASES) or name
        get = {k: s.value for k, s in opts.items()}
        return _Setting(
            "defuzzifier",
            ir.Defuzzifier(kind, get.get("resolution"), get.get("grid"), get.get("weighting"),
                           span),
            span,
        )

    # ------------------------------------------------------------ terms and variables
    def height(self, meta: Meta, c: list[float]) -> float:
        return c[0]

    def shape(self, meta: Meta, c: list[Any]) -> tuple[str, tuple[float, ...], None]:
        params = tuple(x for x in c[1:] if x is not None)
        kind, params = canonical_term(str(c[0]), params)
        return kind, params, None

    def function(self, meta: Meta, c: list[Any]) -> tuple[str, tuple[float, ...], ir.Expr]:
        return "function", (), _un(c[1])

    def term(self, meta: Meta, c: list[Any]) -> ir.Term:
        kind, params, expr = c[1]
        height = c[2] if len(c) > 2 else 1.0
        return ir.Term(str(c[0]), kind, params, height, expr, self._span(meta))

    def names(self, meta: Meta, c: list[Token]) -> list[Token]:
        return list(c)

    def uses(self, meta: Meta, c: list[Token]) -> _Uses:
        return _Uses(tuple(str(t) for t in c), self._span(meta))

    def term_set(self, meta: Meta, c: list[Any]) -> ir.TermSet:
        self._anchor(self._span(meta), [], meta)
        return ir.TermSet(str(c[0]), tuple(x for x in c[1:] if isinstance(x, ir.Term)),
                          self._span(meta))

    def _declared(self, meta: Meta, c: list[Any], word: str
                  ) -> tuple[list[tuple[str, Span]], tuple[float, float], _Uses | None,
                             list[Any], dict[str, Any], tuple[ir.Term, ...]]:
        """The parts of an input/output declaration, which may name several variables."""
        # the first variable is located at the keyword (as a single declaration), the others
        # at their names
        names = [(str(t), self._span(meta) if k == 0 else self._span(t))
                 for k, t in enumerate(c[0])]
        lo_hi = c[1]
        uses = c[2] if len(c) > 2 and isinstance(c[2], _Uses) else None
        items = [x for x in c[2:] if x is not None and not isinstance(x, _Uses)]
        what = f"{word} '{names[0][0]}'" if len(names) == 1 else \
            f"{word}s {', '.join(n for n, _ in names)}"
        s = {k: v.value for k, v in self._settings(items, what).items()}
        for _, span in names:
            self._anchor(span, items, meta)
        terms = tuple(x for x in items if isinstance(x, ir.Term))
        return names, lo_hi, uses, items, s, terms

    def _variables(self, meta: Meta, c: list[Any], word: str, cls: type[Any],
                   own: dict[str, Any]) -> list[Any]:
        """The variables of one ``input``/``output`` declaration: ``own`` maps the
        keyword arguments only ``cls`` has to their setting names and defaults."""
        names, (lo, hi), uses, _, s, terms = self._declared(meta, c, word)
        group = tuple(n for n, _ in names) if len(names) > 1 else ()
        out = [
            cls(
                name, lo, hi, terms,
                **{k: s.get(k, default) for k, default in own.items()},
                lock_range=s.get("lock_range", False),
                enabled=s.get("enabled", True),
                description=s.get("description", ""),
                uses=uses.names if uses else (),
                declared_with=group,
                span=span,
            )
            for name, span in names
        ]
        if uses:
            self.uses_at[id(out[0])] = uses.span
        return out

    def input(self, meta: Meta, c: list[Any]) -> list[ir.InputVariable]:
        return self._variables(meta, c, "input", ir.InputVariable, {})

    def output(self, meta: Meta, c: list[Any]) -> list[ir.OutputVariable]:
        return self._variables(meta, c, "output", ir.OutputVariable, {
            "defuzzifier": None, "aggregation": None, "default": math.nan,
            "lock_previous": False})

    def _with_term_sets(self, variables: list[Any], sets: list[ir.TermSet]) -> list[Any]:
        """Each variable with the terms of the sets it uses first (unknown sets reported)."""
        by_name: dict[str, ir.TermSet] = {}
        for ts in sets:
            if ts.name in by_name:
                first = by_name[ts.name].span
                self._problem(f"term set '{ts.name}' is declared twice", ts.span or Span(
                    self.filename), hint=f"first declared at line {first.line}" if first else None)
            by_name[ts.name] = ts
        out = []
        where: Span | None = None
        for v in variables:
            if id(v) in self.uses_at:
                where = self.uses_at[id(v)]
            if not v.uses:
                out.append(v)
                continue
            shared: list[ir.Term] = []
            for name in v.uses:
                ts = by_name.get(name)
                if ts is None:
                    if v.declared_with[:1] in ((), (v.name,)):  # once per declaration
                        from fuzzydsl.passes.validate import suggest

                        self._problem(f"unknown term set '{name}'", where or v.span,
                                      suggest(name, list(by_name)))
                    continue
                shared += ts.terms
            out.append(replace(v, terms=(*shared, *v.terms)))
        return out

    # ------------------------------------------------------------ expressions
    def num(self, meta: Meta, c: list[Token]) -> ir.Num:
        return ir.Num(float(c[0]), self._span(meta))

    def name(self, meta: Meta, c: list[Token]) -> ir.Name:
        return ir.Name(str(c[0]), self._span(meta))

    def paren(self, meta: Meta, c: list[Any]) -> _Paren:
        return _Paren(_un(c[0]))

    def fn_name(self, meta: Meta, c: list[Token]) -> str:
        return str(c[0])

    def call(self, meta: Meta, c: list[Any]) -> ir.Call:
        args = tuple(_un(a) for a in c[1:] if a is not None)
        return ir.Call(c[0], args, self._span(meta))

    def _binary(self, op: str, meta: Meta, c: list[Any]) -> ir.Binary:
        return ir.Binary(op, _un(c[0]), _un(c[1]), self._span(meta))

    def add(self, meta: Meta, c: list[Any]) -> ir.Binary:
        return self._binary("+", meta, c)

    def sub(self, meta: Meta, c: list[Any]) -> ir.Binary:
        return self._binary("-", meta, c)

    def mul(self, meta: Meta, c: list[Any]) -> ir.Binary:
        return self._binary("*", meta, c)

    def div(self, meta: Meta, c: list[Any]) -> ir.Binary:
        return self._binary("/", meta, c)

    def mod(self, meta: Meta, c: list[Any]) -> ir.Binary:
        return self._binary("%", meta, c)

    def pow(self, meta: Meta, c: list[Any]) -> ir.Binary:
        return self._binary("^", meta, c)

    def and_(self, meta: Meta, c: list[Any]) -> ir.Binary:
        return self._binary("and", meta, c)

    def or_(self, meta: Meta, c: list[Any]) -> ir.Binary:
        return self._binary("or", meta, c)

    def neg(self, meta: Meta, c: list[Any]) -> ir.Expr:
        # A minus written directly before a literal is part of the number (``-2`` is Num(-2));
        # ``-(2)`` keeps the operator.
        if isinstance(c[0], ir.Num):
            return ir.Num(-c[0].value, self._span(meta))
        return ir.Unary("-", _un(c[0]), self._span(meta))

    def pos(self, meta: Meta, c: list[Any]) -> ir.Unary:
        return ir.Unary("+", _un(c[0]), self._span(meta))

    def lnot(self, meta: Meta, c: list[Any]) -> ir.Unary:
        return ir.Unary("!", _un(c[0]), self._span(meta))

    # ------------------------------------------------------------ rules
    def proposition(self, meta: Meta, c: list[Token]) -> ir.Proposition:
        words = tuple(str(t) for t in c)
        variable, rest = words[0], words[1:]
        if rest[-1] == "any":
            return ir.Proposition(variable, None, rest, self._span(meta))
        return ir.Proposition(variable, rest[-1], rest[:-1], self._span(meta))

    def a_and(self, meta: Meta, c: list[Any]) -> ir.And:
        return ir.And(c[0], c[1], self._span(meta))

    def a_or(self, meta: Meta, c: list[Any]) -> ir.Or:
        return ir.Or(c[0], c[1], self._span(meta))

    def consequents(self, meta: Meta, c: list[ir.Proposition]) -> tuple[ir.Proposition, ...]:
        return tuple(c)

    def weight(self, meta: Meta, c: list[float]) -> float:
        return c[0]

    def rule(self, meta: Meta, c: list[Any]) -> ir.Rule:
        enabled = True
        if isinstance(c[0], Token) and c[0].type == "DISABLED":
            enabled, c = False, c[1:]
        weight = c[2] if len(c) > 2 else 1.0
        span = self._span(meta)
        end = getattr(meta, "end_line", None)
        if isinstance(end, int) and end > span.line:  # a rule written over several lines
            self.anchors[(span, "end")] = Span(self.filename, end, 1)
        return ir.Rule(c[0], c[1], weight, enabled, span)

    def row_weight(self, meta: Meta, c: list[Token]) -> _Setting:
        return _Setting("weight", float(c[0]), self._span(meta))

    def table_row(self, meta: Meta, c: list[Any]) -> _Row:
        weight = c[-1] if isinstance(c[-1], _Setting) else None
        toks = tuple(t for t in c if isinstance(t, Token))
        return _Row(toks, weight, self._span(meta))

    def _lines(self, row: _Row) -> list[_Line]:
        """The lines of a ROWS token as (text, line, column of the text), blanks around each
        line kept (the IR steps over them when it locates a row); ``with`` weights the last."""
        tok = row.tokens[0]
        texts = tok.split("\n")
        line = tok.line or 0
        columns = itertools.chain((tok.column or 1,), itertools.repeat(1))
        return list(zip(texts, range(line, line + len(texts)), columns, strict=False))

    def _line_row(self, line: _Line, weight: _Setting | None) -> _Row:
        """A line of a ROWS token as a row of one ROW token."""
        text, number, column = line
        body = text.lstrip(_GAP)
        column += len(text) - len(body)
        return _Row((Token("ROW", body.rstrip(_GAP), line=number, column=column),), weight,
                    Span(self.filename, number, column))

    def _row_tokens(self, row: Token) -> tuple[Token, ...]:
        """The CELL, SLASH, BAR and ARROW tokens a ROW token is made of (for the header)."""
        from fuzzydsl.lang.parser import row_pieces  # the parser imports this module

        return tuple(Token(m.lastgroup or "", m.group(), line=row.line,
                           column=row.column + m.start())
                     for m in row_pieces(bars=True).finditer(row))

    def table(self, meta: Meta, c: list[Any]) -> tables.RawTable:
        span = self._span(meta)
        raw = tables.RawTable((), (), tables.RawRows(), self._body_start(meta) or span)
        lines: list[_Row | _Line] = []
        weights: dict[int, _Setting] = {}  # line index -> `with`, where written
        for r in c:
            if not isinstance(r, _Row):
                continue
            if r.tokens[0].type == "ROWS":
                lines += self._lines(r)
            else:
                lines.append(r)
            if r.weight is not None:
                weights[len(lines) - 1] = r.weight
        if lines:
            head = (lines[0] if isinstance(lines[0], _Row)
                    else self._line_row(lines[0], weights.get(0)))
            try:
                inputs, outputs = self._table_header(head)
                rows = self._table_rows(lines, weights)
                raw = tables.RawTable(inputs, outputs, rows, head.span)
            except FzError as err:
                self.problems.append(err)
        self.anchors[(raw.span, "table")] = span
        self._anchor(raw.span, [], meta)
        return raw

    def _table_rows(self, lines: list[_Row | _Line], weights: dict[int, _Setting]
                    ) -> tables.RawRows:
        """The rows after the header, by column: each cell as written ("/" for don't care),
        each row's weight and place. A line of a ROWS token is well formed by the grammar
        (cells between bars, one arrow), so it is only split, not checked again; a line read
        token by token is checked and located cell by cell."""
        ins: list[list[str]] = []
        outs: list[list[str]] = []
        places: list[object] = []
        k = 1
        while k < len(lines):
            line = lines[k]
            if isinstance(line, tuple):  # a run of lines of ROWS tokens, split in bulk
                j = k + 1
                while j < len(lines) and isinstance(lines[j], tuple):
                    j += 1
                run = lines[k:j]
                parts = [t[0].partition("=>") for t in run]  # type: ignore[index]
                ins += [p[0].split("|") for p in parts]
                outs += [p[2].split("|") for p in parts]
                places += run
                k = j
                continue
            row = self._table_row(line)
            spans = tuple(None if x is None else x.span for x in (*row.inputs, *row.outputs))
            ins.append([" ".join(x.words) if x else "/" for x in row.inputs])
            outs.append([" ".join(x.words) if x else "/" for x in row.outputs])
            places.append((row.span, spans))
            k += 1
        ws = [1.0] * len(ins)
        for k, w in weights.items():
            if k > 0:
                ws[k - 1] = w.value
        return tables.RawRows.build(ins, outs, ws, self.filename, places)

    def _body_start(self, meta: Meta) -> Span | None:
        """Where a table's body begins (just after its ``{``), if it has one."""
        start = getattr(meta, "start_pos", None)
        if not self.text or not isinstance(start, int):
            return None
        pos = self.text.find("{", start) + 1
        if pos <= 0 or pos >= len(self.text) or self.text[pos] == "}":
            return None
        line = self.text.count("\n", 0, pos) + 1
        return Span(self.filename, line, pos - (self.text.rfind("\n", 0, pos) + 1) + 1)

    # the shape of a table line: cells between bars, one arrow between inputs and outputs
    def _halves(self, row: _Row, what: str) -> list[list[list[Token]]]:
        halves: list[list[list[Token]]] = [[[]]]
        for t in row.tokens:
            if t.type == "ARROW":
                halves.append([[]])
            elif t.type == "BAR":
                halves[-1].append([])
            else:
                halves[-1][-1].append(t)
        if len(halves) != 2:
            where = row.span
            if len(halves) > 2:
                extra = [t for col in halves[2] for t in col]
                where = self._span(extra[0]) if extra else row.span
            raise FzError(f"{what} needs exactly one '=>' between input and output "
                          f"{'columns' if what == 'the table header' else 'cells'}", where)
        return halves

    def _table_header(self, row: _Row) -> tuple[tuple[str, ...], tuple[str, ...]]:
        if len(row.tokens) == 1 and row.tokens[0].type == "ROW":
            row = _Row(self._row_tokens(row.tokens[0]), row.weight, row.span)
        if row.weight is not None:
            raise FzError("each header column must be a single name", row.weight.span)
        names: list[tuple[str, ...]] = []
        for half in self._halves(row, "the table header"):
            cols = []
            for col in half:
                if len(col) != 1 or col[0].type != "CELL" or len(col[0].split()) != 1:
                    where = self._span(col[0]) if col else row.span
                    raise FzError("each header column must be a single name", where)
                cols.append(str(col[0]))
            names.append(tuple(cols))
        return names[0], names[1]

    def _table_row(self, row: _Row) -> tables.RawRow:
        toks = row.tokens
        if row.weight is not None and toks and toks[-1].type == "BAR":
            toks = toks[:-1]  # `... | with 0.5` is accepted too
        halves = self._halves(_Row(toks, row.weight, row.span), "a table row")
        cells: list[tuple[tables.RawCell | None, ...]] = []
        for half in halves:
            out: list[tables.RawCell | None] = []
            for col in half:
                if not col:
                    raise FzError("empty table cell", row.span, hint="write '/' for don't care")
                if len(col) > 1:
                    raise FzError(f"unexpected {str(col[1])!r} in a table cell",
                                  self._span(col[1]), hint=tables.CELL_HINT)
                tok = col[0]
                out.append(None if tok.type == "SLASH" else
                           tables.RawCell(tuple(str(tok).split()), self._span(tok)))
            cells.append(tuple(out))
        weight = 1.0 if row.weight is None else row.weight.value
        return tables.RawRow(cells[0], cells[1], weight, row.span)

    def activation_args(self, meta: Meta, c: list[Any]) -> list[Any]:
        return [x for x in c if x is not None]

    def activation(self, meta: Meta, c: list[Any]) -> _Setting:
        name = str(c[0])
        span = self._span(meta)
        if name.lower() == "none":
            return _Setting("activation", None, span)
        args = c[1] if len(c) > 1 else []
        comparisons = [str(a) for a in args if isinstance(a, Token)]
        params = tuple(a for a in args if not isinstance(a, Token))
        if len(comparisons) > 1:
            self._problem("an activation takes at most one comparison", span)
        kind = canonical(name, ACTIVATIONS) or name
        act = ir.Activation(kind, params, comparisons[0] if comparisons else None, span)
        return _Setting("activation", act, span)

    def rule_block(self, meta: Meta, c: list[Any]) -> ir.RuleBlock:
        name = ""
        if c and isinstance(c[0], Token) and c[0].type == "NAME":
            name, c = str(c[0]), c[1:]
        what = f"rule block '{name}'" if name else "the rule block"
        s = {k: v.value for k, v in self._settings(c, what).items()}
        self._anchor(self._span(meta), c, meta)
        items = tuple(x for x in c if isinstance(x, (ir.Rule, tables.RawTable)))
        return ir.RuleBlock(
            name, items,  # type: ignore[arg-type]  # tables resolved in system()
            conjunction=s.get("conjunction"),
            disjunction=s.get("disjunction"),
            implication=s.get("implication"),
            activation=s.get("activation"),
            enabled=s.get("enabled", True),
            description=s.get("description", ""),
            span=self._span(meta),
        )

    # ------------------------------------------------------------ declarations
    def prop_inputs(self, meta: Meta, c: list[Token]) -> _Setting:
        return _Setting("inputs", tuple(str(t) for t in c), self._span(meta))

    def prop_range(self, meta: Meta, c: list[Any]) -> _Setting:
        return _Setting("args", c[0], self._span(meta))

    prop_over = prop_range

    def prop_about(self, meta: Meta, c: list[float]) -> _Setting:
        return _Setting("args", (c[0],), self._span(meta))

    prop_value = prop_about

    def property(self, meta: Meta, c: list[Any]) -> ir.Property:
        names = [str(t) for t in c if isinstance(t, Token)]
        clauses = [x for x in c if isinstance(x, _Setting)]
        s = {k: v.value for k, v in self._settings(clauses, f"property '{names[0]}'").items()}
        direction = names[1] if len(names) == 3 else None
        return ir.Property(
            names[0], names[-1], s.get("inputs", ()), s.get("args", ()), direction,
            self._span(meta),
        )

    def target(self, meta: Meta, c: list[Token]) -> str:
        return ".".join(str(t) for t in c)

    def allow(self, meta: Meta, c: list[Any]) -> ir.Suppression:
        check = str(c[0])
        target: str | None = None
        reason = ""
        for x in c[1:]:
            if isinstance(x, Token) and x.type == "STRING":
                reason = self._string(x)
            elif isinstance(x, str):
                target = x
        return ir.Suppression(check, target, reason, self._span(meta))

    # ------------------------------------------------------------ the system
    def system(self, meta: Meta, c: list[Any]) -> ir.System:
        name = str(c[0])
        items = [y for x in c[1:] for y in (x if isinstance(x, list) else [x])]
        s = {k: v.value for k, v in self._settings(items, f"system '{name}'").items()}
        self._anchor(self._span(meta), items, meta)
        term_sets = tuple(x for x in items if isinstance(x, ir.TermSet))
        variables = self._with_term_sets(
            [x for x in items if isinstance(x, (ir.InputVariable, ir.OutputVariable))],
            list(term_sets))
        inputs = tuple(x for x in variables if isinstance(x, ir.InputVariable))
        outputs = tuple(x for x in variables if isinstance(x, ir.OutputVariable))
        variables = frozenset(v.name for v in (*inputs, *outputs))
        blocks = tuple(
            replace(b, items=tuple(
                tables.resolve(i, variables) if isinstance(i, tables.RawTable) else i
                for i in b.items
            ))
            for b in items if isinstance(b, ir.RuleBlock)
        )
        return ir.System(
            name, inputs, outputs, blocks,
            kind=s.get("kind"),
            description=s.get("description", ""),
            properties=tuple(x for x in items if isinstance(x, ir.Property)),
            suppressions=tuple(x for x in items if isinstance(x, ir.Suppression)),
            lint_epsilon=s.get("lint_epsilon"),
            term_sets=term_sets,
            span=self._span(meta),
        )

    def start(self, meta: Meta, c: list[Any]) -> ir.System:
        return c[0]
