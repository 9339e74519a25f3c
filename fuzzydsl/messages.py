"""Message texts that several readers of ``.fz`` share (the parser's syntax errors, the table
reader, the validator), so that each mistake is worded once whichever stage meets it."""

from __future__ import annotations

#: The form of a proposition, quoted by every message about one.
PROPOSITION_FORM = "a proposition is 'VAR is [not] [HEDGE ...] TERM'"

#: Messages about rule tables (format fields in braces).
TABLE_MESSAGES: dict[str, str] = {
    "unknown_column": "column '{header}' is not a declared {side} variable, and its cell does "
                      "not name one",
    "empty_table": "rule table without rows",
    "empty_block": "{label} has no rules",
}

#: Words people write for a keyword (fuzzylite's and MATLAB's names of the settings).
KEYWORD_ALIASES: dict[str, str] = {
    "aggregation": "aggregate", "accumulation": "aggregate", "defuzzifier": "defuzzify",
    "defuzzification": "defuzzify", "conjunction": "and", "disjunction": "or",
    "implies": "implication", "inputvariable": "input", "outputvariable": "output",
    "ruleblock": "rules", "engine": "system",
}
