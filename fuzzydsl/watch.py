"""The edit–recompile loop behind ``fuzzydsl watch``: rebuild a rule file on every save and
say only what changed.

One :class:`Watcher` follows one or more files by polling their modification time (no extra
dependency, works on every file system). A rebuild (:meth:`Watcher.rebuild`) is check ->
warnings -> lint -> C header -> outputs on a fixed probe set, then (with ``test``) the declared
properties on a small example budget. What is printed is the difference to the previous
build of the same file: an error appearing or going away, new and fixed warnings and lint
findings (compared without their line numbers, so moving a rule does not re-report it),
properties that started or stopped failing, and the probe points whose outputs moved.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir

#: Probe points per input when the full grid is small enough, else a fixed random sample.
PROBE_LEVELS = 5
PROBE_MAX = 243
#: Outputs differing by more than this (relative to the output's range) are reported.
PROBE_RTOL = 1e-9
#: Examples per property while watching (``--full`` uses the ``test`` default).
QUICK_EXAMPLES = 50


def probe_points(system: ir.System, seed: int = 0) -> np.ndarray:
    """A fixed set of input points: the ``PROBE_LEVELS``-level grid over every input's range
    when it has at most ``PROBE_MAX`` points, else ``PROBE_MAX`` seeded random points."""
    from fuzzydsl.verify.firing import finite_range

    ranges = [finite_range(v) for v in system.inputs]
    if not ranges:
        return np.zeros((1, 0))
    if PROBE_LEVELS ** len(ranges) <= PROBE_MAX:
        axes = [np.linspace(lo, hi, PROBE_LEVELS) for lo, hi in ranges]
        grid = np.meshgrid(*axes, indexing="ij")
        return np.stack([g.ravel() for g in grid], axis=1)
    rng = np.random.default_rng(seed)
    lo = np.array([r[0] for r in ranges])
    hi = np.array([r[1] for r in ranges])
    return lo + (hi - lo) * rng.random((PROBE_MAX, len(ranges)))


def _key(text: str) -> str:
    """A diagnostic without its ``FILE:LINE:COL:`` place (so moved lines compare equal)."""
    first = text.splitlines()[0] if text else text
    parts = first.split(": ", 1)
    return parts[1] if len(parts) == 2 and parts[0].count(":") >= 2 else first


@dataclass
class Build:
    """What one rebuild of a file found."""

    error: str | None = None
    warnings: dict[str, str] = field(default_factory=dict)  # key -> rendered
    findings: dict[str, str] = field(default_factory=dict)
    failing: dict[str, str] = field(default_factory=dict)  # property -> rendered failure
    properties: int = 0
    inputs: tuple[str, ...] = ()
    outputs: tuple[str, ...] = ()
    probe: np.ndarray | None = None
    probe_y: np.ndarray | None = None
    header: str | None = None
    times: dict[str, float] = field(default_factory=dict)


def _diff(kind: str, old: dict[str, str], new: dict[str, str]) -> list[str]:
    lines = [f"  new {kind}: {new[k]}" for k in new if k not in old]
    lines += [f"  fixed {kind}: {old[k].splitlines()[0]}" for k in old if k not in new]
    return lines


def _fmt(v: float) -> str:
    return f"{v:.6g}" if math.isfinite(v) else str(v)


def probe_changes(old: Build, new: Build, limit: int = 5) -> list[str]:
    """Lines describing the probe points whose outputs moved from ``old`` to ``new``."""
    if new.probe_y is None or old.probe_y is None:
        return []
    if (old.inputs, old.outputs) != (new.inputs, new.outputs) or old.probe is None or (
            new.probe is None or old.probe.shape != new.probe.shape
            or not np.array_equal(old.probe, new.probe)):
        return ["  probe set changed with the variables: outputs not compared"]
    a, b = old.probe_y, new.probe_y
    scale = np.nanmax(np.abs(np.concatenate([a.ravel(), b.ravel(), [1.0]])))
    moved = ~((np.isnan(a) & np.isnan(b)) | (np.abs(a - b) <= PROBE_RTOL * scale))
    if not moved.any():
        return []
    rows = np.flatnonzero(moved.any(axis=1))
    out = [f"  outputs changed at {len(rows)} of {len(a)} probe points:"]
    for r in rows[:limit]:
        point = ", ".join(f"{n}={_fmt(x)}" for n, x in zip(new.inputs, new.probe[r], strict=True))
        change = ", ".join(f"{n} {_fmt(a[r, k])} -> {_fmt(b[r, k])}"
                           for k, n in enumerate(new.outputs) if moved[r, k])
        out.append(f"    at {point}: {change}")
    if len(rows) > limit:
        out.append(f"    ... and {len(rows) - limit} more")
    return out


class Watcher:
    """Rebuilds files when they change and prints what changed (see the module docstring)."""

    def __init__(
        self,
        paths: Sequence[str],
        c_out: str | None = None,
        test: bool = False,
        plot: str | None = None,
        max_examples: int = QUICK_EXAMPLES,
        out: TextIO | None = None,
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        self.paths = [str(p) for p in paths]
        self.c_out = c_out
        self.test = test
        self.plot = plot
        self.max_examples = max_examples
        self.out = out or sys.stdout
        self.clock = clock
        self.mtimes: dict[str, float | None] = {}
        self.builds: dict[str, Build] = {}
        self.lint_cache: dict = {}  # incompleteness searches by what they depend on

    # ------------------------------------------------------------ paths
    def header_path(self, path: str) -> Path | None:
        if self.c_out is None:
            return None
        target = Path(self.c_out)
        if len(self.paths) > 1 or target.is_dir():
            return target / (Path(path).stem + ".h")
        return target

    def plot_path(self, path: str) -> Path | None:
        if self.plot is None:
            return None
        if self.plot and len(self.paths) == 1:
            return Path(self.plot)
        return Path(path).with_suffix(".png")

    def _mtime(self, path: str) -> float | None:
        try:
            return Path(path).stat().st_mtime_ns / 1e9
        except OSError:
            return None

    def changed(self) -> list[str]:
        """Files whose modification time moved since the last look (all of them at first)."""
        out = []
        for p in self.paths:
            m = self._mtime(p)
            if p not in self.mtimes or m != self.mtimes[p]:
                self.mtimes[p] = m
                out.append(p)
        return out

    # ------------------------------------------------------------ one rebuild
    def rebuild(self, path: str) -> Build:
        """Check, lint, write C, probe (and test) one file; print what changed; return it."""
        t0 = self.clock()
        old = self.builds.get(path)
        new = Build()
        system = self._check(path, new)
        lines: list[str] = []
        if system is not None:
            self._lint(system, new)
            self._header(path, system, new)
            self._probe(system, new)
            if self.plot is not None:
                self._plot(path, system, new)
        new.times["fast"] = self.clock() - t0
        lines += self._report(old, new)
        stamp = time.strftime("%H:%M:%S")
        if new.error is not None:
            status = "error"
        else:
            status = "ok"
        self._print(f"[{stamp}] {path}: {status} (check+lint+C {new.times['fast']:.2f} s)", lines)
        if system is not None and self.test:
            t1 = self.clock()
            self._properties(system, new)
            new.times["properties"] = self.clock() - t1
            plines = _diff("property failure", old.failing if old else {}, new.failing)
            self._print(f"[{time.strftime('%H:%M:%S')}] {path}: {new.properties} properties, "
                        f"{len(new.failing)} failing ({self.max_examples} examples each, "
                        f"{new.times['properties']:.2f} s)", plines)
        elif old is not None:
            new.failing, new.properties = old.failing, old.properties
        self.builds[path] = new
        return new

    def _print(self, head: str, lines: list[str]) -> None:
        self.out.write(head + "\n")
        for ln in lines:
            self.out.write(ln + "\n")
        self.out.flush()

    def _check(self, path: str, new: Build) -> ir.System | None:
        from fuzzydsl.cli.check import diagnose

        err, found, system = diagnose(path)
        if err is not None:
            new.error = err.render()
            return None
        new.warnings = {_key(w.render()): w.render().splitlines()[0] for w in found}
        return system

    def _lint(self, system: ir.System, new: Build) -> None:
        from fuzzydsl.verify.lint import lint

        try:
            if len(self.lint_cache) > 4096:
                self.lint_cache.clear()
            report = lint(system, cache=self.lint_cache)
        except FzError as err:
            new.findings = {_key(err.render()): err.render()}
            return
        new.findings = {_key(f.render()): f.render() for f in report.active}

    def _header(self, path: str, system: ir.System, new: Build) -> None:
        target = self.header_path(path)
        if target is None:
            return
        from fuzzydsl.backends.c import render_header

        text = render_header(system)
        new.header = str(target)
        if not target.exists() or target.read_text() != text:
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(text)

    def _probe(self, system: ir.System, new: Build) -> None:
        from fuzzydsl.verify.properties import evaluator

        new.inputs, new.outputs = system.input_names, system.output_names
        new.probe = probe_points(system)
        try:
            with np.errstate(all="ignore"):
                new.probe_y = np.asarray(evaluator(system, "numpy")(new.probe), float)
        except FzError as err:
            new.error = err.render()

    def _plot(self, path: str, system: ir.System, new: Build) -> None:
        target = self.plot_path(path)
        if target is None:
            return
        from fuzzydsl.plot import save_figure, terms_figure

        save_figure(terms_figure(system), target)

    def _properties(self, system: ir.System, new: Build) -> None:
        from fuzzydsl.verify.properties import check_properties, describe

        try:
            results = check_properties(system, max_examples=self.max_examples)
        except FzError as err:
            new.failing = {"error": err.render()}
            return
        new.properties = len(results)
        new.failing = {describe(r.prop): r.render() for r in results if not r.ok}

    def _report(self, old: Build | None, new: Build) -> list[str]:
        lines: list[str] = []
        if new.error is not None:
            if old is None or old.error != new.error:
                lines += ["  " + ln for ln in new.error.splitlines()]
            return lines
        if old is not None and old.error is not None:
            lines.append("  fixed: the file checks again")
        prev = old if old is not None and old.error is None else None
        lines += _diff("warning", prev.warnings if prev else {}, new.warnings)
        lines += _diff("finding", prev.findings if prev else {}, new.findings)
        if new.header is not None and (prev is None or prev.header != new.header):
            lines.append(f"  C header: {new.header}")
        if prev is not None:
            lines += probe_changes(prev, new)
        return lines

    # ------------------------------------------------------------ the loop
    def poll(self) -> list[Build]:
        """Rebuild every file that changed since the last poll."""
        return [self.rebuild(p) for p in self.changed()]

    def run(self, interval: float = 0.2, iterations: int | None = None,
            sleep: Callable[[float], Any] = time.sleep) -> None:
        """Poll every ``interval`` seconds (``iterations`` times, or until interrupted)."""
        n = 0
        while iterations is None or n < iterations:
            self.poll()
            n += 1
            if iterations is None or n < iterations:
                sleep(interval)
