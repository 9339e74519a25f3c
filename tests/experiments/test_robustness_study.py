"""The robustness study: the YAML section and its errors, per-robot streams, the same numbers
in process, chunked and on a Dask LocalCluster, the statistics, the command."""

from __future__ import annotations

import io
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.errors import FzError
from fuzzydsl.experiments import robustness as rb
from fuzzydsl.experiments.batch_run import Study, robot_config, robot_values, run_chunk
from fuzzydsl.experiments.paths import TipPath
from fuzzydsl.robot import load_robot
from fuzzydsl.robot.sampling import SampledParameter, draw
from fuzzydsl.sim import Plant
from fuzzydsl.sim.streams import KeyedNormals, generator

ROOT = Path(__file__).resolve().parents[2]
CR3 = ROOT / "robots" / "cr3.yaml"
# the fast constant-curvature plant (cr3.yaml defaults to the Cosserat plant)
FAST = ["plant.model=pcc"]
FAST_ARGS = ["--robot", str(CR3), "--set", FAST[0]]


def short_path(duration_s: float = 2.0) -> TipPath:
    """A slow small arc: cheap, and within what the controllers can follow."""
    t = np.linspace(0.0, duration_s, 21)
    pos = np.stack([12.0 + 2.0 * np.sin(t / duration_s * np.pi), 1.0 * t / duration_s,
                    np.full_like(t, 162.0)], -1)
    z = np.zeros_like(t)
    return TipPath("arc", t, pos, z, z.copy(), "test arc")


def study(controller: str = "flc", seed: int = 7) -> Study:
    robot = load_robot(CR3, FAST)
    rules = (ROOT / "rules" / "cr3" / "flc.fz").read_text(encoding="utf-8")
    return Study(robot, robot.robustness.for_model("pcc"), short_path(1.2), controller, seed,
                 rules if controller == "flc" else None, "numpy", lead_in_s=1.0, settle_s=0.3)


# ----------------------------------------------------------------- the YAML section
def test_cr3_samples_the_documented_parameters_within_their_ranges() -> None:
    robot = load_robot(CR3, FAST)
    params = robot.robustness.for_model("pcc")
    keys = {p.key for p in params}
    assert {"plant.cable_stiffness_n_per_mm", "plant.backlash_mm", "plant.friction_coefficient",
            "plant.hole_misalignment_deg", "sensor.position_noise_mm",
            "plant.tip_load.payload_kg"} <= keys
    values = np.array([draw(params, robot, generator(3, i, 0)) for i in range(300)])
    for j, p in enumerate(params):
        assert values[:, j].min() >= p.range[0] and values[:, j].max() <= p.range[1]
        assert np.ptp(values[:, j]) > 0.5 * (p.range[1] - p.range[0])
    stiff = values[:, [p.key for p in params].index("plant.cable_stiffness_n_per_mm")]
    # loguniform on [7.5, 30]: the geometric middle 15 is the median
    assert np.median(stiff) == pytest.approx(15.0, rel=0.15)


def test_normal_parameter_is_truncated_to_its_range() -> None:
    robot = load_robot(CR3, FAST)
    p = SampledParameter("k", "plant.cable_stiffness_n_per_mm", (14.0, 15.5), "normal", sd=2.0)
    x = np.array([draw([p], robot, generator(0, i, 0))[0] for i in range(200)])
    assert x.min() >= 14.0 and x.max() <= 15.5
    assert abs(np.mean(x) - 14.8) < 0.2  # mean = the file's 15 N/mm, truncated


@pytest.mark.parametrize("override, where, message", [
    ("robustness.parameters.0.key=plant.stiffness", "robustness.parameters.0.key",
     "no key 'plant.stiffness'"),
    ("robustness.parameters.1.key=plant.effects.backlash", "robustness.parameters.1.key",
     "is not a number"),
    ("robustness.parameters.1.key=geometry.sections.3.length_mm", "robustness.parameters.1.key",
     "index out of range"),
    ("robustness.parameters.1.range=[-0.1, 0.2]", "robustness.parameters.1.range",
     "must stay at least 0"),
    ("robustness.parameters.1.range=[0.3, 0.2]", "robustness.parameters.1.range",
     "low <= high"),
    ("robustness.parameters.2.distribution=gauss", "robustness.parameters.2.distribution",
     "must be one of uniform, loguniform, normal"),
    ("robustness.parameters.2.name=backlash", "robustness.parameters.2.name",
     "repeats the name 'backlash'"),
    ("robustness.failure_rmse_mm=-1", "robustness.failure_rmse_mm", "greater than 0"),
    ("robustness.parameters.0.rnage=[1, 2]", "robustness.parameters.0.rnage", "unknown key"),
])
def test_bad_robustness_entries_name_the_key(override: str, where: str, message: str) -> None:
    with pytest.raises(FzError) as err:
        load_robot(CR3, [override])
    text = str(err.value)
    assert f"'{where}'" in text and message in text


def test_robustness_error_points_at_the_yaml_line(tmp_path: Path) -> None:
    text = CR3.read_text(encoding="utf-8").replace("range: [0.05, 0.2]", "range: [-0.05, 0.2]")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text, encoding="utf-8")
    line = next(i for i, s in enumerate(text.splitlines(), 1) if "[-0.05, 0.2]" in s)
    with pytest.raises(FzError) as err:
        load_robot(bad)
    assert f"bad.yaml:{line}:" in str(err.value)
    assert "'robustness.parameters.2.range' must stay at least 0" in str(err.value)


def test_a_sampled_value_reaches_the_plant() -> None:
    st = study()
    values = robot_values(st, 4)
    cfg = robot_config(st, values)
    for p, v in zip(st.parameters, values, strict=True):
        node = cfg
        for part in p.key.split("."):
            node = getattr(node, part)
        assert node == v
    plant = Plant([cfg], fast=False, stream_keys=[4])
    j = [p.key for p in st.parameters].index("plant.tip_load.payload_kg")
    assert plant.tip_mass(0.0)[0] == pytest.approx(values[j])


# ----------------------------------------------------------------- streams
def test_keyed_normals_do_not_depend_on_the_batch() -> None:
    both = KeyedNormals(5, [3, 8], 14)
    alone = KeyedNormals(5, [8], 14)
    for _ in range(300):  # across block boundaries
        assert np.array_equal(both.next()[1], alone.next()[0])


def test_plant_with_stream_keys_gives_each_robot_its_own_numbers() -> None:
    robot = load_robot(CR3, FAST)
    batch = Plant([robot] * 3, seed=2, stream_keys=[0, 1, 2], fast=False)
    alone = Plant([robot], seed=2, stream_keys=[1], fast=False)
    fast = Plant([robot], seed=2, stream_keys=[1])
    assert np.array_equal(batch.hole_angles_rad[1], alone.hole_angles_rad[0])
    assert not np.array_equal(batch.hole_angles_rad[0], batch.hole_angles_rad[1])
    mb, _ = batch.reset()
    ma, _ = alone.reset()
    mf, _ = fast.reset()
    u = np.linspace(-1.0, 1.0, 12)
    for _ in range(5):
        assert np.array_equal(mb.markers_mm[1], ma.markers_mm[0])
        assert np.allclose(mf.markers_mm[0], ma.markers_mm[0], atol=1e-9)  # scalar kernel
        mb, _ = batch.step(u)
        ma, _ = alone.step(u)
        mf, _ = fast.step(u)


# ----------------------------------------------------------------- equality
def _fields(results) -> dict[str, np.ndarray]:
    results = sorted(results, key=lambda r: r.start)
    return {k: np.concatenate([getattr(r, k) for r in results])
            for k in ("rmse_mm", "max_error_mm", "orientation_rmse_deg", "diverged", "values",
                      "hole_error_rms_deg")}


def _assert_same(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> None:
    for k in a:
        assert np.array_equal(a[k], b[k]), k


def test_in_process_chunked_and_dask_give_the_same_numbers() -> None:
    pytest.importorskip("dask.distributed")
    from fuzzydsl.experiments.engines import DaskEngine, InProcess

    st = study("flc")
    n = 4
    whole = _fields(InProcess().map(st, rb.chunks_for(n, n)))
    assert np.isfinite(whole["rmse_mm"]).all() and (whole["rmse_mm"] < 3.0).all()
    assert len(set(whole["rmse_mm"].tolist())) == n  # different plants, different results
    _assert_same(whole, _fields(InProcess().map(st, rb.chunks_for(n, 2))))
    engine = DaskEngine("local", workers=2)
    try:
        assert engine.workers == 2
        _assert_same(whole, _fields(engine.map(st, rb.chunks_for(n, 2))))
        # the same cluster by its address, as `--dask tcp://host:8786` reaches one
        remote = DaskEngine(engine._cluster.scheduler_address)
        try:
            assert remote.name.startswith("dask tcp://") and remote.workers == 2
            again = remote.run_one(st, 3, 4, trace=3)
        finally:
            remote.close()
    finally:
        engine.close()
    assert again.rmse_mm[0] == whole["rmse_mm"][3]
    err = np.linalg.norm(again.trace["actual_mm"] - again.trace["desired_mm"], axis=1)
    on = again.trace["t_s"] >= 0
    assert math.sqrt(np.mean(err[on] ** 2)) == pytest.approx(whole["rmse_mm"][3], rel=1e-12)


def test_pcc_chunks_single_robots_and_seeds() -> None:
    st = study("pcc", seed=1)
    whole = _fields([run_chunk(st, 0, 2)])
    _assert_same(whole, _fields([run_chunk(st, i, i + 1) for i in range(2)]))
    other = _fields([run_chunk(study("pcc", seed=2), 0, 2)])
    assert not np.array_equal(whole["values"], other["values"])


def test_in_process_run_imports_no_dask() -> None:
    code = (
        "import sys, numpy as np\n"
        "from fuzzydsl.robot import load_robot\n"
        "from fuzzydsl.experiments.paths import TipPath\n"
        "from fuzzydsl.experiments.robustness import run_robustness\n"
        "t = np.array([0.0, 0.1]); p = np.array([[10.0, 0, 162], [10.0, 0.1, 162]])\n"
        "path = TipPath('p', t, p, np.zeros(2), np.zeros(2))\n"
        f"r = load_robot({str(CR3)!r}, {FAST!r})\n"
        "data, _ = run_robustness(r, path, 'pcc', robots=2, lead_in_s=0.1, settle_s=0.0)\n"
        "assert len(data['per_robot_rmse_mm']) == 2\n"
        "print('dask' in sys.modules, 'distributed' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "False"]


# ----------------------------------------------------------------- statistics
def test_sensitivity_finds_the_parameter_that_explains_the_spread() -> None:
    rng = np.random.default_rng(0)
    x = rng.random((200, 3))
    y = 0.2 + 0.5 * x[:, 1] + 0.01 * rng.standard_normal(200)
    y[:3] = np.inf  # diverged robots rank highest and stay out of the regression
    out = rb.sensitivity(["a", "b", "c"], x, y)
    top = out["table"][0]
    assert top["parameter"] == "b" and top["spearman_rho"] > 0.9 and top["p_value"] < 1e-6
    assert out["regression"]["robots"] == 197 and out["regression"]["r2"] > 0.95
    assert out["regression"]["coefficients_mm_per_sd"]["b"] == pytest.approx(
        0.5 * x[3:, 1].std(), rel=0.05)
    const = rb.sensitivity(["k"], np.ones((10, 1)), np.arange(10.0))
    assert const["table"][0]["spearman_rho"] is None


def test_distribution_reports_diverged_ranks_as_null() -> None:
    d = rb.distribution(np.array([1.0, 2.0, 3.0, np.inf]))
    assert d["median"] == 2.5 and d["max"] is None and d["mean"] is None
    d = rb.distribution(np.arange(1.0, 101.0))
    assert d["p95"] == pytest.approx(95.05) and d["max"] == 100.0


# ----------------------------------------------------------------- the command
def _csv(tmp_path: Path) -> Path:
    path = short_path(1.0)
    f = tmp_path / "arc.csv"
    rows = ["t,x,y,z,pitch,yaw"] + [f"{t},{p[0]},{p[1]},{p[2]},0,0"
                                    for t, p in zip(path.t_s, path.position_mm, strict=True)]
    f.write_text("\n".join(rows) + "\n", encoding="utf-8")
    return f


def test_command_writes_json_and_figure(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    from fuzzydsl.cli.main import main

    out, png = tmp_path / "r.json", tmp_path / "r.png"
    code = main(["experiment", "robustness", *FAST_ARGS, "--robots", "3",
                 "--path", str(_csv(tmp_path)), "--controller", "pcc", "--lead-in", "0.5",
                 "--settle", "0.2", "--chunk", "2", "--seed", "4", "--json", str(out),
                 "--plot", str(png), "--fail-rmse", "0.8"])
    assert code == 0
    captured = capsys.readouterr()
    assert "RMSE median" in captured.out and "Spearman" in captured.out
    assert "plant-step" not in captured.err  # no progress bar: stderr is not a terminal
    data = json.loads(out.read_text())
    assert data["robots"] == 3 and data["chunk"] == 2 and data["failure_rmse_mm"] == 0.8
    assert set(data["rmse_mm"]) == {"median", "p95", "max", "mean"}
    assert len(data["per_robot_rmse_mm"]) == 3
    rm = np.array(data["per_robot_rmse_mm"])
    assert data["rmse_mm"]["max"] == rm.max()
    assert data["failure_rate"] == pytest.approx(np.mean(rm > 0.8))
    assert all(len(v) == 3 for v in data["sampled_parameters"].values())
    assert {r["parameter"] for r in data["sensitivity"]["table"]} >= {"backlash", "tip_mass"}
    assert data["worst"]["index"] == int(np.argmax(rm))
    assert png.stat().st_size > 10_000


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_on_a_terminal_stderr(tmp_path: Path,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    from fuzzydsl.cli.main import main

    args = ["experiment", "robustness", *FAST_ARGS, "--robots", "2", "--path",
            str(_csv(tmp_path)), "--controller", "pcc", "--lead-in", "0", "--settle", "0.1"]
    shown = {}
    for flag in ([], ["--no-progress"]):
        err = _Terminal()
        monkeypatch.setattr(sys, "stderr", err)
        assert main(args + flag) == 0
        shown[bool(flag)] = err.getvalue()
    assert "robustness" in shown[False] and "plant-step" in shown[False]
    assert "100%" in shown[False]  # closed at the end, every step counted
    assert shown[True] == ""


@pytest.mark.parametrize("args, message", [
    (["--robots", "0"], "--robots must be at least 1"),
    (["--dask", "nowhere"], "bad Dask address"),
    (["--chunk", "0"], "--chunk must be at least 1"),
    (["--set", "robustness.parameters=[]"], "samples no parameter"),
])
def test_command_errors_are_clear(args: list[str], message: str,
                                  capsys: pytest.CaptureFixture) -> None:
    from fuzzydsl.cli.main import main

    code = main(["experiment", "robustness", *FAST_ARGS, "--path", "circle",
                 "--no-progress", *args])
    assert code == 1
    assert message in capsys.readouterr().err


# ----------------------------------------------------------------- memory
def _tiny_path(duration_s: float) -> TipPath:
    t = np.array([0.0, duration_s])
    return TipPath("p", t, np.array([[12.0, 0.0, 162.0], [12.5, 0.3, 162.0]]), np.zeros(2),
                   np.zeros(2))


def test_a_long_run_keeps_no_chunk_result_or_trace() -> None:
    """Results stream in: every chunk's result is released once its per-robot scalars are
    stored, and none carries a time series (only the worst robot's rerun does)."""
    import gc
    import weakref

    from fuzzydsl.experiments.engines import InProcess

    seen: list[weakref.ref] = []
    traces: list[bool] = []

    class Probe(InProcess):
        def map(self, study, chunks, progress=None):  # type: ignore[no-untyped-def]
            for res in super().map(study, chunks, progress):
                seen.append(weakref.ref(res))
                traces.append(res.trace is not None)
                yield res

    data, worst = rb.run_robustness(load_robot(CR3, FAST), _tiny_path(0.1), "pcc", robots=12,
                                    chunk=2, engine=Probe(), lead_in_s=0.1, settle_s=0.0)
    gc.collect()
    assert len(seen) == data["chunks"] == 6 and not any(traces)
    assert [r() for r in seen] == [None] * 6
    assert worst is not None and worst.trace is not None


def test_a_chunk_keeps_nothing_per_step() -> None:
    """The memory a chunk leaves behind, its result included, is the same for a path five
    times as long: nothing is kept per robot per period (a time series of the 16 robots
    would add 16 x 24 B a period, 31 kB here)."""
    import gc
    import tracemalloc

    robot = load_robot(CR3, FAST)
    params = robot.robustness.for_model("pcc")
    held = []
    for duration in (0.2, 1.0):
        st = Study(robot, params, _tiny_path(duration), "pcc", 3, None, "numpy", 0.0, 0.0)
        run_chunk(st, 0, 16)  # one-off allocations (caches) outside the measurement
        tracemalloc.start()
        try:
            res = run_chunk(st, 0, 16)
            # garbage awaiting the cycle collector is not kept memory: it made the two
            # readings differ by up to 8 kB either way from run to run (the shorter path
            # holding more), against the 31 kB a per-period series would add
            gc.collect()
            held.append(tracemalloc.get_traced_memory()[0])  # with the result alive
        finally:
            tracemalloc.stop()
        assert res.trace is None
        assert res.steps == round(duration / robot.controller.period_s) + 1
        del res
    assert abs(held[1] - held[0]) < 8192, held


# ----------------------------------------------------------------- the C backend
def test_c_backend_study_matches_numpy_and_its_own_chunks() -> None:
    """``--backend c``: every chunk builds the generated C evaluator; the per-robot numbers
    equal the NumPy backend's within the C tolerance (the evaluators differ in the last bits,
    which the controller's 1 nm motor resolution absorbs) and do not depend on the chunks."""
    import shutil
    from dataclasses import replace

    from fuzzydsl.experiments.batch_run import _evaluator

    if shutil.which("cc") is None and shutil.which("gcc") is None:
        pytest.skip("no C compiler")
    st_c = replace(study("flc"), backend="c")
    n = 3
    c_whole = _fields([run_chunk(st_c, 0, n)])
    assert type(_evaluator(st_c.rules_text, "c")).__module__.startswith("fuzzydsl.backends.c")
    _assert_same(c_whole, _fields([run_chunk(st_c, 0, 1), run_chunk(st_c, 1, n)]))
    numpy_whole = _fields([run_chunk(study("flc"), 0, n)])
    assert np.isfinite(c_whole["rmse_mm"]).all()
    assert np.abs(c_whole["rmse_mm"] - numpy_whole["rmse_mm"]).max() < 1e-6
    assert np.abs(c_whole["max_error_mm"] - numpy_whole["max_error_mm"]).max() < 1e-6
    assert np.array_equal(c_whole["values"], numpy_whole["values"])



def test_batch_starts_the_flc_shape_like_a_single_run(monkeypatch: pytest.MonkeyPatch) -> None:
    """``run_chunk`` (the robustness study) and ``run_path_following`` start the FLC's middle
    section bent towards the path's side (``FuzzyController.reset(..., toward_mm)``), not from
    the YAML's δ: on a path on the −X/−Y side both start with δ5, δ6 > 0."""
    from fuzzydsl.control.flc import FuzzyController
    from fuzzydsl.experiments.path_following import run_path_following

    starts: list[np.ndarray] = []
    reset = FuzzyController.reset

    def spy(self, batch=1, toward_mm=None):  # noqa: ANN001, ANN202
        state, motor = reset(self, batch, toward_mm)
        starts.append(state.ideal_mm.copy())
        return state, motor

    monkeypatch.setattr(FuzzyController, "reset", spy)
    arc = short_path(0.3)
    mirrored = TipPath("arc-", arc.t_s, arc.position_mm * np.array([-1.0, -3.0, 1.0]),
                       arc.pitch_deg, arc.yaw_deg, "mirrored arc")
    robot = load_robot(CR3, FAST)
    run_path_following(robot, mirrored, "flc", lead_in_s=0.05, settle_s=0.0)
    st = Study(robot, (), mirrored, "flc", 1, None, "numpy", 0.05, 0.0)
    run_chunk(st, 0, 1)
    single, batch = starts[0][0], starts[1][0]
    assert single[1, 0] > 0 and single[1, 1] > 0, single
    np.testing.assert_array_equal(batch, single)
