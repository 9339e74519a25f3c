"""Structural rule checks: contradictions, duplicates and subsumed rules (IR only, no numbers)."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from fuzzydsl.errors import Span
from fuzzydsl.ir import nodes as ir
from fuzzydsl.passes.tables import block_rules
from fuzzydsl.verify.antecedents import Atom, Cube, antecedent_le, cubes, needs_lattice
from fuzzydsl.verify.findings import Finding


@dataclass(frozen=True)
class RuleInfo:
    """A rule with its position and its antecedent/consequents in comparable form."""

    block: int
    index: int
    rule: ir.Rule
    cubes: frozenset[Cube]
    conclusions: frozenset[tuple[str, Atom]]
    lattice: bool  # the block combines with minimum/maximum
    block_name: str | None = None

    @property
    def span(self) -> Span | None:
        return self.rule.span

    def outputs(self) -> dict[str, frozenset[Atom]]:
        out: dict[str, set[Atom]] = {}
        for var, atom in self.conclusions:
            out.setdefault(var, set()).add(atom)
        return {k: frozenset(v) for k, v in out.items()}


def rule_infos(system: ir.System) -> list[RuleInfo]:
    """Every enabled rule of every enabled block, tables expanded."""
    infos = []
    for b, block in enumerate(system.blocks):
        if not block.enabled:
            continue
        lattice = block.conjunction in (None, "minimum") and block.disjunction in (
            None,
            "maximum",
        )
        for i, rule in enumerate(block_rules(block)):
            if not rule.enabled:
                continue
            concl = frozenset(
                (c.variable, (tuple(c.hedges), c.term or "")) for c in rule.consequents
            )
            infos.append(
                RuleInfo(b, i, rule, cubes(rule.antecedent), concl, lattice, block.name or None)
            )
    return infos


def _where(info: RuleInfo) -> str:
    return str(info.span) if info.span is not None else f"rule {info.index + 1}"


def _ordered(b: RuleInfo, a: RuleInfo) -> bool:
    """True when rule ``b``'s antecedent fires at most as strongly as ``a``'s everywhere."""
    if b.block != a.block:
        return False
    if not b.lattice and (needs_lattice(b.cubes) or needs_lattice(a.cubes)):
        return b.cubes == a.cubes
    return antecedent_le(b.cubes, a.cubes)


def structural_findings(system: ir.System) -> Iterator[Finding]:
    """Contradictions, duplicate (redundant) rules and subsumed rules.

    * contradiction: two rules with the same antecedent conclude different terms of one output;
    * redundant: a rule repeats an earlier rule (same antecedent, same conclusions);
    * subsumed: a rule's antecedent is covered by a more general rule of the same block (more
      don't cares / larger term sets) that concludes everything it does with at least its
      weight, so (under max aggregation) it never changes the output.

    Rules are compared through indexes (:class:`_Index`), not pairwise, so the cost grows with
    the number of rules times the candidates each has (a full table: one), and the findings
    are those of comparing every pair, in the same order.
    """
    infos = rule_infos(system)
    same: dict[frozenset[Cube], list[int]] = {}
    index = _Index(infos)
    for j, b in enumerate(infos):
        reported = False
        earlier = same.setdefault(b.cubes, [])
        for i in earlier:
            a = infos[i]
            if a.conclusions == b.conclusions:
                extra = "" if a.rule.weight == b.rule.weight else (
                    f" (weights {a.rule.weight:g} and {b.rule.weight:g})"
                )
                yield Finding(
                    "redundant",
                    f"rule duplicates the rule at {_where(a)}{extra}",
                    b.span,
                    related=_spans(a),
                    also=(b.block_name,) if b.block_name else (),
                )
                reported = True
                break
            ao, bo = a.outputs(), b.outputs()
            for var in sorted(ao.keys() & bo.keys()):
                if ao[var] != bo[var]:
                    yield Finding(
                        "contradiction",
                        f"same antecedent as the rule at {_where(a)} but concludes "
                        f"{var} is {_atoms(bo[var])} where that rule concludes "
                        f"{var} is {_atoms(ao[var])}",
                        b.span,
                        target=var,
                        related=_spans(a),
                        also=(b.block_name,) if b.block_name else (),
                    )
                    reported = True
        earlier.append(j)
        if reported:
            continue
        for i in index.candidates(j):
            a = infos[i]
            if a is b or a.cubes == b.cubes and a.conclusions == b.conclusions:
                continue
            if not (b.conclusions <= a.conclusions and b.rule.weight <= a.rule.weight):
                continue
            if _ordered(b, a):
                how = "more general antecedent" if a.cubes != b.cubes else "same antecedent"
                yield Finding(
                    "subsumed",
                    f"rule is subsumed by the rule at {_where(a)} ({how}, concludes "
                    "everything this rule does)",
                    b.span,
                    related=_spans(a),
                    also=(b.block_name,) if b.block_name else (),
                )
                break


#: a cube with more atom combinations than this is a candidate for every rule of its block
_MAX_COMBINATIONS = 64


class _Index:
    """Candidates ``a`` for "``b`` is subsumed by ``a``": every rule of ``b``'s block whose
    antecedent could be ordered above ``b``'s (a superset of the true ones, in rule order).

    A cube ``ca`` can be above ``cb`` only if it constrains a subset ``S`` of ``cb``'s
    variables and, on each of them, its atoms include ``cb``'s; in particular the smallest
    atom of ``cb`` on each variable of ``S``. So each cube of each rule is filed under
    (block, S, one atom per variable) for every choice of its atoms, and ``b`` looks up, for
    each variable set ``S`` filed in its block within its first cube's variables, the key of
    its smallest atoms. Cubes that only compare by equality (repeated variables) are filed
    under themselves."""

    def __init__(self, infos: list[RuleInfo]) -> None:
        self.infos = infos
        self.keys: dict[tuple, list[int]] = {}
        self.signatures: dict[int, set[tuple[str, ...]]] = {}
        self.everywhere: dict[int, list[int]] = {}
        for i, info in enumerate(infos):
            for cube in info.cubes:
                self._file(i, info.block, cube)

    def _file(self, i: int, block: int, cube: Cube) -> None:
        if cube.repeated:
            self.keys.setdefault((block, "=", cube), []).append(i)
            return
        clauses = sorted(cube.clauses, key=lambda c: c[0])
        sig = tuple(v for v, _ in clauses)
        combos = 1
        for _, atoms in clauses:
            combos *= len(atoms)
        if combos > _MAX_COMBINATIONS:
            self.everywhere.setdefault(block, []).append(i)
            return
        self.signatures.setdefault(block, set()).add(sig)
        choices: list[tuple[Atom, ...]] = [()]
        for _, atoms in clauses:
            choices = [c + (atom,) for c in choices for atom in atoms]
        for c in choices:
            self.keys.setdefault((block, sig, c), []).append(i)

    def candidates(self, j: int) -> list[int]:
        b = self.infos[j]
        found: set[int] = set(self.everywhere.get(b.block, ()))
        cube = min(b.cubes, key=_cube_order)  # any one cube of b must be covered
        found.update(self.keys.get((b.block, "=", cube), ()))
        if not cube.repeated:
            mine = {v: min(atoms) for v, atoms in cube.clauses}
            for sig in self.signatures.get(b.block, ()):
                if all(v in mine for v in sig):
                    found.update(self.keys.get((b.block, sig, tuple(mine[v] for v in sig)), ()))
        # the pairwise check ran over every rule: keep its order (and its first match)
        return sorted(found)


def _cube_order(c: Cube) -> tuple:
    return (c.repeated, sorted((v, sorted(a)) for v, a in c.clauses))


def _spans(info: RuleInfo) -> tuple[Span, ...]:
    return (info.span,) if info.span is not None else ()


def _atoms(atoms: frozenset[Atom]) -> str:
    return " and ".join(sorted(" ".join((*h, t)) for h, t in atoms))
