"""The Cosserat plant under heavy sideways loads and on random robots it was never tuned for:
every robot either converges to a shape that is a true equilibrium (checked by a free-body
balance of the whole robot, which needs none of the solver's internals) or is reported
diverged (flag set, NaN pose, the rest of the batch unaffected) — never a traceback, never a
silent wrong number."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from fuzzydsl.robot import kinematics as kin
from fuzzydsl.robot import load_robot
from fuzzydsl.sim import Plant
from fuzzydsl.sim.cosserat import RodSolver

CR3 = Path(__file__).resolve().parents[2] / "robots" / "cr3.yaml"
SIDEWAYS = ["plant.model=cosserat", "plant.gravity_direction=[1.0, 0.0, 0.0]"]


def base_balance(model, sol, gravity: np.ndarray, tip_force: np.ndarray) -> tuple[float, float]:
    """Force (N) and moment (N mm) left over when the whole robot above its base is cut free:
    rod wrench from the base strains plus the cables' pull at the cut, against the rod's and
    disks' weights and the tip load, moments about the base. Relative to the load's size."""
    rot, p0 = sol.rotations[0], sol.positions[0]
    v, u = sol.strains[0, :3], sol.strains[0, 3:]
    n = rot @ (model.kse[0] * (v - [0.0, 0.0, 1.0]))
    m = rot @ (model.kbt[0] * u)
    for i in range(model.n_tendons):
        q = v + np.cross(u, model.r[i])
        t = rot @ q / np.linalg.norm(q)
        n = n + sol.rod_tensions[0, i] * t
        m = m + sol.rod_tensions[0, i] * np.cross(rot @ model.r[i], t)
    pts = sol.positions
    # each step's weight at its centroid: the cubic through the nodes with tangents dp/ds =
    # R v has it at the chord midpoint + h (p'_0 - p'_1) / 12 (exact to O(h^4))
    tangent = np.einsum("kij,kj->ki", sol.rotations, sol.strains[:, :3])
    centroid = (0.5 * (pts[1:] + pts[:-1])
                + model.h[:, None] * (tangent[:-1] - tangent[1:]) / 12.0)
    w = (model.mass_per_length * model.h)[:, None] * gravity
    wd = model.node_mass[:, None] * gravity
    force = w.sum(0) + wd.sum(0) + tip_force
    moment = (np.cross(centroid - p0, w).sum(0)
              + np.cross(pts - p0, wd).sum(0) + np.cross(pts[-1] - p0, tip_force))
    return (float(np.linalg.norm(n - force) / max(np.linalg.norm(force), 1e-3)),
            float(np.linalg.norm(m - moment) / max(np.linalg.norm(moment), 1e-3)))


def plant_solution(plant, b: int) -> SimpleNamespace:
    """Robot ``b``'s shape as the plant holds it: the nodes of its accepted solve and its
    solved cable tensions (the batch kernel's arrays when the batch is solved together)."""
    nt = plant.models[b].n_tendons
    if plant._batched:
        rec, x = plant._brec[b], plant._bx[b]
    else:
        rec, x = plant.solvers[b]._rec, plant.solvers[b]._x[True]
    _, route = plant._friction_inputs()
    rod_t = np.zeros((rec.shape[0], nt))
    rod_t[0] = x[3:3 + nt] * route[b]          # at the base: the routing's friction only
    return SimpleNamespace(positions=rec[:, 0:3], rotations=rec[:, 3:12].reshape(-1, 3, 3),
                           strains=rec[:, 15 + nt:21 + nt], rod_tensions=rod_t)


def check_plant(plant, st, mass: np.ndarray) -> np.ndarray:
    """Every robot of the batch: diverged (NaN, flagged) or its pose is an equilibrium: the
    whole robot balances in the shape the plant solved, with the tensions it solved."""
    p = plant.params
    div = np.asarray(st.diverged)
    for b in range(plant.batch):
        if div[b]:
            assert np.isnan(st.tip_position_mm[b]).all() and np.isnan(st.tension_n[b]).all()
            continue
        assert np.isfinite(st.tip_position_mm[b]).all()
        assert (st.tension_n[b] >= 0).all()
        sol = plant_solution(plant, b)
        np.testing.assert_allclose(st.tip_position_mm[b], sol.positions[-1], atol=1e-9)
        df, dm = base_balance(plant.models[b], sol, p.gravity[b], mass[b] * p.gravity[b])
        assert df < 1e-6 and dm < 1e-4, (b, df, dm)
    return div


@pytest.mark.slow
def test_heavy_sideways_tip_masses_balance_or_are_reported_diverged() -> None:
    """0.4 and 0.5 kg hung on cr3 with gravity along +X from the start, the robot then bent
    towards -X against the load: 0.4 kg converges (a balanced shape far over towards +X);
    whatever the heavier robot does it does cleanly. Gravity along -Y for one robot."""
    robots = [load_robot(CR3, SIDEWAYS + ["plant.tip_load.payload_kg=0.4"]),
              load_robot(CR3, SIDEWAYS + ["plant.tip_load.payload_kg=0.5"]),
              load_robot(CR3, ["plant.model=cosserat", "plant.gravity_direction=[0, -1, 0]",
                               "plant.tip_load.payload_kg=0.4"])]
    plant = Plant(robots)
    _, st = plant.reset()
    mass = np.array([0.4, 0.5, 0.4])
    div = check_plant(plant, st, mass)
    assert not div[0] and st.tip_position_mm[0, 0] > 90.0      # hangs far over towards +X
    assert not div[2] and st.tip_position_mm[2, 1] < -90.0
    v = np.zeros((3, 2))
    v[0] = 1.5, 0.0                                          # bend the base against the load
    u = kin.motor_from_ideal(v, robots[0])
    for k in range(1, 4):
        _, st = plant.step(u * k / 3)
        div = check_plant(plant, st, mass) | div
    assert np.array_equal(np.asarray(st.diverged), div)     # diverged stays diverged


def _random_robot(rng: np.random.Generator) -> tuple[list[str], float]:
    """A cr3 variant drawn inside and beyond its robustness ranges (E, Poisson ratio, payload
    rod, cables, friction, backlash, wrap, disks, rod radius, gravity direction, tip mass)."""
    g = rng.normal(size=3)
    g /= np.linalg.norm(g)
    mass = float(rng.uniform(0.0, 0.3))
    over = ["plant.model=cosserat", "sensor.noise=false",
            f"rod.backbone.youngs_modulus_gpa={rng.uniform(25.0, 90.0):.3f}",
            f"rod.backbone.poisson_ratio={rng.uniform(0.2, 0.45):.3f}",
            f"rod.backbone.extra_bending_stiffness_nmm2={rng.uniform(0.0, 150.0):.2f}",
            f"rod.backbone.outer_radius_mm={rng.uniform(0.35, 0.8):.3f}",
            f"plant.cable_stiffness_n_per_mm={rng.uniform(3.0, 60.0):.2f}",
            f"plant.cable_pretension_n={rng.uniform(2.0, 15.0):.2f}",
            f"plant.friction_coefficient={rng.uniform(0.0, 0.35):.3f}",
            f"plant.backlash_mm={rng.uniform(0.0, 0.5):.3f}",
            f"plant.routing_wrap_deg={rng.uniform(0.0, 180.0):.1f}",
            f"plant.hole_misalignment_deg={rng.uniform(0.0, 4.0):.2f}",
            f"plant.gravity_direction=[{g[0]:.4f}, {g[1]:.4f}, {g[2]:.4f}]",
            f"plant.tip_load.payload_kg={mass:.4f}"]
    for s in range(3):
        over.append(f"rod.sections.{s}.disks={int(rng.integers(3, 9))}")
    return over, round(mass, 4)


@pytest.mark.parametrize("seed", [11, 12])
def test_random_unseen_robots_balance_or_are_reported_diverged(seed: int) -> None:
    """Three random robots per seed, each in its own plant (different grids), driven through a
    bend of every section: each step is balanced or the robot is cleanly diverged."""
    rng = np.random.default_rng(seed)
    for _ in range(3):
        over, mass = _random_robot(rng)
        robot = load_robot(CR3, over)
        plant = Plant(robot)
        _, st = plant.reset()
        check_plant(plant, st, np.array([mass]))
        v = np.zeros((3, 2))
        for k in range(1, 4):
            v[k - 1] = rng.uniform(-2.0, 2.0, 2)
            _, st = plant.step(kin.motor_from_ideal(v, robot))
            check_plant(plant, st, np.array([mass]))


def test_random_statics_runs_report_converged_or_diverged(tmp_path, capsys) -> None:
    """``fuzzydsl experiment statics`` on random cr3 variants with random tensions and tip
    forces up to 2 N: exit 0 with a shape or exit 2 with ``diverged: true``, never a
    traceback; a converged shape is balanced."""
    from fuzzydsl.cli.main import main
    from fuzzydsl.robot.rod_config import load_rod_robot
    from fuzzydsl.sim.cosserat import gravity_vector, rod_model

    rng = np.random.default_rng(5)
    seen = set()
    for i in range(5):
        over, _ = _random_robot(rng)
        over = [o for o in over if o.startswith(("rod.", "plant.gravity"))]
        tau = np.round(rng.uniform(0.0, 12.0, 12) * (rng.random(12) < 0.5), 3)
        force = np.round(rng.normal(size=3) * rng.uniform(0.0, 2.0) / np.sqrt(3), 4)
        out = tmp_path / f"{i}.json"
        args = ["experiment", "statics", "--robot", str(CR3),
                "--tension-n", ",".join(f"{t:.3f}" for t in tau),
                "--tip-force-n=" + ",".join(f"{f:.4f}" for f in force), "--json", str(out)]
        for o in over:
            args += ["--set", o]
        rc = main(args)
        data = json.loads(out.read_text())
        seen.add(rc)
        assert rc in (0, 2) and data["converged"] == (rc == 0) and data["diverged"] == (rc == 2)
        if rc == 2:
            assert data["tip_position_mm"] is None
            continue
        robot = load_rod_robot(CR3, over)
        model = rod_model(robot)
        g = gravity_vector(robot.plant.gravity_m_per_s2, robot.plant.gravity_direction)
        sol = RodSolver(model).solve_tensions(tau, force, gravity=g)
        assert sol.converged
        np.testing.assert_allclose(data["tip_position_mm"], sol.tip_position, atol=1e-6)
        df, dm = base_balance(model, sol, g, force)
        assert df < 1e-6 and dm < 1e-4, (i, df, dm)
    assert 0 in seen
    capsys.readouterr()
