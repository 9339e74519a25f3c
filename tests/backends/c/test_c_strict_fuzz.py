"""The cross-backend fuzzer for the C backend: every random system compiles under the strict
flags (gcc and clang, double and float; the native evaluator too), and its values equal
NumPy's on rows with NaN, +-inf, huge and subnormal inputs: double within 1e-12 of the output
range (or of the value, where that is larger: linear terms at huge inputs); float equals
NumPy on the binary32-rounded system within 1e-5 (of the larger of the range and the value),
except where the float header states why not: degrees below binary32's normal range (per
row), and the outputs semantics.conditioning names (discontinuous or ill-conditioned in the
degrees; named in the failure text and the header) on the rows where they are near the jump
or singular slope (the double reference moves by more than the tolerance when the degrees
move by a few binary32 units); on their other rows those outputs are held to 1e-5 too. In
double the same outputs are exempt only on rows within ~256 ulps of a jump.
Systems are drawn in batches that share one compiler run."""

from __future__ import annotations

import numpy as np
import pytest
from c_support import STRICT, binary32, compile_headers, float_exempt, near_jump, scaled_error, tool
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import fuzzydsl
from fuzzydsl.backends.c.build import DEFAULT_FLAGS, compile_many
from fuzzydsl.backends.c.render import render_header
from fuzzydsl.ir import nodes as ir
from fuzzydsl.semantics.conditioning import float_ill_conditioned
from fuzzydsl.testing import systems

pytestmark = pytest.mark.skipif(tool("gcc") is None, reason="no C compiler (install gcc)")
SLOW_OK = list(HealthCheck)
BATCH = 6
#: a batch is slow to shrink (each step compiles it): report the first failure as drawn
NO_SHRINK = (Phase.explicit, Phase.reuse, Phase.generate)
DOUBLE_TOL = 1e-12
FLOAT_TOL = 1e-5
#: beyond NaN/inf: far out of range, huge, subnormal in binary32, negative zero
SPECIALS = (np.nan, np.inf, -np.inf, 1e30, -1e30, 1e-41, -1e-41, -0.0, 1e8, -1e8)


def special_inputs(system: ir.System, n: int = 40, seed: int = 3) -> np.ndarray:
    """Uniform rows over each range widened by 20 %, then one special value per row (cycling
    over inputs and specials) in the first rows, and a row of all-specials per special."""
    rng = np.random.default_rng(seed)
    k = len(system.inputs)
    X = np.empty((n, k))
    for i, v in enumerate(system.inputs):
        lo, hi = v.minimum, v.maximum
        if not (np.isfinite(lo) and np.isfinite(hi)):
            lo, hi = -1e3, 1e3
        X[:, i] = rng.uniform(lo - 0.2 * (hi - lo), hi + 0.2 * (hi - lo), n)
    if k:
        m = min(n, len(SPECIALS) * k)
        for r in range(m):
            X[r, r % k] = SPECIALS[(r // k) % len(SPECIALS)]
        X = np.vstack([X, np.repeat(np.asarray(SPECIALS)[:, None], k, axis=1)])
    return X


def _flags(real: str) -> tuple[str, ...]:
    return STRICT + (("-Wdouble-promotion",) if real == "float" else ())


def _check_batch(batch: list[ir.System], tmp_path, compilers: tuple[str, ...]) -> None:
    # strict compile, every compiler, both types, all systems in one translation unit
    for real in ("double", "float"):
        headers = [(f"fz{k}_", render_header(s, real=real, prefix=f"fz{k}"))
                   for k, s in enumerate(batch)]
        for cc in compilers:
            proc = compile_headers(headers, _flags(real), tmp_path, cc=cc)
            assert proc.returncode == 0, f"{cc} {real}:\n{proc.stderr[:3000]}"
    # values: the native evaluator built with the same warnings as errors
    for real, tol in (("double", DOUBLE_TOL), ("float", FLOAT_TOL)):
        flags = (*DEFAULT_FLAGS, *_flags(real)[1:-1])
        evs = compile_many(batch, real=real, flags=flags)
        for s, ev in zip(batch, evs, strict=True):
            X = special_inputs(s)
            if real == "float":
                with np.errstate(over="ignore"):
                    X = X.astype(np.float32).astype(float)
            ref = binary32(s) if real == "float" else s
            want = np.asarray(fuzzydsl.compile(ref, target="numpy").evaluate(X), dtype=float)
            got = ev.evaluate(X)
            err = scaled_error(s, want, got, relative_to_value=False)
            # relative to the larger of the range and the value itself: Takagi-Sugeno
            # outputs far beyond their range (a linear term at an input of 1e30) carry the
            # type's rounding of the value, which no evaluation order avoids (one ulp of
            # 1.8e30 in double is 4e12 of a range of 70)
            with np.errstate(invalid="ignore"):
                big = np.maximum(1.0, np.abs(want) / np.array(
                    [max(o.maximum - o.minimum, 1e-300) for o in s.outputs]))
            err = np.where(np.isfinite(err) & np.isfinite(big), err / big, err)
            if real == "double":
                # a discontinuous output at a row within ulps of its jump
                err = np.where(near_jump(s, X, "double"), 0.0, err)
            if real == "float":
                # not where the header's stated exception applies
                err = np.where(float_exempt(s, X), 0.0, err)
                # outputs float cannot hold by construction (the header lists them, why), on
                # the rows near their jump or singular slope only: elsewhere held to tol
                err = np.where(near_jump(ref, X), 0.0, err)
            if not np.all(err <= tol):
                i, j = np.unravel_index(int(np.argmax(err)), err.shape)
                exempt = (f"; exempt outputs: {float_ill_conditioned(s)}" if real == "float"
                          else "")
                pytest.fail(f"{real}: {s.outputs[j].name} at row {X[i].tolist()}: C {got[i, j]!r}"
                            f" NumPy {want[i, j]!r} (error {err[i, j]:.3g} of the range)"
                            f"{exempt}\n" + fuzzydsl.to_text(s))


#: C exact defuzzification against NumPy's exact one (double), fraction of the range
EXACT_TOL = 1e-9


def exact_variant(system: ir.System) -> ir.System | None:
    """The system with every integral output that can be integrated exactly set to
    ``exact`` (the others keep their resolution); None when no output can."""
    import dataclasses

    from fuzzydsl.errors import FzError
    from fuzzydsl.passes.tables import block_rules
    from fuzzydsl.semantics import exact
    from fuzzydsl.semantics.kinds import is_integral

    implications: dict[str, list[str]] = {}
    for b in system.blocks:
        for r in block_rules(b):
            for c in r.consequents:
                implications.setdefault(c.variable, []).append(str(b.implication))
    outputs, changed = [], False
    for o in system.outputs:
        d = o.defuzzifier
        if d is not None and is_integral(o) and o.enabled:
            cand = dataclasses.replace(o, defuzzifier=dataclasses.replace(
                d, grid="exact", resolution=None))
            try:
                exact.lower(cand, implications.get(o.name, []))
            except (FzError, KeyError, TypeError, ValueError):
                pass
            else:
                o, changed = cand, True
        outputs.append(o)
    return dataclasses.replace(system, outputs=tuple(outputs)) if changed else None


def _check_exact(batch: list[ir.System], tmp_path, compilers: tuple[str, ...]) -> int:
    """Exact variants of the batch: strict builds (double and float, every compiler) and
    C equal to NumPy's exact defuzzification within EXACT_TOL of the range (double) on the
    special rows. Returns how many systems had an exact variant."""
    variants = [v for v in (exact_variant(s) for s in batch) if v is not None]
    if not variants:
        return 0
    for real in ("double", "float"):
        headers = [(f"fx{k}_", render_header(s, real=real, prefix=f"fx{k}"))
                   for k, s in enumerate(variants)]
        for cc in compilers:
            proc = compile_headers(headers, _flags(real), tmp_path, cc=cc)
            assert proc.returncode == 0, f"{cc} {real} exact:\n{proc.stderr[:3000]}"
    evs = compile_many(variants, real="double", flags=(*DEFAULT_FLAGS, *_flags("double")[1:-1]))
    for s, ev in zip(variants, evs, strict=True):
        X = special_inputs(s)
        want = np.asarray(fuzzydsl.compile(s, target="numpy").evaluate(X), dtype=float)
        got = ev.evaluate(X)
        err = scaled_error(s, want, got, relative_to_value=False)
        if not np.all(err <= EXACT_TOL):
            i, j = np.unravel_index(int(np.argmax(err)), err.shape)
            pytest.fail(f"exact: {s.outputs[j].name} at row {X[i].tolist()}: C {got[i, j]!r}"
                        f" NumPy {want[i, j]!r} (error {err[i, j]:.3g} of the range)\n"
                        + fuzzydsl.to_text(s))
    return len(variants)


def _compilers() -> tuple[str, ...]:
    return tuple(c for c in ("gcc", "clang") if tool(c))


@settings(max_examples=4, deadline=None, derandomize=True, suppress_health_check=SLOW_OK,
          phases=NO_SHRINK)
@given(batch=st.lists(systems(max_rules=5), min_size=BATCH, max_size=BATCH))
def test_random_systems_strict_and_equal(batch: list[ir.System], tmp_path_factory) -> None:
    _check_batch(batch, tmp_path_factory.mktemp("fuzz"), _compilers())
    _check_exact(batch, tmp_path_factory.mktemp("fuzx"), _compilers())


@pytest.mark.slow
@settings(max_examples=60, deadline=None, suppress_health_check=SLOW_OK, phases=NO_SHRINK)
@given(batch=st.lists(systems(max_inputs=4, max_outputs=3, max_rules=8), min_size=BATCH,
                max_size=BATCH))
def test_many_random_systems_strict_and_equal(batch: list[ir.System], tmp_path_factory) -> None:
    _check_batch(batch, tmp_path_factory.mktemp("fuzz"), _compilers())
    _check_exact(batch, tmp_path_factory.mktemp("fuzx"), _compilers())
