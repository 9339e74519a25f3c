"""Parse ``.fz`` text into the IR: the grammar (``fz.lark``), loaded once, plus error reporting.

Whatever the input, :func:`parse` returns a :class:`~fuzzydsl.ir.nodes.System` or raises
:class:`~fuzzydsl.errors.FzError` (never a Lark exception or a traceback).
"""

from __future__ import annotations

import functools
import re
from collections.abc import Iterator

from lark import Lark, Token, Tree
from lark.exceptions import LarkError, UnexpectedInput, VisitError
from lark.lark import PostLex

from fuzzydsl.errors import FzError, FzErrors, Span
from fuzzydsl.gc_pause import gc_paused
from fuzzydsl.ir import nodes as ir
from fuzzydsl.lang.printer import Anchors
from fuzzydsl.lang.syntax_errors import source_context, syntax_error
from fuzzydsl.lang.table_errors import table_syntax_error
from fuzzydsl.lang.transformer import FzTransformer


class _PostLex(PostLex):
    """Keeps NAME in every lexer state (without it, where the grammar expects only keywords
    the contextual lexer would read ``inputs`` as the keyword ``input`` followed by ``s``),
    and line breaks: they reach the parser only inside ``table { ... }``, once per run of
    blank or comment lines, never right after the opening brace."""

    always_accept = ("NAME", "_NL")

    def process(self, stream: Iterator[Token]) -> Iterator[Token]:
        in_table = False
        after_table = False  # the previous token was the keyword `table`
        skip_nl = True  # at the start of a table body or after a line break
        for tok in stream:
            kind = tok.type
            if kind == "_NL":
                if in_table and not skip_nl:
                    skip_nl = True
                    yield tok
                continue
            if in_table:
                if kind == "RBRACE":
                    in_table = False
                skip_nl = False
            elif after_table and kind == "LBRACE":
                in_table = skip_nl = True
            after_table = kind == "TABLE"
            yield tok


# NUL and lone surrogates (which no UTF-8 file can hold) are refused up front.
_BAD_CHAR = re.compile("[\x00\ud800-\udfff]")

MAX_DEPTH = 200
"""Deepest nesting accepted (parentheses, and/or chains, unary operators, hedges). Real files
stay far below; the limit keeps every later pass, including the IR's own ``==``, clear of
Python's recursion limit."""


def check_depth(tree: Tree, filename: str, limit: int = MAX_DEPTH) -> None:
    """Raise FzError where the parse tree nests more than ``limit`` levels (iteratively)."""
    stack: list[tuple[Tree, int]] = [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > limit:
            meta = node.meta
            line = getattr(meta, "line", 0) or 0
            column = getattr(meta, "column", 0) or 0
            raise FzError(f"nested too deeply (more than {limit} levels)",
                          Span(filename, line, column),
                          hint="split long and/or chains and expressions into smaller pieces")
        stack.extend((child, depth + 1) for child in node.children if isinstance(child, Tree))


@functools.cache
def grammar() -> Lark:
    """The LALR parser of ``fz.lark`` (built on first use, then shared; Lark caches its
    analysis of the grammar in the temporary directory, keyed by the grammar's hash, which
    makes a fresh process's first parse about 0.8 s faster)."""
    return Lark.open(
        "fz.lark",
        rel_to=__file__,
        parser="lalr",
        lexer="contextual",
        propagate_positions=True,
        maybe_placeholders=True,
        postlex=_PostLex(),
        cache=True,
    )


@functools.cache
def row_pieces(bars: bool = False) -> re.Pattern[str]:
    """The terminals a line of a ``ROWS`` token is made of, as ``fz.lark`` defines them, in one
    pattern whose group names are the terminals: a line the grammar has matched whole is
    split by the same definitions. BAR only with ``bars``: a well-formed row needs only its
    cells and its arrow read (the bars between them are stepped over)."""
    g = grammar()
    names = ("CELL", "SLASH", "BAR", "ARROW") if bars else ("CELL", "SLASH", "ARROW")
    return re.compile("|".join(f"(?P<{n}>{g.get_terminal(n).pattern.to_regexp()})"
                               for n in names))


def parse_tree(text: str, filename: str = "<string>") -> Tree:
    """The Lark parse tree of ``text`` (syntax errors as :class:`FzError`)."""
    try:
        return grammar().parse(text)
    except UnexpectedInput as err:
        raise (table_syntax_error(err, text, filename)
               or syntax_error(err, text, filename)) from None
    except RecursionError:
        raise FzError("input nested too deeply", Span(filename)) from None
    except LarkError as err:  # pragma: no cover - any other Lark failure, never a traceback
        raise FzError(f"cannot parse: {err}", Span(filename)) from None


def parse(text: str, filename: str = "<string>", *, validate: bool = True) -> ir.System:
    """Parse ``.fz`` text into a :class:`~fuzzydsl.ir.nodes.System`.

    With ``validate`` (the default) the system is also checked by
    :func:`fuzzydsl.passes.validate.validate`, so every error found is raised together as
    :class:`~fuzzydsl.errors.FzErrors`.
    """
    return parse_source(text, filename, validate=validate)[0]


def parse_source(
    text: str, filename: str = "<string>", *, validate: bool = True
) -> tuple[ir.System, Anchors]:
    """Like :func:`parse`, also returning the source lines of settings and closing braces
    (:data:`fuzzydsl.lang.printer.Anchors`), which the IR does not record."""
    if not isinstance(text, str):
        raise FzError("source must be text (str)", Span(filename))
    bad = _BAD_CHAR.search(text)
    if bad is not None:
        pos = bad.start()
        line = text.count("\n", 0, pos) + 1
        column = pos - (text.rfind("\n", 0, pos) + 1) + 1
        raise FzError(f"invalid character U+{ord(bad.group()):04X} in source",
                      Span(filename, line, column))
    with gc_paused():  # a big file is many small objects that all live on
        return _parse_source(text, filename, validate)


def _parse_source(text: str, filename: str, validate: bool) -> tuple[ir.System, Anchors]:
    tree = parse_tree(text, filename)
    check_depth(tree, filename)
    transformer = FzTransformer(filename, text)
    try:
        system = transformer.transform(tree)
    except VisitError as err:
        if isinstance(err.orig_exc, FzError):
            raise err.orig_exc from None
        if isinstance(err.orig_exc, RecursionError):
            raise FzError("input nested too deeply", Span(filename)) from None
        raise FzError(f"internal error while reading the file: {err.orig_exc!r}",
                      Span(filename)) from None
    except RecursionError:
        raise FzError("input nested too deeply", Span(filename)) from None
    if transformer.problems:
        raise _with_context(FzErrors(transformer.problems), text, filename)
    if validate:
        from fuzzydsl.passes.validate import validate as _validate

        try:
            _validate(system, transformer.anchors)
        except FzErrors as errors:
            raise _with_context(errors, text, filename) from None
    return system, transformer.anchors


def _with_context(errors: FzErrors, text: str, filename: str) -> FzErrors:
    """Add the source line and caret to each error located in ``text``."""
    for err in (*errors.errors, errors):
        span = err.span
        if err.context is None and span is not None and span.file == filename and span.line > 0:
            err.context = source_context(text, span.line, span.column)
    return errors
