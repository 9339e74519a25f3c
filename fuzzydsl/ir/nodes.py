"""The IR: plain frozen dataclasses describing a fuzzy system, independent of any backend.

Conventions
-----------
* Names are identifiers (``[A-Za-z_][A-Za-z0-9_]*``).
* Enumerated fields (term kinds, norms, defuzzifiers, hedges ...) hold canonical lower
  snake-case names listed in :mod:`fuzzydsl.ir.names`; aliases (MATLAB names, fuzzylite class
  names) are mapped to these by the front ends.
* Term parameters are stored in fuzzylite's order and meaning (e.g. ``bell`` is
  ``center, width, slope``), whatever the source syntax.
* ``span`` fields locate a node in its source file; they never take part in equality, so
  ``parse(print(ir)) == ir`` holds.
* NaN is canonicalised to the single object :data:`math.nan` so that equal systems compare equal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING

from fuzzydsl.errors import Span

if TYPE_CHECKING:
    from fuzzydsl.ir.table_rows import TableRows


def _canon_float(x: float) -> float:
    x = float(x)
    return math.nan if x != x else x


def _canon_floats(obj: object, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if isinstance(value, tuple):
            object.__setattr__(obj, name, tuple(_canon_float(v) for v in value))
        elif value is not None:
            object.__setattr__(obj, name, _canon_float(value))


def _span() -> Span | None:
    return field(default=None, compare=False, repr=False)  # type: ignore[return-value]


# ---------------------------------------------------------------- arithmetic expressions
# Used by ``function`` terms (and by nothing else): a formula over the point ``x`` (the
# variable's own value) and the current values of the system's variables.


@dataclass(frozen=True)
class Num:
    """A numeric literal."""

    value: float
    span: Span | None = _span()

    def __post_init__(self) -> None:
        _canon_floats(self, "value")


@dataclass(frozen=True)
class Name:
    """A reference: ``x`` (the point), a variable name, or a constant such as ``pi``/``e``."""

    name: str
    span: Span | None = _span()


@dataclass(frozen=True)
class Unary:
    """``op operand`` with op in ``-``, ``+``, ``!`` (logical not)."""

    op: str
    operand: Expr
    span: Span | None = _span()


@dataclass(frozen=True)
class Binary:
    """``left op right`` with op in ``+ - * / % ^ and or``."""

    op: str
    left: Expr
    right: Expr
    span: Span | None = _span()


@dataclass(frozen=True)
class Call:
    """``fn(args...)`` with fn from :data:`fuzzydsl.ir.names.FUNCTIONS`."""

    fn: str
    args: tuple[Expr, ...]
    span: Span | None = _span()


Expr = Num | Name | Unary | Binary | Call


# ---------------------------------------------------------------- terms and variables


@dataclass(frozen=True)
class Term:
    """A linguistic term: a membership function (or a Sugeno/Tsukamoto consequent).

    ``params`` are in fuzzylite's order; ``height`` scales the membership (fuzzylite's optional
    last parameter). ``expr`` is set only for ``kind == "function"``. For ``linear`` the params
    are one coefficient per input variable (in declaration order) followed by the constant.
    """

    name: str
    kind: str
    params: tuple[float, ...] = ()
    height: float = 1.0
    expr: Expr | None = None
    span: Span | None = _span()

    def __post_init__(self) -> None:
        _canon_floats(self, "params", "height")


@dataclass(frozen=True)
class TermSet:
    """``terms NAME { term ... }``: terms that variables declared with ``uses NAME`` share."""

    name: str
    terms: tuple[Term, ...] = ()
    span: Span | None = _span()


@dataclass(frozen=True)
class InputVariable:
    """An input: a range ``[minimum, maximum]`` and its terms.

    ``lock_range`` clamps the input value into the range before fuzzification (fuzzylite).

    How it was written (for printing back; :func:`fuzzydsl.passes.reuse.expand_reuse` drops
    it): ``uses`` names the term sets whose terms open ``terms`` (in order, expanded);
    ``declared_with`` lists the variables declared in the same block (``input a, b [..]``),
    itself included, empty when declared alone.
    """

    name: str
    minimum: float
    maximum: float
    terms: tuple[Term, ...] = ()
    lock_range: bool = False
    enabled: bool = True
    description: str = ""
    uses: tuple[str, ...] = ()
    declared_with: tuple[str, ...] = ()
    span: Span | None = _span()

    def __post_init__(self) -> None:
        _canon_floats(self, "minimum", "maximum")


@dataclass(frozen=True)
class Defuzzifier:
    """How an output's fuzzy set becomes a number.

    ``kind``: centroid, bisector, smallest_of_maximum, largest_of_maximum, mean_of_maximum
    (integral: sampled at ``resolution`` points on ``grid``), weighted_average, weighted_sum
    (``weighting``: automatic, takagi_sugeno, tsukamoto).

    ``grid``: ``midpoint`` (fuzzylite: ``x_i = min + (i + 0.5) dx``, ``dx = (max-min)/res``)
    or ``linspace`` (MATLAB: ``res`` points from min to max, both ends included).
    ``None`` for resolution/grid means "the default" (fuzzylite's 1000 and midpoint).
    """

    kind: str
    resolution: int | None = None
    grid: str | None = None
    weighting: str | None = None
    span: Span | None = _span()


@dataclass(frozen=True)
class OutputVariable:
    """An output: range, terms, aggregation, defuzzifier and the fuzzylite output options.

    ``default`` is returned when no rule fires (may be NaN); ``lock_previous`` returns the
    previous valid output instead (state); ``lock_range`` clamps the defuzzified value.
    ``uses`` and ``declared_with``: as for :class:`InputVariable`.
    """

    name: str
    minimum: float
    maximum: float
    terms: tuple[Term, ...] = ()
    defuzzifier: Defuzzifier | None = None
    aggregation: str | None = None
    default: float = math.nan
    lock_previous: bool = False
    lock_range: bool = False
    enabled: bool = True
    description: str = ""
    uses: tuple[str, ...] = ()
    declared_with: tuple[str, ...] = ()
    span: Span | None = _span()

    def __post_init__(self) -> None:
        _canon_floats(self, "minimum", "maximum", "default")


# ---------------------------------------------------------------- rules


@dataclass(frozen=True)
class Proposition:
    """``variable is [hedges...] term``; ``term`` is None when the last hedge is ``any``.

    Hedges are listed outermost first as written: ``x is not very small`` has
    ``hedges == ("not", "very")`` and means ``not(very(small(x)))``.
    """

    variable: str
    term: str | None
    hedges: tuple[str, ...] = ()
    span: Span | None = _span()


@dataclass(frozen=True)
class And:
    """Conjunction of two antecedents (the rule block's t-norm)."""

    left: Antecedent
    right: Antecedent
    span: Span | None = _span()


@dataclass(frozen=True)
class Or:
    """Disjunction of two antecedents (the rule block's s-norm)."""

    left: Antecedent
    right: Antecedent
    span: Span | None = _span()


Antecedent = Proposition | And | Or


@dataclass(frozen=True)
class Rule:
    """``if antecedent then consequents... with weight``.

    Each consequent is a :class:`Proposition` on an output variable (hedges allowed, no ``any``).
    """

    antecedent: Antecedent
    consequents: tuple[Proposition, ...]
    weight: float = 1.0
    enabled: bool = True
    span: Span | None = _span()

    def __post_init__(self) -> None:
        _canon_floats(self, "weight")


@dataclass(frozen=True)
class Cell:
    """One cell of a rule table: a term (with hedges), optionally naming its own variable.

    ``variable`` is None when the cell takes the column's variable; it is set for cells such
    as ``e_x N`` under a column labelled ``e`` (the paper's Table II).
    """

    term: str
    hedges: tuple[str, ...] = ()
    variable: str | None = None
    span: Span | None = _span()


@dataclass(frozen=True)
class TableRow:
    """A row: one cell per column (None for ``/`` = don't care) and a weight."""

    inputs: tuple[Cell | None, ...]
    outputs: tuple[Cell | None, ...]
    weight: float = 1.0
    span: Span | None = _span()

    def __post_init__(self) -> None:
        _canon_floats(self, "weight")


@dataclass(frozen=True)
class RuleTable:
    """A rule table as the paper prints them: header of input and output columns, one rule a row.

    Column headers are variable names, or labels (not variables) whose cells each name their
    variable. Each row means ``if c1 and c2 and ... then o1 and o2 ...`` over its non-``/``
    cells, joined with the block's conjunction. The rows are stored by column
    (:class:`fuzzydsl.ir.table_rows.TableRows`): a big table is a few tuples, not an object
    per cell.
    """

    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    rows: TableRows  # a sequence of TableRow; a tuple of them is converted
    span: Span | None = _span()

    def __post_init__(self) -> None:
        from fuzzydsl.ir.table_rows import TableRows  # it builds on Cell and TableRow

        if not isinstance(self.rows, TableRows):
            object.__setattr__(self, "rows", TableRows.from_rows(self.rows))


RuleItem = Rule | RuleTable


@dataclass(frozen=True)
class Activation:
    """Rule activation method (fuzzylite): general, first, last, highest, lowest,
    proportional, threshold. ``params``: first/last ``(loops, threshold)``, highest/lowest
    ``(n,)``, threshold ``(value,)`` with ``comparison`` in ``< <= == != >= >``."""

    kind: str = "general"
    params: tuple[float, ...] = ()
    comparison: str | None = None
    span: Span | None = _span()

    def __post_init__(self) -> None:
        _canon_floats(self, "params")


@dataclass(frozen=True)
class RuleBlock:
    """A block of rules sharing operators. ``None`` operators mean "not set" (fuzzylite's
    ``none``); using an operator that is not set is a validation error."""

    name: str = ""
    items: tuple[RuleItem, ...] = ()
    conjunction: str | None = None
    disjunction: str | None = None
    implication: str | None = None
    activation: Activation | None = None
    enabled: bool = True
    description: str = ""
    span: Span | None = _span()


# ---------------------------------------------------------------- verification declarations


@dataclass(frozen=True)
class Property:
    """A declared property the rule base must keep, checked by ``fuzzydsl test``.

    ``kind``: ``odd`` / ``even`` (output in the listed inputs, mirrored about the range centre
    or about ``args[0]`` if given), ``monotone`` (``direction`` increasing/decreasing, in one
    input, optionally restricted to ``args == (lo, hi)``), ``bounded`` (``args == (lo, hi)``),
    ``lipschitz`` (``args == (L,)``, optionally over the listed inputs).
    """

    kind: str
    output: str
    inputs: tuple[str, ...] = ()
    args: tuple[float, ...] = ()
    direction: str | None = None
    span: Span | None = _span()

    def __post_init__(self) -> None:
        _canon_floats(self, "args")


@dataclass(frozen=True)
class Suppression:
    """``allow CHECK [TARGET] "reason"``: a justified linter finding to silence."""

    check: str
    target: str | None = None
    reason: str = ""
    span: Span | None = _span()


# ---------------------------------------------------------------- the system


@dataclass(frozen=True)
class System:
    """A whole fuzzy inference system.

    ``kind``: mamdani, larsen, takagi_sugeno, tsukamoto, inverse_tsukamoto, hybrid, or None to
    infer it from the outputs (as fuzzylite does). Evaluation order: rule blocks in order,
    then outputs in order. ``lint_epsilon`` (``lint epsilon E`` in ``.fz``) is the threshold
    of the linter's incompleteness and coverage checks for this file (None: the default).
    ``term_sets``: the named term sets as written (their terms are already in the variables
    that use them).
    """

    name: str
    inputs: tuple[InputVariable, ...] = ()
    outputs: tuple[OutputVariable, ...] = ()
    blocks: tuple[RuleBlock, ...] = ()
    kind: str | None = None
    description: str = ""
    properties: tuple[Property, ...] = ()
    suppressions: tuple[Suppression, ...] = ()
    lint_epsilon: float | None = None
    term_sets: tuple[TermSet, ...] = ()
    span: Span | None = _span()

    def __post_init__(self) -> None:
        _canon_floats(self, "lint_epsilon")

    # convenience look-ups (not part of the data)
    def input(self, name: str) -> InputVariable:
        for v in self.inputs:
            if v.name == name:
                return v
        raise KeyError(name)

    def output(self, name: str) -> OutputVariable:
        for v in self.outputs:
            if v.name == name:
                return v
        raise KeyError(name)

    def variable(self, name: str) -> InputVariable | OutputVariable:
        for v in (*self.inputs, *self.outputs):
            if v.name == name:
                return v
        raise KeyError(name)

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.inputs)

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.outputs)

    # Notebooks show a system as its term plot (matplotlib imported only when asked).
    def _repr_png_(self) -> bytes:
        from fuzzydsl.plot import figure_bytes

        return figure_bytes(self, "png")

    def _repr_svg_(self) -> str:
        from fuzzydsl.plot import figure_bytes

        return figure_bytes(self, "svg").decode("utf-8")


NODE_TYPES: tuple[type, ...] = (
    Num, Name, Unary, Binary, Call, Term, TermSet, InputVariable, Defuzzifier,
    OutputVariable,
    Proposition, And, Or, Rule, Cell, TableRow, RuleTable, Activation, RuleBlock, Property,
    Suppression, System, Span,
)


def node_fields(node: object) -> tuple[str, ...]:
    """The data fields of a node (span excluded)."""
    return tuple(f.name for f in fields(node) if f.name != "span")  # type: ignore[arg-type]
