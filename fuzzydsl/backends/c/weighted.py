r"""The value of a weighted output: weighted average or sum over its term groups.

Groups are the output's activations joined per term with the aggregation (a plain sum when
there is none), in order of first activation (fuzzylite's grouped terms). Each group gives
:math:`z_t = \mu_t(w_t)` (Takagi-Sugeno: constant, linear, function terms) or the term's
inverse at :math:`w_t` (Tsukamoto); then :math:`\sum w_t z_t / \sum w_t` (average) or that
times :math:`\sum w_t` (sum, as fuzzylite computes it), NaN when nothing was activated
(:mod:`fuzzydsl.semantics.defuzzifiers`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from fuzzydsl.errors import FzError
from fuzzydsl.semantics.kinds import infer_weighting
from fuzzydsl.semantics.terms import INVERSES

if TYPE_CHECKING:
    from fuzzydsl.backends.c.emit import _Emitter, _Out


def emit_weighted(em: _Emitter, o: _Out, v: str) -> None:
    """Emit the weighted defuzzification of output ``o`` into local ``v``."""
    var = o.var
    dfz = var.defuzzifier
    assert dfz is not None
    groups = [g for g in o.groups.values() if g.value is not None]
    if not groups:
        em.emit(f"{v} = {em.L(math.nan)}; /* no rule can activate it */")
        return
    weighting = dfz.weighting or "automatic"
    if weighting == "automatic":
        weighting = infer_weighting([g.term for g in groups]) or ""
        if not weighting:
            raise FzError(
                f"cannot infer the weighting of output '{var.name}': its activated terms "
                "mix Takagi-Sugeno and Tsukamoto kinds", var.span,
                hint="set 'weighting takagi_sugeno' or 'weighting tsukamoto'")
    R, zero = em.R, em.L(0.0)
    num, den = em.tmp("num"), em.tmp("den")
    em.emit(f"{R} {num} = {zero};")
    em.emit(f"{R} {den} = {zero};")
    # float: weights scaled by a power of two near the largest (exact, no new rounding), so
    # that w * z and the sums do not underflow when every weight is tiny (weights binary32
    # cannot hold at all are the header's stated exception); double keeps NumPy's rounding
    scale = None
    if em.real.is_float and len(groups) > 0:
        big = em.tmp("wm")
        em.emit(f"{R} {big} = {zero};")
        for g in groups:
            upd = (f"if ({em.real.fn('fabs')}({g.value}) > {big}) {{ "
                   f"{big} = {em.real.fn('fabs')}({g.value}); }}")
            em.emit(upd if g.flag is None else f"if ({g.flag}) {{ {upd} }}")
        scale = em.tmp("ex")
        em.emit(f"int {scale} = 0;")
        em.emit(f"if ({big} > {zero} && {big} < {em.L(2.0 ** -60)}) {{")
        em.emit(f"    (void){em.real.fn('frexp')}({big}, &{scale});")
        em.emit("}")
    for g in groups:
        assert g.value is not None
        if weighting == "tsukamoto":
            if g.term.kind not in INVERSES:
                raise FzError(
                    f"term '{g.term.name}' of output '{var.name}' is not monotonic: no "
                    "Tsukamoto value", g.term.span)
            z = em.x.inverse(g.term, g.value)
        else:
            z = em.term_value(g.term, g.value)
        w = g.value if scale is None else f"{em.real.fn('ldexp')}({g.value}, -{scale})"
        upd = f"{num} += {w} * ({z}); {den} += {w};"
        em.emit(upd if g.flag is None else f"if ({g.flag}) {{ {upd} }}")
    if o.triggered_static:
        present = "1"
    else:
        flags = sorted({g.flag for g in groups if g.flag is not None})
        present = " || ".join(flags) if flags else "0"
    raw_den = den if scale is None else f"{em.real.fn('ldexp')}({den}, {scale})"
    value = (f"{num} / {den}" if dfz.kind == "weighted_average"
             else f"({num} / {den}) * {raw_den}")
    if present == "1":
        em.emit(f"{v} = {value};")
    else:
        em.emit(f"{v} = ({present}) ? {value} : {em.L(math.nan)};")
