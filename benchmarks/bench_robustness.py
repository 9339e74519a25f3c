"""Throughput of Monte-Carlo studies over plants.

Run: ``python benchmarks/bench_robustness.py [--robots 1000] [--controller flc] [--quick]``.

1. plant-steps per second of the batched plant for batches of 1, 64 and 1,000 sampled robots
   (each with its own parameters and streams, as in ``experiment robustness``), for every plant
   model this tree has (the Cosserat plant when ``plant.model=cosserat`` is accepted);
2. ``--robots`` robots (default 1,000) through the whole dual loop (lead-in, settle, 60 s path:
   7,501 periods) in this process, target <= 5 minutes on 2 cores;
3. the same study on a Dask ``LocalCluster`` with one worker per core, against the in-process
   run on the same cores (target: within 1.5x), and whether both gave identical numbers.

``--quick`` shortens the dual loop to its first 6 s (for a smoke run). ``--memory N`` instead
runs N robots (e.g. 100,000) in chunks of 1,000 on a 0.1 s path and prints the resident memory
after chunks 1, 2, 5, 10, ... and the peak: flat when results stream in per chunk.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

from bench_plant import commands  # the script's folder is on sys.path

from fuzzydsl.errors import FzError
from fuzzydsl.experiments.batch_run import Study, make_plant, robot_config, robot_values
from fuzzydsl.experiments.paths import TipPath, dual_loop
from fuzzydsl.experiments.robustness import plant_model, run_robustness
from fuzzydsl.robot import load_robot

ROOT = Path(__file__).resolve().parents[1]


def plant_rate(robot, batch: int, steps: int, scalar: bool = False) -> float:
    """Plant-steps per second of a batch of sampled robots (best of 3); ``scalar``: the
    single-robot pure-Python kernel (``Plant``'s default for one robot)."""
    study = Study(robot, robot.robustness.for_model(plant_model(robot)), dual_loop())
    configs = [robot_config(study, robot_values(study, i)) for i in range(batch)]
    if scalar:
        from fuzzydsl.sim import Plant

        plant = Plant(configs, seed=0, stream_keys=list(range(batch)))
    else:
        plant = make_plant(configs, 0, list(range(batch)))
    cmd = commands(robot, steps)
    best = float("inf")
    for _ in range(3):
        plant.reset()
        start = time.perf_counter()
        for u in cmd:
            plant.step(u)
        best = min(best, time.perf_counter() - start)
    return batch * steps / best


def main() -> None:
    """Print the benchmark figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default=str(ROOT / "robots" / "cr3.yaml"))
    ap.add_argument("--robots", type=int, default=1000)
    ap.add_argument("--controller", default="flc", choices=("flc", "pcc"))
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--no-dask", action="store_true")
    ap.add_argument("--memory", type=int, metavar="N",
                    help="only the memory run: N robots in chunks of 1,000 on a short path")
    args = ap.parse_args()
    # the PCC plant (rows named "pcc", and the 1000-robot target); cr3.yaml defaults to the
    # Cosserat plant, measured in its own rows below
    robot = load_robot(args.robot, ["plant.model=pcc"])
    if args.memory:
        memory_run(robot, args.memory, args.controller)
        return
    print(f"plant-steps per second ({robot.name}, sampled robots, per-robot streams)")
    models = {"pcc": robot}
    try:
        models["cosserat"] = load_robot(args.robot, ["plant.model=cosserat"])
    except FzError as err:
        print(f"  cosserat plant: not available in this tree ({err.message})")
    for name, rob in models.items():
        for batch, steps, scalar in ((1, 300, True), (1, 300, False), (64, 200, False),
                                     (1000, 40, False)):
            if scalar and name != "pcc":
                continue
            try:
                rate = plant_rate(rob, batch, steps, scalar)
            except FzError as err:
                print(f"  {name:8s} plant: not available ({err.message})")
                break
            kind = "scalar kernel" if scalar else "numpy batch"
            print(f"  {name:8s} plant, batch {batch:5d} ({kind:13s}): {rate:12,.0f} "
                  "plant-steps/s")
    path = dual_loop()
    if args.quick:
        keep = path.t_s <= 6.0
        path = TipPath(path.name, path.t_s[keep], path.position_mm[keep], path.pitch_deg[keep],
                       path.yaw_deg[keep], path.description)
    n = args.robots
    data, _ = run_robustness(robot, path, args.controller, n, chunk=min(n, 1000),
                             worst_trace=False)
    t_in = data["wall_time_s"]
    print(f"{n} robots, {args.controller.upper()}, {path.name} ({data['steps_per_robot']} "
          f"periods each), in process: {t_in:.1f} s wall, {data['chunk_cpu_time_s']:.1f} s "
          f"CPU ({data['plant_steps_per_s']:,.0f} plant-steps/s)  target <= 300 s for 1000; "
          f"p95 RMSE {data['rmse_mm']['p95']:.3f} mm; load average {os.getloadavg()[0]:.1f} "
          f"on {os.cpu_count()} cores")
    if args.no_dask:
        return
    from fuzzydsl.experiments.engines import DaskEngine

    workers = os.cpu_count() or 1
    start = time.perf_counter()
    engine = DaskEngine("local", workers)
    setup = time.perf_counter() - start
    dd, _ = run_robustness(robot, path, args.controller, n, engine=engine, worst_trace=False)
    t_dask = dd["wall_time_s"]
    same = dd["per_robot_rmse_mm"] == data["per_robot_rmse_mm"]
    print(f"Dask LocalCluster ({workers} workers, chunks of {dd['chunk']}): {t_dask:.1f} s "
          f"wall (+{setup:.1f} s to start the cluster), {dd['chunk_cpu_time_s']:.1f} s CPU in "
          f"the workers; wall {t_dask / t_in:.2f}x the in-process run (target <= 1.5x; "
          f"{(t_dask + setup) / t_in:.2f}x with the start-up), CPU "
          f"{dd['chunk_cpu_time_s'] / data['chunk_cpu_time_s']:.2f}x; identical per-robot "
          f"RMSE: {'yes' if same else 'NO'}; load average {os.getloadavg()[0]:.1f}")
    if _autogroup() and os.getloadavg()[0] > workers:
        print("  note: the kernel shares CPU between sessions (sched_autogroup), so on a busy "
              "machine the cluster's workers together get one session's share, as the "
              "in-process run does: the wall ratio can then approach the CPU ratio")


def _rss_mb() -> float:
    """Resident memory of this process now (Linux /proc; else the peak so far)."""
    try:
        pages = int(Path("/proc/self/statm").read_text().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError):
        return _peak_mb()


def _peak_mb() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # kB on Linux


def memory_run(robot, n: int, controller: str) -> None:
    """N robots on a 0.1 s path (lead-in 0.1 s): resident memory after each chunk."""
    import numpy as np

    from fuzzydsl.experiments.engines import InProcess

    rss: list[float] = []

    class Probe(InProcess):
        def map(self, study, chunks, progress=None):
            for res in super().map(study, chunks, progress):
                yield res
                rss.append(_rss_mb())

    t = np.array([0.0, 0.1])
    path = TipPath("short", t, np.array([[12.0, 0.0, 162.0], [12.5, 0.3, 162.0]]),
                   np.zeros(2), np.zeros(2), "0.1 s arc")
    before = _rss_mb()
    start, cpu = time.perf_counter(), time.process_time()
    data, _ = run_robustness(robot, path, controller, n, chunk=1000, engine=Probe(),
                             lead_in_s=0.1, settle_s=0.0, worst_trace=False)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    marks = sorted({k for k in (1, 2, 5, 10, 20, 50, 100, 200, 500, 1000) if k <= len(rss)}
                   | {len(rss)})
    print(f"{n:,} robots, {controller.upper()}, {data['chunks']} chunks of {data['chunk']} "
          f"({data['steps_per_robot']} periods each): {wall:.0f} s wall, {cpu:.0f} s CPU; "
          f"resident memory {before:.0f} MB before the study")
    print("  after chunk " + ", ".join(f"{k}: {rss[k - 1]:.0f} MB" for k in marks)
          + f"; peak {_peak_mb():.0f} MB; growth from chunk 2 to the last "
          f"{rss[-1] - rss[min(1, len(rss) - 1)]:+.1f} MB")


def _autogroup() -> bool:
    try:
        return Path("/proc/sys/kernel/sched_autogroup_enabled").read_text().strip() == "1"
    except OSError:
        return False

if __name__ == "__main__":
    main()
