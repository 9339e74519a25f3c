"""What GNU Octave's fuzzy-logic-toolkit (0.4.6, Debian's ``octave-fuzzy-logic-toolkit``)
accepts and how it differs from MATLAB, for the ``octave`` dialect of :mod:`.fis`.

Read from the toolkit's own sources (``evalfis``, ``private/*.m``, ``defuzz.m``):

* rule codes ``i.f``: term ``i`` with the hedge exponent ``h = round(100 f) / 10``; an input's
  membership becomes ``mu ** h`` (then ``1 - .`` when the code is negative); a Sugeno
  consequent's firing strength becomes ``w ** (1 / h)`` (then ``1 - .``); a Mamdani consequent
  raises the *output membership function* to ``h``, which the IR cannot say (refused);
* rules whose firing strength is 0 are skipped (IR: ``threshold > 0`` activation);
* Sugeno outputs: rules with equal output values are joined with ``AggMethod`` before the
  weighted average (IR: the output's aggregation, terms of equal parameters merged);
* Mamdani ``centroid`` is ``trapz(x, x.*y) / trapz(x, y)`` on 101 points (IR: grid
  ``trapezoid``); ``som``/``lom`` are the smallest/largest maximiser (not by absolute value);
  ``mom`` the mean of all maximisers; with nothing fired ``centroid`` gives NaN and
  ``som``/``lom``/``mom`` the range's minimum/maximum/midpoint; ``bisector`` returns a sample
  index, not a point (refused);
* ``drastic_product``/``drastic_sum`` of three or more antecedents are not folds of the binary
  norm (refused);
* membership function parameters must satisfy the constraints in :data:`CONSTRAINTS`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

__all__ = ["CONSTRAINTS", "constraint_violated", "OCTAVE_TYPES"]


def _sorted(strict: Sequence[bool]) -> Callable[[Sequence[float]], bool]:
    def check(p: Sequence[float]) -> bool:
        return all((a < b) if s else (a <= b)
                   for a, b, s in zip(p, p[1:], strict, strict=False))
    return check


#: MATLAB type -> (number of parameters, predicate on the parameters in file order, wording)
CONSTRAINTS: dict[str, tuple[int | None, Callable[[Sequence[float]], bool], str]] = {
    "trimf": (3, _sorted((True, True)), "a < b < c"),
    "trapmf": (4, _sorted((True, False, True)), "a < b <= c < d"),
    "pimf": (4, _sorted((True, False, True)), "a < b <= c < d"),
    "smf": (2, _sorted((True,)), "a < b"),
    "zmf": (2, _sorted((True,)), "a < b"),
    "gbellmf": (3, lambda p: p[0] != 0 and float(p[1]).is_integer(), "a != 0, b an integer"),
    "gaussmf": (2, lambda p: True, ""),
    "gauss2mf": (4, lambda p: True, ""),
    "sigmf": (2, lambda p: True, ""),
    "dsigmf": (4, lambda p: True, ""),
    "psigmf": (4, lambda p: True, ""),
    "constant": (None, lambda p: True, ""),
    "linear": (None, lambda p: True, ""),
}

OCTAVE_TYPES = tuple(CONSTRAINTS)


def constraint_violated(mtype: str, params: Sequence[float]) -> str | None:
    """Why Octave's toolkit refuses ``mtype`` with ``params`` (file order), or None."""
    entry = CONSTRAINTS.get(mtype)
    if entry is None:
        return f"Octave's fuzzy-logic-toolkit has no membership function '{mtype}'"
    arity, ok, wording = entry
    if arity is not None and len(params) != arity:
        return f"Octave's {mtype} takes {arity} parameters, got {len(params)}"
    if not ok(params):
        return f"Octave's {mtype} requires {wording}, got {list(params)}"
    return None
