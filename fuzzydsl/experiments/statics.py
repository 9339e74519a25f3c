r"""``fuzzydsl experiment statics``: the static shape of a tendon-driven robot (Cosserat rod).

``--robot FILE --tension-n T1,...,Tn [--tip-force-n FX,FY,FZ] [--tip-moment-nmm MX,MY,MZ]
[--friction-mu MU [--sliding pull|release] [--routing-wrap-deg DEG]] [--json OUT]
[--plot OUT.png]``. Tensions are in N in the YAML's tendon order (a full robot such as cr3: its
cables l1..l12), forces in the base frame; gravity as the robot file says.

Friction: with ``--friction-mu`` the tensions are those at the motor end, and the cables slide
through the disks in the direction ``--sliding`` says: ``pull`` (being pulled in, the loading
branch: the tension drops towards the anchor by the capstan law
:math:`T e^{-\mu\psi}`, :math:`\psi` the wrap angle of the routing plus the rod's own
bending up to that point) or ``release`` (paid out, the unloading branch: it rises,
:math:`T e^{+\mu\psi}`). The two branches bound the hysteresis of the robot at those motor
tensions; a cable that sticks lies between them. The JSON then also has the tension each
tendon has left at its anchor. The JSON
has ``tip_position_mm``, ``tip_rotation`` (3 x 3, rows), ``converged`` / ``diverged``, the
backbone points, the base strains ``v``, ``u`` (``base_strains``), the tendon displacements
(change of each tendon's path length) and the constant-curvature shape for those
displacements (per section, least squares of the arc model), which the plot draws for
comparison. A solve that does not converge is reported as such (exit
code 2, ``diverged: true``, no tip position).
"""

from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzydsl.errors import FzError, Span

HELP = "static shape under tendon tensions and a tip force (Cosserat rod)"
#: ``--sliding`` values and their sliding state sigma (+1: tension drops towards the anchor).
SLIDING = {"pull": 1.0, "release": -1.0}

Array = NDArray[np.float64]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of this experiment."""
    parser.add_argument("--tension-n", required=True, metavar="T1,...,Tn",
                        help="tendon tensions in N, in the robot file's tendon order")
    parser.add_argument("--tip-force-n", default="0,0,0", metavar="FX,FY,FZ",
                        help="force at the tip in the base frame, N (default 0,0,0)")
    parser.add_argument("--tip-moment-nmm", default="0,0,0", metavar="MX,MY,MZ",
                        help="moment at the tip in the base frame, N mm (default 0,0,0)")
    parser.add_argument("--friction-mu", type=float, default=0.0, metavar="MU",
                        help="capstan friction coefficient of the cables in the disks; the "
                             "tensions are then the motor-end ones (default 0: none)")
    parser.add_argument("--sliding", choices=SLIDING, default="pull",
                        help="direction the cables slide with friction: pull (pulled in, "
                             "tension drops towards the anchor) or release (paid out, it "
                             "rises); default pull")
    parser.add_argument("--routing-wrap-deg", type=float, default=0.0, metavar="DEG",
                        help="wrap angle of the cables between the motors and the rod's base, "
                             "deg (default 0)")


def parse_numbers(text: str, option: str, count: int | None = None) -> list[float]:
    """``"1,2.5,3"`` -> floats; an ``FzError`` naming ``option`` otherwise."""
    try:
        values = [float(x) for x in text.replace(" ", "").split(",") if x != ""]
    except ValueError:
        raise FzError(f"{option} must be comma-separated numbers, got '{text}'",
                      Span(option)) from None
    if not all(math.isfinite(v) for v in values):
        raise FzError(f"{option} must be finite numbers, got '{text}'", Span(option))
    if count is not None and len(values) != count:
        raise FzError(f"{option} needs {count} numbers, got {len(values)}", Span(option))
    return values


def cc_bends(model: Any, displacements: Array) -> Array:
    """Per-section bend vectors ``(n_sections, 2)`` of the constant-curvature arc model that
    fit tendon displacements ``(nt,)`` best: ``Δl_i = -r_i c_i · sum_{s <= end_i} w_s``."""
    n_sec = model.section_lengths.size
    a = np.zeros((model.n_tendons, 2 * n_sec))
    for i in range(model.n_tendons):
        for s in range(model.tendon_end_section[i] + 1):
            a[i, 2 * s:2 * s + 2] = -model.r[i, :2]
    sol, *_ = np.linalg.lstsq(a, displacements, rcond=None)
    return sol.reshape(n_sec, 2)


def cc_backbone(model: Any, bends: Array, points_per_section: int = 20) -> Array:
    """Points of the constant-curvature shape with section ``bends``."""
    from fuzzydsl.robot.kinematics import backbone

    return backbone(bends, model.section_lengths, points_per_section)


def solve_statics(robot: Any, tensions: list[float], tip_force: list[float],
                  tip_moment: list[float] | None = None, friction_mu: float = 0.0,
                  sliding: str = "pull", routing_wrap_deg: float = 0.0) -> dict[str, Any]:
    """The statics result as JSON-ready data (see the module docstring)."""
    from fuzzydsl.sim.cosserat import RodSolver, gravity_vector, rod_model

    model = rod_model(robot)
    if len(tensions) != model.n_tendons:
        raise FzError(f"--tension-n needs {model.n_tendons} tensions (tendons "
                      f"{', '.join(model.tendon_names)}), got {len(tensions)}",
                      Span("--tension-n"))
    if any(t < 0 for t in tensions):
        raise FzError("--tension-n: a tendon can only pull; tensions must not be negative",
                      Span("--tension-n"))
    if not (math.isfinite(friction_mu) and friction_mu >= 0.0):
        raise FzError(f"--friction-mu must be a number >= 0, got {friction_mu}",
                      Span("--friction-mu"))
    if not (math.isfinite(routing_wrap_deg) and 0.0 <= routing_wrap_deg <= 3600.0):
        raise FzError(f"--routing-wrap-deg must be between 0 and 3600, got {routing_wrap_deg}",
                      Span("--routing-wrap-deg"))
    if sliding not in SLIDING:
        raise FzError(f"--sliding must be one of {', '.join(SLIDING)}, got '{sliding}'",
                      Span("--sliding"))
    if hasattr(robot, "plant"):
        g = gravity_vector(robot.plant.gravity_m_per_s2, robot.plant.gravity_direction)
    else:
        g = gravity_vector(robot.gravity_m_per_s2, robot.gravity_direction)
    sol = RodSolver(model).solve_tensions(tensions, tip_force, tip_moment or (0, 0, 0), g,
                                          friction=friction_mu, sliding=SLIDING[sliding],
                                          routing_wrap_rad=math.radians(routing_wrap_deg))
    data: dict[str, Any] = {
        "friction_mu": friction_mu, "sliding": sliding if friction_mu > 0 else None,
        "routing_wrap_deg": routing_wrap_deg,
        "robot": robot.name, "model": "cosserat", "tensions_n": list(tensions),
        "tendons": list(model.tendon_names), "tip_force_n": list(tip_force),
        "tip_moment_nmm": list(tip_moment or (0.0, 0.0, 0.0)), "gravity_m_per_s2": g.tolist(),
        "converged": sol.converged, "diverged": not sol.converged, "status": sol.status,
        "rod_integrations": sol.evaluations,
    }
    if not sol.converged:
        data.update(tip_position_mm=None, tip_rotation=None, backbone_mm=None)
        return data
    ends = model.section_end_nodes[model.tendon_end_section]
    disp = sol.path_lengths[ends, np.arange(model.n_tendons)] - model.tendon_lengths0
    bends = cc_bends(model, disp)
    data.update(
        tip_position_mm=sol.tip_position.tolist(),
        tip_rotation=sol.tip_rotation.tolist(),
        # the shooting unknowns' solution (v, then u in 1/mm, body frame): lets another solver
        # start from this equilibrium (tests/sim/tdcr_sweep.py's reference does)
        base_strains=sol.strains[0].tolist(),
        section_ends_mm=sol.positions[model.section_end_nodes].tolist(),
        backbone_mm=sol.positions.tolist(),
        disks_mm=sol.positions[model.disk_nodes].tolist(),
        tendon_displacements_mm=disp.tolist(),
        anchor_tensions_n=sol.rod_tensions[ends, np.arange(model.n_tendons)].tolist(),
        cc_bend_rad=bends.tolist(),
        cc_backbone_mm=cc_backbone(model, bends).tolist(),
    )
    data["cc_tip_position_mm"] = data["cc_backbone_mm"][-1]
    data["cc_tip_error_mm"] = float(np.linalg.norm(np.array(data["cc_tip_position_mm"])
                                                   - sol.tip_position))
    return data


def plot(data: dict[str, Any], out: str) -> None:
    """Backbone (Cosserat) and the constant-curvature shape, 3-D and two side views."""
    from fuzzydsl.experiments.figures import _plt, _save

    plt = _plt()
    fig = plt.figure(figsize=(12, 4.5))
    bb = np.array(data["backbone_mm"])
    cc = np.array(data["cc_backbone_mm"])
    disks = np.array(data["disks_mm"])
    ax = fig.add_subplot(1, 3, 1, projection="3d")
    ax.plot(bb[:, 0], bb[:, 1], bb[:, 2], color="tab:blue", label="Cosserat rod")
    ax.plot(cc[:, 0], cc[:, 1], cc[:, 2], "--", color="tab:red",
            label="constant curvature (same tendon displacements)")
    ax.scatter(disks[:, 0], disks[:, 1], disks[:, 2], s=6, color="tab:blue")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.legend(loc="upper left", fontsize=7)
    for k, (i, j, name) in enumerate(((0, 2, "x-z"), (1, 2, "y-z"))):
        a2 = fig.add_subplot(1, 3, 2 + k)
        a2.plot(bb[:, i], bb[:, j], color="tab:blue")
        a2.plot(cc[:, i], cc[:, j], "--", color="tab:red")
        a2.plot(disks[:, i], disks[:, j], ".", color="tab:blue", ms=3)
        a2.set_aspect("equal", adjustable="datalim")
        a2.set_title(name)
        a2.set_xlabel(f"{'xyz'[i]} (mm)")
        a2.set_ylabel(f"{'xyz'[j]} (mm)")
    fig.suptitle(f"{data['robot']}: tensions {data['tensions_n']} N, tip force "
                 f"{data['tip_force_n']} N")
    fig.tight_layout()
    _save(fig, out)


def run(args: argparse.Namespace) -> int:
    """``fuzzydsl experiment statics``."""
    from fuzzydsl.cli.experiment import write_json
    from fuzzydsl.robot.rod_config import load_rod_robot

    robot = load_rod_robot(args.robot, args.overrides)
    tensions = parse_numbers(args.tension_n, "--tension-n")
    force = parse_numbers(args.tip_force_n, "--tip-force-n", 3)
    moment = parse_numbers(args.tip_moment_nmm, "--tip-moment-nmm", 3)
    data = solve_statics(robot, tensions, force, moment, args.friction_mu, args.sliding,
                         args.routing_wrap_deg)
    write_json(args.json, data)
    if not data["converged"]:
        print(f"{data['robot']}: the rod solve did not converge ({data['status']}); "
              "no shape reported (diverged: true)")
        return 2
    tip = data["tip_position_mm"]
    fric = (f", friction mu = {data['friction_mu']:g} sliding {data['sliding']}"
            if data["friction_mu"] > 0 else "")
    print(f"{data['robot']}: tip at ({tip[0]:.3f}, {tip[1]:.3f}, {tip[2]:.3f}) mm{fric} "
          f"(converged, {data['rod_integrations']} rod integrations); constant-curvature "
          f"shape for the same tendon displacements: tip {data['cc_tip_error_mm']:.2f} mm away")
    if args.plot:
        plot(data, args.plot)
    return 0
