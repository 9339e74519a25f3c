"""Reference data for the NumPy backend's tests: FuzzyLite datasets and pyfuzzylite runs."""

from __future__ import annotations

import warnings
import zlib
from pathlib import Path

import fuzzylite as fl
import numpy as np

PACKAGE_EXAMPLES = Path(fl.__file__).resolve().parent / "examples"
SHARED = Path(__file__).resolve().parents[3] / ".." / "shared" / "conformance" / "fuzzylite"
FLD_ATOL = 1e-6  # .fld values are printed with 9 decimals
AGREE_ATOL = 1e-12  # reference interpreter vs NumPy backend


def stable_seed(path: Path) -> int:
    """A seed per example that does not depend on where the checkout lies."""
    return zlib.crc32(path.name.encode())


def package_files() -> list[Path]:
    """Every ``.fll`` shipped with pyfuzzylite that has a ``.fld`` beside it."""
    return [p for p in sorted(PACKAGE_EXAMPLES.glob("**/*.fll")) if p.with_suffix(".fld").exists()]


def shared_files() -> list[Path]:
    """Every ``.fll`` in the shared conformance folder that has a ``.fld`` (none if absent)."""
    if not SHARED.is_dir():
        return []
    return [p for p in sorted(SHARED.glob("**/*.fll")) if p.with_suffix(".fld").exists()]


def read_fld(path: Path) -> tuple[list[str], np.ndarray]:
    """Header names and the ``(rows, columns)`` values of a FuzzyLite dataset."""
    lines = [ln for ln in path.read_text(encoding="utf-8").splitlines() if ln.strip()]
    header = lines[0].split()
    return header, np.array([[float(v) for v in ln.split()] for ln in lines[1:]], dtype=float)


def deviation(ours: np.ndarray, expected: np.ndarray) -> np.ndarray:
    """Element-wise |ours - expected|: 0 where both are NaN or the same infinity, inf where
    only one is NaN."""
    ours, expected = np.broadcast_arrays(np.asarray(ours, float), np.asarray(expected, float))
    same = (np.isnan(ours) & np.isnan(expected)) | (np.isinf(ours) & (ours == expected))
    with np.errstate(invalid="ignore"):
        d = np.where(same, 0.0, np.abs(ours - expected))
    return np.where(np.isnan(d), np.inf, d)


def pyfuzzylite_rows(path: Path, X: np.ndarray) -> np.ndarray:
    """pyfuzzylite 8 on rows ``X`` (one vectorised ``process``, rows in sequence)."""
    engine = fl.FllImporter().from_file(path)
    engine.restart()
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        engine.input_values = np.atleast_2d(X)
        engine.process()
        out = engine.output_values
    return np.asarray(out, dtype=float).reshape(len(X), -1)


def legacy_mean_of_maximum(x: np.ndarray, y: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    """fuzzylite 6's MeanOfMaximum (what produced ``mamdani/Laundry.fld``): the middle of the
    *first* plateau at the maximum, scanning the grid left to right with fuzzylite 6's
    comparisons to within ``eps``; NaN when nothing fired."""
    out = np.empty(y.shape[0])
    for r, row in enumerate(y):
        if not (row > 0).any():
            out[r] = np.nan
            continue
        ymax, lo, hi, same = -1.0, x[0], x[-1], False
        for xi, yi in zip(x, row, strict=True):
            eq = yi == ymax or abs(yi - ymax) < eps
            if yi > ymax and not eq:
                ymax, lo, hi, same = yi, xi, xi, True
            elif eq and same:
                hi = xi
            elif yi < ymax and not eq:
                same = False
        out[r] = (lo + hi) / 2.0
    return out
