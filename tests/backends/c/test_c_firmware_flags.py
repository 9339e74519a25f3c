"""Firmware builds people use: -Os/-O3, -fsingle-precision-constant, -ffast-math (refused
with an #error unless finite-math-only is turned back off), on the host and the Cortex-M4F."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from c_support import ARM, REPO, STRICT, compile_headers, tool

import fuzzydsl
from fuzzydsl.backends.c import render_header
from fuzzydsl.interop import with_integration

SYSTEMS = {
    "tipper": REPO / "rules/examples/matlab/tipper.fis",
    "sugeno": REPO / "rules/examples/sugeno_tip.fz",
    "flc": REPO / "rules/cr3/flc.fz",
}


def _systems():
    out = [fuzzydsl.load(str(p)) for p in SYSTEMS.values()]
    out.append(with_integration(out[-1], "exact"))
    return out


def test_fast_math_is_refused_with_the_reason(tmp_path) -> None:
    header = render_header(fuzzydsl.load(str(SYSTEMS["tipper"])), real="float")
    proc = compile_headers([("t", header)], ("-std=c99", "-ffast-math"), tmp_path)
    assert proc.returncode != 0
    assert "-ffinite-math-only" in proc.stderr and "fno-finite-math-only" in proc.stderr


#: run in a child process: a shared library linked with -ffast-math sets flush-to-zero in the
#: process that loads it (crtfastmath.o), which would change every later test's subnormals
_CHILD = r"""
import sys
import numpy as np
sys.path.insert(0, sys.argv[2])
from c_support import random_inputs, scaled_error
from test_c_firmware_flags import _systems
from fuzzydsl.backends.c.build import DEFAULT_FLAGS, CEvaluator
from c_support import STRICT
opt = sys.argv[1]
flags = tuple(f for f in DEFAULT_FLAGS if not f.startswith("-O")) + (
    opt, "-ffast-math", "-fno-finite-math-only", "-fsingle-precision-constant",
    *STRICT[1:-1], "-Wdouble-promotion")
worst = 0.0
for system in _systems():
    X = random_inputs(system, 40, seed=9)
    want = CEvaluator(system, real="float").evaluate(X)
    got = CEvaluator(system, real="float", flags=flags).evaluate(X)
    err = scaled_error(system, want, got, relative_to_value=False)
    worst = max(worst, float(np.max(err)))
print(worst)
"""


@pytest.mark.parametrize("opt", ["-Os", "-O3"])
def test_fast_math_without_finite_math_only_keeps_nan_and_inf(opt: str) -> None:
    """-ffast-math -fno-finite-math-only -fsingle-precision-constant, float: NaN/inf rows
    as in the plain float build, values within 1e-5 of the range."""
    here = str(Path(__file__).resolve().parent)
    proc = subprocess.run([sys.executable, "-c", _CHILD, opt, here], capture_output=True,
                          text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert float(proc.stdout.strip().splitlines()[-1]) <= 1e-5


@pytest.mark.skipif(tool("arm-none-eabi-gcc") is None, reason="needs arm-none-eabi-gcc")
@pytest.mark.parametrize("opt", ["-O3", "-Os"])
def test_cortex_m4f_builds_warning_free(tmp_path, opt: str) -> None:
    flags = (*STRICT[:-1], "-Wdouble-promotion", *ARM[:-1], opt, "-fsingle-precision-constant",
             "-ffast-math", "-fno-finite-math-only")
    headers = [(f"h{k}", render_header(s, real="float", prefix=f"h{k}"))
               for k, s in enumerate(_systems())]
    proc = compile_headers(headers, flags, tmp_path, cc="arm-none-eabi-gcc")
    assert proc.returncode == 0, proc.stderr[:3000]
