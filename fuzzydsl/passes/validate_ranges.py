"""Warnings: what is legal but most likely not meant (``fuzzydsl check`` prints them).

Terms that are zero over their whole variable's range, Takagi–Sugeno constants outside the
output's range, property intervals reaching past the input's range, rule blocks and tables
without rules. Each names the place; none stops the file from loading (inputs may legally lie
outside their range, so a term out there may be on purpose).
"""

from __future__ import annotations

import math

import numpy as np

from fuzzydsl.errors import FzWarning
from fuzzydsl.ir import nodes as ir
from fuzzydsl.messages import TABLE_MESSAGES

# Points per range when looking for a term's non-zero part (plus the term's breakpoints).
_SAMPLES = 1001
_SHAPELESS = frozenset({"linear", "function", "constant"})


def term_warnings(v: ir.InputVariable | ir.OutputVariable) -> list[FzWarning]:
    """Terms of ``v`` that never rise above 0 on ``[min, max]``."""
    from fuzzydsl.semantics.terms import term_membership

    lo, hi = v.minimum, v.maximum
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        return []
    what = "input" if isinstance(v, ir.InputVariable) else "output"
    out: list[FzWarning] = []
    for t in v.terms:
        if t.kind == "constant" and isinstance(v, ir.OutputVariable) and t.params:
            c = t.params[0]
            if math.isfinite(c) and not lo <= c <= hi:
                out.append(FzWarning(
                    f"term '{v.name}.{t.name}': constant {c:g} lies outside the range "
                    f"[{lo:g}, {hi:g}] of {what} '{v.name}'", t.span,
                    "widen the range or correct the constant"))
            continue
        if t.kind in _SHAPELESS:
            continue
        # the term's own parameters are its kinks and centres: sample them too
        extra = [p for p in t.params if math.isfinite(p) and lo <= p <= hi]
        x = np.unique(np.concatenate([np.linspace(lo, hi, _SAMPLES), np.asarray(extra, float)]))
        with np.errstate(all="ignore"):
            mu = np.asarray(term_membership(t, x), dtype=float)
        if np.all(np.nan_to_num(mu, nan=0.0) <= 0.0) and t.height != 0:
            out.append(FzWarning(
                f"term '{v.name}.{t.name}' is 0 over the whole range [{lo:g}, {hi:g}] of "
                f"{what} '{v.name}'", t.span,
                "check its parameters against the range (or widen the range)"))
    return out


def property_warnings(system: ir.System) -> list[FzWarning]:
    """``monotone ... over [LO, HI]`` intervals that reach outside the input's range."""
    out: list[FzWarning] = []
    for p in system.properties:
        if p.kind != "monotone" or len(p.args) != 2 or len(p.inputs) != 1:
            continue
        v = next((i for i in system.inputs if i.name == p.inputs[0]), None)
        if v is None:
            continue
        a, b = p.args
        if a < v.minimum or b > v.maximum:
            out.append(FzWarning(
                f"property monotone {p.output}: 'over [{a:g}, {b:g}]' reaches outside the "
                f"range [{v.minimum:g}, {v.maximum:g}] of input '{v.name}'", p.span,
                "the property is tested over the interval as written"))
    return out


def block_warnings(system: ir.System) -> list[FzWarning]:
    """Rule blocks without any rule, tables without rows."""
    out: list[FzWarning] = []
    for b in system.blocks:
        label = f"rule block '{b.name}'" if b.name else "rule block"
        if not b.items:
            out.append(FzWarning(TABLE_MESSAGES["empty_block"].format(label=label), b.span,
                                 "every output then takes its default"))
        for item in b.items:
            if isinstance(item, ir.RuleTable) and not item.rows and (item.inputs or item.outputs):
                out.append(FzWarning(TABLE_MESSAGES["empty_table"], item.span or b.span))
    return out


def warnings(system: ir.System) -> list[FzWarning]:
    """Every warning of a (valid) system, in source order."""
    found: list[FzWarning] = []
    for v in (*system.inputs, *system.outputs):
        found += term_warnings(v)
    found += property_warnings(system)
    found += block_warnings(system)
    return sorted(found, key=lambda w: (w.span.line, w.span.column) if w.span else (0, 0))
