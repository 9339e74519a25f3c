"""Full rule tables for scale tests and benchmarks: every combination of input terms, one rule
each, as ``.fz`` text (a table) and the same system as ``.fll`` text.

The default is the 15,552-rule system of issue 13: five inputs with six triangles, one with
two, one output with seven triangles, centroid at resolution 101. Triangles form a strong
partition of [-1, 1] (neighbours cross at 0.5), so a point activates at most two terms per
input. The output term of a rule depends on the sum of its input term indices, as a typical
hand-written table does.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

ISSUE_TERMS = (6, 6, 6, 6, 6, 2)


def _triangles(n: int, lo: float = -1.0, hi: float = 1.0) -> list[tuple[float, float, float]]:
    step = (hi - lo) / (n - 1)
    return [(lo + (i - 1) * step, lo + i * step, lo + (i + 1) * step) for i in range(n)]


def _fmt(x: float) -> str:
    return repr(round(x, 12) + 0.0)


def _consequent(idx: Sequence[int], sizes: Sequence[int], n_out: int) -> int:
    # the normalised sum of term indices, mapped onto the output terms
    total = sum(i / (s - 1) for i, s in zip(idx, sizes, strict=True))
    return min(n_out - 1, round(total / len(sizes) * (n_out - 1)))


def full_table_fz(sizes: Sequence[int] = ISSUE_TERMS, n_out: int = 7,
                  resolution: int = 101, name: str = "full_table") -> str:
    """A Mamdani system with one full table over inputs of ``sizes`` triangles."""
    lines = [f"system {name} {{", "  kind mamdani", ""]
    for k, n in enumerate(sizes):
        lines.append(f"  input x{k} [-1, 1] {{")
        for j, (a, b, c) in enumerate(_triangles(n)):
            lines.append(f"    term t{j} = triangle({_fmt(a)}, {_fmt(b)}, {_fmt(c)})")
        lines.append("  }")
    lines.append("  output y [-1, 1] {")
    lines.append(f"    defuzzify centroid resolution {resolution}")
    lines.append("    aggregate maximum")
    lines.append("    default 0")
    for j, (a, b, c) in enumerate(_triangles(n_out)):
        lines.append(f"    term o{j} = triangle({_fmt(a)}, {_fmt(b)}, {_fmt(c)})")
    lines.append("  }")
    lines += ["  rules {", "    and minimum", "    implication minimum", "    table {"]
    lines.append("      " + " | ".join(f"x{k}" for k in range(len(sizes))) + " => y")
    for idx in itertools.product(*(range(n) for n in sizes)):
        cells = " | ".join(f"t{i}" for i in idx)
        lines.append(f"      {cells} => o{_consequent(idx, sizes, n_out)}")
    lines += ["    }", "  }", "}", ""]
    return "\n".join(lines)


def full_table_fll(sizes: Sequence[int] = ISSUE_TERMS, n_out: int = 7,
                   resolution: int = 101, name: str = "full_table") -> str:
    """The same system as :func:`full_table_fz`, in fuzzylite's ``.fll``."""
    out = [f"Engine: {name}"]
    for k, n in enumerate(sizes):
        out += [f"InputVariable: x{k}", "  enabled: true", "  range: -1.000 1.000",
                "  lock-range: false"]
        for j, (a, b, c) in enumerate(_triangles(n)):
            out.append(f"  term: t{j} Triangle {_fmt(a)} {_fmt(b)} {_fmt(c)}")
    out += ["OutputVariable: y", "  enabled: true", "  range: -1.000 1.000",
            "  lock-range: false", "  aggregation: Maximum",
            f"  defuzzifier: Centroid {resolution}", "  default: 0.000",
            "  lock-previous: false"]
    for j, (a, b, c) in enumerate(_triangles(n_out)):
        out.append(f"  term: o{j} Triangle {_fmt(a)} {_fmt(b)} {_fmt(c)}")
    out += ["RuleBlock: rules", "  enabled: true", "  conjunction: Minimum",
            "  disjunction: none", "  implication: Minimum", "  activation: General"]
    for idx in itertools.product(*(range(n) for n in sizes)):
        ante = " and ".join(f"x{k} is t{i}" for k, i in enumerate(idx))
        out.append(f"  rule: if {ante} then y is o{_consequent(idx, sizes, n_out)}")
    return "\n".join(out) + "\n"
