r"""Sampled integral outputs, compiled: the semantics' own norms under numba.

For each row, an integral output samples :math:`y_i = S_k I_k(d_{rk}, M_{t_k i})` on its grid
and defuzzifies it, row by row. In NumPy every norm is a few passes over ``(rows, res)``
temporaries, so memory traffic, not arithmetic, is the cost (and pyfuzzylite pays the same).
For one row, those passes are some twenty NumPy calls. Here one compiled loop keeps a row's
set (``res`` floats) in L1: per slot, the implication over the grid, then the aggregation, then
the defuzzifier, in one pass.

No norm is written again: the kernels below are the ``.raw`` functions of
:mod:`fuzzydsl.semantics.norms` themselves, compiled by numba for scalars (``error_model
numpy``: IEEE results, 0/0 is NaN), so every sampled value is the one NumPy computes, bit for bit
(tests check each norm on a lattice with NaN and infinities). Norms whose source selects with
``np.where`` (drastic, Hamacher, nilpotent) do not compile to scalars and stay on the NumPy path.
The centroid and the maxima defuzzifiers sum in eight interleaved partial sums (as NumPy's
pairwise sum does for short rows): the same maxima, sums equal to rounding (1e-15 relative).
Other defuzzifiers get the sampled sets and run as the semantics define them.

One kernel serves every output: the aggregation, the implication of each slot and the
defuzzifier are codes, each (aggregation, implication) pair its own loop. numba is imported, and
the kernel loaded, at the first evaluation that needs it. The kernel is written as a small
module to a cache folder and compiled with numba's disk cache: some ten seconds once on a
machine, about half a second in each later process (plus numba's import). The module's name
hashes its source with this file, ``norms.py`` (numba does not track the functions it compiles
in) and the numba and NumPy versions, so a change in any of them compiles afresh.
``FUZZYDSL_JIT=0`` leaves every output to NumPy.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

from fuzzydsl.semantics import norms

Array = np.ndarray

#: implications and aggregations the kernel compiles
TNORMS = ("minimum", "algebraic_product", "bounded_difference", "einstein_product")
SNORMS = ("maximum", "algebraic_sum", "bounded_sum", "einstein_sum", "normalized_sum",
               "unbounded_sum")
#: defuzzifiers computed inside the kernel; any other: the kernel returns the sampled sets
DEFUZZIFIERS = ("centroid", "mean_of_maximum", "smallest_of_maximum", "largest_of_maximum")
#: rows per kernel call when the sets are returned (bounds the (rows, res) buffer)
SET_ROWS = 256

_kernel: list[Any] = []  # the compiled kernel, once loaded


def supports(implications: list[str], aggregation: str | None) -> bool:
    """Whether the kernel compiles these norms."""
    return aggregation in SNORMS and all(i in TNORMS for i in implications)


def available() -> bool:
    """Whether the kernel is to be used: not with ``FUZZYDSL_JIT=0`` in the environment, and
    numba importable (it is a dependency; this guards a broken install)."""
    if os.environ.get("FUZZYDSL_JIT", "1") == "0":
        return False
    try:
        import numba  # noqa: F401
    except ImportError:  # pragma: no cover - numba is a dependency
        return False
    return True


def kernel() -> Any:
    """The compiled kernel (every norm and defuzzifier above, chosen by codes at run time),
    loaded once per process: from numba's disk cache where a cache folder is writable
    (:func:`_module_file`), else compiled in memory."""
    if not _kernel:
        source = _module_source()
        path = _module_file(source)
        if path is None:
            scope: dict[str, Any] = {}
            exec(compile(source.replace("cache=True", "cache=False"),  # noqa: S102
                         "<fuzzydsl.backends.numpy.jit kernel>", "exec"), scope)
            _kernel.append(scope["kernel"])
        else:
            spec = importlib.util.spec_from_file_location(path.stem, path)
            module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
            # registered before it runs: numba's cache finds a kernel's globals by module name
            sys.modules[path.stem] = module
            spec.loader.exec_module(module)  # type: ignore[union-attr]
            _kernel.append(module.kernel)
    return _kernel[0]


def _module_source() -> str:
    """A module defining ``kernel``: the semantics' norms compiled as scalars, and per
    (aggregation, implication) pair one fused loop over a slot's stretch of the grid (slices,
    not a range with a variable start: LLVM vectorises only the former), then the
    defuzzifier. The pair and the defuzzifier are codes (positions in :data:`SNORMS`,
    :data:`TNORMS`, :data:`DEFUZZIFIERS`; ``len(DEFUZZIFIERS)``: return the sets)."""
    head = [
        "import numba",
        "import numpy as np",
        "from fuzzydsl.backends.numpy.jit import _psum8",
        "from fuzzydsl.semantics import norms",
        "_scalar = numba.njit(inline='always', error_model='numpy')",
        "psum8 = _scalar(_psum8)",
    ]
    head += [f"S{j} = _scalar(norms.SNORMS[{n!r}].raw)" for j, n in enumerate(SNORMS)]
    head += [f"T{c} = _scalar(norms.TNORMS[{n!r}].raw)" for c, n in enumerate(TNORMS)]
    cases = []
    for j in range(len(SNORMS)):
        cases.append(f"            {'if' if j == 0 else 'elif'} agg == {j}:")
        for c in range(len(TNORMS)):
            cases.append(f"                {'if' if c == 0 else 'elif'} c == {c}:\n"
                         f"                    for i in range(b - a):\n"
                         f"                        ys[i] = S{j}(ys[i], T{c}(d, ms[i]))")
    body = _KERNEL.replace("{cases}", "\n".join(cases))
    return "\n".join(head) + "\n\n\n@numba.njit(error_model='numpy', cache=True)" + body


def _module_file(source: str) -> Path | None:
    """The kernel module written once to a cache folder (``$FUZZYDSL_CACHE``, else
    ``$XDG_CACHE_HOME/fuzzydsl``, else ``~/.cache/fuzzydsl``; the system's temporary folder
    where that is not writable), so that numba caches its machine code next to it; None where
    neither is writable. The name is a hash of the source, of this file and of ``norms.py``
    (whose functions numba compiles into the kernel but does not track) and of the numba and
    NumPy versions: any change gives a new module."""
    import tempfile

    import numba

    h = hashlib.sha256(source.encode())
    for f in (Path(__file__), Path(norms.__file__)):
        h.update(f.read_bytes())
    h.update(f"{numba.__version__} {np.__version__}".encode())
    name = f"fuzzydsl_kernel_{h.hexdigest()[:24]}.py"
    home = os.environ.get("FUZZYDSL_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"),
        "fuzzydsl")
    user = getattr(os, "getuid", lambda: "user")()
    for base in (home, os.path.join(tempfile.gettempdir(), f"fuzzydsl-{user}")):
        path = Path(base) / "jit" / name
        try:
            if not path.exists():
                path.parent.mkdir(parents=True, exist_ok=True)
                tmp = path.with_suffix(f".{os.getpid()}.tmp")
                tmp.write_text(source)
                os.replace(tmp, path)  # atomic: concurrent processes write the same text
            if os.access(path.parent, os.W_OK):  # numba writes its cache beside the module
                return path
        except OSError:
            continue
    return None


def _psum8(a: Array, n: int) -> float:
    """Eight interleaved partial sums of ``a[:n]``, joined pairwise (compiled by numba)."""
    r0 = r1 = r2 = r3 = r4 = r5 = r6 = r7 = 0.0
    m = n - n % 8
    for i in range(0, m, 8):
        r0 += a[i]
        r1 += a[i + 1]
        r2 += a[i + 2]
        r3 += a[i + 3]
        r4 += a[i + 4]
        r5 += a[i + 5]
        r6 += a[i + 6]
        r7 += a[i + 7]
    s = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    for i in range(m, n):
        s += a[i]
    return s


# the kernel's source; {cases}: the loops of every (aggregation, implication) pair. Per row:
# the set from 0, slot by slot in trigger order, then the defuzzifier: the centroid
# sum x y / sum y (0/0 and NaN give NaN); the maxima, the points where y is its positive
# maximum (NaN anywhere, or no positive value, gives NaN); or the sets themselves
_KERNEL = """
def kernel(D, mask, use_mask, skip0, order, slot_term, slot_impl, lo, hi, M, x, agg, dz,
           out, Y):
    n = D.shape[0]
    R = M.shape[1]
    y = np.empty(R)
    w = np.empty(R)
    for r in range(n):
        for i in range(R):
            y[i] = 0.0
        for j in range(order.size):
            k = order[j]
            if use_mask and not mask[r, k]:
                continue
            d = D[r, k]
            if skip0 and d == 0.0:
                continue
            a = lo[k]
            b = hi[k]
            c = slot_impl[k]
            ys = y[a:b]
            ms = M[slot_term[k], a:b]
{cases}
        if dz == 0:
            for i in range(R):
                w[i] = x[i] * y[i]
            out[r] = psum8(w, R) / psum8(y, R)
        elif dz == 4:
            for i in range(R):
                Y[r, i] = y[i]
        else:
            top = -np.inf
            bad = False
            for i in range(R):
                if y[i] != y[i]:
                    bad = True
                elif y[i] > top:
                    top = y[i]
            if bad or not top > 0.0:
                out[r] = np.nan
            elif dz == 1:
                count = 0
                for i in range(R):
                    if y[i] == top:
                        w[i] = x[i]
                        count += 1
                    else:
                        w[i] = 0.0
                out[r] = psum8(w, R) / count
            elif dz == 2:
                best = np.inf
                for i in range(R):
                    if y[i] == top and x[i] < best:
                        best = x[i]
                out[r] = best
            else:
                best = -np.inf
                for i in range(R):
                    if y[i] == top and x[i] > best:
                        best = x[i]
                out[r] = best
"""


class SampledIntegral:
    """One output's compiled plan: slots (term, implication), support ranges, aggregation,
    defuzzifier. ``__call__(D, mask, order)`` gives ``(N,)`` values, or for a defuzzifier not
    in :data:`DEFUZZIFIERS` applies ``defuzzify(x, y)`` to the sampled sets in slices."""

    def __init__(self, M: Array, x: Array, slot_terms: list[int], implications: list[str],
                 aggregation: str, defuzzifier: str, defuzzify: Any,
                 support: list[tuple[int, int]] | None = None,
                 skip_zero: bool = False) -> None:
        self.M = np.ascontiguousarray(M, dtype=float)
        self.x = np.ascontiguousarray(x, dtype=float)
        self.slot_term = np.asarray(slot_terms, dtype=np.intp)
        self.slot_impl = np.asarray([TNORMS.index(i) for i in implications], dtype=np.intp)
        self.agg = SNORMS.index(aggregation)
        R = self.M.shape[1]
        K = len(slot_terms)
        # per slot, the grid stretch where it can change the set (all of it unless the caller
        # knows its implied value is absorbed elsewhere)
        sup = support if support is not None else [(0, R)] * K
        self.lo = np.asarray([a for a, _ in sup], dtype=np.intp)
        self.hi = np.asarray([b for _, b in sup], dtype=np.intp)
        self.dz = DEFUZZIFIERS.index(defuzzifier) if defuzzifier in DEFUZZIFIERS \
            else len(DEFUZZIFIERS)
        self.defuzzify = defuzzify
        self.skip_zero = skip_zero  # a slot of degree 0 changes nothing (the caller checked)
        self.identity = np.arange(K, dtype=np.intp)
        self._no_mask = np.zeros((0, 0), dtype=bool)
        self._no_sets = np.empty((0, 0))

    def __call__(self, D: Array, mask: Array | None, order: Array | None) -> Array:
        f = _kernel[0] if _kernel else kernel()
        n = D.shape[0]
        if D.dtype != np.float64 or not D.flags.c_contiguous:
            D = np.ascontiguousarray(D, dtype=float)
        m = self._no_mask if mask is None else np.ascontiguousarray(mask, dtype=bool)
        o = self.identity if order is None else np.asarray(order, dtype=np.intp)
        out = np.empty(n)
        if self.dz < len(DEFUZZIFIERS):
            f(D, m, mask is not None, self.skip_zero, o, self.slot_term, self.slot_impl,
              self.lo, self.hi, self.M, self.x, self.agg, self.dz, out, self._no_sets)
            return out
        Y = np.empty((min(n, SET_ROWS), self.M.shape[1]))
        for a in range(0, n, SET_ROWS):
            b = min(n, a + SET_ROWS)
            f(D[a:b], m if mask is None else m[a:b], mask is not None, self.skip_zero, o,
              self.slot_term, self.slot_impl, self.lo, self.hi, self.M, self.x, self.agg,
              self.dz, out[a:b], Y[:b - a])
            out[a:b] = self.defuzzify(self.x, Y[:b - a])
        return out
