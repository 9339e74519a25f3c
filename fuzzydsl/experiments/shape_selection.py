"""``fuzzydsl experiment shape-selection``: the paper's Fig. 8 (δ5/δ6 choose the shape).

(a) From the straight (singular) start, the FLC is run on the plant towards one tip target
    with each pair of singularity offsets ``(δ5, δ6)`` of a sweep (``--delta5`` values, each
    with ``--delta6``, and the same with the signs of a second category): the offsets decide
    which of the many shapes reaching the target the robot settles in. JSON ``delta5_sweep``:
    ``{delta5_mm, delta6_mm, category, section_ends_mm, tip_error_mm}`` (true, simulated
    state at the end); ``distinct_shapes`` counts shapes whose middle-section ends are more
    than :data:`DISTINCT_MM` apart.
(b) Obstacles (``sphere:X,Y,Z,R`` or ``cylinder:X,Y,R`` — vertical, infinite — on the
    command line, repeatable, or a ``--scene FILE.yaml`` with ``obstacles: [{sphere: [x, y,
    z, r]}, {cylinder: [x, y, r]}]``; a default scene otherwise) and a tip path; every
    ``(δ5, δ6)`` of the sweep is run along the path and the one whose simulated backbone
    (a tube of the robot's outer radius around the true PCC shape of the plant) keeps the
    largest clearance while the tip follows (RMSE within :data:`TIP_RMSE_MM`) is chosen.
    JSON ``obstacle``: ``{delta5_mm, delta6_mm, min_clearance_mm, tip_rmse_mm}`` and every
    candidate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path as FsPath
from typing import Any

import numpy as np

from fuzzydsl.errors import FzError, Span
from fuzzydsl.experiments.progress import Progress
from fuzzydsl.experiments.progress import add_argument as add_progress_argument
from fuzzydsl.robot import kinematics
from fuzzydsl.robot.config import RobotConfig

HELP = "Fig. 8: delta5/delta6 choose the robot's shape; obstacle avoidance"
DEFAULT_TARGET = (10.0, 0.0, 161.0)
DEFAULT_DELTA5 = (-0.02, -0.5, -1.0, -2.0, -3.0, 1.0, 3.0)
DEFAULT_DELTA6 = -0.02
#: Two end-of-middle-section positions farther apart than this are different shapes (mm).
DISTINCT_MM = 2.0
TIP_RMSE_MM = 0.3
SETTLE_S = 8.0


@dataclass(frozen=True)
class Obstacle:
    """A sphere (centre ``(x, y, z)``, radius) or a vertical cylinder (axis at ``(x, y)``)."""

    kind: str
    centre: tuple[float, ...]
    radius: float

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance (mm) of points ``(..., 3)`` from the obstacle's surface (< 0 inside)."""
        c = np.asarray(self.centre)
        if self.kind == "sphere":
            return np.linalg.norm(points - c, axis=-1) - self.radius
        return np.hypot(points[..., 0] - c[0], points[..., 1] - c[1]) - self.radius

    def as_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "centre_mm": list(self.centre), "radius_mm": self.radius}


#: The default scene: a vertical post beside the robot where the default offsets' shape
#: (category I towards the default target) puts its middle section (y < 0), so that the
#: offsets have to choose another shape.
DEFAULT_SCENE: tuple[Obstacle, ...] = (Obstacle("cylinder", (1.0, -15.0), 3.0),)


def parse_obstacle(text: str, where: str = "--obstacle") -> Obstacle:
    """``sphere:X,Y,Z,R`` or ``cylinder:X,Y,R`` (mm)."""
    kind, _, rest = text.partition(":")
    kind = kind.strip().lower()
    try:
        vals = [float(v) for v in rest.split(",")]
    except ValueError:
        vals = []
    need = {"sphere": 4, "cylinder": 3}.get(kind)
    if need is None or len(vals) != need or not all(math.isfinite(v) for v in vals) \
            or vals[-1] <= 0:
        raise FzError(f"bad obstacle '{text}'", Span(where),
                      hint="write sphere:X,Y,Z,R or cylinder:X,Y,R (mm, radius > 0)")
    return Obstacle(kind, tuple(vals[:-1]), vals[-1])


def load_scene(filename: str) -> tuple[Obstacle, ...]:
    """Obstacles from a YAML file ``obstacles: [{sphere: [x, y, z, r]}, {cylinder: [...]}]``."""
    import yaml

    try:
        doc = yaml.safe_load(FsPath(filename).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FzError(f"scene file not found: {filename}", Span(filename)) from None
    except yaml.YAMLError as err:
        raise FzError(f"bad YAML in {filename}: {err}", Span(filename)) from None
    items = doc.get("obstacles") if isinstance(doc, dict) else None
    if not isinstance(items, list) or not items:
        raise FzError("a scene needs a non-empty 'obstacles' list", Span(filename),
                      hint="obstacles: [{sphere: [x, y, z, r]}, {cylinder: [x, y, r]}]")
    out = []
    for k, item in enumerate(items):
        if not (isinstance(item, dict) and len(item) == 1):
            raise FzError(f"obstacle {k}: expected one key 'sphere' or 'cylinder'",
                          Span(filename))
        (kind, vals), = item.items()
        if not isinstance(vals, list):
            raise FzError(f"obstacle {k}: expected a list of numbers", Span(filename))
        out.append(parse_obstacle(f"{kind}:{','.join(str(v) for v in vals)}",
                                  f"{filename}: obstacle {k}"))
    return tuple(out)


def with_offsets(robot: RobotConfig, d5: float, d6: float) -> RobotConfig:
    """``robot`` with the singularity offsets ``(δ5, δ6)``."""
    return replace(robot, controller=replace(robot.controller, delta5_mm=d5, delta6_mm=d6))


def clearance(robot: RobotConfig, bend: np.ndarray, obstacles: tuple[Obstacle, ...]
              ) -> np.ndarray:
    """Smallest distance (mm) between the robot's surface (a tube of its outer radius around
    the backbone of bends ``(..., 3, 2)``) and any obstacle, ``(...)``."""
    pts = kinematics.backbone(bend, robot.geometry.lengths_mm, 20)
    r = robot.geometry.outer_diameter_mm / 2
    d = np.min([ob.distance(pts).min(axis=-1) for ob in obstacles], axis=0)
    return d - r


def sweep(robot: RobotConfig, target: np.ndarray, offsets: list[tuple[float, float]],
          seed: int = 0, settle_s: float = SETTLE_S, progress: Any = None
          ) -> list[dict[str, Any]]:
    """(a): from straight, each offset pair towards ``target``; the final true shapes.
    ``progress``: a :class:`~fuzzydsl.experiments.progress.Progress` over the runs."""
    from fuzzydsl.control.shape import category
    from fuzzydsl.experiments.paths import TipPath

    path = TipPath("hold", np.array([0.0, 1.0]), np.stack([target, target]), np.zeros(2),
                   np.zeros(2))
    out = []
    for d5, d6 in offsets:
        rob = with_offsets(robot, d5, d6)
        _announce(progress, f"(a) d5={d5:g} d6={d6:g}")
        res, state = _run(rob, path, seed, settle_s)
        _done(progress)
        v = res[1]
        try:
            cat = category(float(v[0]), float(v[1]))
        except ValueError:
            cat = "-"
        out.append({"delta5_mm": d5, "delta6_mm": d6, "category": cat,
                    "section_ends_mm": [[float(x) for x in row] for row in state[0]],
                    "bend": [[float(x) for x in row] for row in state[1]],
                    "tip_error_mm": float(np.linalg.norm(state[0][-1] - target))})
    return out


def _run(robot: RobotConfig, path: Any, seed: int, lead_in_s: float,
         obstacles: tuple[Obstacle, ...] = ()) -> tuple[Any, Any]:
    """One FLC run from straight along ``path`` (lead-in ``lead_in_s``); returns ((metrics,
    final middle ideal displacement, min clearance over the scored part), (final section
    ends, final bends))."""
    from fuzzydsl.control.flc import Feedback, FuzzyController, Target
    from fuzzydsl.experiments.path_following import RunResult, metrics, targets
    from fuzzydsl.sim import Plant

    ctrl = FuzzyController(robot)
    t, pos, pitch, yaw = targets(robot, path, lead_in_s, 2.0)
    t0 = float(t[0])
    plant = Plant(robot, batch=1, seed=seed)
    meas, state = plant.reset()
    cs, _ = ctrl.reset(1)
    n = len(t)
    actual = np.empty((n, 3))
    bends = np.empty((n, 3, 2))
    actual[0] = state.tip_position_mm[0]
    bends[0] = state.bend[0]
    for i in range(n - 1):
        fb = Feedback(meas.tip_position_mm, meas.pitch_deg, meas.yaw_deg)
        cs, motor = ctrl.step(cs, fb, Target(pos[i], pitch[i], yaw[i]))
        meas, state = plant.step(motor[0], float(t[i + 1] - t0))
        actual[i + 1] = state.tip_position_mm[0]
        bends[i + 1] = state.bend[0]
    err = np.linalg.norm(actual - pos, axis=1)
    res = RunResult("flc", path.name, t, pos, actual, actual, err, np.zeros(n), np.zeros(n),
                    pitch, yaw, [], None, 0.0)
    m = metrics(res)
    on = t >= 0
    clear = float(clearance(robot, bends[on], obstacles).min()) if obstacles else None
    ends = kinematics.forward(bends[-1], robot.geometry.lengths_mm).section_ends
    return (m, cs.ideal_mm[0, 1], clear, bends), (ends, bends[-1])


def distinct_shapes(entries: list[dict[str, Any]]) -> int:
    """Number of shapes whose middle-section ends are more than DISTINCT_MM apart (greedy)."""
    reps: list[np.ndarray] = []
    for e in entries:
        p = np.array(e["section_ends_mm"][1])
        if all(np.linalg.norm(p - q) > DISTINCT_MM for q in reps):
            reps.append(p)
    return len(reps)


def avoid(robot: RobotConfig, path: Any, offsets: list[tuple[float, float]],
          obstacles: tuple[Obstacle, ...], seed: int = 0, progress: Any = None
          ) -> tuple[dict[str, Any], list[Any]]:
    """(b): every offset pair along ``path``; the chosen one and all candidates."""
    cands = []
    runs = []
    for d5, d6 in offsets:
        _announce(progress, f"(b) d5={d5:g} d6={d6:g}")
        (m, _v, clear, bends), _ = _run(with_offsets(robot, d5, d6), path, seed, SETTLE_S,
                                        obstacles)
        _done(progress)
        cands.append({"delta5_mm": d5, "delta6_mm": d6, "min_clearance_mm": clear,
                      "tip_rmse_mm": m["rmse_mm"]})
        runs.append(bends)
    ok = [c for c in cands if c["tip_rmse_mm"] is not None and c["tip_rmse_mm"] <= TIP_RMSE_MM]
    pool = ok or cands
    best = max(pool, key=lambda c: c["min_clearance_mm"])
    return {**best, "cleared": best["min_clearance_mm"] > 0, "candidates": cands,
            "obstacles": [o.as_json() for o in obstacles]}, runs


def _announce(progress: Any, label: str) -> None:
    if progress is not None:
        progress.run(label)


def _done(progress: Any) -> None:
    if progress is not None and progress.steps is not None:
        progress.steps(1)


def default_path() -> Any:
    """The tip path of (b): a 4 mm circle about the sweep's target, 20 s."""
    from fuzzydsl.experiments.paths import _sampled

    cx, cy, cz = DEFAULT_TARGET
    w = 2 * math.pi / 20.0

    def fn(t: np.ndarray) -> np.ndarray:
        return np.stack([cx + 4.0 * np.cos(w * t) - 4.0, cy + 4.0 * np.sin(w * t),
                         np.full_like(t, cz)], -1)

    return _sampled("obstacle-circle", "4 mm circle through the target, 20 s", 20.0, 100.0, fn)


def figure(robot: RobotConfig, data: dict[str, Any], obstacles: tuple[Obstacle, ...],
           chosen_bends: np.ndarray | None, out: str) -> None:
    """(a) the sweep's shapes, side and top view; (b) the scene and the chosen shape."""
    from fuzzydsl.experiments.figures import _plt, _save

    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(15, 5))
    cmap = plt.get_cmap("viridis")
    sw = data["delta5_sweep"]
    for k, e in enumerate(sw):
        pts = kinematics.backbone(np.array(e["bend"]), robot.geometry.lengths_mm, 20)
        c = cmap(k / max(1, len(sw) - 1))
        lab = f"d5={e['delta5_mm']:g}, d6={e['delta6_mm']:g} ({e['category']})"
        axes[0].plot(pts[:, 0], pts[:, 2], color=c, lw=1.5, label=lab)
        axes[1].plot(pts[:, 0], pts[:, 1], color=c, lw=1.5, label=lab)
    axes[0].set_title("(a) side view: shape per offset")
    axes[1].set_title("(a) top view")
    axes[0].set_xlabel("x (mm)")
    axes[0].set_ylabel("z (mm)")
    axes[1].set_xlabel("x (mm)")
    axes[1].set_ylabel("y (mm)")
    axes[1].legend(fontsize=6)
    ax = axes[2]
    for ob in obstacles:
        c = ob.centre
        ax.add_patch(plt.Circle((c[0], c[1]), ob.radius, color="0.6", alpha=0.6))
    if chosen_bends is not None:
        pts = kinematics.backbone(chosen_bends[:: max(1, len(chosen_bends) // 30)],
                                  robot.geometry.lengths_mm, 20)
        for p in pts:
            ax.plot(p[:, 0], p[:, 1], color="tab:blue", lw=0.5, alpha=0.5)
    ob = data["obstacle"]
    ax.set_title(f"(b) top view: d5={ob['delta5_mm']:g}, d6={ob['delta6_mm']:g}: clearance "
                 f"{ob['min_clearance_mm']:.2f} mm, tip RMSE {ob['tip_rmse_mm']:.3f} mm",
                 fontsize=9)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    for a in axes:
        a.set_aspect("equal", adjustable="datalim")
        a.grid(True, lw=0.3)
    fig.tight_layout()
    _save(fig, out)


def _floats(text: str, where: str) -> list[float]:
    try:
        vals = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        vals = []
    if not vals or not all(math.isfinite(v) for v in vals):
        raise FzError(f"bad list '{text}'", Span(where), hint="comma-separated mm values")
    return vals


def add_arguments(parser: Any) -> None:
    """Options of ``fuzzydsl experiment shape-selection``."""
    parser.add_argument("--target", default=",".join(f"{v:g}" for v in DEFAULT_TARGET),
                        metavar="X,Y,Z", help="tip target of the sweep (default %(default)s)")
    parser.add_argument("--delta5", default=",".join(f"{v:g}" for v in DEFAULT_DELTA5),
                        metavar="LIST", help="delta5 values, mm (default %(default)s)")
    parser.add_argument("--delta6", default=f"{DEFAULT_DELTA6:g}", metavar="LIST",
                        help="delta6 values, mm; every pair is run (default %(default)s)")
    parser.add_argument("--obstacle", action="append", default=[],
                        metavar="sphere:X,Y,Z,R|cylinder:X,Y,R",
                        help="an obstacle (repeatable; default: a post beside the robot)")
    parser.add_argument("--scene", metavar="FILE.yaml", help="obstacles from a YAML file")
    add_progress_argument(parser)


def run(args: Any) -> int:
    """``fuzzydsl experiment shape-selection``."""
    from fuzzydsl.cli.experiment import robot_from_args, write_json
    from fuzzydsl.experiments.configurations import parse_target

    robot = robot_from_args(args)
    target = parse_target(args.target)
    offsets = [(d5, d6) for d6 in _floats(args.delta6, "--delta6")
               for d5 in _floats(args.delta5, "--delta5")]
    obstacles: tuple[Obstacle, ...] = tuple(parse_obstacle(o) for o in args.obstacle)
    if args.scene:
        obstacles = obstacles + load_scene(args.scene)
    if not obstacles:
        obstacles = DEFAULT_SCENE
    bar = Progress(2 * len(offsets), f"shape-selection ({robot.plant.model} plant)",
                   not args.no_progress, unit="run")
    with bar:
        sw = sweep(robot, target, offsets, args.seed, progress=bar)
        ob, runs = avoid(robot, default_path(), offsets, obstacles, args.seed, progress=bar)
    n = distinct_shapes(sw)
    print(f"(a) delta5 sweep towards ({args.target}) from straight: {n} distinct shapes")
    for e in sw:
        mid = e["section_ends_mm"][1]
        print(f"  d5={e['delta5_mm']:+g} d6={e['delta6_mm']:+g} mm: category {e['category']}, "
              f"middle end ({mid[0]:.1f}, {mid[1]:.1f}, {mid[2]:.1f}) mm, tip error "
              f"{e['tip_error_mm']:.3f} mm")
    print(f"(b) obstacles {', '.join(f'{o.kind} {o.centre} r={o.radius:g}' for o in obstacles)}:")
    for c in ob["candidates"]:
        print(f"  d5={c['delta5_mm']:+g} d6={c['delta6_mm']:+g}: clearance "
              f"{c['min_clearance_mm']:.2f} mm, tip RMSE {c['tip_rmse_mm']:.3f} mm")
    print(f"  chosen d5={ob['delta5_mm']:g}, d6={ob['delta6_mm']:g}: min clearance "
          f"{ob['min_clearance_mm']:.2f} mm ({'cleared' if ob['cleared'] else 'NOT cleared'}), "
          f"tip RMSE {ob['tip_rmse_mm']:.3f} mm")
    data = {"robot": robot.name, "target_mm": [float(x) for x in target],
            "delta5_sweep": sw, "distinct_shapes": n, "obstacle": ob}
    write_json(args.json, data)
    if args.plot:
        k = next(i for i, c in enumerate(ob["candidates"])
                 if (c["delta5_mm"], c["delta6_mm"]) == (ob["delta5_mm"], ob["delta6_mm"]))
        figure(robot, data, obstacles, runs[k], args.plot)
    return 0
