"""Benchmark of one plant step: microseconds for one robot, milliseconds for a batch of 1,000.

Run: ``python benchmarks/bench_plant.py [--robot robots/cr3.yaml] [--repeat 7]``. Each figure
is the best of ``--repeat`` runs (the machine may be shared), for a slowly moving command with
every effect of the robot file on; "loaded" adds the 100 g tip mass.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from fuzzydsl.robot import kinematics as kin
from fuzzydsl.robot import load_robot
from fuzzydsl.sim import Plant

ROOT = Path(__file__).resolve().parents[1]


def commands(robot, n: int) -> np.ndarray:
    """``n`` periods of a slowly moving motor command (also driven by bench_robustness)."""
    t = np.arange(n) * robot.controller.period_s
    v = np.zeros((n, 3, 2))
    v[:, 0, 0] = -2.5 + 0.5 * np.sin(t)
    v[:, 0, 1] = 1.0 * np.cos(0.7 * t)
    v[:, 1, 0] = 1.5 * np.sin(0.5 * t)
    v[:, 1, 1] = -1.0
    v[:, 2] = -0.5 * v[:, 0]
    return kin.motor_from_ideal(v, robot)


def time_steps(plant: Plant, commands: np.ndarray, repeat: int) -> tuple[float, float]:
    """Best wall-clock and best CPU seconds per step over ``repeat`` passes."""
    best_wall = best_cpu = float("inf")
    for _ in range(repeat):
        plant.reset()
        wall, cpu = time.perf_counter(), time.process_time()
        for u in commands:
            plant.step(u)
        best_wall = min(best_wall, (time.perf_counter() - wall) / len(commands))
        best_cpu = min(best_cpu, (time.process_time() - cpu) / len(commands))
    return best_wall, best_cpu


def main() -> None:
    """Print the benchmark figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default=str(ROOT / "robots" / "cr3.yaml"))
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--no-cosserat", action="store_true", help="skip the Cosserat plant")
    args = ap.parse_args()
    robot = load_robot(args.robot, ["plant.model=pcc"])
    mass = robot.plant.tip_load.disturbance_mass_kg
    cmd = commands(robot, 2000)

    rows = []
    single = Plant(robot, seed=0)
    rows.append(("1 robot (fast path)", 1e6, "us", time_steps(single, cmd, args.repeat),
                 "target < 50 us"))
    single.schedule_tip_load([(mass, 0.0, 1e9)])
    rows.append((f"1 robot, {1000 * mass:.0f} g tip load", 1e6, "us",
                 time_steps(single, cmd[:500], args.repeat), ""))
    numpy_single = Plant(robot, seed=0, fast=False)
    rows.append(("1 robot (numpy path)", 1e6, "us",
                 time_steps(numpy_single, cmd[:300], max(1, args.repeat // 2)), ""))
    batch = Plant(robot, batch=1000, seed=0)
    cmd_b = np.repeat(cmd[:40, None, :], 1000, axis=1)
    rows.append(("1000 robots", 1e3, "ms", time_steps(batch, cmd_b, args.repeat),
                 "target < 5 ms"))
    batch.schedule_tip_load([(mass, 0.0, 1e9)])
    rows.append(("1000 robots, tip load", 1e3, "ms",
                 time_steps(batch, cmd_b[:15], max(1, args.repeat // 2)), ""))
    if not args.no_cosserat:
        rows.extend(cosserat_rows(args.robot, cmd, mass, max(1, args.repeat // 3)))
    print(f"plant step ({robot.name}, all effects of the file on; best of {args.repeat})")
    for name, scale, unit, (wall, cpu), note in rows:
        print(f"  {name:28s} {wall * scale:9.2f} {unit} wall  {cpu * scale:9.2f} {unit} cpu"
              f"  {note}")


def cosserat_rows(robot_file: str, cmd: np.ndarray, mass: float, repeat: int) -> list:
    """Warm-started quasi-static steps of the Cosserat-rod plant (numba compiled once,
    before timing)."""
    robot = load_robot(robot_file, ["plant.model=cosserat"])
    rows = []
    single = Plant(robot, seed=0)
    time_steps(single, cmd[:5], 1)   # compile / load the numba cache
    rows.append(("cosserat, 1 robot", 1e3, "ms", time_steps(single, cmd[:200], repeat),
                 "target <= 5 ms"))
    single.schedule_tip_load([(mass, 0.0, 1e9)])
    rows.append((f"cosserat, 1 robot, {1000 * mass:.0f} g", 1e3, "ms",
                 time_steps(single, cmd[:100], repeat), ""))
    batch = Plant(robot, batch=100, seed=0)
    cmd_b = np.repeat(cmd[:12, None, :], 100, axis=1)
    for u in cmd_b[:4]:    # warm start: the first steps build each robot's Jacobian
        batch.step(u)
    wall, cpu = time.perf_counter(), time.process_time()
    for u in cmd_b[4:]:
        batch.step(u)
    n = len(cmd_b) - 4
    rows.append(("cosserat, 100 robots (warm)", 1e3, "ms",
                 ((time.perf_counter() - wall) / n, (time.process_time() - cpu) / n),
                 "target <= 100 ms"))
    return rows

if __name__ == "__main__":
    main()
