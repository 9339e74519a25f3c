"""Exact integral defuzzification of an output, emitted from the shared lowered form.

:func:`fuzzydsl.semantics.exact.lower` cuts the output range into pieces on which every term
is a quadratic in ``t = x - lo``; this module writes that form as two ``static const`` tables
and a call of one helper (``templates/helpers.h.j2``): per piece the run-time cut points
(roots of quadratics), sorted, then per sub-interval the centroid's Gauss-Legendre sums, the
bisector's cumulative area or the maxima of ``y``'s quadratic, as the NumPy backend does.
The code is the same loop for every output (flash: one copy, tables per output).

For ``maximum`` aggregation the activations of one term (and implication) are joined first
(by the helper, from a table, not by a comparison per rule in the code):
``max_k I(d_k, mu) = I(max_k d_k, mu)`` for the supported implications (all are
non-decreasing in ``d``), which leaves fewer cut points and the same set.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from fuzzydsl.errors import FzError
from fuzzydsl.semantics import exact

if TYPE_CHECKING:
    from fuzzydsl.backends.c.emit import _Emitter, _Out


def _poly(em: _Emitter, c: tuple[float, float, float], t: str) -> str:
    L = em.L
    c0, c1, c2 = c
    if c2 != 0.0:
        return f"({L(c0)} + {t} * ({L(c1)} + {t} * {L(c2)}))"
    if c1 != 0.0:
        return f"({L(c0)} + {L(c1)} * {t})"
    return L(c0)


def _implied(em: _Emitter, imp: str, d: str, mu: str) -> str:
    if imp == "minimum":
        return f"({d} < {mu} ? {d} : {mu})"
    if imp == "algebraic_product":
        return f"{d} * {mu}"
    v = f"{d} + {mu} - {em.L(1.0)}"
    return f"(({v}) > {em.L(0.0)} ? ({v}) : {em.L(0.0)})"


#: the C helper of each exact defuzzifier, and its extra argument (the maxima share one)
_HELPER = {"centroid": ("exact_centroid", None), "bisector": ("exact_bisector", None),
           "smallest_of_maximum": ("exact_maxima", 0), "largest_of_maximum": ("exact_maxima", 1),
           "mean_of_maximum": ("exact_maxima", 2)}
#: placeholder ctype of the exact index tables (resolved by :func:`exact_index_type`)
EXACT_INDEX = "@exact_index"
_IMP_CODE = {"minimum": 0, "algebraic_product": 1, "bounded_difference": 2}


def emit_exact(em: _Emitter, o: _Out, v: str) -> None:
    """The exact defuzzified value of output ``o`` into local ``v``: the lowered form as two
    ``static const`` tables (shared between outputs with the same form) and one helper call."""
    var = o.var
    dfz = var.defuzzifier
    assert dfz is not None
    if dfz.kind not in _HELPER:
        raise FzError(f"output '{var.name}': no exact {dfz.kind} defuzzifier",
                      dfz.span or var.span, hint="use a resolution for this output")
    agg = str(var.aggregation)
    imps = [str(s.implication) for s in o.slots]
    form = exact.lower(var, imps)
    R, L = em.R, em.L
    zero = L(0.0)
    index = {t.name: j for j, t in enumerate(var.terms)}
    # activations (term index, implication); under maximum the slots of one term and
    # implication join into one (the helper takes their largest degree), under a sum each
    # slot is its own
    acts: list[tuple[int, str]] = []
    slot_act: list[int] = []
    for s in o.slots:
        key = (index[s.term.name], str(s.implication))
        if agg != "maximum" or key not in acts:
            acts.append(key)
        slot_act.append(len(acts) - 1 if agg != "maximum" else acts.index(key))
    degrees = [s.degree if s.flag is None else f"({s.flag} ? {s.degree} : {zero})"
               for s in o.slots]
    terms = [a[0] for a in acts]
    aimps = [a[1] for a in acts]
    pieces = [pc for pc in form.pieces
              if exact.active(form, pc, terms, aggregation=agg, implications=aimps)]
    if not pieces:
        # the triggered degrees and flags are set and never read (-Wunused-but-set-variable)
        for s in o.slots:
            for ref in (s.degree, s.flag):
                if ref is not None and ref.isidentifier():
                    em.emit(f"(void){ref};")
        em.emit(f"{v} = {L(math.nan)}; /* no term is non-zero on the range */")
        return
    na = len(acts)
    # the cut points one piece can have: two per quadratic (clips; pairs of branches). The
    # clips are counted for every activation, products too (which have none): the helper
    # decides by the implication code in the table at run time, and gcc, not bounding that
    # through its loop, reads a write past the buffer into the sort (-Warray-bounds)
    n_cut = 2 * na
    if agg == "maximum":
        nb = [2 if imp == "minimum" else 1 for imp in aimps]
        n_cut += sum(2 * nb[a] * nb[b] for a in range(na) for b in range(a + 1, na))
    # the table holds piece edges only: a gap left by dropped pieces becomes one zero piece
    pieces = _with_gaps(pieces)
    # the scratch's length too: the helper zeroes all of it (see exact_join)
    shape = ([len(pieces), na, 0 if agg == "maximum" else 1, len(o.slots), na + n_cut]
             + [_IMP_CODE[i] for i in aimps] + slot_act)
    if max(shape) > 0x7FFF:
        raise FzError(f"output '{var.name}': {len(pieces)} pieces, {len(o.slots)} rule "
                      f"slots and {na + n_cut} scratch values (its activations and their "
                      "cut points) are more than the C backend's exact tables hold (32767)",
                      dfz.span or var.span, hint="use a resolution for this output")
    shape_t = _int_table(em, shape)
    tab = [L(pc.lo) for pc in pieces] + [L(pieces[-1].hi)]
    tab += [L(c) for pc in pieces for t in terms for c in pc.coef[t]]
    tab_t = _table(em, "x", tab)
    for helper in ("qroots", "sort_reals", "exact_y", "exact_branch", "exact_off",
                   "exact_cuts", "exact_cell", "exact_join"):
        em.x.h(helper)
    name, which = _HELPER[dfz.kind]
    if name != "exact_centroid":
        em.x.h("exact_quad")
    fn = em.x.h(name)
    ev, scratch = em.tmp("ev"), em.tmp("scratch")
    em.emit(f"{R} {scratch}[{na + n_cut}];")
    em.emit(f"const {R} {ev}[{len(degrees)}] = {{{', '.join(degrees)}}};")
    extra = "" if which is None else f", {which}"
    em.emit(f"{v} = {fn}({shape_t}, {tab_t}, {ev}, {scratch}{extra});")


def _with_gaps(pieces: list[exact.Piece]) -> list[exact.Piece]:
    """The active pieces with an all-zero piece filling each gap between them (the C table
    holds edges only; an all-zero piece is skipped at run time where it changes nothing)."""
    out: list[exact.Piece] = []
    for pc in pieces:
        if out and out[-1].hi != pc.lo:
            n = len(pc.coef)
            out.append(exact.Piece(out[-1].hi, pc.lo, ((0.0, 0.0, 0.0),) * n, (True,) * n))
        out.append(pc)
    return out


def _int_table(em: _Emitter, values: list[int]) -> str:
    """A ``static const`` index table of these values (an existing equal one when there is);
    its type, ``exact_index``, is set by the render to the smallest that holds every such
    table of the header (flash)."""
    rows = [", ".join(str(x) for x in values[i:i + 16]) for i in range(0, len(values), 16)]
    for t in em.index_tables:
        if t["ctype"] == EXACT_INDEX and t["rows"] == rows:
            return str(t["name"])
    name = em.names.helper(f"xs{len(em.index_tables)}")
    em.index_tables.append({"name": name, "ctype": EXACT_INDEX, "n": len(values),
                            "rows": rows, "largest": max(values)})
    return name


def exact_index_type(index_tables: list[dict]) -> str:
    """The C type of the exact-integration index tables: the smallest one that holds their
    largest entry (signed, as the ``int`` they are compared with: MISRA 10.4)."""
    largest = max((int(t["largest"]) for t in index_tables if t["ctype"] == EXACT_INDEX),
                  default=0)
    return "signed char" if largest <= 0x7F else "short"


def _table(em: _Emitter, stem: str, literals: list[str]) -> str:
    """A ``static const`` table of these literals: an existing one when equal (outputs with
    the same terms share their pieces)."""
    for name, lits in em.x.tables:
        if lits == literals:
            return name
    name = em.names.helper(f"g{len(em.x.tables)}_{stem}")
    em.x.tables.append((name, literals))
    return name
