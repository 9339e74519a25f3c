"""The backend's membership kernels equal the semantics' kernels bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzydsl.backends.numpy.kernels import family, prepare, prepare_splines
from fuzzydsl.semantics import terms as T
from fuzzydsl.semantics._quiet import silenced


def assert_same_bits(got: np.ndarray, want: np.ndarray) -> None:
    """Equal values, NaN where NaN, and the same sign of zero."""
    np.testing.assert_array_equal(got, want)
    num = ~np.isnan(want)
    np.testing.assert_array_equal(np.signbit(got[num]), np.signbit(want[num]))


EDGE = [np.nan, np.inf, -np.inf, 0.0, -0.0, 1e-300, -1e300, 1e300]


def _sets(rng: np.random.Generator) -> list[tuple[float, float]]:
    """Random (start, end) pairs, plus reversed, coincident, tiny and infinite ones."""
    sets = [tuple(np.sort(rng.uniform(-5, 5, 2))) for _ in range(30)]
    sets += [tuple(rng.uniform(-5, 5, 2)) for _ in range(10)]  # either order
    sets += [(1.0, 1.0), (0.0, 1e-300), (-1.0, 1.0), (2.0, -2.0), (0.1, 0.3),
             (-np.inf, 1.0), (0.0, np.inf), (-np.inf, np.inf), (np.nan, 1.0)]
    return sets  # type: ignore[return-value]


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("kind", ["s_shape", "z_shape"])
def test_spline_kernels_equal_the_semantics(kind: str) -> None:
    rng = np.random.default_rng(7)
    sets = _sets(rng)
    # the vertices, their half-way points and their neighbours are where branches change
    special = [v for s, e in sets for v in (s, e, 0.5 * (s + e))]
    special += [np.nextafter(v, d) for v in special for d in (-np.inf, np.inf)]
    x = np.concatenate([rng.uniform(-7, 7, 300), EDGE, special])[:, None]
    for h in (1.0, 0.7):
        for s, e in sets:
            with silenced():
                got = prepare(kind, s, e, h)(x)
            assert_same_bits(got, T.SHAPES[kind](x, s, e, h))
        cols = [np.asarray(c) for c in zip(*sets, strict=True)]
        heights = rng.uniform(0.2, 1.0, len(sets)) if h != 1.0 else np.ones(len(sets))
        with silenced():
            got = prepare(kind, *cols, heights)(x)
        assert_same_bits(got, T.SHAPES[kind](x, *cols, heights))


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("heights", [1.0, 0.6])
def test_s_and_z_shapes_in_one_kernel_equal_the_semantics(heights: float) -> None:
    rng = np.random.default_rng(8)
    sets = [p for p in _sets(rng) if family("s_shape", p) == "spline"]
    s, e = (np.asarray(c) for c in zip(*sets, strict=True))
    special = np.concatenate([s, e, 0.5 * (s + e)])
    special = np.concatenate([special, np.nextafter(special, -np.inf),
                              np.nextafter(special, np.inf)])
    x = np.concatenate([rng.uniform(-7, 7, 300), EDGE, special])[:, None]
    # both kinds on the same parameters, side by side, then shuffled
    is_z = np.r_[np.zeros(len(sets), bool), np.ones(len(sets), bool)]
    S, E = np.r_[s, s], np.r_[e, e]
    order = rng.permutation(is_z.size)
    is_z, S, E = is_z[order], S[order], E[order]
    h = np.where(rng.random(is_z.size) < 0.5, 1.0, heights)
    with silenced():
        got = prepare_splines(is_z, S, E, h)(x)
    want = np.where(is_z, T.z_shape(x, S, E, h), T.s_shape(x, S, E, h))
    assert_same_bits(got, want)
    assert family("z_shape", (0.0, np.inf)) == "z_shape"


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("kind", sorted(T.SHAPES))
def test_every_family_kernel_equals_the_semantics(kind: str) -> None:
    """Each kind through :func:`family` and :func:`prepare` as the membership table builds
    it: one term at a time, all terms of a family in one call on one input column, and on one
    column per term (terms of several inputs in one group)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parents[2] / "semantics"))
    from test_terms import EDGE_X, _params

    rng = np.random.default_rng(11)
    sets = _params(kind, rng, 30)
    points = np.asarray([p for s in sets for p in s], float)
    points = points[np.isfinite(points)]
    x = np.concatenate([rng.uniform(-7, 7, 200), EDGE, EDGE_X, points,
                        np.nextafter(points, -np.inf), np.nextafter(points, np.inf)])[:, None]
    by: dict[str, list[tuple[float, ...]]] = {}
    for p in sets:
        by.setdefault(family(kind, p), []).append(p)
    def make(fam: str, cols: list, heights: np.ndarray):  # noqa: ANN202
        if fam == "spline":
            return prepare_splines(np.full(cols[0].shape, kind == "z_shape"), *cols, heights)
        return prepare(fam, *cols, heights)

    for fam, members in by.items():
        cols = [np.asarray([c]) for c in zip(*members, strict=True)]
        for h in (1.0, 0.7):
            heights = np.where(rng.random(len(members)) < 0.5, 1.0, h)[None, :]
            want = T.SHAPES[kind](x, *cols, heights)
            with silenced():
                f = make(fam, cols, heights)
                assert_same_bits(f(x), want)
                xs = x + np.zeros((1, len(members)))  # one column per term
                assert_same_bits(f(xs), T.SHAPES[kind](xs, *cols, heights))
            for p, hh in zip(members, heights[0], strict=True):
                with silenced():
                    one = make(fam, [np.asarray([[v]]) for v in p], np.asarray([[hh]]))(x)
                assert_same_bits(one, T.SHAPES[kind](x, *p, hh))


def test_membership_table_equals_the_semantics_term_by_term() -> None:
    """The whole table as a compiled system builds it (families, discrete terms with and
    without a height, terms of two inputs in one group) against ``term_membership``."""
    import fuzzydsl
    from fuzzydsl.backends.numpy import memberships
    from fuzzydsl.semantics.terms import term_membership

    s = fuzzydsl.parse("""system t {
  input a [0, 6] {
    term d1 = discrete(0, 1, 1, 1, 2, 0.8, 5, 0)
    term d2 = discrete(3, 0, 4, 1, 6, 0) height 0.6
    term c1 = concave(0.85, 0.25)
    term c2 = concave(5.65, 6.25)
    term p = pi_shape(1, 2, 3, 4) height 0.9
    term g = gaussian_product(2, 0.5, 3, 0.7)
    term sd = sigmoid_difference(1, 8, -4, 4)
    term r = rectangle(4, 2)
  }
  input b [0, 6] {
    term c3 = concave(2, 1)
    term p2 = pi_shape(0, 1, 5, 6)
    term sp = sigmoid_product(1, 3, -2, 4) height 0.7
    term r2 = rectangle(1, 3) height 0.5
  }
  output y [0, 1] {
    defuzzify centroid
    aggregate maximum
    term t = triangle(0, 0.5, 1)
  }
  rules {
    implication minimum
  }
}""")
    used = [(v.name, t.name) for v in s.inputs for t in v.terms]
    plan = memberships.build(s, used)
    rng = np.random.default_rng(12)
    X = np.concatenate([rng.uniform(-1, 7, (300, 2)),
                        np.column_stack([EDGE, EDGE[::-1]]),
                        np.asarray([[0.25, 1.0], [5.0, 3.0], [6.25, 2.0], [2.0, 5.0]])])
    with silenced():
        got = plan.evaluate(X)
    for (var, name), col in plan.index.items():
        i = s.input_names.index(var)
        term = s.input(var).term(name) if hasattr(s.input(var), "term") else next(
            t for t in s.input(var).terms if t.name == name)
        assert_same_bits(got[:, col], term_membership(term, X[:, i]))
