"""``fuzzydsl watch`` driven one poll at a time, and ``fuzzydsl build`` (issue 16)."""

from __future__ import annotations

import io
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.backends.c import render_header
from fuzzydsl.cli.main import main
from fuzzydsl.lang.parser import parse
from fuzzydsl.watch import Watcher, probe_points

ROOT = Path(__file__).resolve().parents[2]
PD = ROOT / "rules" / "examples" / "pd_table.fz"


def save(path: Path, text: str) -> None:
    """Write and move the mtime forward (file systems with coarse timestamps)."""
    path.write_text(text)
    st = path.stat()
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 10_000_000))


@pytest.fixture
def pd(tmp_path: Path) -> Path:
    f = tmp_path / "pd.fz"
    shutil.copy(PD, f)
    return f


def test_first_build_then_nothing_until_a_save(pd: Path, tmp_path: Path) -> None:
    out = io.StringIO()
    w = Watcher([str(pd)], c_out=str(tmp_path / "pd.h"), out=out)
    [build] = w.poll()
    assert build.error is None
    assert (tmp_path / "pd.h").read_text() == render_header(parse(PD.read_text()))
    assert "ok (check+lint+C" in out.getvalue()
    assert w.poll() == []  # unchanged file: no rebuild, nothing printed


def test_a_save_reports_only_what_changed(pd: Path) -> None:
    out = io.StringIO()
    w = Watcher([str(pd)], out=out)
    w.poll()
    text = pd.read_text()
    # a new output term no rule reaches, and one rule's conclusion changed
    save(pd, text.replace("    term PB = triangle(0.5, 1, 1.5)\n",
                          "    term PB = triangle(0.5, 1, 1.5)\n    term XX = triangle(0, 1, 2)\n")
         .replace("      P     | P      => PB", "      P     | P      => PS"))
    out.truncate(0)
    out.seek(0)
    [build] = w.poll()
    report = out.getvalue()
    assert "new finding: " in report and "no rule concludes force is XX" in report
    assert "outputs changed at" in report and "force" in report
    # the same save again with a comment added above: lines move, nothing is re-reported
    out.truncate(0)
    out.seek(0)
    save(pd, "# moved\n" + pd.read_text())
    w.poll()
    assert "new finding" not in out.getvalue() and "outputs changed" not in out.getvalue()
    assert "fixed finding" not in out.getvalue()


def test_an_error_is_shown_once_and_its_fix_reported(pd: Path) -> None:
    out = io.StringIO()
    w = Watcher([str(pd)], out=out)
    w.poll()
    good = pd.read_text()
    save(pd, good.replace("      N     | N      => NB", "      N     | N      => NB with 2"))
    [b] = w.poll()
    assert b.error is not None and "table row weight must be in [0, 1]" in out.getvalue()
    out.truncate(0)
    out.seek(0)
    save(pd, good)
    w.poll()
    assert "fixed: the file checks again" in out.getvalue()


def test_watch_test_runs_properties_and_reports_a_new_failure(pd: Path) -> None:
    out = io.StringIO()
    w = Watcher([str(pd)], test=True, max_examples=20, out=out)
    [b] = w.poll()
    assert b.properties >= 1 and b.failing == {}
    # break the odd symmetry: N,N no longer mirrors P,P
    save(pd, pd.read_text().replace("      N     | N      => NB", "      N     | N      => Z"))
    out.truncate(0)
    out.seek(0)
    [b] = w.poll()
    assert b.failing and "new property failure: " in out.getvalue()


def test_probe_points_are_fixed_and_cover_the_box() -> None:
    system = parse(PD.read_text())
    a, b = probe_points(system), probe_points(system)
    assert np.array_equal(a, b) and a.shape == (25, 2)
    assert a.min(axis=0).tolist() == [-1, -1] and a.max(axis=0).tolist() == [1, 1]


def test_watch_once_on_the_command_line(pd: Path, tmp_path: Path, capsys) -> None:
    header = tmp_path / "h.h"
    assert main(["watch", str(pd), "--c", str(header), "--once"]) == 0
    assert header.exists() and "check+lint+C" in capsys.readouterr().out
    bad = tmp_path / "bad.fz"
    bad.write_text("system s {")
    assert main(["watch", str(bad), "--once"]) == 1


def test_watch_run_is_bounded_by_iterations(pd: Path) -> None:
    out = io.StringIO()
    w = Watcher([str(pd)], out=out)
    slept: list[float] = []
    w.run(interval=0.05, iterations=3, sleep=slept.append)
    assert slept == [0.05, 0.05] and out.getvalue().count("check+lint+C") == 1


def test_build_writes_checks_and_removes(tmp_path: Path, capsys, monkeypatch) -> None:
    rules, gen = tmp_path / "rules", tmp_path / "generated"
    (rules / "ex").mkdir(parents=True)
    shutil.copy(PD, rules / "ex" / "pd.fz")
    monkeypatch.chdir(tmp_path)
    assert main(["build", "--check"]) == 1
    assert "out of date: generated/ex/pd.h" in capsys.readouterr().out
    assert main(["build"]) == 0
    assert (gen / "ex" / "pd.h").exists() and (gen / "ex" / "pd_float.h").exists()
    capsys.readouterr()
    assert main(["build", "--check"]) == 0
    (gen / "ex" / "orphan.h").write_text("x")
    assert main(["build", "--check"]) == 1
    assert main(["build"]) == 0 and not (gen / "ex" / "orphan.h").exists()


def test_build_check_passes_on_the_repository(capsys, monkeypatch) -> None:
    monkeypatch.chdir(ROOT)
    assert main(["build", "--check"]) == 0, capsys.readouterr().out


def test_build_without_rules_directory_is_a_clear_error(tmp_path: Path, capsys,
                                                        monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["build"]) == 1
    assert "no rules directory rules" in capsys.readouterr().err


def test_watch_plot_redraws_on_save(pd: Path, tmp_path: Path) -> None:
    png = tmp_path / "terms.png"
    w = Watcher([str(pd)], plot=str(png), out=io.StringIO())
    w.poll()
    first = png.stat().st_mtime_ns
    assert png.read_bytes()[:4] == b"\x89PNG"
    save(pd, pd.read_text().replace("term Z = triangle(-0.5, 0, 0.5)",
                                    "term Z = triangle(-0.4, 0, 0.4)", 1))
    w.poll()
    assert png.stat().st_mtime_ns != first
