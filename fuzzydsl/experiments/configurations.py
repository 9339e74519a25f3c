"""``fuzzydsl experiment configurations``: the paper's Fig. 4 (two shapes, one tip pose).

The same tip position with the tip upright is reached by many shapes of the 3-section robot
(the redundancy Section III.B resolves with the shape categories of Table I). This experiment
finds them with the robot's PCC kinematics: damped least-squares inverse kinematics
(:class:`fuzzydsl.control.pcc.PccController.solve`, tip section keeping the tip upright)
started from many seeds spread over the base/middle bending directions, keeps the solutions
within every section's bending limit that reach the target, groups them by the Table I
category of the middle section, and reports one configuration for each of two categories
(I and IV as in the paper when both exist). JSON ``configurations``: a list of ``{category,
tip_position_mm, bend, section_ends_mm}`` (bend: ``(3, 2)`` bend vectors in rad, module
``fuzzydsl.robot.kinematics``); the figure draws them in side and top views, base to tip
dark to light.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from fuzzydsl.errors import FzError, Span
from fuzzydsl.robot import kinematics
from fuzzydsl.robot.config import RobotConfig

HELP = "Fig. 4: two configurations of different shape categories reaching one tip pose"
DEFAULT_TARGET = (12.0, 6.0, 160.0)
#: A solution counts when its tip is this close to the target (mm).
REACHED_MM = 0.05
PREFERRED: tuple[str, ...] = ("I", "IV", "II", "III")


def middle_category(bend: np.ndarray, radius: float) -> str:
    """Table I category of the middle section of bends ``(3, 2)`` (its ideal displacement
    ``(dl5, dl6) = -r w_mid``)."""
    from fuzzydsl.control.shape import category

    v = kinematics.ideal_from_bend(bend[1], radius)
    return category(float(v[0]), float(v[1]))


def solve_configurations(robot: RobotConfig, target: np.ndarray, n_seeds: int = 48,
                         seed: int = 0) -> list[dict[str, Any]]:
    """Every distinct upright solution found for ``target`` within the limits, one per
    category (the one whose bends are smallest), as JSON-able dicts."""
    from fuzzydsl.control.pcc import PccController, full_bend

    pcc = PccController(robot)
    rng = np.random.default_rng(seed)
    lim = np.array([math.radians(s.max_bending_deg) for s in robot.geometry.sections])
    th = rng.uniform(0.1, 0.9, (n_seeds, 2)) * lim[:2]
    ph = rng.uniform(0.0, 2 * math.pi, (n_seeds, 2))
    q0 = np.stack([th[:, 0] * np.cos(ph[:, 0]), th[:, 0] * np.sin(ph[:, 0]),
                   th[:, 1] * np.cos(ph[:, 1]), th[:, 1] * np.sin(ph[:, 1])], -1)
    tgt = np.broadcast_to(np.asarray(target, float), (n_seeds, 3))
    axis = np.broadcast_to(np.array([0.0, 0.0, 1.0]), (n_seeds, 3))
    q = q0
    for _ in range(4):  # the pull towards the seed keeps each start in its own family
        q = pcc.solve(q, q0, tgt, axis, 40)
    w = full_bend(q, axis)
    pose = kinematics.forward(w, robot.geometry.lengths_mm)
    err = np.linalg.norm(pose.tip_position - tgt, axis=1)
    theta = np.hypot(w[..., 0], w[..., 1])
    ok = (err < REACHED_MM) & (theta <= lim + 1e-9).all(axis=1)
    best: dict[str, tuple[float, int]] = {}
    r = robot.geometry.cable_hole_radius_mm
    for i in np.flatnonzero(ok):
        try:
            cat = middle_category(w[i], r)
        except ValueError:
            continue
        size = float(theta[i].max())
        if cat not in best or size < best[cat][0]:
            best[cat] = (size, int(i))
    out = []
    for cat in PREFERRED:
        if cat in best:
            i = best[cat][1]
            out.append({"category": cat,
                        "tip_position_mm": [float(x) for x in pose.tip_position[i]],
                        "bend": [[float(x) for x in row] for row in w[i]],
                        "bending_deg": [float(x) for x in np.degrees(theta[i])],
                        "section_ends_mm": [[float(x) for x in row]
                                            for row in pose.section_ends[i]]})
    return out


def figure(robot: RobotConfig, configs: list[dict[str, Any]], out: str) -> None:
    """Side (x-z) and top (x-y) views of the configurations, base to tip dark to light."""
    from fuzzydsl.experiments.figures import _plt, _save

    plt = _plt()
    fig, (side, top) = plt.subplots(1, 2, figsize=(10, 5))
    cmaps = ["Blues", "Oranges", "Greens", "Purples"]
    n = 20
    for k, c in enumerate(configs):
        pts = kinematics.backbone(np.array(c["bend"]), robot.geometry.lengths_mm, n)
        cmap = plt.get_cmap(cmaps[k % len(cmaps)])
        for s in range(3):
            seg = pts[s * n: (s + 1) * n + 1]
            colour = cmap(0.95 - 0.25 * s)
            lab = f"configuration {k + 1} (category {c['category']})" if s == 0 else None
            side.plot(seg[:, 0], seg[:, 2], color=colour, lw=4, label=lab)
            top.plot(seg[:, 0], seg[:, 1], color=colour, lw=4, label=lab)
        ends = np.array(c["section_ends_mm"])
        side.plot(ends[:, 0], ends[:, 2], "o", color="k", ms=3)
        top.plot(ends[:, 0], ends[:, 1], "o", color="k", ms=3)
    side.set_xlabel("x (mm)")
    side.set_ylabel("z (mm)")
    side.set_title("side view")
    top.set_xlabel("x (mm)")
    top.set_ylabel("y (mm)")
    top.set_title("top view")
    for ax in (side, top):
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, out)


def parse_target(text: str) -> np.ndarray:
    """``X,Y,Z`` in mm."""
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        vals = []
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        raise FzError(f"bad target '{text}'", Span("--target"), hint="write X,Y,Z in mm")
    return np.array(vals)


def add_arguments(parser: Any) -> None:
    """Options of ``fuzzydsl experiment configurations``."""
    parser.add_argument("--target", default=",".join(f"{v:g}" for v in DEFAULT_TARGET),
                        metavar="X,Y,Z", help="tip position (mm), tip upright "
                                              "(default %(default)s)")


def run(args: Any) -> int:
    """``fuzzydsl experiment configurations``."""
    from fuzzydsl.cli.experiment import robot_from_args, write_json

    robot = robot_from_args(args)
    target = parse_target(args.target)
    found = solve_configurations(robot, target, seed=args.seed)
    if len(found) < 2:
        raise FzError(f"found {len(found)} shape categories reaching {args.target} upright "
                      "within the bending limits; Fig. 4 needs two", Span("--target"),
                      hint="try a target nearer the axis or lower")
    configs = found[:2]
    gap = float(np.linalg.norm(np.subtract(configs[0]["tip_position_mm"],
                                           configs[1]["tip_position_mm"])))
    for k, c in enumerate(configs, 1):
        print(f"configuration {k}: category {c['category']}, tip "
              f"({', '.join(f'{x:.2f}' for x in c['tip_position_mm'])}) mm, bending "
              f"{', '.join(f'{x:.1f}' for x in c['bending_deg'])} deg")
    print(f"tips {gap:.4f} mm apart; categories found: {', '.join(f['category'] for f in found)}")
    write_json(args.json, {"robot": robot.name, "target_mm": [float(x) for x in target],
                           "tip_distance_mm": gap, "categories_found":
                           [f["category"] for f in found], "configurations": configs})
    if args.plot:
        figure(robot, configs, args.plot)
    return 0
