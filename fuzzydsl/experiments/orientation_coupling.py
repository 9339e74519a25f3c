r"""The Fig. 5 study: how much the tip orientation changes when the tip cables are held fixed
while the base and middle sections move over the workspace (Section III.C).

The base and middle sections get ideal displacements :math:`v_0, v_1` on a grid; the middle
compensates the base's motion, the tip section's motors stay at zero (the paper's scheme,
``kinematics.PAPER_COMPENSATION``). With the routed cable model the tip then bends by
:math:`-(v_0+v_1)`: planar motions keep the orientation exactly, spatial ones change it because
rotations do not commute. Reported: the distribution of the yaw and pitch change (mean,
standard deviation, mean ± 3σ and the fraction inside) beside the paper's ±7.91° / ±7.94°
(97.90 % / 98.00 % inside).

Sampling (the paper does not say how its workspace was swept): ``square`` (default) is a grid
over the four ideal displacements :math:`\Delta l_1, \Delta l_2, \Delta l_5, \Delta l_6`, each in
``[-D, D]`` with ``D = r θ_max / √2`` (the largest square inside each section's bending limit);
``disk`` keeps the grid points with :math:`|v| \le r θ_max`. ``--model plant`` runs the same
commands through the simulated plant of the robot's ``plant.model`` (the Cosserat rod by
default for cr3; elasticity, misalignment, backlash; no noise) instead of pure kinematics.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzydsl.errors import FzError
from fuzzydsl.experiments.progress import Progress
from fuzzydsl.experiments.progress import add_argument as add_progress_argument
from fuzzydsl.robot import kinematics as kin
from fuzzydsl.robot.config import RobotConfig

HELP = "Fig. 5: tip yaw/pitch change with the tip cables held while base and middle move"

PAPER = {"yaw_three_sigma_deg": 7.91, "pitch_three_sigma_deg": 7.94,
         "yaw_within_three_sigma": 0.9790, "pitch_within_three_sigma": 0.9800}
SENSITIVITY_BENDS_DEG = (30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0)

Array = NDArray[np.float64]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of this experiment."""
    parser.add_argument("--grid", type=int, default=17,
                        help="grid points per ideal displacement axis (default 17)")
    parser.add_argument("--sampling", choices=("square", "disk"), default="square")
    parser.add_argument("--max-bend-deg", type=float, default=None,
                        help="bending limit of base and middle (default: the robot's)")
    parser.add_argument("--model", choices=("kinematic", "plant"), default="kinematic",
                        help="pure kinematics (default) or the simulated plant of the robot's "
                             "plant.model")
    parser.add_argument("--plant-samples", type=int, default=20000,
                        help="random subset simulated with --model plant (default 20000; the "
                             "Cosserat plant takes ~20 ms CPU per pose)")
    add_progress_argument(parser)


def _section_grid(limit_rad: float, radius: float, n: int, sampling: str) -> Array:
    if sampling == "square":
        d = radius * limit_rad / math.sqrt(2.0)
        g = np.linspace(-d, d, n)
        xx, yy = np.meshgrid(g, g, indexing="ij")
        return np.stack([xx.ravel(), yy.ravel()], axis=-1)
    d = radius * limit_rad
    g = np.linspace(-d, d, n)
    xx, yy = np.meshgrid(g, g, indexing="ij")
    pts = np.stack([xx.ravel(), yy.ravel()], axis=-1)
    return pts[np.hypot(pts[:, 0], pts[:, 1]) <= d * (1 + 1e-12)]


def ideal_samples(robot: RobotConfig, grid: int, sampling: str,
                  max_bend_deg: float | None = None) -> Array:
    """Per-section ideal displacements ``(N, 3, 2)`` of the sweep (tip zero)."""
    radius = robot.geometry.cable_hole_radius_mm
    limits = [math.radians(max_bend_deg if max_bend_deg is not None else s.max_bending_deg)
              for s in robot.geometry.sections[:2]]
    g0 = _section_grid(limits[0], radius, grid, sampling)
    g1 = _section_grid(limits[1], radius, grid, sampling)
    v = np.zeros((len(g0) * len(g1), 3, 2))
    v[:, 0] = np.repeat(g0, len(g1), axis=0)
    v[:, 1] = np.tile(g1, (len(g0), 1))
    return v


def _stats(values: Array) -> dict[str, float]:
    mean, std = float(values.mean()), float(values.std())
    inside = float(np.mean(np.abs(values - mean) <= 3 * std)) if std > 0 else 1.0
    return {"mean_deg": mean, "std_deg": std, "three_sigma_deg": 3 * std,
            "within_three_sigma": inside, "min_deg": float(values.min()),
            "max_deg": float(values.max())}


def kinematic_changes(robot: RobotConfig, v: Array) -> tuple[Array, Array, Array, Array]:
    """Yaw, pitch, roll changes (deg) and tip positions for ideal displacements ``v``, pure
    PCC with the routed cable model (tip motors at zero)."""
    motors = kin.motor_from_ideal(v, robot, kin.PAPER_COMPENSATION)
    w = kin.bend_from_cable_displacements(motors, robot)
    pose = kin.forward(w, robot.geometry.lengths_mm)
    pitch, yaw, roll = kin.pitch_yaw_roll(pose.tip_rotation)
    return np.degrees(yaw), np.degrees(pitch), np.degrees(roll), pose.tip_position


#: Poses simulated per plant batch by ``--model plant`` (one progress-bar update each).
PLANT_CHUNK = 200


def plant_changes(robot: RobotConfig, v: Array, seed: int,
                  progress: Any = None) -> tuple[Array, Array, Array, Array]:
    """As :func:`kinematic_changes` through the simulated plant (sensor noise off), relative to
    each robot's state after ``reset``. Pose ``i`` is robot ``i`` with its own hole errors
    (streams keyed by ``(seed, i)``), so the numbers do not depend on the chunking;
    ``progress(n)`` is told the poses done (a bar)."""
    from dataclasses import replace

    from fuzzydsl.sim import Plant

    quiet = replace(robot, sensor=replace(robot.sensor, noise=False))
    motors = kin.motor_from_ideal(v, robot, kin.PAPER_COMPENSATION)
    out = np.full((4, len(v), 3), np.nan)
    for lo in range(0, len(v), PLANT_CHUNK):
        hi = min(lo + PLANT_CHUNK, len(v))
        plant = Plant([quiet] * (hi - lo), seed=seed, fast=False,
                      stream_keys=list(range(lo, hi)))
        _, start = plant.reset()
        _, state = plant.step(motors[lo:hi])
        out[0, lo:hi, 0] = state.yaw_deg - start.yaw_deg
        out[1, lo:hi, 0] = state.pitch_deg - start.pitch_deg
        out[2, lo:hi, 0] = state.roll_deg - start.roll_deg
        out[3, lo:hi] = state.tip_position_mm
        if progress is not None:
            progress(hi - lo)
    return out[0, :, 0], out[1, :, 0], out[2, :, 0], out[3]


def orientation_coupling(robot: RobotConfig, grid: int = 17, sampling: str = "square",
                         max_bend_deg: float | None = None, model: str = "kinematic",
                         seed: int = 0, plant_samples: int = 20000,
                         progress: Any = None) -> dict[str, Any]:
    """Run the study; returns a JSON-ready dict (``samples`` holds arrays for the plot)."""
    if grid < 2:
        raise FzError(f"--grid must be at least 2, got {grid}")
    v = ideal_samples(robot, grid, sampling, max_bend_deg)
    if model == "plant":
        if len(v) > plant_samples:
            v = v[np.random.default_rng(seed).choice(len(v), plant_samples, replace=False)]
        if progress is not None:
            progress.set_total(len(v))
        yaw, pitch, roll, tips = plant_changes(robot, v, seed,
                                               progress.steps if progress else None)
    else:
        yaw, pitch, roll, tips = kinematic_changes(robot, v)
    sensitivity = []
    for bend in SENSITIVITY_BENDS_DEG:
        y, p, _, _ = kinematic_changes(robot, ideal_samples(robot, min(grid, 13), sampling, bend))
        sensitivity.append({"max_bend_deg": bend, "yaw_three_sigma_deg": 3 * float(y.std()),
                            "pitch_three_sigma_deg": 3 * float(p.std())})
    s3 = np.array([0.5 * (s["yaw_three_sigma_deg"] + s["pitch_three_sigma_deg"])
                   for s in sensitivity])
    target = 0.5 * (PAPER["yaw_three_sigma_deg"] + PAPER["pitch_three_sigma_deg"])
    match = (float(np.interp(target, s3, SENSITIVITY_BENDS_DEG))
             if s3[0] <= target <= s3[-1] else None)
    radius = robot.geometry.cable_hole_radius_mm
    return {
        "experiment": "orientation-coupling",
        "robot": robot.name,
        "source": robot.source,
        "model": model,
        "sampling": sampling,
        "n_samples": int(len(v)),
        "max_displacement_mm": [float(np.abs(v[:, s]).max()) for s in range(2)],
        "max_bend_deg": [max_bend_deg if max_bend_deg is not None else s.max_bending_deg
                         for s in robot.geometry.sections[:2]],
        "cable_hole_radius_mm": radius,
        "yaw": _stats(yaw),
        "pitch": _stats(pitch),
        "roll": _stats(roll),
        "paper": PAPER,
        "sensitivity": sensitivity,
        "max_bend_matching_paper_deg": match,
        "samples": {"yaw_deg": yaw, "pitch_deg": pitch, "tip_mm": tips},
    }


def plot(result: dict[str, Any], path: str) -> None:
    """A figure like Fig. 5: change over the tip workspace and its histogram, yaw and pitch."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    samples = result["samples"]
    tips = samples["tip_mm"]
    rng = np.random.default_rng(0)
    show = rng.choice(len(tips), min(len(tips), 20000), replace=False)
    fig, axes = plt.subplots(2, 2, figsize=(11, 8.5))
    for row, (key, label) in enumerate((("yaw", "Yaw"), ("pitch", "Pitch"))):
        values = samples[f"{key}_deg"]
        st = result[key]
        lim = max(abs(st["min_deg"]), abs(st["max_deg"]), 1e-9)
        ax = axes[row, 0]
        sc = ax.scatter(tips[show, 0], tips[show, 1], c=values[show], s=2, cmap="coolwarm",
                        vmin=-lim, vmax=lim)
        fig.colorbar(sc, ax=ax, label=f"{label} change (deg)")
        ax.set_xlabel("tip x (mm)")
        ax.set_ylabel("tip y (mm)")
        ax.set_aspect("equal")
        ax.set_title(f"({'ab'[row]}) {label} change over the workspace")
        ax = axes[row, 1]
        ax.hist(values, bins=80, color="0.55")
        m, s3 = st["mean_deg"], st["three_sigma_deg"]
        paper = result["paper"][f"{key}_three_sigma_deg"]
        for x in (m - s3, m + s3):
            ax.axvline(x, color="tab:blue", lw=1.2)
        for x in (-paper, paper):
            ax.axvline(x, color="tab:red", lw=1.2, ls="--")
        ax.set_xlabel(f"{label} change (deg)")
        ax.set_ylabel("count")
        ax.set_title(f"mean {m:+.2f}°, 3σ ±{s3:.2f}° ({100 * st['within_three_sigma']:.2f} % "
                     f"inside); paper ±{paper:.2f}° (dashed)", fontsize=9)
    fig.suptitle(f"Orientation change with the tip cables held ({result['robot']}, "
                 f"{result['model']}, {result['sampling']} sweep, {result['n_samples']} poses)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def run(args: argparse.Namespace) -> int:
    """CLI entry point."""
    from fuzzydsl.cli.experiment import robot_from_args, write_json

    robot = robot_from_args(args)
    with Progress(0, f"orientation-coupling ({robot.plant.model} plant)",
                  args.model == "plant" and not args.no_progress, unit="pose") as bar:
        result = orientation_coupling(robot, args.grid, args.sampling, args.max_bend_deg,
                                      args.model, args.seed, args.plant_samples, bar)
    if args.plot:
        plot(result, args.plot)
    out = {k: v for k, v in result.items() if k != "samples"}
    write_json(args.json, out)
    y, p = result["yaw"], result["pitch"]
    print(f"orientation-coupling: {result['n_samples']} poses ({result['model']}, "
          f"{result['sampling']} sweep)")
    print(f"  yaw   change: mean {y['mean_deg']:+.3f} deg, 3 sigma +-{y['three_sigma_deg']:.2f} "
          f"deg ({100 * y['within_three_sigma']:.2f} % inside)   paper +-7.91 deg (97.90 %)")
    print(f"  pitch change: mean {p['mean_deg']:+.3f} deg, 3 sigma +-{p['three_sigma_deg']:.2f} "
          f"deg ({100 * p['within_three_sigma']:.2f} % inside)   paper +-7.94 deg (98.00 %)")
    if result["max_bend_matching_paper_deg"] is not None:
        print(f"  kinematic sensitivity: the paper's spread corresponds to a bending limit of "
              f"{result['max_bend_matching_paper_deg']:.1f} deg per section")
    return 0
