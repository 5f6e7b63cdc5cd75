"""Exact friction cones (edges: exact): the cone program against independent polyhedral bounds.

The bounds come from another formulation, solved by scipy's linprog: each contact's tangential
force (u, v) limited by a regular l-gon inscribed in the cone's circle (an inner bound: σ at least
the exact one) or circumscribed about it (an outer bound: σ at most the exact one), torsion limited
by |τ| ≤ γ f_n on its own (the decoupled soft-finger limits). As l grows both close in on the cone.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linprog

from grasp_cli.geometry.transforms import tangent_frames
from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.planner import Plan, plan
from grasp_cli.planning.problem import build_problem
from grasp_cli.quality import INFEASIBLE, SigmaProgram, program_for, task_quality
from grasp_cli.quality.conic import ConicProgram
from grasp_cli.quality.contacts import edge_wrenches
from grasp_cli.quality.friction import EXACT, Friction
from grasp_cli.quality.task import TaskSamples

ROOT = Path(__file__).resolve().parent.parent


def polygon_sigma(
    points: np.ndarray,
    normals: np.ndarray,
    hints: np.ndarray,
    friction: Friction,
    wrench: np.ndarray,
    sides: int,
    outer: bool,
) -> float:
    """σ_min with each cone replaced by an l-gon (inscribed, or circumscribed when ``outer``),
    by linprog over per-contact variables (a, x, y, s): force f_U (a n + x o + y t), moment
    f_U γ s n. −1 when infeasible."""
    o, t = tangent_frames(normals, hints)
    c = len(points)
    size = 4 * c + 1
    balance = np.zeros((6, size))
    ub_rows, ub = [], []
    angles = 2 * np.pi * np.arange(sides) / sides
    if not outer:
        angles = angles + np.pi / sides  # facets between the inscribed polygon's vertices
    reach = 1.0 if outer else np.cos(np.pi / sides)
    for i in range(c):
        a, x, y, s = 4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3
        limit, mu, gamma = friction.force_limit[i], friction.mu[i], friction.torsions[i]
        for col, force in ((a, normals[i]), (x, o[i]), (y, t[i])):
            balance[:3, col] = limit * force
            balance[3:, col] = np.cross(points[i], limit * force)
        balance[3:, s] = limit * gamma * normals[i]
        for angle in angles:  # cos·x + sin·y ≤ μ a reach
            row = np.zeros(size)
            row[[x, y, a]] = np.cos(angle), np.sin(angle), -mu * reach
            ub_rows.append(row)
        for sign in (1.0, -1.0):  # |s| ≤ a
            row = np.zeros(size)
            row[[s, a]] = sign, -1.0
            ub_rows.append(row)
        row = np.zeros(size)
        row[[a, size - 1]] = 1.0, -1.0  # a ≤ σ
        ub_rows.append(row)
    ub = np.zeros(len(ub_rows))
    bounds = [(0, None) if k % 4 == 0 else (None, None) for k in range(4 * c)] + [(0, None)]
    cost = np.zeros(size)
    cost[-1] = 1.0
    result = linprog(cost, A_ub=np.array(ub_rows), b_ub=ub, A_eq=balance, b_eq=-wrench,
                     bounds=bounds, method="highs")  # fmt: skip
    if result.status == 2:
        return INFEASIBLE
    assert result.status == 0, result.message
    return float(result.fun)


def _exact(friction: Friction) -> Friction:
    return Friction(
        friction.mu, friction.force_limit, (EXACT,) * len(friction.mu), friction.bodies,
        friction.torsions,
    )  # fmt: skip


def _sphere_grasp(rng: np.random.Generator, c: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    points = rng.normal(size=(c, 3))
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    return points * 20.0, -points, rng.normal(size=(c, 3))


@pytest.mark.parametrize("soft", [False, True])
def test_exact_sigma_lies_between_the_inscribed_and_circumscribed_bounds(soft: bool) -> None:
    """Random grasps of 3 and 4 contacts on a ball, random wrenches: outer ≤ exact ≤ inner at
    l = 8 (where they are far apart), and again at l = 720, where the bounds are within 0.1 %."""
    rng = np.random.default_rng(11)
    checked = 0
    for trial in range(12):
        c = 3 + trial % 2
        points, normals, hints = _sphere_grasp(rng, c)
        torsion = np.full(c, 2.0 if soft else 0.0)
        friction = Friction(np.full(c, 0.6), np.full(c, 10.0), (8,) * c, (), torsion)
        program = ConicProgram(points, normals, hints, _exact(friction))
        for w in rng.normal(size=(4, 6)) * [2, 2, 2, 20, 20, 20]:
            exact = program.sigmas(w[None])[0]
            inner = polygon_sigma(points, normals, hints, friction, w, 8, outer=False)
            outer = polygon_sigma(points, normals, hints, friction, w, 8, outer=True)
            if inner == INFEASIBLE:
                continue
            assert outer != INFEASIBLE and exact != INFEASIBLE
            assert outer <= exact * (1 + 1e-6) + 1e-9
            assert exact <= inner * (1 + 1e-6) + 1e-9
            inner720, outer720 = (
                polygon_sigma(points, normals, hints, friction, w, 720, outer=side)
                for side in (False, True)
            )
            assert outer720 * (1 - 1e-7) <= exact <= inner720 * (1 + 1e-7)
            assert inner720 - outer720 <= 1e-3 * inner720  # the sandwich closes in
            checked += 1
    assert checked >= 20


def test_the_inscribed_polygon_bound_is_the_planners_pyramid_lp() -> None:
    """The independent inner bound with l sides is the LP the planner solves with l edges (point
    contacts): the two formulations agree, so the sandwich is around the shipped values."""
    rng = np.random.default_rng(5)
    points, normals, hints = _sphere_grasp(rng, 4)
    friction = Friction(np.full(4, 0.5), np.full(4, 10.0), (10,) * 4, (), np.zeros(4))
    lp = SigmaProgram(edge_wrenches(points, normals, hints, friction))
    for w in rng.normal(size=(6, 6)) * [2, 2, 2, 20, 20, 20]:
        expected = polygon_sigma(points, normals, hints, friction, w, 10, outer=False)
        assert lp.sigmas(w[None])[0] == pytest.approx(expected, rel=1e-7, abs=1e-10)


def test_the_forces_at_the_optimum_balance_the_wrench_inside_the_cones() -> None:
    rng = np.random.default_rng(2)
    points, normals, hints = _sphere_grasp(rng, 4)
    friction = _exact(Friction(np.full(4, 0.4), np.full(4, 5.0), (8,) * 4, (), np.zeros(4)))
    program = ConicProgram(points, normals, hints, friction)
    w = np.array([1.0, -0.5, 2.0, 10.0, -5.0, 3.0])
    sigma, forces = program.contact_forces(-w)
    assert sigma == pytest.approx(program.sigmas(w[None])[0], rel=1e-9)
    assert np.allclose(forces.sum(axis=0), -w[:3], atol=1e-6)
    assert np.allclose(np.cross(points, forces).sum(axis=0), -w[3:], atol=1e-5)
    normal = np.einsum("ij,ij->i", forces, normals)
    tangential = np.linalg.norm(forces - normal[:, None] * normals, axis=1)
    assert np.all(normal <= sigma * 5.0 * (1 + 1e-6))
    assert np.all(tangential <= 0.4 * normal * (1 + 1e-6) + 1e-9)
    assert np.isclose(normal.max(), sigma * 5.0, rtol=1e-5)  # some contact is at σ


def test_a_wrench_the_contacts_cannot_balance_is_minus_one() -> None:
    """Two point contacts on a line cannot resist a moment about it, cone or pyramid."""
    points = np.array([[10.0, 0, 0], [-10.0, 0, 0]])
    normals = np.array([[-1.0, 0, 0], [1.0, 0, 0]])
    friction = _exact(Friction(np.full(2, 0.5), np.full(2, 10.0), (8, 8), (), np.zeros(2)))
    program = ConicProgram(points, normals, normals, friction)
    assert program.sigmas(np.array([[0, 0, 0, 1.0, 0, 0]]))[0] == INFEASIBLE
    assert program.sigmas(np.array([[0, 0, -1.0, 0, 0, 0]]))[0] > 0


def test_mixed_contacts_keep_their_pyramids() -> None:
    """Exact fingertips and a 10-edge palm: between all-exact and all-pyramid."""
    rng = np.random.default_rng(8)
    points, normals, hints = _sphere_grasp(rng, 4)
    base = Friction(np.full(4, 0.5), np.full(4, 10.0), (10,) * 4, (), np.zeros(4))
    mixed = Friction(base.mu, base.force_limit, (EXACT, EXACT, EXACT, 10), (), base.torsions)
    programs = [program_for(points, normals, hints, f) for f in (_exact(base), mixed, base)]
    assert isinstance(programs[1], ConicProgram) and isinstance(programs[2], SigmaProgram)
    for w in rng.normal(size=(5, 6)) * [2, 2, 2, 20, 20, 20]:
        exact, middle, pyramid = (p.sigmas(w[None])[0] for p in programs)
        if pyramid == INFEASIBLE:
            continue
        assert exact <= middle * (1 + 1e-6) + 1e-9 <= pyramid * (1 + 2e-6) + 2e-9


def _exact_quality(result: Plan, index: int, task: TaskSamples) -> float:
    g = result.grasps[index]
    friction = _exact(result.problem.friction.of(g.bodies))
    return task_quality(
        ConicProgram(g.points, g.normals, g.tangents, friction), task.wrenches
    ).quality


@pytest.mark.slow
def test_the_bulbs_exact_quality_is_between_its_pyramid_bounds(bulb_plan: Plan) -> None:
    """Grasps of the bulb, each task: the exact Q ≤ the shipped 10-edge Q, and ≥ the Q with the
    circumscribed 10-gon (the independent LP, at every sample)."""
    checked = 0
    for task in bulb_plan.problem.tasks:
        for i in range(0, len(bulb_plan.grasps), 29):
            q_pyr = bulb_plan.selections[task.name].qualities[i].quality
            if q_pyr == INFEASIBLE:
                continue
            g = bulb_plan.grasps[i]
            friction = bulb_plan.problem.friction.of(g.bodies)
            outer = max(
                polygon_sigma(g.points, g.normals, g.tangents, friction, w, 10, outer=True)
                for w in task.wrenches
            )
            q_exact = _exact_quality(bulb_plan, i, task)
            assert outer <= q_exact * (1 + 1e-6) <= q_pyr * (1 + 2e-6)
            checked += 1
    assert checked >= 6


def test_exact_cones_at_many_edges_meet_the_pyramid(bulb_plan: Plan) -> None:
    """The bulb's optima: the exact Q equals the 720-edge pyramid's to the pyramid's error
    (1/cos(π/720) − 1 ≈ 1e-5). These are the values in docs/method.md."""
    expected = {"a": 0.76696, "b": 0.76026}
    for task in bulb_plan.problem.tasks:
        best = bulb_plan.selections[task.name].optimal
        assert best is not None
        g = bulb_plan.grasps[best]
        fine = bulb_plan.problem.friction.of(g.bodies)
        fine = Friction(
            fine.mu, fine.force_limit, (720,) * len(fine.mu), fine.bodies, fine.torsions
        )
        q720 = task_quality(SigmaProgram(edge_wrenches(g.points, g.normals, g.tangents, fine)),
                            task.wrenches).quality  # fmt: skip
        q_exact = _exact_quality(bulb_plan, best, task)
        assert q_exact == pytest.approx(q720, rel=2e-5)
        assert q_exact == pytest.approx(expected[task.name], abs=1e-5)


def test_a_scenario_with_exact_cones_plans_with_them(tmp_path: Path) -> None:
    """edges: exact in a scenario: every grasp's Q is at most its 8-edge pyramid's (point
    contacts both: a patch takes a pyramid, so the pyramid's plan is asked for none)."""
    source = (ROOT / "tests" / "gripper_pads.yaml").read_text()
    assert "edges: 8" in source
    path = tmp_path / "exact.yaml"
    path.write_text(source.replace("edges: 8", "edges: exact"))
    points = tmp_path / "points.yaml"
    points.write_text(source.replace("edges: 8", "edges: 8, patch: false"))
    pyramid = plan(build_problem(load_scenario(points)), workers=1)
    exact = plan(build_problem(load_scenario(path)), workers=1)
    from typer.testing import CliRunner

    from grasp_cli.cli import app

    shown = CliRunner().invoke(app, ["validate", str(path)])
    assert shown.exit_code == 0 and shown.output.count("exact") == 3  # left, right, palm
    assert len(exact.grasps) == len(pyramid.grasps) > 0
    compared = 0
    for name, selection in exact.selections.items():
        for i, q in selection.qualities.items():
            q_pyr = pyramid.selections[name].qualities[i].quality
            assert (q.quality == INFEASIBLE) == (q_pyr == INFEASIBLE)
            if q_pyr != INFEASIBLE:
                assert q.quality <= q_pyr * (1 + 1e-6)
                compared += 1
    assert compared > 0


def test_the_bottles_exact_quality_is_between_its_pyramid_bounds() -> None:
    """The bottle's optima under both tasks (wrench boxes): exact Q between the circumscribed
    10-gon's (the independent LP, every vertex) and the shipped 10-edge value; the values in
    docs/method.md."""
    result = plan(build_problem(load_scenario(ROOT / "scenarios" / "bottle.yaml")), workers=1)
    expected = {("a", "a"): 0.770533, ("a", "b"): 1.038159, ("b", "a"): 1.038159,
                ("b", "b"): 0.770533}  # fmt: skip
    for owner, selection in result.selections.items():
        assert selection.optimal is not None
        for task in result.problem.tasks:
            q_exact = _exact_quality(result, selection.optimal, task)
            assert q_exact == pytest.approx(expected[(owner, task.name)], abs=1e-6)
            g = result.grasps[selection.optimal]
            friction = result.problem.friction.of(g.bodies)
            outer = max(
                polygon_sigma(g.points, g.normals, g.tangents, friction, w, 10, outer=True)
                for w in task.wrenches
            )
            q_pyr = result.selections[task.name].qualities[selection.optimal].quality
            assert outer <= q_exact * (1 + 1e-6) <= q_pyr * (1 + 2e-6)
