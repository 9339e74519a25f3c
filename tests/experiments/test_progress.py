"""The long experiments' progress: a tqdm bar on a terminal, run lines in a log, or nothing."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.cli.main import main
from fuzzydsl.experiments.path_following import run_path_following, run_steps
from fuzzydsl.experiments.paths import TipPath
from fuzzydsl.experiments.progress import Progress
from fuzzydsl.experiments.table_v import total_steps
from fuzzydsl.robot import load_robot

CR3 = Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml"


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def _arc() -> TipPath:
    t = np.linspace(0.0, 1.0, 11)
    pos = np.stack([10.0 + t, np.zeros_like(t), np.full_like(t, 162.0)], -1)
    return TipPath("arc", t, pos, np.zeros_like(t), np.zeros_like(t))


def test_bar_on_a_terminal_counts_every_plant_step() -> None:
    robot = load_robot(CR3, ["plant.model=pcc"])
    path = _arc()
    n = run_steps(robot, path, 0.7, 0.2)
    out = _Terminal()
    with Progress(n, "test", stream=out) as bar:
        bar.run("arc / pcc")
        res = run_path_following(robot, path, "pcc", lead_in_s=0.7, settle_s=0.2,
                                 progress=bar.steps)
        assert bar.bar.n == n == len(res.t_s) - 1
    text = out.getvalue()
    assert "test" in text and "arc / pcc" in text and f"{n}/{n}" in text
    assert "running" not in text


def test_log_gets_run_lines_and_no_bar() -> None:
    out = io.StringIO()
    with Progress(100, "test", stream=out) as bar:
        assert bar.steps is None
        bar.run("circle / flc")
        bar.note("workspace ok")
    assert out.getvalue() == "  running circle / flc ...\nworkspace ok\n"


@pytest.mark.parametrize("stream", [io.StringIO(), _Terminal()])
def test_disabled_progress_is_silent(stream: io.StringIO) -> None:
    with Progress(100, "test", enabled=False, stream=stream) as bar:
        bar.run("circle / flc")
        assert bar.steps is None
        bar.note("path arc: 2 samples outside")  # a result, not progress: still shown
    assert stream.getvalue() == "path arc: 2 samples outside\n"


def test_table_v_total_is_the_sum_of_its_runs() -> None:
    robot = load_robot(CR3, ["plant.model=pcc"])
    from fuzzydsl.experiments.paths import get_path

    c, d = (run_steps(robot, get_path(p)) for p in ("circle", "dual-loop"))
    assert total_steps(robot) == 2 * (c + d) + 4 * d + c + d
    assert total_steps(robot, seeds=3) - total_steps(robot) == 4 * (c + d)


@pytest.mark.parametrize("quiet", [False, True])
def test_no_progress_option_silences_table_v(quiet: bool, monkeypatch: pytest.MonkeyPatch,
                                             capsys: pytest.CaptureFixture) -> None:
    from fuzzydsl.errors import FzError
    from fuzzydsl.experiments import table_v

    def first_run_only(*_args, progress=None, **_kw):
        progress.run("circle / pcc")
        raise FzError("stopped after the first run's announcement")

    monkeypatch.setattr(table_v, "run_table_v", first_run_only)
    argv = ["experiment", "table-v", "--robot", str(CR3)] + (["--no-progress"] if quiet else [])
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert "stopped after" in err
    assert ("running circle / pcc" in err) is not quiet
