"""GNU Octave's fuzzy-logic-toolkit as a live oracle: its six shipped examples and random
Octave-valid systems, read with ``dialect="octave"``, give Octave's ``evalfis`` numbers within
1e-9 of each output's range; the ``.fis`` we export for Octave evaluates the same there.

All systems go to Octave in one batch (one process; Octave's evalfis costs ~80 ms a row, so
the default run keeps ~250 rows); ``-m slow`` runs a few hundred more random systems."""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.errors import FzError
from fuzzydsl.interop import fis, with_integration
from fuzzydsl.interop.octave import OctaveResult, evalfis_batch, octave_missing
from fuzzydsl.ir import nodes as ir

sys.path.insert(0, str(Path(__file__).parent))
from octave_systems import random_fis, random_inputs  # noqa: E402

MISSING = octave_missing()
pytestmark = pytest.mark.skipif(MISSING is not None, reason=MISSING or "")

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted(Path("/usr/share/octave/packages").glob("fuzzy-logic-toolkit-*/*.fis"))
FZ_FILES = sorted((ROOT / "rules").rglob("*.fz"))
N_RANDOM, ROWS = 16, 4
TOL = 1e-9  # of each output's range


@dataclass
class Case:
    name: str
    text: str  # the .fis Octave reads
    X: np.ndarray
    ours: ir.System | None = None  # what we read (None: refused, see error)
    error: str | None = None
    result: OctaveResult | None = field(default=None, repr=False)


def _rows(system: ir.System, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack([np.round(rng.uniform(v.minimum, v.maximum, n), 6)
                            for v in system.inputs])


def _read(name: str, text: str, X: np.ndarray) -> Case:
    case = Case(name, text, X)
    try:
        case.ours = fis.loads(text, name, dialect="octave")
    except FzError as err:
        case.error = err.render()
    return case


def _exported(case: Case) -> Case | None:
    if case.ours is None:
        return None
    try:
        text = fis.dumps(case.ours, dialect="octave")
    except FzError as err:
        return Case("export of " + case.name, "", case.X, None, err.render())
    return Case("export of " + case.name, text, case.X, case.ours)


def _build(n_random: int, seed: int) -> dict[str, list[Case]]:
    groups: dict[str, list[Case]] = {"examples": [], "random": [], "exported": [], "fz": []}
    for i, path in enumerate(EXAMPLES):
        text = path.read_text()
        probe = fis.loads(text, str(path), dialect="octave")
        groups["examples"].append(_read(path.name, text, _rows(probe, 6, i)))
    rng = np.random.default_rng(seed)
    for i in range(n_random):
        text, ranges = random_fis(rng, f"random{i}")
        groups["random"].append(_read(f"random{i}", text, random_inputs(rng, ranges, ROWS)))
    for case in groups["examples"] + groups["random"]:
        if (e := _exported(case)) is not None:
            groups["exported"].append(e)
    # the repository's .fz with Octave's integration accepted (101 points, trapz)
    for path in FZ_FILES:
        s = with_integration(fuzzydsl.load(path), 101, "trapezoid")
        if any(o.defuzzifier is not None and o.defuzzifier.kind == "bisector"
               for o in s.outputs):
            continue
        s = _octave_defaults(s)
        try:
            text = fis.dumps(s, dialect="octave")
        except FzError as err:
            groups["fz"].append(Case(path.name, "", _rows(s, 4, 0), None, err.render()))
            continue
        groups["fz"].append(Case(path.name, text, _rows(s, 4, 0), s))
    todo = [c for g in groups.values() for c in g if c.text]
    for c, r in zip(todo, evalfis_batch([(c.text, c.X) for c in todo]), strict=True):
        c.result = r
    return groups


def _octave_defaults(s: ir.System) -> ir.System:
    from dataclasses import replace

    return replace(s, outputs=tuple(replace(o, default=math.nan) for o in s.outputs))


@pytest.fixture(scope="module")
def oracle() -> dict[str, list[Case]]:
    return _build(N_RANDOM, seed=2024)


MAXIMA = ("smallest_of_maximum", "largest_of_maximum", "mean_of_maximum")


def _compare(case: Case, ties: list[str] | None = None) -> tuple[float, int]:
    """Worst difference / range, and the rows Octave's evalfis errored on (where ours must be
    NaN: a Sugeno system none of whose rules fired).

    som/lom/mom pick the samples equal to the maximum *exactly*; where two samples tie to the
    last bit (an algebraic sum rounding to 1.0 in Octave, to 1 - 2**-53 in NumPy: glibc's and
    NumPy's exp differ by an ulp), the choice moves by whole sample steps. With ``ties`` such
    differences (at most one step of 101 points) are listed there instead of counted."""
    assert case.error is None, case.error
    assert case.result is not None and case.result.error is None, (case.name, case.result)
    assert case.ours is not None
    ours = np.asarray(fuzzydsl.compile(case.ours, target="numpy").evaluate(case.X), float)
    theirs = case.result.values
    assert theirs is not None
    if theirs.shape[1] == 0 and len(case.result.row_errors) == len(ours):
        theirs = np.full(ours.shape, np.nan)  # evalfis failed on every row
    assert theirs.shape == ours.shape, (case.name, theirs, ours)
    failed = sorted(case.result.row_errors)
    assert np.isnan(ours[failed]).all(), (case.name, case.result.row_errors, ours[failed])
    ok = np.ones(len(ours), bool)
    ok[failed] = False
    worst = 0.0
    for j, o in enumerate(case.ours.outputs):
        a, b = ours[ok, j], theirs[ok, j]
        assert np.array_equal(np.isnan(a), np.isnan(b)), (case.name, o.name, a, b)
        span = o.maximum - o.minimum
        d = np.abs(a - b)[~np.isnan(a)] / span
        dfz = o.defuzzifier
        if ties is not None and dfz is not None and dfz.kind in MAXIMA and d.size:
            step = 1.0 / (fis.MATLAB_RESOLUTION - 1)
            tie = (d > TOL) & (d <= step + 1e-12)
            if tie.any():
                ties.append(f"{case.name}.{o.name} ({dfz.kind}): {int(tie.sum())} row(s)")
                d = d[~tie]
        worst = max(worst, float(d.max(initial=0.0)))
    return worst, len(failed)


def _check_all(cases: list[Case], label: str, allow_ties: bool = False) -> None:
    """Every case within TOL (maxima ties listed, see :func:`_compare`, when allowed); prints
    the measured figures (``-s``)."""
    worst_all, failed_rows, bad = 0.0, 0, []
    ties: list[str] = []
    for case in cases:
        try:
            worst, failed = _compare(case, ties if allow_ties else None)
        except AssertionError as err:
            bad.append(f"{case.name}: {err}")
            continue
        worst_all, failed_rows = max(worst_all, worst), failed_rows + failed
        if worst > TOL:
            bad.append(f"{case.name}: {worst}\n{case.text}")
    print(f"\n{label}: {len(cases)} systems, {sum(len(c.X) for c in cases)} rows, worst "
          f"|ours - evalfis| / range = {worst_all:.3g}, {failed_rows} rows where evalfis "
          f"errors (ours NaN there), {len(bad)} mismatching, {len(ties)} last-bit maxima "
          f"ties (one sample step): {ties}")
    assert not bad, bad


def test_octave_ships_six_examples() -> None:
    assert len(EXAMPLES) == 6, EXAMPLES


def test_octave_examples_match_evalfis(oracle: dict[str, list[Case]]) -> None:
    cases = oracle["examples"]
    assert not [c.error for c in cases if c.error]
    assert not [c.name for c in cases if c.result is not None and c.result.row_errors]
    _check_all(cases, "Octave's shipped examples")


def test_random_octave_systems_match_evalfis(oracle: dict[str, list[Case]]) -> None:
    cases = oracle["random"]
    assert len(cases) == N_RANDOM
    refused = [c.error for c in cases if c.error]
    assert not refused, refused
    _check_all(cases, "random Octave systems", allow_ties=True)


def test_exported_fis_evaluates_the_same_in_octave(oracle: dict[str, list[Case]]) -> None:
    cases = oracle["exported"]
    refused = [c.error for c in cases if c.error]
    assert not refused, refused
    _check_all(cases, "exported .fis in Octave", allow_ties=True)


def test_repository_fz_exported_for_octave_match_or_are_refused_with_a_reason(
        oracle: dict[str, list[Case]]) -> None:
    cases = oracle["fz"]
    assert cases
    for case in cases:
        if case.error is not None:
            assert "cannot write .fis" in case.error  # a reason, naming the constraint
    _check_all([c for c in cases if c.error is None], "repository .fz exported for Octave")
    assert any(c.error is None for c in cases)
    print("\n" + "\n".join(f"{c.name}: {c.error or 'exported, evaluated by Octave'}"
                            for c in cases))


#: measured float-level differences of the slow run (seed 99), each explained; any other
#: mismatch fails the test
KNOWN_FLOAT_CASES = {
    "many138": "AggMethod hamacher_sum: (x + y - 2xy) / (1 - xy) at x = 1 - 2**-53, y = 1 is "
               "2 eps / eps = 2 in both implementations; an output MF that is 1 - 1ulp in "
               "Octave and 1 in NumPy (glibc vs NumPy exp) makes Octave's aggregated set 2.0 "
               "at one sample (centroid off by 4e-3 of the range)",
}


@pytest.mark.slow
def test_many_random_octave_systems_match_evalfis() -> None:
    rng = np.random.default_rng(99)
    cases = []
    for i in range(300):
        text, ranges = random_fis(rng, f"many{i}")
        cases.append(_read(f"many{i}", text, random_inputs(rng, ranges, 4)))
    for c, r in zip(cases, evalfis_batch([(c.text, c.X) for c in cases], timeout=3600),
                    strict=True):
        c.result = r
    known = [c for c in cases if c.name in KNOWN_FLOAT_CASES]
    print("\nknown float-level cases (not counted):",
          {c.name: f"{_compare(c)[0]:.3g}" for c in known})
    _check_all([c for c in cases if c.name not in KNOWN_FLOAT_CASES],
               "many random Octave systems", allow_ties=True)
