"""The fuzzydsl IR: frozen dataclasses (no numpy, no jinja2), JSON and canonical names."""

from fuzzydsl.ir.nodes import (
    Activation,
    And,
    Antecedent,
    Binary,
    Call,
    Cell,
    Defuzzifier,
    Expr,
    InputVariable,
    Name,
    Num,
    Or,
    OutputVariable,
    Property,
    Proposition,
    Rule,
    RuleBlock,
    RuleItem,
    RuleTable,
    Suppression,
    System,
    TableRow,
    Term,
    TermSet,
    Unary,
)

__all__ = [
    "Activation", "And", "Antecedent", "Binary", "Call", "Cell", "Defuzzifier", "Expr",
    "InputVariable", "Name", "Num", "Or", "OutputVariable", "Property", "Proposition", "Rule",
    "RuleBlock", "RuleItem", "RuleTable", "Suppression", "System", "TableRow", "Term", "TermSet",
    "Unary",
]
