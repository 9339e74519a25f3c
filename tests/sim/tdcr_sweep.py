"""Validation sweep of ``fuzzydsl experiment statics`` on robots/tdcr_demo.yaml against the
independent reference (tests/sim/rucker_reference.py).

The reference's robot is built here from the issue's description of TDCR-Modeling's demo
robot (two 200 mm segments, tendons at 10 mm and 90, -30, -150 deg, NiTi rod of radius 0.7 mm,
E = 54 GPa, G = E / 2.6), not from the YAML loader, so a wrong key or unit in the robot file
or its parsing shows up as a difference too. Our side is the CLI, run as a user runs it.

Cases (the issue's list): single tendons 1-8 N, S shapes (a segment-1 tendon with the two
segment-2 tendons opposite it), spatial shapes (a segment-1 and a segment-2 tendon in different
planes), tip forces up to 1 N alone and on bent shapes.

``python tests/sim/tdcr_sweep.py [--fast] [--out FILE]`` prints every case and the maximum
difference; tests/sim/test_tdcr_sweep.py runs the same code.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import rucker_reference  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "robots" / "tdcr_demo.yaml"

# TDCR-Modeling's demo robot, units N and mm
E_MPA = 54e3
G_MPA = E_MPA / 2.6
RO_MM = 0.7
LENGTHS = np.array([200.0, 200.0])
ANGLES_DEG = np.array([90.0, -30.0, -150.0, 90.0, -30.0, -150.0])
PITCH_MM = 10.0
END_SECTION = np.array([0, 0, 0, 1, 1, 1])


def reference_robot() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Diagonals of K_se, K_bt and the tendon offsets ``(6, 3)`` of the demo robot."""
    area = math.pi * RO_MM**2
    inertia = math.pi / 4.0 * RO_MM**4
    kse = np.array([G_MPA * area, G_MPA * area, E_MPA * area])
    kbt = np.array([E_MPA * inertia, E_MPA * inertia, 2.0 * G_MPA * inertia])
    ang = np.radians(ANGLES_DEG)
    r = np.stack([PITCH_MM * np.cos(ang), PITCH_MM * np.sin(ang), 0.0 * ang], axis=1)
    return kse, kbt, r


@dataclass(frozen=True)
class Case:
    kind: str
    tensions: tuple[float, ...]
    force: tuple[float, float, float]


def _tau(entries: dict[int, float]) -> tuple[float, ...]:
    return tuple(float(entries.get(i, 0.0)) for i in range(6))


def cases(fast: bool = False) -> list[Case]:
    """The sweep; ``fast``: a few of each kind (the default test run)."""
    out: list[Case] = []
    zero = (0.0, 0.0, 0.0)
    single = range(1, 9) if not fast else (3, 8)
    for tendon, t in itertools.product(range(6), single):
        if fast and tendon not in (0, 4):
            continue
        out.append(Case("single", _tau({tendon: t}), zero))
    s_pairs = [(2, 1), (4, 2), (6, 3), (4, 1), (8, 3), (8, 2)] if not fast else [(4, 2)]
    for prox, (t1, t2) in itertools.product(range(3), s_pairs):
        if fast and prox != 1:
            continue
        others = [3 + j for j in range(3) if j != prox]
        out.append(Case("S", _tau({prox: t1, others[0]: t2, others[1]: t2}), zero))
    spatial = [(2, 3), (4, 2), (6, 6), (1, 5)] if not fast else [(4, 2)]
    for prox, dist, (t1, t2) in itertools.product(range(3), range(3), spatial):
        if dist == prox or (fast and (prox, dist) != (0, 2)):
            continue
        out.append(Case("spatial", _tau({prox: t1, 3 + dist: t2}), zero))
    # tip forces: alone (sideways: a straight rod under an axial push would be buckling)
    # and on bent shapes, in several directions, up to 1 N
    alone = [(m * d[0], m * d[1], 0.0) for m in (0.1, 0.5, 1.0)
             for d in ((1, 0), (0, -1), (math.sqrt(0.5), math.sqrt(0.5)))]
    bent = [_tau({0: 4}), _tau({4: 4}), _tau({0: 4, 4: 2, 5: 2}), _tau({1: 2, 3: 3})]
    dirs = [(1, 0, 0), (0, -1, 0), (0, 1, 0), (0, 0, -1), (0, 0, 1), (0.6, -0.48, -0.64)]
    if fast:
        out.append(Case("force", _tau({}), alone[4]))
        out.append(Case("force", bent[2], (0.6, -0.48, -0.64)))
        return out
    out += [Case("force", _tau({}), f) for f in alone]
    for tau, d, m in itertools.product(bent, dirs, (0.5, 1.0)):
        out.append(Case("force", tau, tuple(m * x for x in d)))
    return out


def ours(case: Case, workdir: Path) -> dict:
    """``fuzzydsl experiment statics`` on the demo robot, its JSON."""
    from fuzzydsl.cli.main import main

    out = workdir / "statics.json"
    rc = main(["experiment", "statics", "--robot", str(DEMO),
               "--tension-n", ",".join(f"{t:g}" for t in case.tensions),
               "--tip-force-n", ",".join(f"{f:.17g}" for f in case.force), "--json", str(out)])
    data = json.loads(out.read_text())
    data["exit_code"] = rc
    return data


def compare(case: Case, workdir: Path) -> dict:
    """One case: our tip vs the reference's (mm), tip frames (max entry difference)."""
    data = ours(case, workdir)
    row = {"kind": case.kind, "tensions_n": list(case.tensions), "tip_force_n": list(case.force),
           "converged": bool(data["converged"]), "exit_code": data["exit_code"]}
    if not data["converged"]:
        return row
    kse, kbt, r = reference_robot()
    # our base strains are only the reference's start: its fsolve must close its own residual
    tip, rot, res = rucker_reference.solve(
        LENGTHS, kse, kbt, r, END_SECTION, np.array(case.tensions), np.array(case.force),
        np.zeros(3), np.array(data["base_strains"]), "rod_jump")
    row.update(reference_residual=res, tip_mm=data["tip_position_mm"],
               reference_tip_mm=tip.tolist(),
               tip_difference_mm=float(np.linalg.norm(tip - np.array(data["tip_position_mm"]))),
               rotation_difference=float(np.abs(rot - np.array(data["tip_rotation"])).max()))
    return row


def sweep(fast: bool = False, progress: bool = False) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        todo = cases(fast)
        for i, c in enumerate(todo):
            rows.append(compare(c, Path(tmp)))
            if progress:
                print(f"[{i + 1}/{len(todo)}] {c.kind} {c.tensions} {c.force}: "
                      f"{rows[-1].get('tip_difference_mm')}", file=sys.stderr, flush=True)
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fast", action="store_true", help="the default test run's subset")
    parser.add_argument("--out", help="write the rows as JSON")
    args = parser.parse_args()
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):   # the CLI's one-line summaries
        rows = sweep(args.fast, progress=True)
    for row in rows:
        d = row.get("tip_difference_mm")
        print(f"{row['kind']:8s} tau {row['tensions_n']} F {np.round(row['tip_force_n'], 3)}: "
              + (f"tip diff {d:.5f} mm, frame {row['rotation_difference']:.1e}, "
                 f"ref residual {row['reference_residual']:.1e}" if d is not None
                 else "NOT CONVERGED"))
    done = [r for r in rows if r["converged"]]
    worst = max(done, key=lambda r: r["tip_difference_mm"])
    print(f"{len(rows)} cases, {len(rows) - len(done)} not converged; max tip difference "
          f"{worst['tip_difference_mm']:.5f} mm ({worst['kind']} {worst['tensions_n']} "
          f"{worst['tip_force_n']}); max frame difference "
          f"{max(r['rotation_difference'] for r in done):.1e}; max reference residual "
          f"{max(r['reference_residual'] for r in done):.1e}")
    if args.out:
        Path(args.out).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
