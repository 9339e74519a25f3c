"""Conformance of the NumPy backend (and the reference interpreter) with fuzzylite.

* every pyfuzzylite example, evaluated on its ``.fld`` inputs, gives the ``.fld`` outputs within
  1e-6 (NaN = NaN, ±inf = ±inf); where pyfuzzylite itself is further from its ``.fld``
  (``terms/discrete``; measured here, on that file), within pyfuzzylite's own deviation, and
  then we must also agree with pyfuzzylite;
* every shared example (computed by fuzzylite 6) likewise within 1e-6, after
  :func:`fuzzydsl.passes.compat.fuzzylite6_activation` (fuzzylite 6 did not fire rules below
  1e-6); without it, we still match wherever pyfuzzylite 8 matches;
* ``mamdani/Laundry`` (shared) was computed by fuzzylite 6, whose MeanOfMaximum took the middle
  of the *first* maximal plateau (fuzzylite 8: the mean of all maximal points): we check our
  fuzzy sets reproduce it under the old rule, and our values match pyfuzzylite 8;
* on random inputs (inside and outside the ranges, NaN and ±inf rows) we agree with pyfuzzylite
  8 evaluated live, and the reference interpreter agrees with the backend within 1e-12.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from fld_data import (  # noqa: E402
    AGREE_ATOL,
    FLD_ATOL,
    PACKAGE_EXAMPLES,
    SHARED,
    deviation,
    legacy_mean_of_maximum,
    package_files,
    pyfuzzylite_rows,
    read_fld,
    shared_files,
    stable_seed,
)

import fuzzydsl  # noqa: E402
from fuzzydsl.errors import FzWarning  # noqa: E402
from fuzzydsl.passes.compat import fuzzylite6_activation  # noqa: E402
from fuzzydsl.semantics.reference import ReferenceEvaluator  # noqa: E402

LAUNDRY = "mamdani/Laundry.fll"
LIVE_ATOL = 1e-9  # same float64 arithmetic as pyfuzzylite, up to summation order


def _id(p: Path) -> str:
    base = PACKAGE_EXAMPLES if PACKAGE_EXAMPLES in p.parents else SHARED
    tag = "fl8" if base is PACKAGE_EXAMPLES else "fl6"
    return f"{tag}:{p.relative_to(base)}"


ALL = package_files() + shared_files()


def _data(path: Path) -> tuple[fuzzydsl.ir.System, np.ndarray, np.ndarray]:
    with warnings.catch_warnings():  # juggler.fll's duplicate term names are warned about
        warnings.simplefilter("ignore", FzWarning)
        system = fuzzydsl.load(str(path))
    _, data = read_fld(path.with_suffix(".fld"))
    n_in = len(system.inputs)
    assert data.shape[1] == n_in + len(system.outputs), "fld columns: inputs then outputs"
    return system, data[:, :n_in], data[:, n_in:]


def test_conformance_data_present() -> None:
    assert len(package_files()) >= 50
    if not SHARED.is_dir():
        pytest.skip(f"shared conformance data not found at {SHARED}")
    assert len(shared_files()) >= 20


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("path", [p for p in shared_files() if not str(p).endswith(LAUNDRY)],
                         ids=_id)
def test_fuzzylite6_fld(path: Path) -> None:
    system, X, expected = _data(path)
    ours = fuzzydsl.compile(fuzzylite6_activation(system)).evaluate(X)
    dev = deviation(ours, expected)
    worst = np.unravel_index(np.argmax(dev), dev.shape)
    assert dev.max() <= FLD_ATOL, f"row {worst[0]}: ours {ours[worst]!r}, .fld {expected[worst]!r}"


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("path", [p for p in ALL if not str(p).endswith(LAUNDRY)], ids=_id)
def test_fld(path: Path) -> None:
    system, X, expected = _data(path)
    ours = fuzzydsl.compile(system).evaluate(X)
    dev = deviation(ours, expected)
    if dev.max() <= FLD_ATOL:
        return
    # Off by more than the print precision: acceptable only where pyfuzzylite itself is off
    # from this dataset by as much, and only if we then agree with pyfuzzylite.
    theirs = pyfuzzylite_rows(path, X)
    their_dev = deviation(theirs, expected)
    worst = np.unravel_index(np.argmax(dev - their_dev), dev.shape)
    assert np.all(dev <= their_dev + FLD_ATOL), (
        f"row {worst[0]} output {system.outputs[worst[1]].name}: ours "
        f"{ours[worst]!r}, .fld {expected[worst]!r}, pyfuzzylite {theirs[worst]!r}")
    assert deviation(ours, theirs).max() <= FLD_ATOL


@pytest.mark.filterwarnings("error")
def test_laundry_fuzzylite6_mean_of_maximum() -> None:
    path = SHARED / LAUNDRY
    if not path.exists():
        pytest.skip(f"{path} not found")
    system, X, expected = _data(path)
    ev = fuzzydsl.compile(fuzzylite6_activation(system))
    sets = ev.fuzzy_sets(X)
    old = np.column_stack([legacy_mean_of_maximum(*sets[o.name]) for o in system.outputs])
    assert deviation(old, expected).max() <= FLD_ATOL  # our fuzzy sets, fuzzylite 6's rule
    ours = fuzzydsl.compile(system).evaluate(X)
    assert deviation(ours, pyfuzzylite_rows(path, X)).max() <= LIVE_ATOL  # fuzzylite 8's rule
    # the two rules do differ on this data: the test above is not vacuous
    assert (deviation(ours, expected) > FLD_ATOL).sum() > 10


def _random_rows(system: fuzzydsl.ir.System, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo = np.array([v.minimum for v in system.inputs])
    hi = np.array([v.maximum for v in system.inputs])
    span = np.where(np.isfinite(hi - lo), hi - lo, 2.0)
    X = lo + span * rng.uniform(-0.25, 1.25, (n, len(lo)))  # a quarter beyond each end
    X[0], X[1], X[2] = np.nan, np.inf, -np.inf
    X[3] = lo
    X[4] = hi
    return X


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("path", ALL, ids=_id)
def test_live_pyfuzzylite_on_random_inputs(path: Path) -> None:
    system, _, _ = _data(path)
    X = _random_rows(system, 200, seed=stable_seed(path))
    ours = fuzzydsl.compile(system).evaluate(X)
    theirs = pyfuzzylite_rows(path, X)
    dev = deviation(ours, theirs)
    worst = np.unravel_index(np.argmax(dev), dev.shape)
    assert dev.max() <= LIVE_ATOL, f"row {X[worst[0]]}: ours {ours[worst]}, fl {theirs[worst]}"


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("path", ALL, ids=_id)
def test_reference_agrees_with_backend(path: Path) -> None:
    system, X, _ = _data(path)
    rows = np.vstack([X[:: max(1, len(X) // 24)], _random_rows(system, 16, seed=5)])
    backend = fuzzydsl.compile(system)
    ours = backend.evaluate(rows)
    ref = ReferenceEvaluator(system).evaluate(rows)
    assert deviation(ours, ref).max() <= AGREE_ATOL
    if not backend._stateful and not any(o.lock_previous for o in system.outputs):
        # (batches may take the analytic centroid, single rows sample the set: same to 1e-12)
        one_by_one = np.vstack([backend.evaluate(r) for r in rows])
        assert deviation(one_by_one, ours).max() <= AGREE_ATOL
