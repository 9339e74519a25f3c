"""Expand the reuse syntax (term sets, variables declared together): the plain system.

The parser already puts a term set's terms into every variable that ``uses`` it, so the
expanded system is the same system with how it was written dropped: no term sets, and no
``uses``/``declared_with`` on the variables. Exporters (``.fll``, ``.fis``, ``.fcl``) and the
backends read the variables' terms, so they see the expansion either way.
"""

from __future__ import annotations

from dataclasses import replace

from fuzzydsl.ir import nodes as ir


def expand_reuse(system: ir.System) -> ir.System:
    """``system`` as if every variable had been declared alone with all its terms."""
    def plain(v):  # type: ignore[no-untyped-def]
        return replace(v, uses=(), declared_with=()) if v.uses or v.declared_with else v

    return replace(system, term_sets=(),
                   inputs=tuple(plain(v) for v in system.inputs),
                   outputs=tuple(plain(v) for v in system.outputs))
