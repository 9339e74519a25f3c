"""Shared data for the C backend tests: the example systems, random inputs, tolerances, tools."""

from __future__ import annotations

import shutil
import subprocess
import zlib
from functools import cache
from pathlib import Path

import fuzzylite as fl
import numpy as np

import fuzzydsl
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.serialize import from_data, to_data
from fuzzydsl.semantics.conditioning import degree_sensitivity, float_ill_conditioned
from fuzzydsl.semantics.reference import ReferenceEvaluator

REPO = Path(__file__).resolve().parents[3]
SHARED = REPO / ".." / "shared" / "conformance" / "fuzzylite"
PACKAGE_EXAMPLES = Path(fl.__file__).resolve().parent / "examples"

#: C ``double`` must equal NumPy within this fraction of the output range
DOUBLE_TOL = 1e-12
#: C ``float`` within this fraction of max(output range, largest |value|): binary32 keeps ~7
#: digits, and Takagi-Sugeno outputs can lie far outside their declared range
FLOAT_TOL = 1e-5
#: outputs whose float evaluation is ill-conditioned by construction, with the reason
FLOAT_EXCEPTIONS: dict[tuple[str, str], str] = {
    ("tsukamoto", "Sigmoids"): (
        "Tsukamoto inverse log(h/w - 1) of a sigmoid at degrees w that round to h in binary32 "
        "(bell memberships within 6e-8 of 1): infinite in float, finite in double"),
    ("tsukamoto", "ZSShapes"): (
        "Tsukamoto inverse of s/z-shapes, e - (e-s) sqrt((h-w)/2h), at the same degrees: the "
        "square root turns the 6e-8 rounding of w into ~2e-4 relative error of h - w (seen "
        "at 3.5e-5 of the range on the seeded rows; an earlier, path-dependent seed hid it)"),
}

#: the strict flags every generated header must pass
STRICT = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion", "-O2")
ARM = ("-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-Os")
#: cppcheck does not read system headers: give it the two macros we use from <math.h>
CPPCHECK_DEFINES = ("-DNAN=(__builtin_nanf(\"\"))", "-DINFINITY=(__builtin_inff())")


def example_files() -> list[Path]:
    """Every pyfuzzylite example and every shared conformance engine (when present)."""
    files = sorted(PACKAGE_EXAMPLES.glob("**/*.fll"))
    if SHARED.is_dir():
        files += sorted(SHARED.glob("**/*.fll"))
    return files


def file_id(path: Path) -> str:
    base = PACKAGE_EXAMPLES if PACKAGE_EXAMPLES in path.parents else SHARED.parent
    return str(path.relative_to(base))


def stable_seed(path: Path) -> int:
    """A seed per example that does not depend on where the checkout lies."""
    return zlib.crc32(path.name.encode())


@cache
def load(path: Path) -> ir.System:
    return fuzzydsl.load(str(path))


def random_inputs(system: ir.System, n: int, seed: int = 0) -> np.ndarray:
    """``n`` rows: uniform over each range widened by 20% on both sides, with NaN, +inf and
    -inf planted in the first rows (one special per row, cycling over the inputs)."""
    rng = np.random.default_rng(seed)
    X = np.empty((n, len(system.inputs)))
    for i, v in enumerate(system.inputs):
        lo, hi = v.minimum, v.maximum
        if not (np.isfinite(lo) and np.isfinite(hi)):
            lo, hi = -1e3, 1e3
        w = hi - lo
        X[:, i] = rng.uniform(lo - 0.2 * w, hi + 0.2 * w, n)
    specials = (np.nan, np.inf, -np.inf)
    if system.inputs:
        for k in range(min(n, 3 * len(system.inputs))):
            X[k, (k // 3) % len(system.inputs)] = specials[k % 3]
    return X


def scaled_error(system: ir.System, ref: np.ndarray, got: np.ndarray,
                 relative_to_value: bool) -> np.ndarray:
    """|got - ref| per element over the output's range (``relative_to_value``: over the
    larger of the range and the largest finite |ref| of that output, for outputs that leave
    their range); 0 where both are NaN or the same infinity; inf where only one is NaN."""
    width = np.array([o.maximum - o.minimum for o in system.outputs], dtype=float)
    scale = np.broadcast_to(width, ref.shape).copy()
    if relative_to_value:
        finite = np.where(np.isfinite(ref), np.abs(ref), 0.0)
        scale = np.maximum(scale, finite.max(axis=0, initial=0.0))
    scale = np.where(scale > 0, scale, 1.0)
    with np.errstate(invalid="ignore"):
        err = np.abs(got - ref) / scale
    same = (np.isnan(ref) & np.isnan(got)) | (np.isinf(ref) & (ref == got))
    err = np.where(same, 0.0, err)
    return np.where(np.isnan(ref) != np.isnan(got), np.inf, err)


def tool(name: str) -> str | None:
    return shutil.which(name)


def run(cmd: list[str], cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(cmd, capture_output=True, text=True, cwd=cwd)


def compile_headers(headers: list[tuple[str, str]], flags: tuple[str, ...], tmp: Path,
                    cc: str = "gcc", main: bool = False, link: bool = False
                    ) -> subprocess.CompletedProcess[str]:
    """Compile ``(prefix, header text)`` pairs, all in one translation unit, with ``flags``.

    Each header is written to its own file and included; ``main`` adds an empty ``main``.
    """
    lines = []
    for k, (_prefix, text) in enumerate(headers):
        (tmp / f"h{k}.h").write_text(text)
        lines.append(f'#include "h{k}.h"')
    if main:
        lines.append("int main(void) { return 0; }")
    src = tmp / "all.c"
    src.write_text("\n".join(lines) + "\n")
    out = tmp / ("a.out" if link else "all.o")
    cmd = [cc, *flags, str(src), "-o", str(out)] + (["-lm"] if link else ["-c"])
    return run(cmd, cwd=tmp)


def driver_source(entries: list[tuple[str, ir.System, bool]], rows: int, real: str) -> str:
    """A C program that runs every ``(prefix, system, stateful)`` on ``rows`` pseudo-random
    input rows (LCG): values across and beyond each range, NaN, ±inf, ±huge, -0, subnormal."""
    huge, tiny = ("1e300", "4.9e-324") if real == "double" else ("3e38", "1.4e-45")
    out = [
        "#include <math.h>",
        "#include <stdio.h>",
        "static unsigned long fz_seed = 12345u;",
        "static double fz_unit(void) { fz_seed = fz_seed * 1103515245u + 12345u;"
        " return (double)((fz_seed >> 8) & 0xFFFFFFu) / 16777216.0; }",
        "static double fz_pick(double lo, double hi) {",
        "    double u = fz_unit();",
        "    if (u < 0.04) return NAN;",
        "    if (u < 0.06) return INFINITY;",
        "    if (u < 0.08) return -INFINITY;",
        f"    if (u < 0.09) return {huge};",
        f"    if (u < 0.10) return -{huge};",
        "    if (u < 0.11) return -0.0;",
        f"    if (u < 0.12) return {tiny};",
        "    return lo - 0.2 * (hi - lo) + 1.4 * (hi - lo) * fz_unit();",
        "}",
        "int main(void) {",
        "    double check = 0.0;",
        "    int r;",
    ]
    for prefix, system, stateful in entries:
        n_in, n_out = max(len(system.inputs), 1), len(system.outputs)
        lo = ", ".join(repr(float(v.minimum if np.isfinite(v.minimum) else -1e3))
                       for v in system.inputs) or "0.0"
        hi = ", ".join(repr(float(v.maximum if np.isfinite(v.maximum) else 1e3))
                       for v in system.inputs) or "1.0"
        out += [
            "    {",
            f"        static const double lo[{n_in}] = {{{lo}}};",
            f"        static const double hi[{n_in}] = {{{hi}}};",
            f"        {real} in[{n_in}];",
            f"        {real} res[{n_out}];",
        ]
        if stateful:
            out += [f"        {prefix}_state st;", f"        {prefix}_init(&st);"]
        call = f"{prefix}_eval({'&st, ' if stateful else ''}in, res);"
        out += [
            f"        for (r = 0; r < {rows}; ++r) {{",
            "            int i;",
            f"            for (i = 0; i < {n_in}; ++i) {{",
            f"                in[i] = ({real})fz_pick(lo[i], hi[i]);",
            "            }",
            f"            {call}",
            f"            for (i = 0; i < {n_out}; ++i) {{",
            "                if (res[i] == res[i]) check += (double)res[i];",
            "            }",
            "        }",
            "    }",
        ]
    out += ['    printf("%g\\n", check);', "    return 0;", "}"]
    return "\n".join(out) + "\n"


def binary32(system: ir.System) -> ir.System:
    """The system with every number rounded to binary32, as the float header holds it: the
    NumPy evaluation of this is "NumPy float" (parameter rounding is not an error of C)."""
    def rnd(v: object) -> object:
        if isinstance(v, float):
            with np.errstate(over="ignore"):
                return float(np.float32(v))
        if isinstance(v, dict):
            return {k: rnd(x) for k, x in v.items()}
        if isinstance(v, list):
            return [rnd(x) for x in v]
        return v

    return from_data(rnd(to_data(system)))


#: double's probe: degrees moved by 2^-44 (~256 ulps: libm's exp against NumPy's differ by
#: an ulp or two, hedges and norms amplify that a little), flushed below double's normal range
DOUBLE_PROBE = {"rel": 2.0 ** -44, "tiny": float(np.finfo(np.float64).tiny)}


def near_jump(system: ir.System, X: np.ndarray, real: str = "float") -> np.ndarray:
    """``(N, n_outputs)``: the outputs semantics.conditioning names (the float header lists
    them) on the rows where moving the degrees by a few units of ``real``'s last place moves
    them by more than its tolerance. In double that is a row within ulps of a jump (a drastic
    norm of ``(1 + x) - x``, where C's and NumPy's ``exp`` differ in the last bit)."""
    ill = float_ill_conditioned(system)
    named = np.array([o.name in ill for o in system.outputs], dtype=bool)
    if not named.any():
        return np.zeros((len(X), len(named)), dtype=bool)
    if real == "float":
        return named[None, :] & (degree_sensitivity(system, X) > FLOAT_TOL)
    return named[None, :] & (degree_sensitivity(system, X, **DOUBLE_PROBE) > DOUBLE_TOL)


#: binary32's smallest normal number: degrees below it lose precision in float, and below
#: 1.4e-45 vanish (the exception the float header states)
FLOAT_NORMAL = float(np.finfo(np.float32).tiny)


class _DegreeWatch(ReferenceEvaluator):
    """The reference evaluator, noting per row which outputs got an activation degree, or a
    rule over an input membership (before its hedges), that binary32 cannot hold."""

    def __init__(self, system: ir.System) -> None:
        super().__init__(system)
        self.tiny: list[set[str]] = []
        #: (input, term) -> the outputs of the rules whose antecedents read it
        self._reads: dict[tuple[str, str | None], set[str]] = {}
        for rules in self._rules:
            for rule in rules:
                outs = {c.variable for c in rule.consequents}
                for v, t in _propositions(rule.antecedent):
                    self._reads.setdefault((v, t), set()).update(outs)

    def step(self, row, state):  # type: ignore[no-untyped-def]
        self.tiny.append(set())
        return super().step(row, state)

    def _membership(self, term, var, r):  # type: ignore[no-untyped-def]
        m = super()._membership(term, var, r)
        if 0.0 < abs(m) < FLOAT_NORMAL:
            self.tiny[-1].update(self._reads.get((var.name, term.name), ()))
        return m

    def _trigger(self, rule, degree, block, r):  # type: ignore[no-untyped-def]
        super()._trigger(rule, degree, block, r)
        for out, acts in r.fuzzy.items():
            if any(0.0 < abs(a.degree) < FLOAT_NORMAL for a in acts):
                self.tiny[-1].add(out)


def _propositions(a: ir.Antecedent) -> list[tuple[str, str | None]]:
    if isinstance(a, ir.Proposition):
        return [(a.variable, a.term)]
    return _propositions(a.left) + _propositions(a.right)


def float_exempt(system: ir.System, X: np.ndarray) -> np.ndarray:
    """``(N, n_outputs)``: where the float header's stated exception applies (a degree below
    binary32's normal range in double)."""
    watch = _DegreeWatch(system)
    watch.evaluate(X)
    names = system.output_names
    return np.array([[n in t for n in names] for t in watch.tiny], dtype=bool).reshape(
        len(X), len(names))
