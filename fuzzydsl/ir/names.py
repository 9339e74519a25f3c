"""Canonical names of everything enumerated in the IR, with their accepted aliases.

Front ends map aliases (fuzzylite class names, MATLAB names, short forms) to the canonical
lower snake-case name with :func:`canonical`. Parameter-order conversions for MATLAB aliases
are described in :data:`MATLAB_TERMS`.
"""

from __future__ import annotations

import re

# term kind -> number of parameters (None = variable: discrete pairs, linear coefficients)
TERM_ARITY: dict[str, int | None] = {
    "triangle": 3,
    "trapezoid": 4,
    "rectangle": 2,
    "discrete": None,
    "semi_ellipse": 2,
    "bell": 3,
    "cosine": 2,
    "gaussian": 2,
    "gaussian_product": 4,
    "pi_shape": 4,
    "sigmoid_difference": 4,
    "sigmoid_product": 4,
    "spike": 2,
    "arc": 2,
    "binary": 2,
    "concave": 2,
    "ramp": 2,
    "sigmoid": 2,
    "s_shape": 2,
    "z_shape": 2,
    "constant": 1,
    "linear": None,
    "function": 0,
}

TERM_KINDS: tuple[str, ...] = tuple(TERM_ARITY)

# fuzzylite parameter names, for messages and docs
TERM_PARAMS: dict[str, tuple[str, ...]] = {
    "triangle": ("vertex_a", "vertex_b", "vertex_c"),
    "trapezoid": ("vertex_a", "vertex_b", "vertex_c", "vertex_d"),
    "rectangle": ("start", "end"),
    "discrete": ("x1", "y1", "..."),
    "semi_ellipse": ("start", "end"),
    "bell": ("center", "width", "slope"),
    "cosine": ("center", "width"),
    "gaussian": ("mean", "standard_deviation"),
    "gaussian_product": ("mean_a", "standard_deviation_a", "mean_b", "standard_deviation_b"),
    "pi_shape": ("bottom_left", "top_left", "top_right", "bottom_right"),
    "sigmoid_difference": ("left", "rising", "falling", "right"),
    "sigmoid_product": ("left", "rising", "falling", "right"),
    "spike": ("center", "width"),
    "arc": ("start", "end"),
    "binary": ("start", "direction"),
    "concave": ("inflection", "end"),
    "ramp": ("start", "end"),
    "sigmoid": ("inflection", "slope"),
    "s_shape": ("start", "end"),
    "z_shape": ("start", "end"),
    "constant": ("value",),
    "linear": ("c1", "...", "constant"),
    "function": (),
}

# alias -> canonical term kind (fuzzylite class names; lower-cased before lookup)
TERM_ALIASES: dict[str, str] = {
    "semiellipse": "semi_ellipse",
    "gaussianproduct": "gaussian_product",
    "pishape": "pi_shape",
    "sigmoiddifference": "sigmoid_difference",
    "sigmoidproduct": "sigmoid_product",
    "sshape": "s_shape",
    "zshape": "z_shape",
}

# MATLAB names: canonical kind and the permutation taking MATLAB params to fuzzylite params
# (fuzzylite_params[i] = matlab_params[perm[i]]).
MATLAB_TERMS: dict[str, tuple[str, tuple[int, ...]]] = {
    "trimf": ("triangle", (0, 1, 2)),
    "trapmf": ("trapezoid", (0, 1, 2, 3)),
    "gaussmf": ("gaussian", (1, 0)),  # gaussmf(sigma, c) -> gaussian(c, sigma)
    "gauss2mf": ("gaussian_product", (1, 0, 3, 2)),  # (s1, c1, s2, c2) -> (c1, s1, c2, s2)
    "gbellmf": ("bell", (2, 0, 1)),  # (a, b, c) -> bell(center=c, width=a, slope=b)
    "sigmf": ("sigmoid", (1, 0)),  # (a, c) -> sigmoid(inflection=c, slope=a)
    "dsigmf": ("sigmoid_difference", (1, 0, 2, 3)),  # (a1, c1, a2, c2) -> (c1, a1, a2, c2)
    "psigmf": ("sigmoid_product", (1, 0, 2, 3)),  # (a1, c1, a2, c2) -> (c1, a1, a2, c2)
    "smf": ("s_shape", (0, 1)),
    "zmf": ("z_shape", (0, 1)),
    "pimf": ("pi_shape", (0, 1, 2, 3)),
}

TNORMS: tuple[str, ...] = (
    "minimum",
    "algebraic_product",
    "bounded_difference",
    "drastic_product",
    "einstein_product",
    "hamacher_product",
    "nilpotent_minimum",
)
SNORMS: tuple[str, ...] = (
    "maximum",
    "algebraic_sum",
    "bounded_sum",
    "drastic_sum",
    "einstein_sum",
    "hamacher_sum",
    "nilpotent_maximum",
    "normalized_sum",
    "unbounded_sum",
)
NORM_ALIASES: dict[str, str] = {
    "min": "minimum",
    "prod": "algebraic_product",
    "product": "algebraic_product",
    "max": "maximum",
    "sum": "unbounded_sum",
    "probor": "algebraic_sum",
}

HEDGES: tuple[str, ...] = ("not", "very", "somewhat", "extremely", "seldom", "any")

#: power hedges (Octave's fuzzy-logic-toolkit rule codes): ``pow_K`` is ``y ** K`` and
#: ``root_K`` is ``y ** (1 / K)``, ``K`` a positive decimal written with ``_`` for its point
#: (``pow_3``, ``pow_1_5``, ``root_3``)
_POWER_HEDGE = re.compile(r"(pow|root)_([0-9]+)(?:_([0-9]+))?\Z")


def power_hedge(name: str) -> float | None:
    """The exponent of a power hedge name (``pow_1_5`` -> 1.5, ``root_2`` -> 0.5), else None."""
    m = _POWER_HEDGE.match(name)
    if m is None:
        return None
    k = float(m.group(2) + ("." + m.group(3) if m.group(3) else ""))
    if k <= 0.0:
        return None
    return k if m.group(1) == "pow" else 1.0 / k


def power_hedge_name(kind: str, tenths: int) -> str:
    """``pow``/``root`` hedge name for the exponent ``tenths / 10`` (> 0)."""
    whole, frac = divmod(int(tenths), 10)
    return f"{kind}_{whole}" + (f"_{frac}" if frac else "")


def is_hedge(name: str) -> bool:
    """A named hedge of :data:`HEDGES` or a power hedge."""
    return name in HEDGES or power_hedge(name) is not None

DEFUZZIFIERS: tuple[str, ...] = (
    "centroid",
    "bisector",
    "smallest_of_maximum",
    "largest_of_maximum",
    "mean_of_maximum",
    "weighted_average",
    "weighted_sum",
)
INTEGRAL_DEFUZZIFIERS: tuple[str, ...] = DEFUZZIFIERS[:5]
DEFUZZIFIER_ALIASES: dict[str, str] = {
    "som": "smallest_of_maximum",
    "lom": "largest_of_maximum",
    "mom": "mean_of_maximum",
    "wtaver": "weighted_average",
    "wtsum": "weighted_sum",
}
WEIGHTINGS: tuple[str, ...] = ("automatic", "takagi_sugeno", "tsukamoto")
#: ``exact``: no grid, the closed-form integral (fuzzydsl.semantics.exact)
GRIDS: tuple[str, ...] = ("midpoint", "linspace", "trapezoid", "exact")
DEFAULT_RESOLUTION = 1000  # fuzzylite's default

#: Optional settings and their defaults (fuzzylite's): the one list that docs/language.md,
#: ``fmt`` (which leaves a setting at its default out) and the exports follow.
SETTING_DEFAULTS: dict[str, object] = {
    "description": "", "enabled": True, "lock_range": False, "height": 1.0,
    "resolution": DEFAULT_RESOLUTION, "grid": "midpoint", "weighting": "automatic",
    "default": float("nan"), "lock_previous": False, "activation": "general",
}
#: Settings without a default: required where the system uses them (``check`` says where).
REQUIRED_WHERE_USED: tuple[str, ...] = ("defuzzify", "aggregate", "and", "or", "implication")

ACTIVATIONS: tuple[str, ...] = (
    "general",
    "first",
    "last",
    "highest",
    "lowest",
    "proportional",
    "threshold",
)
COMPARISONS: tuple[str, ...] = ("<", "<=", "==", "!=", ">=", ">")

SYSTEM_KINDS: tuple[str, ...] = (
    "mamdani",
    "larsen",
    "takagi_sugeno",
    "tsukamoto",
    "inverse_tsukamoto",
    "hybrid",
)

# functions allowed in ``function`` terms: name -> arity
FUNCTIONS: dict[str, int] = {
    **{f: 1 for f in (
        "abs", "fabs", "acos", "asin", "atan", "ceil", "cos", "cosh", "exp", "floor", "log",
        "log10", "round", "sin", "sinh", "sqrt", "tan", "tanh", "log1p", "expm1", "acosh",
        "asinh", "atanh", "not",
    )},
    **{f: 2 for f in (
        "atan2", "fmod", "pow", "max", "min", "eq", "neq", "lt", "le", "gt", "ge", "and", "or",
        "hypot",
    )},
}
CONSTANTS: dict[str, float] = {"pi": 3.141592653589793, "e": 2.718281828459045}

PROPERTY_KINDS: tuple[str, ...] = ("odd", "even", "monotone", "bounded", "lipschitz")
LINT_CHECKS: tuple[str, ...] = (
    "incomplete",
    "contradiction",
    "redundant",
    "subsumed",
    "unused_term",
    "unused_variable",
    "unreached_term",
    "unread_input",
    "coverage_gap",
)

#: One line per lint check (``fuzzydsl lint --list``, docs/language.md).
LINT_DESCRIPTIONS: dict[str, str] = {
    "incomplete": "a point of the input box where no rule concluding an output fires above "
                  "epsilon (witness given)",
    "contradiction": "two rules with the same antecedent conclude different terms of an output",
    "redundant": "a rule duplicates an earlier one (same antecedent and conclusions)",
    "subsumed": "a rule whose antecedent is covered by a more general rule concluding the same",
    "unused_term": "an input term that no enabled rule reads",
    "unused_variable": "an output that no enabled rule concludes (it always takes its default)",
    "unreached_term": "an output term that no enabled rule concludes",
    "unread_input": "an input that no rule reads and no term formula depends on",
    "coverage_gap": "a stretch of an input's range where no term reaches epsilon",
}

_CAMEL = re.compile(r"(?<=[a-z0-9])(?=[A-Z])")


def snake(name: str) -> str:
    """``SmallestOfMaximum`` -> ``smallest_of_maximum``; ``einstein-sum`` -> ``einstein_sum``."""
    return _CAMEL.sub("_", name.strip()).replace("-", "_").replace(" ", "_").lower()


def canonical(
    name: str, choices: tuple[str, ...], aliases: dict[str, str] | None = None
) -> str | None:
    """The canonical spelling of ``name`` among ``choices`` (case/camel-insensitive), or None."""
    s = snake(name)
    if s in choices:
        return s
    flat = s.replace("_", "")
    for c in choices:
        if c.replace("_", "") == flat:
            return c
    if aliases:
        hit = aliases.get(s) or aliases.get(flat) or aliases.get(name.strip().lower())
        if hit in choices:
            return hit
    return None


IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def is_identifier(name: str) -> bool:
    """True when ``name`` is a plain identifier (letters, digits, underscore; not leading digit)."""
    return bool(IDENTIFIER.match(name))
