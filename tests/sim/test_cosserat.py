"""Cosserat-rod statics on robots/tdcr_demo.yaml (and cr3): physical facts and an independent
reference (Rucker & Webster's derivative form, tests/sim/rucker_reference.py)."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import rucker_reference  # noqa: E402  (tests/sim is on sys.path: rootdir-relative import)

from fuzzydsl.robot.rod_config import load_rod_robot
from fuzzydsl.sim.cosserat import RodSolver, rod_model

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "robots" / "tdcr_demo.yaml"
CR3 = ROOT / "robots" / "cr3.yaml"


@pytest.fixture(scope="module")
def demo():
    robot = load_rod_robot(DEMO)
    return robot, rod_model(robot)


@pytest.fixture(scope="module")
def demo_continuous():
    """tdcr_demo with the continuous termination (tdcr_demo.yaml uses TDCR-Modeling's
    rod_jump): one conservative body whose wrench balances everywhere."""
    robot = load_rod_robot(DEMO, ["rod.tendon_termination=continuous"])
    return robot, rod_model(robot)


def _ei(robot) -> float:
    bb = robot.rod.backbone
    return bb.youngs_modulus_gpa * 1e3 * bb.second_moment_mm4


def test_zero_tension_is_straight(demo) -> None:
    _, model = demo
    sol = RodSolver(model).solve_tensions(np.zeros(6))
    assert sol.converged
    np.testing.assert_allclose(sol.positions[:, :2], 0.0, atol=1e-12)
    np.testing.assert_allclose(sol.tip_position, [0, 0, 400.0], atol=1e-9)


@pytest.mark.parametrize("tension", [1.0, 4.0, 8.0])
def test_single_proximal_tendon_is_a_constant_curvature_arc(demo, tension: float) -> None:
    robot, model = demo
    sol = RodSolver(model).solve_tensions([tension, 0, 0, 0, 0, 0])
    assert sol.converged
    # the CC model: curvature tau r / EI towards the tendon (+Y), segment 2 straight
    k = tension * 10.0 / _ei(robot)
    s = model.node_s
    th = np.minimum(s, 200.0) * k
    y = (1 - np.cos(th)) / k + np.maximum(s - 200.0, 0) * np.sin(200 * k)
    z = np.sin(th) / k + np.maximum(s - 200.0, 0) * np.cos(200 * k)
    err = np.linalg.norm(sol.positions - np.stack([0 * s, y, z], axis=1), axis=1)
    assert err.max() < 0.1
    # and it really bends (the tolerance is far below the deflection)
    assert sol.tip_position[1] > 10 * tension


def test_equal_tensions_only_compress_axially(demo) -> None:
    robot, model = demo
    sol = RodSolver(model).solve_tensions([3, 3, 3, 2, 2, 2])
    assert sol.converged
    np.testing.assert_allclose(sol.positions[:, :2], 0.0, atol=1e-9)
    ea = robot.rod.backbone.youngs_modulus_gpa * 1e3 * robot.rod.backbone.area_mm2
    # segment 1 carries all six tendons (15 N), segment 2 the last three (6 N)
    expected = 400.0 - 200.0 * 15.0 / ea - 200.0 * 6.0 / ea
    assert sol.tip_position[2] == pytest.approx(expected, abs=1e-6)
    assert sol.tip_position[2] < 400.0 - 1e-3


@pytest.mark.parametrize("mu,sliding", [(0.0, 1.0), (0.3, 1.0), (0.3, -0.5)])
def test_equilibrium_residuals_vanish(demo_continuous, mu: float, sliding: float) -> None:
    """Rod-only wrench from the strains at every node vs a free-body balance of the distal part
    (with friction the local tensions vary along the rod; the balance must still close)."""
    _, model = demo_continuous
    f_tip = np.array([0.2, -0.3, 0.1])
    sol = RodSolver(model).solve_tensions([2.0, 0.0, 1.0, 0.0, 1.5, 0.0], tip_force=f_tip,
                                          friction=mu, sliding=sliding, routing_wrap_rad=0.5)
    assert sol.converged
    kse, kbt = model.kse[0], model.kbt[0]
    tip = sol.tip_position
    for node in range(0, model.h.size + 1, 5):
        rot, p = sol.rotations[node], sol.positions[node]
        v, u = sol.strains[node, :3], sol.strains[node, 3:]
        n_rod = rot @ (kse * (v - [0, 0, 1]))
        m_rod = rot @ (kbt * u)
        step = max(node - 1, 0)  # recorded node strains belong to the step ending there
        act = model.act[step] > 0
        n_tot, m_tot = n_rod.copy(), m_rod.copy()
        tau = sol.rod_tensions[node]
        for i in np.flatnonzero(act):
            q = v + np.cross(u, model.r[i])
            t = rot @ q / np.linalg.norm(q)
            n_tot += tau[i] * t
            m_tot += tau[i] * np.cross(rot @ model.r[i], t)
        # distal part: only the tip force acts on it (tendon forces are internal)
        np.testing.assert_allclose(n_tot, f_tip, atol=1e-6)
        np.testing.assert_allclose(m_tot, np.cross(tip - p, f_tip), atol=1e-4)


CASES = [
    # single tendons 1-8 N (proximal and distal), S shapes, spatial, tip forces up to 1 N
    ([1, 0, 0, 0, 0, 0], [0, 0, 0]),
    ([0, 0, 0, 0, 8, 0], [0, 0, 0]),
    ([0, 0, 0, 0, 0, 4], [0, 0, 0]),
    ([4, 0, 0, 0, 2, 2], [0, 0, 0]),      # S shape
    ([0, 3, 0, 1.5, 0, 0], [0, 0, 0]),    # S shape
    ([2, 1, 0, 0, 1, 3], [0, 0, 0]),      # spatial
    ([0, 0, 2, 1, 0, 0], [0.5, 0, 0]),
    ([3, 0, 0, 0, 0, 0], [0, 0, -1.0]),
    ([0, 0, 0, 0, 2, 0], [0, 1.0, 0]),
    ([0, 0, 0, 0, 0, 0], [0.3, 0.3, 0]),
]


@pytest.mark.parametrize("tau,force", CASES[:4])
def test_against_rucker_reference(demo, tau, force) -> None:
    _check_reference(demo, tau, force)


@pytest.mark.slow
@pytest.mark.parametrize("tau,force", CASES[4:])
def test_against_rucker_reference_more(demo, tau, force) -> None:
    _check_reference(demo, tau, force)


# twisted, loaded shapes where the two termination conventions differ (by 0.36 and 0.021 mm)
TWISTED = [([0, 0, 8, 0, 0, 8], [0, -1, 0], 0.2), ([2, 1, 0, 0, 1, 3], [0.5, 0.5, 0], 0.01)]


@pytest.mark.parametrize("tau,force,differ_mm", TWISTED)
def test_both_termination_conventions_against_the_reference(demo, demo_continuous, tau,
                                                            force, differ_mm) -> None:
    """Each convention of rod.tendon_termination against the reference integrating that
    convention, and the two really differ (else this would not test the option)."""
    tip_jump = _check_reference(demo, tau, force, "rod_jump")
    tip_cont = _check_reference(demo_continuous, tau, force, "continuous")
    assert np.linalg.norm(tip_jump - tip_cont) > differ_mm


def _check_reference(demo, tau, force, termination="rod_jump") -> np.ndarray:
    _, model = demo
    sol = RodSolver(model).solve_tensions(tau, tip_force=force)
    assert sol.converged
    guess = sol.strains[0]  # a start only: fsolve must drive its own residual to zero
    tip, rot, res = rucker_reference.solve(
        model.section_lengths, model.kse[0], model.kbt[0], model.r, model.tendon_end_section,
        tau, np.array(force, float), np.zeros(3), guess, termination)
    assert res < 1e-4   # the reference's own fsolve residual (N, N mm)
    assert np.linalg.norm(tip - sol.tip_position) < 0.01   # target: 1 mm, wanted 0.1 mm
    np.testing.assert_allclose(rot, sol.tip_rotation, atol=1e-4)
    return sol.tip_position


def test_warm_start_reuses_the_solution(demo) -> None:
    _, model = demo
    solver = RodSolver(model)
    first = solver.solve_tensions([0, 0, 0, 0, 2, 0], tip_force=[0, 0.2, 0])
    again = solver.solve_tensions([0, 0, 0, 0, 2.01, 0], tip_force=[0, 0.2, 0])
    assert first.converged and again.converged
    assert again.evaluations < first.evaluations


def test_gravity_and_disk_weights_bend_a_horizontal_rod() -> None:
    robot = load_rod_robot(DEMO, ["gravity_m_per_s2=0.5", "gravity_direction=[1, 0, 0]",
                                  "rod.backbone.density_kg_per_m3=6450",
                                  "rod.sections.1.disk_mass_kg=0.001"])
    model = rod_model(robot)
    sol = RodSolver(model).solve_tensions(np.zeros(6), gravity=[0.5, 0, 0])
    assert sol.converged
    # small deflection of a cantilever: distributed q L^4 / 8EI plus the disks
    q = 6450e-9 * robot.rod.backbone.area_mm2 * 0.5
    ei = _ei(robot)
    w_dist = q * 400.0**4 / (8 * ei)
    w_disks = sum(0.001 * 0.5 * a**2 * (3 * 400.0 - a) / (6 * ei)
                  for a in np.arange(220.0, 401.0, 20.0))
    assert sol.tip_position[0] == pytest.approx(w_dist + w_disks, rel=0.03)


def test_displacement_control_and_slack(demo) -> None:
    _, model = demo
    solver = RodSolver(model)
    y = np.array([0, 3.0, 0, 0, -2.0, 0])     # pull t5, release t2 (same side)
    sol = solver.solve_displacements(y, stiffness=5.0, pretension=1.0)
    assert sol.converged
    ends = model.section_end_nodes[model.tendon_end_section]
    dpath = sol.path_lengths[ends, np.arange(6)] - model.tendon_lengths0
    expected = np.maximum(5.0 * (dpath - y + 1.0 / 5.0), 0.0)
    np.testing.assert_allclose(sol.tensions, expected, atol=1e-6)
    assert sol.tensions[4] > 2.0            # pulled cable carries more than the pretension
    assert (sol.tensions >= 0).all()
    assert sol.tensions[1] == 0.0           # the released cable went slack
    assert sol.tensions[3] > 1.0            # the antagonist (fixed motor) is stretched


def test_cr3_rod_converges_under_gravity_and_load() -> None:
    robot = load_rod_robot(CR3)
    model = rod_model(robot)
    assert model.n_tendons == 12
    solver = RodSolver(model)
    sol = solver.solve_tensions(np.r_[[12.0, 8, 8, 8], np.full(8, 8.0)],
                                tip_force=[0, 0, -0.1], gravity=[0, 0, -9.81])
    # below the upright rod's buckling load (pi^2 EI / 4 L^2 ~ 0.25 N with fixed tensions)
    assert sol.converged and sol.tip_position[0] > 50.0
    unloaded = RodSolver(model).solve_tensions(np.r_[[12.0, 8, 8, 8], np.full(8, 8.0)])
    assert sol.tip_position[0] > unloaded.tip_position[0] + 1.0   # the weights bend it further


@pytest.mark.parametrize("override,key", [
    ("rod.tendons.0.radius_mm=13", "rod.tendons.0.radius_mm"),
    ("rod.backbone.youngs_modulus_gpa=-1", "rod.backbone.youngs_modulus_gpa"),
    ("rod.sections.0.length_mm=0", "rod.sections.0.length_mm"),
    ("rod.tendons.3.end_section=5", "rod.tendons.3.end_section"),
    ("rod.backbone.inner_radius_mm=0.8", "rod.backbone.inner_radius_mm"),
])
def test_non_physical_values_name_the_key(override: str, key: str) -> None:
    from fuzzydsl.errors import FzError

    with pytest.raises(FzError) as err:
        load_rod_robot(DEMO, [override])
    assert key in str(err.value)


def test_statics_cli(tmp_path, capsys) -> None:
    from fuzzydsl.cli.main import main

    out = tmp_path / "s.json"
    png = tmp_path / "s.png"
    rc = main(["experiment", "statics", "--robot", str(DEMO), "--tension-n", "0,0,0,0,3,0",
               "--tip-force-n", "0,0.2,0", "--json", str(out), "--plot", str(png)])
    assert rc == 0
    data = json.loads(out.read_text())
    assert data["converged"] and not data["diverged"]
    assert len(data["tip_position_mm"]) == 3
    rot = np.array(data["tip_rotation"])
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-6)
    assert png.stat().st_size > 1000
    assert math.isfinite(data["cc_tip_error_mm"])
    rc = main(["experiment", "statics", "--robot", str(DEMO), "--tension-n", "1,2"])
    assert rc != 0
    assert "6 tensions" in capsys.readouterr().err


def test_statics_cli_reports_a_failed_solve_as_diverged(tmp_path, capsys) -> None:
    from fuzzydsl.cli.main import main

    out = tmp_path / "d.json"
    rc = main(["experiment", "statics", "--robot", str(DEMO), "--tension-n", "0,0,0,0,300,0",
               "--tip-force-n", "50,0,0", "--json", str(out)])
    assert rc == 2
    data = json.loads(out.read_text())
    assert data["diverged"] and not data["converged"] and data["tip_position_mm"] is None
    assert "did not converge" in capsys.readouterr().out


def _capstan_arc(t: float, r: float, ei: float, mu_sigma: float, psi0: float,
                 length: float, n: int = 20001) -> tuple[np.ndarray, float]:
    """Closed form of a single tendon with capstan friction on an inextensible rod: the
    curvature is tau(s) r / EI with tau = T exp(-mu sigma (psi0 + psi)), psi' = curvature, so
    psi(s) = ln(1 + c a s) / c (c = mu sigma, a = T r exp(-c psi0) / EI); tip of the arc."""
    a = t * r * math.exp(-mu_sigma * psi0) / ei
    s = np.linspace(0.0, length, n)
    psi = a * s if mu_sigma == 0 else np.log1p(mu_sigma * a * s) / mu_sigma
    ds = s[1] - s[0]
    trap = lambda f: float(np.sum(0.5 * (f[1:] + f[:-1])) * ds)  # noqa: E731
    return np.array([0.0, trap(np.sin(psi)), trap(np.cos(psi))]), float(psi[-1])


def test_capstan_friction_matches_the_closed_form_and_gives_hysteresis(demo) -> None:
    """Tendon 1 (proximal, +Y) at 4 N from the motor, mu = 0.2 after a 0.3 rad routing turn:
    pulling in (sigma +1) the tension drops along the rod, paying out (-1) it rises; the wrap
    angle is the solved shape's own bending. Tip angle and position against the closed form;
    the loading/unloading difference is the one the capstan law predicts and vanishes with
    mu = 0."""
    robot, model = demo
    ei = _ei(robot)
    end = model.section_end_nodes[0]
    ends, angles, tips = {}, {}, {}
    for mu, sigma in ((0.2, 1.0), (0.2, -1.0), (0.0, 1.0), (0.0, -1.0)):
        sol = RodSolver(model).solve_tensions([4.0, 0, 0, 0, 0, 0], friction=mu,
                                              sliding=sigma, routing_wrap_rad=0.3)
        assert sol.converged
        arc_end, psi_end = _capstan_arc(4.0, 10.0, ei, mu * sigma, 0.3, 200.0)
        assert sol.wrap[end] == pytest.approx(psi_end, abs=2e-4)
        # segment 2 is straight: the tip frame is bent by psi_end only
        angles[(mu, sigma)] = math.acos(sol.tip_rotation[2, 2])
        assert angles[(mu, sigma)] == pytest.approx(psi_end, abs=2e-4)
        np.testing.assert_allclose(sol.positions[end], arc_end, atol=0.02)
        # the tension in the rod follows the capstan law along it from the given motor side
        expected = 4.0 * np.exp(-mu * sigma * (0.3 + sol.wrap[1:end + 1]))
        np.testing.assert_allclose(sol.rod_tensions[1:end + 1, 0], expected, rtol=1e-9)
        ends[(mu, sigma)], tips[(mu, sigma)] = sol.positions[end], sol.tip_position
    # hysteresis: paying out (-1) vs pulling in (+1) at the same motor tension
    pull, pay = _capstan_arc(4.0, 10.0, ei, 0.2, 0.3, 200.0), \
        _capstan_arc(4.0, 10.0, ei, -0.2, 0.3, 200.0)
    np.testing.assert_allclose(ends[(0.2, -1.0)] - ends[(0.2, 1.0)], pay[0] - pull[0],
                               atol=0.04)
    assert angles[(0.2, -1.0)] - angles[(0.2, 1.0)] == pytest.approx(pay[1] - pull[1],
                                                                       abs=4e-4)
    assert pay[1] - pull[1] > 0.1                           # 7 deg: a large effect
    assert np.linalg.norm(tips[(0.2, -1.0)] - tips[(0.2, 1.0)]) > 10.0
    np.testing.assert_allclose(tips[(0.0, 1.0)], tips[(0.0, -1.0)], atol=1e-9)


def test_friction_inputs_are_checked(demo) -> None:
    _, model = demo
    for kw in ({"friction": -0.1}, {"sliding": 1.5}, {"routing_wrap_rad": -1.0}):
        with pytest.raises(ValueError):
            RodSolver(model).solve_tensions([1.0, 0, 0, 0, 0, 0], **kw)


def test_tip_moment_bends_into_a_constant_curvature_arc(demo) -> None:
    """A pure tip moment M about +X gives the uniform curvature M / EI (towards -Y)."""
    robot, model = demo
    moment = 40.0   # N mm: 0.79 rad over the 400 mm rod
    sol = RodSolver(model).solve_tensions(np.zeros(6), tip_moment=[moment, 0, 0])
    assert sol.converged
    k = moment / _ei(robot)
    s = model.node_s
    arc = np.stack([0 * s, -(1 - np.cos(k * s)) / k, np.sin(k * s) / k], axis=1)
    np.testing.assert_allclose(sol.positions, arc, atol=0.01)
    np.testing.assert_allclose(sol.strains[:, 3], k, rtol=1e-6)   # about body x: z turns to -Y
    # the internal moment equals the tip moment everywhere (no force acts)
    np.testing.assert_allclose(sol.moments, np.tile([moment, 0, 0], (s.size, 1)), atol=1e-6)


def test_cr3_payload_rod_stiffness_adds_to_the_backbone() -> None:
    """cr3's silicone payload rod (extra_bending_stiffness_nmm2) stiffens bending: a base
    cable bends the base section with curvature tau r / (E I + EI_payload)."""
    curv = {}
    for extra in (38.0, 0.0):
        robot = load_rod_robot(CR3, [f"rod.backbone.extra_bending_stiffness_nmm2={extra}"])
        model = rod_model(robot)
        tau = np.zeros(12)
        tau[0] = 6.0
        sol = RodSolver(model).solve_tensions(tau)
        assert sol.converged
        end = model.section_end_nodes[0]
        bb = robot.rod.backbone
        ei = bb.youngs_modulus_gpa * 1e3 * bb.second_moment_mm4 + extra
        expected = 6.0 * robot.geometry.cable_hole_radius_mm / ei
        kappa = np.hypot(sol.strains[1:end + 1, 3], sol.strains[1:end + 1, 4])
        np.testing.assert_allclose(kappa, expected, rtol=2e-3)
        curv[extra] = kappa.mean()
    assert curv[0.0] > curv[38.0] * 1.01   # the payload rod's 38 N mm^2 is 1.4 % of EI


def test_shear_modulus_from_poisson_ratio() -> None:
    from fuzzydsl.errors import FzError

    robot = load_rod_robot(CR3)
    bb = robot.rod.backbone
    assert bb.shear_modulus == pytest.approx(bb.youngs_modulus_gpa / 2.6)
    soft = load_rod_robot(CR3, ["rod.backbone.youngs_modulus_gpa=40"])
    assert rod_model(soft).kse[0, 0] == pytest.approx(rod_model(robot).kse[0, 0] * 40 / 54)
    with pytest.raises(FzError, match="rod.backbone.poisson_ratio"):
        load_rod_robot(CR3, ["rod.backbone.shear_modulus_gpa=20"])
    with pytest.raises(FzError, match="rod.backbone.poisson_ratio"):
        load_rod_robot(CR3, ["rod.backbone.poisson_ratio=0.5"])


def test_statics_cli_friction_branches(tmp_path, capsys) -> None:
    """--friction-mu: the tensions are at the motor; pull (loading) bends less than release
    (unloading), the anchor tension drops resp. rises by the capstan factor; bad input named."""
    from fuzzydsl.cli.main import main

    runs = {}
    for sliding in ("pull", "release"):
        out = tmp_path / f"{sliding}.json"
        rc = main(["experiment", "statics", "--robot", str(DEMO), "--tension-n", "0,0,0,3,0,0",
                   "--friction-mu", "0.15", "--sliding", sliding, "--routing-wrap-deg", "30",
                   "--json", str(out)])
        assert rc == 0
        runs[sliding] = json.loads(out.read_text())
    pull, release = runs["pull"], runs["release"]
    assert pull["sliding"] == "pull" and pull["friction_mu"] == 0.15
    bend = {k: math.acos(np.array(v["tip_rotation"])[2, 2]) for k, v in runs.items()}
    psi = math.radians(30) + bend["pull"]      # tendon 4 runs to the tip: the whole bend
    assert pull["anchor_tensions_n"][3] == pytest.approx(3.0 * math.exp(-0.15 * psi),
                                                         rel=1e-6)
    assert release["anchor_tensions_n"][3] > 3.0
    assert bend["release"] > bend["pull"] * 1.05
    assert "sliding pull" in capsys.readouterr().out
    rc = main(["experiment", "statics", "--robot", str(DEMO), "--tension-n", "0,0,0,3,0,0",
               "--friction-mu", "-0.1"])
    assert rc != 0
    assert "--friction-mu" in capsys.readouterr().err


def test_energy_reciprocity_of_the_frictionless_rod(demo_continuous) -> None:
    """Without friction the statics derive from a potential, Pi = U_rod + sum tau_i l_i -
    F . p_tip (a constant tension stores tau l; l_i the tendon's path length). Its minimum
    Pi*(tau, F) has dPi*/dtau_i = l_i and dPi*/dF = -p_tip, so the mixed second derivatives
    agree (Maxwell-Betti): dl_i/dtau_j = dl_j/dtau_i and dl_i/dF_k = -dp_k/dtau_i. With friction
    the tendon load is not conservative and the symmetry breaks."""
    _, model = demo_continuous
    tau0 = np.array([2.0, 0.5, 1.0, 0.3, 1.5, 0.4])
    f0 = np.array([0.2, -0.3, 0.1])
    anchors = model.section_end_nodes[model.tendon_end_section]
    h = 1e-3

    solvers = {0.0: RodSolver(model), 0.3: RodSolver(model)}   # warm-started nearby solves

    def solve(tau, f, mu=0.0):
        sol = solvers[mu].solve_tensions(tau, tip_force=f, friction=mu, sliding=1.0)
        assert sol.converged
        return sol.path_lengths[anchors, np.arange(6)], sol.tip_position

    def derivatives(mu):
        dl_dtau = np.zeros((6, 6))
        dp_dtau = np.zeros((3, 6))
        for j in range(6):
            e = np.zeros(6)
            e[j] = h
            (lp, pp), (lm, pm) = solve(tau0 + e, f0, mu), solve(tau0 - e, f0, mu)
            dl_dtau[:, j], dp_dtau[:, j] = (lp - lm) / (2 * h), (pp - pm) / (2 * h)
        dl_df = np.zeros((6, 3))
        for k in range(3):
            e = np.zeros(3)
            e[k] = h
            dl_df[:, k] = (solve(tau0, f0 + e, mu)[0] - solve(tau0, f0 - e, mu)[0]) / (2 * h)
        return dl_dtau, dp_dtau, dl_df

    dl_dtau, dp_dtau, dl_df = derivatives(0.0)
    assert np.abs(dl_dtau).max() > 0.5                  # mm/N: a real compliance
    np.testing.assert_allclose(dl_dtau, dl_dtau.T, atol=2e-4 * np.abs(dl_dtau).max())
    np.testing.assert_allclose(dl_df, -dp_dtau.T, atol=2e-4 * np.abs(dp_dtau).max())
    fric = derivatives(0.3)[0]
    assert np.abs(fric - fric.T).max() > 100 * 2e-4 * np.abs(fric).max()
