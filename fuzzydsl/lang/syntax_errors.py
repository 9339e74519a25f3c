"""Friendly syntax errors: Lark's *labelled bad examples* technique.

Each label below comes with small programs that fail in the way it describes. On the first
syntax error the examples are parsed once and the LALR state (and offending token) each stops in
is remembered; a real error is then labelled by looking up its own state. Errors in states no
example covers get a generic ``unexpected X; expected Y`` message built from the parser's
expected terminals.
"""

from __future__ import annotations

import functools
import re

from lark import Token
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from fuzzydsl.errors import FzError, Span
from fuzzydsl.ir.names import HEDGES
from fuzzydsl.messages import KEYWORD_ALIASES, PROPOSITION_FORM

_V = "input x [0, 1] { term a = triangle(0, 0.5, 1) }\n"
_O = "output y [0, 1] { term b = triangle(0, 0.5, 1) }\n"


def _in_rules(rule: str) -> str:
    return f"system s {{\n{_V}{_O}rules {{\n{rule}\n}}\n}}\n"


def _in_input(item: str) -> str:
    return f"system s {{\ninput x [0, 1] {{\n{item}\n}}\n}}\n"


def _in_system(item: str) -> str:
    return f"system s {{\n{item}\n}}\n"


# label -> programs that fail where the label applies. ``test_syntax_errors.py`` checks that each
# example really raises its own label.
EXAMPLES: dict[str, tuple[str, ...]] = {
    "expected a term name after 'is'": (
        _in_rules("if x is a then y is )"),
        _in_rules("if x is 3 then y is b"),
    ),
    "expected 'is' after the variable name": (
        _in_rules("if x a then y is b"),
        _in_rules("if x is a then y b"),
        _in_rules("if x then y is b"),
        _in_rules("if x is a and y then y is b"),
    ),
    "expected a proposition 'VARIABLE is TERM'": (
        _in_rules("if x is a then then"),
        _in_rules("if x is a then 3"),
        _in_rules("if 3 then y is b"),
    ),
    "expected 'and', 'or' or 'then' after the proposition": (
        _in_rules("if x is a"),
        _in_rules("if x is a 3 then y is b"),
        _in_rules("if (x is a then y is b"),
    ),
    "expected a rule 'if ... then ...', a table, or a block setting": (
        _in_rules("x is a then y is b"),
        _in_rules("3"),
        _in_rules("term a = triangle(0, 1, 2)"),
    ),
    "expected a number after 'with'": (
        _in_rules("if x is a then y is b with"),
        _in_rules("if x is a then y is b with high"),
    ),
    "expected '=' after the term name": (
        _in_input("term a triangle(0, 1, 2)"),
        _in_input("term a : triangle(0, 1, 2)"),
    ),
    "expected a term name after 'term'": (
        _in_input("term = triangle(0, 1, 2)"),
        _in_input("term 3 = triangle(0, 1, 2)"),
    ),
    "expected a term shape such as triangle(0, 1, 2) after '='": (
        _in_input("term a = 3"),
        _in_input("term a = (0, 1, 2)"),
        _in_input("term a = }"),
    ),
    "expected '(' and the parameters after the term kind": (
        _in_input("term a = triangle 0, 1, 2"),
        _in_input("term a = triangle }"),
    ),
    "expected a number in the parameter list": (
        _in_input("term a = triangle(0, b, 2)"),
        _in_input("term a = triangle(0, , 2)"),
        _in_input("term a = triangle(,)"),
    ),
    "expected ',' or ')' in the parameter list": (
        _in_input("term a = triangle(0 1 2)"),
        _in_input("term a = triangle(0, 1 2)"),
        _in_input("term a = triangle(0, 1, 2"),
        _in_input("term a = triangle(0, 1, 2 }"),
    ),
    "expected a term, 'description', 'enabled' or 'lock_range' in an input": (
        _in_input("defuzzify centroid"),
        _in_input("default 0"),
        _in_input("aggregate maximum"),
        _in_input("lock_previous true"),
        _in_input("a = triangle(0, 1, 2)"),
        _in_input("3"),
    ),
    "expected a term or an output setting (defuzzify, aggregate, default, ...)": (
        _in_system("output y [0, 1] { a = triangle(0, 1, 2) }"),
        _in_system("output y [0, 1] { if x is a then y is b }"),
        _in_system("output y [0, 1] { 3 }"),
    ),
    "expected true or false": (
        _in_input("lock_range yes"),
        _in_input("enabled 1"),
        _in_system("output y [0, 1] { lock_previous no }"),
    ),
    "expected the range [MIN, MAX] after the variable name": (
        _in_system("input x { }"),
        _in_system("output y { }"),
        _in_system("input x 0, 1 { }"),
    ),
    "expected a number in the range [MIN, MAX]": (
        _in_system("input x [a, 1] { }"),
        _in_system("input x [0, b] { }"),
        _in_system("input x [] { }"),
        _in_system("input x [0] { }"),
        _in_system("input x [0 1] { }"),
        _in_system("input x [0, 1, 2] { }"),
    ),
    "expected a variable name": (
        _in_system("input [0, 1] { }"),
        _in_system("input 3 [0, 1] { }"),
        _in_system("output { }"),
    ),
    "expected a declaration: input, output, rules, property, allow, kind or description": (
        _in_system("term a = triangle(0, 1, 2)"),
        _in_system("if x is a then y is b"),
        _in_system("3"),
        _in_system("inputs x [0, 1] { }"),
    ),
    "a file holds one system: 'system NAME { ... }'": (
        "input x [0, 1] { }",
        "rules { }",
        "3",
        "{",
        "system { }",
    ),
    "expected '{' to open the block": (
        "system s input",
        "system s",
        _in_system("input x [0, 1] term"),
        _in_system("rules r if"),
    ),
    "unexpected text after the end of the system": (
        "system s { }\n}",
        "system s { }\nsystem t { }",
        "system s { } x",
    ),
    "expected a number after 'height'": (
        _in_input("term a = triangle(0, 1, 2) height"),
        _in_input("term a = triangle(0, 1, 2) height x"),
    ),
    "expected a number after 'resolution'": (
        _in_system("output y [0, 1] { defuzzify centroid resolution }"),
        _in_system("output y [0, 1] { defuzzify centroid resolution high }"),
    ),
    "expected a number after 'default'": (
        _in_system("output y [0, 1] { default }"),
        _in_system("output y [0, 1] { default none }"),
    ),
    "expected a string in double quotes": (
        _in_system("description tipper"),
        _in_input("description 3"),
    ),
    "expected a name after the setting": (
        _in_system("kind 3"),
        _in_rules("and 3"),
        _in_rules("implication"),
        _in_system("output y [0, 1] { defuzzify 3 }"),
    ),
    "expected an expression": (
        _in_input("term f = function()"),
        _in_input("term f = function(x +)"),
        _in_input("term f = function(x * * 2)"),
        _in_input("term f = function(sin(,))"),
    ),
    "expected an operator or ')' in the expression": (
        _in_input("term f = function(x x)"),
        _in_input("term f = function(x"),
        _in_input("term f = function(2 3)"),
    ),
}


@functools.cache
def _state_labels() -> tuple[dict[tuple[int, str], str], dict[int, str]]:
    """(state, token type) -> label, and state -> label, from parsing every example once."""
    from fuzzydsl.lang.parser import grammar

    exact: dict[tuple[int, str], str] = {}
    by_state: dict[int, str] = {}
    for label, programs in EXAMPLES.items():
        for program in programs:
            try:
                grammar().parse(program)
            except UnexpectedInput as err:
                state = _state_id(err)
                if state is None:
                    continue
                exact.setdefault((state, _token_type(err)), label)
                by_state.setdefault(state, label)
            else:  # pragma: no cover - guarded by a test over EXAMPLES
                raise AssertionError(f"syntax example parses: {program!r}")
    return exact, by_state


def label_for(err: UnexpectedInput) -> str | None:
    """The label of the example failing like ``err``, if any."""
    state = _state_id(err)
    if state is None:
        return None
    exact, by_state = _state_labels()
    return exact.get((state, _token_type(err))) or by_state.get(state)


def _state_id(err: UnexpectedInput) -> int | None:
    state = getattr(err, "state", None)
    state = getattr(state, "position", state)  # Lark >= 1.2 hands over a ParserState
    return state if isinstance(state, int) else None


def _token_type(err: UnexpectedInput) -> str:
    if isinstance(err, UnexpectedToken):
        return str(err.token.type)
    return "<char>"


_TERMINAL_WORDS = {
    "NAME": "a name",
    "NUMBER": "a number",
    "NAN": "a number",
    "INF": "a number",
    "STRING": "a string",
    "BOOL": "true or false",
    "COMPARISON": "a comparison (<, <=, ==, !=, >=, >)",
    "ROWS": "cell",  # well-formed table lines read whole begin with a cell, as CELL says
    "$END": "the end of the file",
}


def describe_terminal(name: str) -> str:
    """A terminal as a reader would name it: ``'}'``, ``a name``, ``'then'``."""
    if name in _TERMINAL_WORDS:
        return _TERMINAL_WORDS[name]
    from fuzzydsl.lang.parser import grammar

    try:
        pattern = grammar().get_terminal(name).pattern
    except KeyError:
        return name.lower()
    return repr(pattern.value) if pattern.type == "str" else name.lower()


def _expected(names: object) -> str:
    words = sorted({describe_terminal(str(n)) for n in (names or ())})  # type: ignore[union-attr]
    if len(words) > 8:
        words = words[:8] + ["..."]
    return ", ".join(words)


_LEXEME = re.compile(r'"[^"\n]*"?|[A-Za-z_][A-Za-z0-9_]*|[0-9][A-Za-z0-9_.]*|=>|[<>=!]=|\S')


def _lexeme(text: str, tok: Token) -> str:
    """What the reader sees at the token: the root lexer's fallback may hand over a long
    ``ROWS`` match, of which only the first word is the culprit."""
    if tok.type != "ROWS":
        return str(tok)
    pos = tok.start_pos or 0
    while pos < len(text) and text[pos].isspace():
        pos += 1
    m = _LEXEME.match(text, pos)
    return m.group() if m else str(tok)[:1]


_KEYWORD_WORDS = frozenset({"and", "or", "then", "if", "is", "with"})

def _keyword_hint(word: str, accepts: object) -> str | None:
    """``did you mean 'defuzzify'?`` for a word written where keywords were expected."""
    import difflib

    from fuzzydsl.lang.parser import grammar

    keywords: list[str] = []
    for name in accepts or ():  # type: ignore[union-attr]
        try:
            pattern = grammar().get_terminal(str(name)).pattern
        except KeyError:
            continue
        if pattern.type == "str" and pattern.value.isidentifier():
            keywords.append(pattern.value)
    if not keywords:
        return None
    alias = KEYWORD_ALIASES.get(word.lower())
    if alias in keywords:
        return f"did you mean '{alias}'?"
    close = difflib.get_close_matches(word.lower(), keywords, n=1, cutoff=0.6)
    return f"did you mean '{close[0]}'?" if close else None


def _proposition_words(err: UnexpectedToken) -> list[Token] | None:
    """The tokens of the proposition just reduced before the error, if the stack ends in one."""
    from lark import Tree

    parser = getattr(err, "interactive_parser", None)
    stack = getattr(getattr(parser, "parser_state", None), "value_stack", None)
    if not stack or not isinstance(stack[-1], Tree):
        return None
    node = stack[-1]
    while isinstance(node, Tree) and node.data != "proposition" and node.children:
        node = node.children[-1]  # the rightmost proposition of an and/or chain
    if not isinstance(node, Tree) or node.data != "proposition":
        return None
    return [t for t in node.children if isinstance(t, Token)]


def _missing_connective(err: UnexpectedToken) -> tuple[Token, str] | None:
    """``x is hi y is big``: the word (``y``) before which an and/or/then is missing."""
    words = _proposition_words(err)
    if not words or len(words) < 4:
        return None
    for k in range(2, len(words)):
        if str(words[k]) == "is":
            second = words[k - 1]
            head = " ".join(str(w) for w in words[: k - 1])
            head = f"{words[0]} is {head.split(' ', 1)[1]}"
            return second, (f"'{head}' is followed by '{second} is ...': write 'and', 'or' "
                            f"or 'then' between them ({PROPOSITION_FORM})")
    return None


def _previous_token(err: UnexpectedToken) -> Token | None:
    parser = getattr(err, "interactive_parser", None)
    stack = getattr(getattr(parser, "parser_state", None), "value_stack", None)
    if stack and isinstance(stack[-1], Token):
        return stack[-1]
    return None


def _previous_word(err: UnexpectedToken) -> str | None:
    """The NAME token just before the error, if the parser state shows one."""
    parser = getattr(err, "interactive_parser", None)
    stack = getattr(getattr(parser, "parser_state", None), "value_stack", None)
    if stack:
        last = stack[-1]
        if isinstance(last, Token) and last.type == "NAME":
            return str(last)
    return None


def source_context(text: str, line: int, column: int) -> str:
    """The source line and a caret under ``column`` (both 1-based)."""
    lines = text.split("\n")
    if not 1 <= line <= len(lines):
        return ""
    src = lines[line - 1].rstrip("\r")
    if len(src) > 200:  # keep the caret visible on very long lines
        start = max(0, column - 100)
        src, column = src[start : start + 200], column - start
    pad = "".join("\t" if ch == "\t" else " " for ch in src[: max(0, column - 1)])
    return f"  {src}\n  {pad}^"


def _end_position(text: str) -> tuple[int, int]:
    body = text.rstrip()
    line = body.count("\n") + 1
    column = len(body) - (body.rfind("\n") + 1) + 1
    return line, column


def syntax_error(err: UnexpectedInput, text: str, filename: str) -> FzError:
    """The :class:`FzError` for a Lark syntax error in ``text``."""
    line, column = getattr(err, "line", 0) or 0, getattr(err, "column", 0) or 0
    label = label_for(err)
    if isinstance(err, UnexpectedCharacters):
        char = text[err.pos_in_stream] if 0 <= err.pos_in_stream < len(text) else ""
        if char == '"':
            message = "unterminated string"
            hint = "a string ends with '\"' on the same line; write \\n for a line break"
        else:
            message = f"unexpected character {char!r}"
            hint = None
            allowed = getattr(err, "allowed", None)
            if label:
                message = f"{label} (found {char!r})"
            elif allowed:
                hint = f"expected {_expected(allowed)}"
    elif isinstance(err, UnexpectedToken):
        tok = err.token
        if tok.type == "$END":
            line, column = _end_position(text)
            message = "unexpected end of file"
            hint = f"expected {_expected(err.accepts or err.expected)}"
            if label and label != "unexpected text after the end of the system":
                hint = label
        else:
            found = repr(_lexeme(text, tok))
            if label:
                message = f"{label}, found {found}"
                hint = None
            else:
                message = f"unexpected {found}"
                hint = f"expected {_expected(err.accepts or err.expected)}"
            previous = _previous_word(err)
            prev_tok = _previous_token(err)
            missing = _missing_connective(err) if "THEN" in (err.accepts or ()) else None
            if previous in _KEYWORD_WORDS:
                hint = f"'{previous}' was read as a name here; {PROPOSITION_FORM}"
            elif (previous in HEDGES and prev_tok is not None and tok.type == "NAME"
                  and "IS" in (err.accepts or ())):
                # `and not x is a`: the hedge came before the variable
                line, column = prev_tok.line or line, prev_tok.column or column
                message = (f"'{previous}' goes after 'is': write '{tok} is {previous} ...'")
                hint = PROPOSITION_FORM
            elif missing is not None:
                word, hint = missing
                line, column = word.line or line, word.column or column
                message = f"missing 'and', 'or' or 'then' before '{word}'"
            elif label is not None and ("'is'" in label or "proposition" in label):
                hint = PROPOSITION_FORM
            elif tok.type == "NAME":
                hint = _keyword_hint(str(tok), err.accepts or err.expected) or hint
    else:  # pragma: no cover - Lark's LALR raises only the two above
        message, hint = "syntax error", None
    if line <= 0:
        line, column = _end_position(text)
    return FzError(message, Span(filename, line, column), hint, source_context(text, line, column))
