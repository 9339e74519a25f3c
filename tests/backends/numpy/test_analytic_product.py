"""The analytic centroid under algebraic_product with overlapping pairs of terms equals the
sampled one (max of scaled memberships, then the dot-product centroid) to rounding."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzydsl.backends.numpy.centroid import AnalyticCentroid

X = np.linspace(-1.0, 2.0, 1001)


def _tri(a: float, b: float, c: float) -> np.ndarray:
    return np.maximum(0.0, np.minimum((X - a) / (b - a), (c - X) / (c - b)))


def _sampled(D: np.ndarray, M: np.ndarray) -> np.ndarray:
    y = np.max(D[:, :, None] * M[None], axis=1)
    with np.errstate(invalid="ignore"):
        return (y @ X) / y.sum(axis=1)


@pytest.mark.parametrize("seed", range(6))
def test_pairs_under_product_equal_sampling(seed: int) -> None:
    rng = np.random.default_rng(seed)
    # a random chain of terms where only neighbours overlap, with heights and gaps
    n = int(rng.integers(2, 7))
    peaks = np.sort(rng.uniform(-1.0, 2.0, n))
    M = []
    for i, p in enumerate(peaks):
        left = peaks[i - 1] if i else p - rng.uniform(0.05, 1.0)
        right = peaks[i + 1] if i + 1 < n else p + rng.uniform(0.05, 1.0)
        if rng.random() < 0.3:  # a gap: shrink to not reach the neighbours
            left, right = (p + left) / 2, (p + right) / 2
        M.append(rng.uniform(0.3, 1.0) * _tri(left - 1e-9, p, right + 1e-9))
    M = np.stack(M)
    ac = AnalyticCentroid.build(X, M, "algebraic_product")
    assert ac is not None
    D = rng.random((2000, n))
    D[rng.random(D.shape) < 0.3] = 0.0
    got, ref = ac(D), _sampled(D, M)
    assert np.array_equal(np.isnan(got), np.isnan(ref))
    ok = ~np.isnan(ref)
    np.testing.assert_allclose(got[ok], ref[ok], rtol=1e-12, atol=1e-12)


def test_ramps_overlapping_everywhere() -> None:
    M = np.stack([np.clip(1.0 - (X + 1) / 3, 0, 1), np.clip((X + 1) / 3, 0, 1)])
    ac = AnalyticCentroid.build(X, M, "algebraic_product")
    assert ac is not None
    D = np.random.default_rng(9).random((3000, 2))
    D[::7, 0] = 0.0
    D[::11, 1] = 0.0
    np.testing.assert_allclose(ac(D), _sampled(D, M), rtol=1e-12, atol=1e-12)


def test_three_overlapping_products_not_applicable() -> None:
    M = np.stack([_tri(0, .5, 1), _tri(.2, .5, .8), _tri(.4, .6, 1)])
    assert AnalyticCentroid.build(X, M, "algebraic_product") is None


def test_first_slot_without_aggregation_is_bit_identical() -> None:
    """Outputs whose aggregation keeps 0 as identity skip aggregating the first slot into the
    empty set; the result is the same to the last bit as aggregating it."""
    from pathlib import Path

    import fuzzylite as fl

    import fuzzydsl

    root = Path(fl.__file__).parent / "examples" / "mamdani"
    rng = np.random.default_rng(3)
    seen = 0
    for f in sorted(root.rglob("*.fll")):
        ev = fuzzydsl.compile(fuzzydsl.load(str(f)), target="numpy")
        outs = getattr(ev, "_outs", [])
        if not any(o.zero_start for o in outs):
            continue
        seen += 1
        lo = np.array([v.minimum for v in ev.system.inputs])
        hi = np.array([v.maximum for v in ev.system.inputs])
        X = lo + (hi - lo) * rng.random((300, len(lo)))
        fast = ev.evaluate(X), [ev.evaluate(r) for r in X[:5]]
        for o in outs:
            o.zero_start = False
        slow = ev.evaluate(X), [ev.evaluate(r) for r in X[:5]]
        assert np.array_equal(fast[0], slow[0], equal_nan=True), f.name
        for a, b in zip(fast[1], slow[1], strict=True):
            assert np.array_equal(a, b, equal_nan=True), f.name
    assert seen >= 3

