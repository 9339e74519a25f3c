"""Build generated headers with the system C compiler and load them with ctypes.

:class:`CEvaluator` has the interface of the other backends (``input_names``,
``output_names``, ``evaluate(X)``): the rows of ``X`` are one time sequence starting from no
previous outputs, as in :class:`fuzzydsl.semantics.reference.ReferenceEvaluator`.

Shared libraries are cached by a hash of their source and compiler command, in
``$FUZZYDSL_CACHE`` or ``<tmp>/fuzzydsl-cache-<uid>/c``, so a test session compiles each
system once. :func:`compile_many` puts several systems in one translation unit (one compiler
run for a whole test suite).
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fuzzydsl.backends.c.naming import Names, c_prefix
from fuzzydsl.backends.c.render import render_header
from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir

#: flags of the native evaluator: ISO C99 (so no floating-point contraction), optimised;
#: -fno-math-errno lets sqrt be an instruction without changing any result
DEFAULT_FLAGS: tuple[str, ...] = (
    "-std=c99", "-O2", "-fPIC", "-shared", "-ffp-contract=off", "-fno-math-errno",
)


def cache_dir() -> Path:
    """Where compiled libraries are kept."""
    root = os.environ.get("FUZZYDSL_CACHE")
    if root:
        path = Path(root) / "c"
    else:
        uid = os.getuid() if hasattr(os, "getuid") else 0
        path = Path(tempfile.gettempdir()) / f"fuzzydsl-cache-{uid}" / "c"
    path.mkdir(parents=True, exist_ok=True)
    return path


def find_cc(cc: str | None = None) -> str:
    """The C compiler to use: ``cc``, ``$CC``, then ``cc``/``gcc``/``clang`` on the PATH."""
    for cand in (cc, os.environ.get("CC"), "cc", "gcc", "clang"):
        if cand and shutil.which(cand):
            return cand
    raise FzError("no C compiler found", hint="install gcc or clang, or set CC")


def build_shared(source: str, cc: str | None = None,
                 flags: Sequence[str] = DEFAULT_FLAGS) -> Path:
    """Compile C ``source`` into a shared library (cached) and return its path."""
    compiler = find_cc(cc)
    cmd = [compiler, *flags]
    key = hashlib.sha256(("\0".join(cmd) + "\0" + source).encode()).hexdigest()[:24]
    out = cache_dir() / f"fz_{key}.so"
    if out.exists():
        return out
    with tempfile.TemporaryDirectory(dir=cache_dir()) as tmp:
        src = Path(tmp) / "lib.c"
        src.write_text(source)
        lib = Path(tmp) / "lib.so"
        proc = subprocess.run([*cmd, str(src), "-o", str(lib), "-lm"],
                              capture_output=True, text=True)
        if proc.returncode != 0:
            raise FzError(f"the C compiler failed on generated code:\n{proc.stderr.strip()}",
                          hint="this is a fuzzydsl bug; please report it")
        os.replace(lib, out)  # atomic: a concurrent build of the same key is harmless
    return out


def library_source(headers: Sequence[tuple[str, str]]) -> str:
    """One translation unit defining every header's functions with external linkage."""
    parts = []
    for prefix, text in headers:
        api = f"{Names(prefix).upper}_API"
        parts.append(f"#define {api}\n{text}\n#undef {api}\n")
    return "\n".join(parts)


class CEvaluator:
    """A system compiled to native code through its generated C header.

    ``real``: ``double`` or ``float`` (inputs are rounded to it, outputs returned as float64).
    """

    def __init__(self, system: ir.System, real: str = "double", prefix: str | None = None,
                 cc: str | None = None, flags: Sequence[str] = DEFAULT_FLAGS,
                 tables: str = "auto", _library: Any = None, rule_tables: str = "auto") -> None:
        self.system = system
        self.input_names: tuple[str, ...] = system.input_names
        self.output_names: tuple[str, ...] = system.output_names
        self.real = real
        self.prefix = c_prefix(system.name, prefix, system.span)
        self.header = render_header(system, real=real, prefix=self.prefix, tables=tables,
                                    rule_tables=rule_tables)
        self.stateful = f"{self.prefix}_state" in self.header
        if _library is None:
            path = build_shared(library_source([(self.prefix, self.header)]), cc, flags)
            _library = ctypes.CDLL(str(path))
        self._lib = _library
        self._ctype = ctypes.c_double if real == "double" else ctypes.c_float
        self._dtype = np.float64 if real == "double" else np.float32
        p = ctypes.POINTER(self._ctype)
        names = Names(self.prefix)
        self._batch = getattr(_library, names.eval_batch)
        if self.stateful:
            self._batch.argtypes = [p, p, p, ctypes.c_size_t]
        else:
            self._batch.argtypes = [p, p, ctypes.c_size_t]
        self._batch.restype = None

    def initial_state(self) -> tuple[float, ...]:
        """The state before the first step: no previous output values (NaN per output)."""
        return (np.nan,) * len(self.output_names)

    def evaluate(self, X: Any, state: tuple[float, ...] | None = None) -> np.ndarray:
        """Evaluate rows ``X`` (``(N, n_inputs)`` or one row) in sequence from ``state``
        (default: :meth:`initial_state`); returns ``(N, n_outputs)`` float64."""
        return self._run(X, state)[0]

    def step(self, row: Any, state: tuple[float, ...] | None = None
             ) -> tuple[np.ndarray, tuple[float, ...]]:
        """One evaluation: ``(outputs (n_outputs,), new_state)`` for one input row."""
        row = np.asarray(row, dtype=float).reshape(1, -1)
        out, new = self._run(row, state)
        return out[0], new

    def __call__(self, X: Any) -> np.ndarray:
        return self.evaluate(X)

    def _run(self, X: Any, state: tuple[float, ...] | None
             ) -> tuple[np.ndarray, tuple[float, ...]]:
        X = np.asarray(X, dtype=float)
        if X.ndim == 1:
            X = X.reshape(1, -1)
        n_in, n_out = len(self.input_names), len(self.output_names)
        if X.ndim != 2 or X.shape[1] != n_in:
            raise FzError(f"expected inputs of shape (N, {n_in}) for "
                          f"{', '.join(self.input_names)}; got {X.shape}")
        xin = np.ascontiguousarray(X, dtype=self._dtype)
        out = np.empty((X.shape[0], n_out), dtype=self._dtype)
        p = ctypes.POINTER(self._ctype)
        if self.stateful:
            prev = self.initial_state() if state is None else state
            if len(prev) != n_out:
                raise FzError(f"expected a state of {n_out} previous output values")
            st = np.array(prev, dtype=self._dtype)
            self._batch(st.ctypes.data_as(p), xin.ctypes.data_as(p), out.ctypes.data_as(p),
                        X.shape[0])
        else:
            self._batch(xin.ctypes.data_as(p), out.ctypes.data_as(p), X.shape[0])
        result = out.astype(np.float64, copy=False)
        new = tuple(float(v) for v in result[-1]) if len(result) else (
            self.initial_state() if state is None else state)
        return result, new

    def __repr__(self) -> str:
        return f"CEvaluator({self.system.name!r}, real={self.real!r})"


def compile_many(systems: Sequence[ir.System], real: str = "double", cc: str | None = None,
                 flags: Sequence[str] = DEFAULT_FLAGS, tables: str = "auto"
                 ) -> list[CEvaluator]:
    """Compile several systems into one shared library (one compiler run); prefixes are
    ``fzN_`` + the system's own, so equal system names do not collide."""
    prefixes = [f"fz{k}_{c_prefix(s.name, None, s.span)}"[:40] for k, s in enumerate(systems)]
    pairs = list(zip(prefixes, systems, strict=True))
    headers = [(p, render_header(s, real=real, prefix=p, tables=tables)) for p, s in pairs]
    path = build_shared(library_source(headers), cc, flags)
    lib = ctypes.CDLL(str(path))
    return [CEvaluator(s, real=real, prefix=p, cc=cc, flags=flags, tables=tables, _library=lib)
            for p, s in pairs]
