"""Linter findings: what was found, where, the witness point, and whether it is suppressed."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from fuzzydsl.errors import Span
from fuzzydsl.ir import nodes as ir


@dataclass(frozen=True)
class Finding:
    """One linter finding.

    ``check`` is one of :data:`fuzzydsl.ir.names.LINT_CHECKS`; ``target`` names what it is about
    (``var``, ``var.term``, an output name) and is what an ``allow CHECK TARGET`` suppression
    matches (as do the names in ``also``: the rule block of a rule finding, the other
    outputs of a grouped finding); ``witness`` is an input point (name -> value)
    showing the problem; ``value`` a number that goes with it (the largest activation there).
    """

    check: str
    message: str
    span: Span | None = None
    target: str | None = None
    witness: tuple[tuple[str, float], ...] = ()
    value: float | None = None
    related: tuple[Span, ...] = ()
    also: tuple[str, ...] = ()
    suppressed_by: ir.Suppression | None = field(default=None, compare=False)

    def render(self) -> str:
        """``FILE:LINE:COL: warning: CHECK: message [witness: a=1, b=2]``, like compiler errors."""
        where = f"{self.span}: " if self.span is not None else ""
        text = f"{where}warning: {self.check}: {self.message}"
        if self.witness:
            text += " [witness: " + ", ".join(f"{k}={_fmt(v)}" for k, v in self.witness) + "]"
        if self.suppressed_by is not None:
            text += f" (suppressed: {self.suppressed_by.reason!r})"
        return text

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (``--format json``)."""
        out: dict[str, Any] = {
            "check": self.check,
            "message": self.message,
            "file": self.span.file if self.span else None,
            "line": self.span.line if self.span else None,
            "column": self.span.column if self.span else None,
            "target": self.target,
            "witness": {k: v for k, v in self.witness} if self.witness else None,
            "value": self.value,
        }
        if self.related:
            out["related"] = [str(s) for s in self.related]
        if self.suppressed_by is not None:
            out["suppressed"] = self.suppressed_by.reason
        return out


def _fmt(v: float) -> str:
    if math.isnan(v) or math.isinf(v):
        return str(v)
    return f"{v:.6g}"


def matches(sup: ir.Suppression, finding: Finding) -> bool:
    """True when ``allow CHECK [TARGET]`` covers the finding.

    A suppression without a target covers every finding of its check. A target matches the
    finding's target exactly, or as a prefix at a ``.`` (``allow unused_term dl5`` covers
    ``dl5.Z``).
    """
    if sup.check != finding.check:
        return False
    if sup.target is None:
        return True
    for name in (finding.target, *finding.also):
        if name is not None and (name == sup.target or name.startswith(sup.target + ".")):
            return True
    return False


def apply_suppressions(
    findings: Iterable[Finding], suppressions: Sequence[ir.Suppression]
) -> list[Finding]:
    """The findings, each marked with the first suppression that covers it (if any)."""
    out = []
    for f in findings:
        sup = next((s for s in suppressions if matches(s, f)), None)
        out.append(replace(f, suppressed_by=sup) if sup is not None else f)
    return out


def unused_suppressions(
    findings: Sequence[Finding], suppressions: Sequence[ir.Suppression]
) -> list[ir.Suppression]:
    """Suppressions that silenced nothing (stale justifications worth deleting)."""
    used = {id(f.suppressed_by) for f in findings if f.suppressed_by is not None}
    return [s for s in suppressions if id(s) not in used]


def suggest_check(sup: ir.Suppression, findings: Sequence[Finding]) -> str | None:
    """For an ``allow`` that matched nothing: the check whose finding it would silence (the
    same target under another check, e.g. ``unreached_term`` for an output term), or None."""
    from dataclasses import replace as _replace

    for f in findings:
        if f.check != sup.check and sup.target is not None and matches(
                _replace(sup, check=f.check), f):
            return f.check
    return None
