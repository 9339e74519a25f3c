"""Fill in every default the IR leaves implicit, so an export states it for the peer.

``None`` in the IR means "the default": General activation for a rule block, fuzzylite's
resolution (1000) and midpoint grid for integral defuzzifiers, ``automatic`` weighting for
weighted ones. Peers differ in their own defaults (pyfuzzylite 8 refuses ``activation: none``;
MATLAB samples 101 points), so writers export :func:`explicit` of a system, never the bare IR.
The result evaluates exactly as the input.
"""

from __future__ import annotations

from dataclasses import replace

from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import DEFAULT_RESOLUTION, INTEGRAL_DEFUZZIFIERS

__all__ = ["explicit"]


def _defuzzifier(d: ir.Defuzzifier | None) -> ir.Defuzzifier | None:
    if d is None:
        return None
    if d.kind in INTEGRAL_DEFUZZIFIERS:
        return replace(d, resolution=DEFAULT_RESOLUTION if d.resolution is None else d.resolution,
                       grid=d.grid or "midpoint")
    return replace(d, weighting=d.weighting or "automatic")


def explicit(system: ir.System) -> ir.System:
    """``system`` with each implicit default written as its value (same meaning)."""
    outputs = tuple(replace(o, defuzzifier=_defuzzifier(o.defuzzifier)) for o in system.outputs)
    blocks = tuple(replace(b, activation=b.activation or ir.Activation("general"))
                   for b in system.blocks)
    return replace(system, outputs=outputs, blocks=blocks)
