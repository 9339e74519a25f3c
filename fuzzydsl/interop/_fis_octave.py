"""Write ``.fis`` for GNU Octave's fuzzy-logic-toolkit 0.4.6 (``dumps(s, dialect="octave")``):
the file Octave's ``evalfis`` evaluates as fuzzydsl evaluates ``s``, or an FzError naming the
constraint that keeps Octave from it (see :mod:`fuzzydsl.interop._octave` for its semantics).

Beyond the checks of every ``.fis`` (:mod:`._fis_writer`), Octave needs: its membership
functions and parameter constraints (``trapmf`` a < b <= c < d ...); its norm names; Mamdani
``centroid`` on the ``trapezoid`` grid (its ``trapz``; MATLAB's sums on ``linspace`` differ),
maxima on 101 points, no bisector; Sugeno outputs that join rules of one term with an
aggregation (Octave always does, by value: equal terms, or repeated terms with no
aggregation, are refused); ``general`` or ``threshold > 0`` activation; hedges that are
powers (``pow_K``, ``somewhat``, ``very``; on Sugeno consequents ``root_K``); no hedge on a
Mamdani consequent; drastic norms on at most two antecedents. A ``default`` other than what
Octave returns when nothing fires (NaN; for som/lom/mom the range's min/max/midpoint) is a
warning, not a refusal: the numbers agree wherever a rule fires.
"""

from __future__ import annotations

import math

from fuzzydsl.errors import warn
from fuzzydsl.interop._fis_writer import _TO_FIS, _refuse, _Writer
from fuzzydsl.interop._octave import constraint_violated
from fuzzydsl.interop.fis import MATLAB_RESOLUTION
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import INTEGRAL_DEFUZZIFIERS, power_hedge

__all__ = ["dumps_octave"]

_T = {"minimum": "min", "algebraic_product": "prod", "bounded_difference": "bounded_difference",
      "einstein_product": "einstein_product", "hamacher_product": "hamacher_product",
      "drastic_product": "drastic_product"}
_S = {"maximum": "max", "unbounded_sum": "sum", "algebraic_sum": "algebraic_sum",
      "bounded_sum": "bounded_sum", "einstein_sum": "einstein_sum",
      "hamacher_sum": "hamacher_sum", "drastic_sum": "drastic_sum"}
_DRASTIC = ("drastic_product", "drastic_sum")
_IDEMPOTENT = ("minimum", "maximum")


def _tenths(exponent: float) -> int | None:
    t = round(exponent * 10)
    return t if 0 < t < 100 and abs(t - exponent * 10) < 1e-9 else None


class _OctaveWriter(_Writer):
    tnorm_names = _T
    snorm_names = _S

    def check(self) -> None:
        super().check()
        s = self.s
        for what, name, names in (("AND", self.conj, _T), ("OR", self.disj, _S),
                                  ("implication", self.imp, _T)):
            if name is not None and name not in names:
                raise _refuse(f"Octave's fuzzy-logic-toolkit has no {what} method {name}", s,
                              hint="Octave has: " + ", ".join(names))
        for v in (*s.inputs, *s.outputs):
            if not v.enabled:
                raise _refuse(f"'{v.name}' is disabled; Octave has no disabled variables", v)
            for t in v.terms:
                self._octave_term(t, v.name)
        for o in s.outputs:
            self._octave_output(o)
        self.sugeno_agg = self._sugeno_aggregation()

    def _output_ok(self, v: ir.OutputVariable) -> None:
        # the common checks, on the output as MATLAB would hold it (Octave's own ones, on the
        # real output, in _octave_output)
        from dataclasses import replace

        d = v.defuzzifier
        if d is not None and d.kind in INTEGRAL_DEFUZZIFIERS and d.grid == "trapezoid":
            v = replace(v, defuzzifier=replace(d, grid="linspace"))
        elif d is not None and d.kind not in INTEGRAL_DEFUZZIFIERS:
            v = replace(v, aggregation=None)
        super()._output_ok(v)

    def _octave_term(self, t: ir.Term, variable: str) -> None:
        if t.kind == "function":
            raise _refuse(f"term '{variable}.{t.name}' is a function; Octave has none", t)
        if t.kind == "linear":
            return
        if t.kind == "constant":
            return
        ftype, perm = _TO_FIS[t.kind]
        params = [t.params[i] for i in perm] if perm else list(t.params)
        why = constraint_violated(ftype, params)
        if why is None and t.height != 1.0:
            why = f"Octave's membership functions have no height ({t.height})"
        if why is not None:
            raise _refuse(f"term '{variable}.{t.name}': {why}", t)

    def _octave_output(self, o: ir.OutputVariable) -> None:
        d = o.defuzzifier
        assert d is not None
        if o.lock_previous or o.lock_range:
            raise _refuse(f"output '{o.name}' locks its range or previous value; Octave does "
                          "neither", o)
        if d.kind in INTEGRAL_DEFUZZIFIERS:
            if d.kind == "bisector":
                raise _refuse(f"output '{o.name}': Octave's bisector returns a sample index, "
                              "not a point", d, hint="use centroid, mom, som or lom")
            grids = ("trapezoid",) if d.kind == "centroid" else ("linspace", "trapezoid")
            if d.resolution != MATLAB_RESOLUTION or d.grid not in grids:
                raise _refuse(
                    f"output '{o.name}': Octave's {d.kind} uses 101 points from min to max"
                    + (" and the trapezoidal rule (grid trapezoid)" if d.kind == "centroid"
                       else "") + f"; this one has {d.resolution} points on grid {d.grid}", d,
                    hint=f"set 'defuzzify {d.kind} resolution 101 grid "
                         f"{grids[0]}' to accept Octave's integration")
            expected = {"smallest_of_maximum": o.minimum, "largest_of_maximum": o.maximum,
                        "mean_of_maximum": (o.minimum + o.maximum) / 2.0}.get(d.kind, math.nan)
        else:
            expected = math.nan
        same = (math.isnan(expected) and math.isnan(o.default)) or expected == o.default
        if not same:
            what = "an error for Sugeno" if d.kind.startswith("weighted") else d.kind
            warn(f"output '{o.name}' has default {o.default}; when no rule fires Octave "
                 f"returns {expected} ({what})", o.span)

    def _sugeno_aggregation(self) -> str | None:
        """The one aggregation Octave's Sugeno outputs join rules with (None: none needed)."""
        found: set[str] = set()
        for o in self.s.outputs:
            d = o.defuzzifier
            if d is None or d.kind in INTEGRAL_DEFUZZIFIERS:
                continue
            used = [c.term for _, r in self.rules for c in r.consequents if c.variable == o.name]
            shapes = {}
            for t in o.terms:
                if t.name in used and (t.kind, t.params) in shapes.values():
                    raise _refuse(f"output '{o.name}': terms of equal parameters ({t.name}); "
                                  "Octave joins them as one", t)
                shapes[t.name] = (t.kind, t.params)
            if o.aggregation is None:
                if len(set(used)) != len(used):
                    raise _refuse(
                        f"output '{o.name}' counts each rule on its own (no aggregation); "
                        "Octave joins rules of the same term with AggMethod", o,
                        hint="set an aggregation (e.g. maximum) on the output")
                continue
            if o.aggregation not in _S:
                raise _refuse(f"output '{o.name}': Octave has no aggregation {o.aggregation}", o)
            found.add(o.aggregation)
        integral = {o.aggregation for o in self.integral if o.aggregation is not None}
        if len(found | integral) > 1:
            raise _refuse("outputs use different aggregations; Octave has one AggMethod",
                          self.s)
        return next(iter(found | integral), None)

    def agg_method(self, agg: str | None) -> str:
        return agg or self.sugeno_agg or "maximum"

    # activation: general or threshold > 0 (Octave skips rules of strength 0)
    def _operators(self) -> None:
        for b in self.s.blocks:
            a = b.activation
            if a is not None and not (a.kind == "general" or (
                    a.kind == "threshold" and a.comparison == ">" and a.params == (0.0,))):
                raise _refuse(f"rule block '{b.name}' uses activation {a.kind}; Octave fires "
                              "every rule of strength > 0", b)
        self.s = _general(self.s)  # the common checks then see MATLAB's general activation
        super()._operators()

    def _flatten(self, rule: ir.Rule) -> tuple[list[ir.Proposition], str | None]:
        a = rule.antecedent
        if isinstance(a, ir.And | ir.Or) and a.left == a.right and isinstance(a.left,
                                                                             ir.Proposition):
            norm = self.conj if isinstance(a, ir.And) else self.disj
            if norm in _DRASTIC or norm in _IDEMPOTENT:
                # T(mu, mu) is what Octave's norm does to a single antecedent
                return [a.left], "and" if isinstance(a, ir.And) else "or"
        props, conn = super()._flatten(rule)
        norm = self.conj if conn == "and" else self.disj if conn == "or" else None
        if len(props) > 2 and norm in _DRASTIC:
            raise _refuse(f"Octave's {norm} of {len(props)} antecedents is not the binary norm "
                          "in turn", rule)
        return props, conn

    def connection(self, props: list[ir.Proposition], conn: str | None) -> int:
        if conn is None:  # one antecedent: Octave still applies the connective's norm to it
            if self.conj not in _DRASTIC:
                return 1
            if self.disj not in _DRASTIC:
                return 2
            raise _refuse("a rule of one antecedent under drastic AND and OR: Octave applies "
                          "the drastic norm to it", props[0])
        return 2 if conn == "or" else 1

    def code(self, p: ir.Proposition | None, var: ir.InputVariable | ir.OutputVariable) -> str:
        if p is None:
            return "0"
        negated = p.hedges[:1] == ("not",)
        rest = p.hedges[1:] if negated else p.hedges
        consequent = isinstance(var, ir.OutputVariable)
        d = var.defuzzifier if isinstance(var, ir.OutputVariable) else None
        sugeno = d is not None and d.kind not in INTEGRAL_DEFUZZIFIERS
        if consequent and not sugeno and p.hedges:
            raise _refuse(f"hedges on the Mamdani consequent '{p.variable}': Octave applies them "
                          "to the output membership function, fuzzydsl to the rule's degree", p)
        if p.term is None:
            raise _refuse(f"'any' on '{p.variable}' has no Octave rule code", p)
        tenths = self._tenths(rest, root=consequent)
        if tenths is None:
            raise _refuse(f"hedges {' '.join(p.hedges)} on '{p.variable}' have no Octave rule "
                          "code", p, hint="Octave's codes: not, then one power mu^(k/10) "
                          "(somewhat, very, very very, pow_K)")
        index = [t.name for t in var.terms].index(p.term) + 1
        text = str(index) if tenths == 0 else f"{index}.{tenths:02d}"
        return ("-" if negated else "") + text

    @staticmethod
    def _tenths(hedges: tuple[str, ...], root: bool) -> int | None:
        """Octave's exponent x 10 for the hedges (0: none), None when not one power."""
        exponent = 1.0
        for h in hedges:
            k = {"very": 2.0, "somewhat": 0.5}.get(h, power_hedge(h))
            if k is None:
                return None
            exponent *= k
        if exponent == 1.0:
            return 0
        return _tenths(1.0 / exponent if root else exponent)


def _general(system: ir.System) -> ir.System:
    from dataclasses import replace

    return replace(system, blocks=tuple(replace(b, activation=None) for b in system.blocks))


def dumps_octave(system: ir.System) -> str:
    """``system`` as ``.fis`` for Octave's fuzzy-logic-toolkit, or FzError naming why not."""
    w = _OctaveWriter(system)
    w.check()
    return w.text("octave").replace("(octave dialect of .fis)",
                                    "(octave dialect of .fis: read with --dialect octave)", 1)
