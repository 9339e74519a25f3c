"""Run GNU Octave's fuzzy-logic-toolkit ``evalfis`` on many ``.fis`` systems in one process.

Used as a live oracle by the tests (and available to users comparing a system with Octave):
:func:`evalfis_batch` writes every system and its input rows to a temporary directory, runs
one ``octave`` process that reads each with ``readfis`` and evaluates it with ``evalfis``,
and returns each result (or the error Octave gave for it). Starting Octave costs ~0.3 s, so
callers batch as many systems as they can into one call.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np

__all__ = ["octave_missing", "evalfis_batch", "OctaveResult"]

_SCRIPT = r"""
pkg load fuzzy-logic-toolkit;
n = %d;
for i = 1:n
  base = sprintf('case%%d', i);
  try
    fis = readfis([base '.fis']);
    x = dlmread([base '.in']);
    f = fopen([base '.out'], 'w');
    for r = 1:rows(x)
      try
        y = evalfis(x(r, :), fis);
        fprintf(f, [repmat('%%.17g ', 1, columns(y)) '\n'], y);
      catch rowerr
        fprintf(f, 'error %%s\n', strrep(rowerr.message, "\n", " "));
      end_try_catch
    endfor
    fclose(f);
  catch err
    f = fopen([base '.err'], 'w');
    fprintf(f, '%%s', err.message);
    fclose(f);
  end_try_catch
endfor
"""


class OctaveResult:
    """One system's result: ``values`` (rows x outputs; NaN rows where evalfis failed, with
    its message in ``row_errors[row]``) or ``error`` (Octave could not read the system)."""

    def __init__(self, values: np.ndarray | None, error: str | None,
                 row_errors: dict[int, str] | None = None) -> None:
        self.values = values
        self.error = error
        self.row_errors = row_errors or {}

    def __repr__(self) -> str:
        return (f"OctaveResult(values={self.values!r}, error={self.error!r}, "
                f"row_errors={self.row_errors!r})")


def octave_missing() -> str | None:
    """Why Octave's toolkit cannot be run here, or None when it can."""
    if shutil.which("octave") is None:
        return "octave is not installed (apt-get install octave octave-fuzzy-logic-toolkit)"
    try:
        done = subprocess.run(
            ["octave", "--no-gui", "--quiet", "--norc", "--eval",
             "pkg load fuzzy-logic-toolkit; disp(exist('evalfis'))"],
            capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as err:
        return f"octave does not run: {err}"
    if done.stdout.strip() not in ("2", "3"):
        return ("octave's fuzzy-logic-toolkit is not installed "
                "(apt-get install octave-fuzzy-logic-toolkit)")
    return None


def evalfis_batch(cases: Sequence[tuple[str, np.ndarray]], timeout: float = 600.0
                  ) -> list[OctaveResult]:
    """Octave's ``evalfis(X, readfis(fis))`` for each ``(fis_text, X)``, in one process."""
    with tempfile.TemporaryDirectory(prefix="fuzzydsl-octave-") as tmp:
        d = Path(tmp)
        for i, (text, X) in enumerate(cases, start=1):
            (d / f"case{i}.fis").write_text(text, encoding="utf-8")
            np.savetxt(d / f"case{i}.in", np.atleast_2d(np.asarray(X, float)), fmt="%.17g")
        (d / "run.m").write_text(_SCRIPT % len(cases), encoding="utf-8")
        subprocess.run(["octave", "--no-gui", "--quiet", "--norc", "run.m"], cwd=d,
                       capture_output=True, text=True, timeout=timeout)
        results = []
        for i in range(1, len(cases) + 1):
            out, err = d / f"case{i}.out", d / f"case{i}.err"
            if out.exists():
                rows, errors = [], {}
                for k, line in enumerate(x for x in out.read_text().splitlines() if x.strip()):
                    if line.startswith("error "):
                        errors[k] = line[6:].strip()
                        rows.append(None)
                    else:
                        rows.append([float(w) for w in line.split()])
                width = max((len(r) for r in rows if r is not None), default=0)
                values = np.asarray([r if r is not None else [np.nan] * width for r in rows],
                                    float).reshape(len(rows), width)
                results.append(OctaveResult(values, None, errors))
            elif err.exists():
                results.append(OctaveResult(None, err.read_text().strip()))
            else:
                results.append(OctaveResult(None, "octave stopped before this case"))
        return results
