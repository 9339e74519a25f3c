"""The rule-base linter: every check over one system, suppressions applied."""

from __future__ import annotations

from dataclasses import dataclass, field

from fuzzydsl import settings
from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import LINT_CHECKS
from fuzzydsl.verify.coverage import coverage_findings, incompleteness_findings
from fuzzydsl.verify.findings import Finding, apply_suppressions, unused_suppressions
from fuzzydsl.verify.structure import structural_findings
from fuzzydsl.verify.usage import usage_findings


@dataclass(frozen=True)
class LintReport:
    """All findings of one system (suppressed ones marked), and what could not be checked."""

    findings: tuple[Finding, ...]
    notes: tuple[str, ...] = ()
    unused_suppressions: tuple[ir.Suppression, ...] = field(default=())

    @property
    def active(self) -> tuple[Finding, ...]:
        """The findings that are not suppressed."""
        return tuple(f for f in self.findings if f.suppressed_by is None)

    @property
    def suppressed(self) -> tuple[Finding, ...]:
        """The findings silenced by an ``allow`` declaration."""
        return tuple(f for f in self.findings if f.suppressed_by is not None)


def lint(
    system: ir.System,
    epsilon: float | None = None,
    budget: int = settings.DEFAULT_BUDGET,
    seed: int = settings.DEFAULT_SEED,
    checks: tuple[str, ...] = LINT_CHECKS,
    cache: dict | None = None,
) -> LintReport:
    """Run the ``checks`` (default: all of :data:`fuzzydsl.ir.names.LINT_CHECKS`) on a system.

    ``epsilon``: activation/membership threshold of the incomplete and coverage_gap checks
    (None: the file's ``lint epsilon`` if it sets one, else the default);
    ``budget``: seed evaluations per output group of the incompleteness search; ``seed``: its
    random seed (results are deterministic for a given seed); ``cache``: a dict the caller keeps
    between calls so that the incompleteness search is not repeated for outputs whose rules and
    inputs did not change (``fuzzydsl watch``).
    """
    unknown = [c for c in checks if c not in LINT_CHECKS]
    if unknown:
        raise FzError(f"unknown lint check {unknown[0]!r}", hint="one of " + ", ".join(LINT_CHECKS))
    if epsilon is None:
        epsilon = settings.DEFAULT_EPSILON if system.lint_epsilon is None else system.lint_epsilon
    found: list[Finding] = []
    notes: list[str] = []
    found += structural_findings(system)
    found += usage_findings(system)
    if "coverage_gap" in checks:
        found += coverage_findings(system, epsilon)
    if "incomplete" in checks:
        found += incompleteness_findings(system, epsilon, budget, seed, notes, cache)
    found = sorted(
        (f for f in found if f.check in checks),
        key=lambda f: (f.span.line, f.span.column) if f.span is not None else (0, 0),
    )
    marked = apply_suppressions(found, system.suppressions)
    stale = tuple(s for s in unused_suppressions(marked, system.suppressions) if s.check in checks)
    return LintReport(tuple(marked), tuple(notes), stale)
