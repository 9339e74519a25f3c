"""The linter's scaling paths give the findings and values of the plain ones: structural
checks through indexes instead of every pair, rule activations evaluated sparsely."""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fuzzydsl
from fuzzydsl.full_tables import full_table_fz
from fuzzydsl.ir import nodes as ir
from fuzzydsl.passes.tables import expand_tables
from fuzzydsl.testing import conjunctive_systems, systems
from fuzzydsl.verify import firing
from fuzzydsl.verify.lint import lint
from fuzzydsl.verify.structure import _atoms, _ordered, _where, rule_infos, structural_findings


def _pairwise(system: ir.System) -> list[tuple[str, str]]:
    """The structural checks comparing every pair of rules (the definition)."""
    infos = rule_infos(system)
    out = []
    for j, b in enumerate(infos):
        reported = False
        for a in infos[:j]:
            if a.cubes != b.cubes:
                continue
            if a.conclusions == b.conclusions:
                out.append(("redundant", _where(a)))
                reported = True
                break
            ao, bo = a.outputs(), b.outputs()
            for var in sorted(ao.keys() & bo.keys()):
                if ao[var] != bo[var]:
                    out.append(("contradiction", f"{_where(a)} {_atoms(bo[var])}"))
                    reported = True
        if reported:
            continue
        for a in infos:
            if a is b or a.cubes == b.cubes and a.conclusions == b.conclusions:
                continue
            if b.conclusions <= a.conclusions and b.rule.weight <= a.rule.weight and \
                    _ordered(b, a):
                out.append(("subsumed", _where(a)))
                break
    return out


def _indexed(system: ir.System) -> list[tuple[str, str]]:
    out = []
    for f in structural_findings(system):
        where = re.split(r" \(| but concludes ", f.message.split("rule at ", 1)[1])[0]
        if f.check == "contradiction":
            where += " " + f.message.split(" but concludes ")[1].split(" is ", 1)[1].split(
                " where")[0]
        out.append((f.check, where))
    return out


@st.composite
def _with_overlaps(draw: st.DrawFn) -> ir.System:
    """A system with copies of its rules: verbatim, with a don't care more, with other
    conclusions or a smaller weight, so that every structural finding occurs."""
    s = expand_tables(draw(systems(kind="mamdani", max_rules=6, activations=False)))
    blocks = []
    for b in s.blocks:
        extra = []
        for r in b.items:
            how = draw(st.integers(0, 4))
            if how == 1:
                extra.append(replace(r, span=None))
            elif how == 2 and isinstance(r.antecedent, ir.And):
                extra.append(replace(r, antecedent=r.antecedent.left))
            elif how == 3:
                other = draw(st.sampled_from(s.outputs))
                extra.append(replace(r, consequents=(ir.Proposition(
                    other.name, draw(st.sampled_from(other.terms)).name),)))
            elif how == 4:
                extra.append(replace(r, weight=r.weight / 2))
        order = draw(st.permutations(list(b.items) + extra))
        blocks.append(replace(b, items=tuple(order)))
    return replace(s, blocks=tuple(blocks))


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(_with_overlaps())
def test_indexed_structural_checks_find_what_every_pair_does(system: ir.System) -> None:
    assert _indexed(system) == _pairwise(system)


@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
@given(conjunctive_systems(), st.integers(0, 2**31))
def test_sparse_max_activation_equals_the_rule_by_rule_one(system: ir.System,
                                                            seed: int) -> None:
    rules = [(b, r) for b in system.blocks for r in b.items if r.enabled]
    if not rules:
        return
    sparse = firing._sparse_max_activation(system, rules)
    assert sparse is not None
    X = np.random.default_rng(seed).uniform(-1.3, 1.3, (50, len(system.inputs)))
    real = firing._sparse_max_activation
    try:
        firing._sparse_max_activation = lambda *_: None  # type: ignore[assignment]
        dense = firing.max_activation(system, rules)
    finally:
        firing._sparse_max_activation = real  # type: ignore[assignment]
    assert np.allclose(sparse(X), dense(X), rtol=0, atol=1e-12)


def test_full_table_lints_clean() -> None:
    s = fuzzydsl.parse(full_table_fz((6, 6, 6, 2)))
    assert lint(s).active == ()
