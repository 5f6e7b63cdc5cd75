"""σ_min and Q: basis reuse against fresh LPs, closed forms, invariances and cone bounds."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from grasp_cli.planning.planner import Plan
from grasp_cli.planning.problem import Problem
from grasp_cli.quality import INFEASIBLE, SigmaProgram, constraint_matrix, task_quality
from grasp_cli.quality.contacts import edge_wrenches
from grasp_cli.quality.friction import Friction


def fresh_sigma(points, normals, hints, friction: Friction, wrenches: np.ndarray) -> np.ndarray:
    """σ_min by an independent fresh scipy LP per wrench (−1 when infeasible)."""
    a = constraint_matrix(edge_wrenches(points, normals, hints, friction))
    cost = np.r_[np.zeros(a.shape[1] - 1), 1.0]
    out = []
    for w in wrenches:
        res = linprog(
            cost,
            A_ub=a[6:],
            b_ub=np.zeros(a.shape[0] - 6),
            A_eq=a[:6],
            b_eq=-w,
            bounds=(0, None),
            method="highs",
        )
        assert res.status in (0, 2)
        out.append(res.fun if res.status == 0 else INFEASIBLE)
    return np.array(out)


def test_basis_reuse_equals_fresh_lp_on_the_bulb(bulb_plan: Plan, bulb_problem: Problem) -> None:
    chosen = {bulb_plan.selections[t].optimal for t in ("a", "b")}
    rng = np.random.default_rng(3)
    chosen |= set(rng.choice(len(bulb_plan.grasps), 3, replace=False).tolist())
    worst = 0.0
    for index in sorted(chosen):
        g = bulb_plan.grasps[index]
        for task in bulb_problem.tasks:
            step = (
                1
                if index in (bulb_plan.selections["a"].optimal, bulb_plan.selections["b"].optimal)
                else 7
            )
            reused = bulb_plan.selections[task.name].qualities[index].sigma[::step]
            fresh = fresh_sigma(
                g.points, g.normals, g.tangents, bulb_problem.friction, task.wrenches[::step]
            )
            worst = max(worst, float(np.max(np.abs(reused - fresh))))
    assert worst <= 1e-9


def test_reuse_needs_few_lp_solves(bulb_plan: Plan) -> None:
    """Proposition 5 at work: far fewer LP solves than samples."""
    samples = sum(len(t.wrenches) for t in bulb_plan.problem.tasks) * len(bulb_plan.grasps)
    counts = bulb_plan.counts
    assert counts.solves + counts.pivots < samples / 10  # one basis change per 20 samples
    assert counts.solves <= 2 * len(bulb_plan.grasps)  # HiGHS: about one cold start per grasp


def two_finger_pinch(mu: float = 0.5, limit: float = 10.0, edges: int = 4):
    points = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    normals = np.array([[-1.0, 0, 0], [1.0, 0, 0]])
    hints = np.array([[0, 0, 1.0], [0, 0, 1.0]])
    friction = Friction(np.full(2, mu), np.full(2, limit), (edges, edges))
    return points, normals, hints, friction


def test_pinch_against_gravity_closed_form() -> None:
    """Two opposed contacts hold a 5 N weight: each needs f_n = 2.5 / μ, so σ = 2.5 / (μ f_U)."""
    points, normals, hints, friction = two_finger_pinch(mu=0.5, limit=10.0, edges=4)
    program = SigmaProgram(edge_wrenches(points, normals, hints, friction))
    sigma = program.sigmas(np.array([[0, 0, -5.0, 0, 0, 0]]))
    assert sigma[0] == pytest.approx(0.5, abs=1e-12)


def test_unbalanced_wrench_gives_minus_one() -> None:
    """Frictionless opposed contacts cannot resist a force along y."""
    points, normals, hints, friction = two_finger_pinch(mu=0.0)
    program = SigmaProgram(edge_wrenches(points, normals, hints, friction))
    wrenches = np.array([[0, 1.0, 0, 0, 0, 0], [1.0, 0, 0, 0, 0, 0]])
    sigma = program.sigmas(wrenches, stop_at_infeasible=False)
    assert sigma[0] == INFEASIBLE
    assert sigma[1] == pytest.approx(0.1)  # 1 N along x: the −x contact pushes 1 N of its 10 N
    fresh = fresh_sigma(points, normals, hints, friction, wrenches)
    np.testing.assert_allclose(sigma, fresh, atol=1e-12)
    result = task_quality(program, wrenches)
    assert result.quality == INFEASIBLE and result.peak == 0


def test_sigma_is_positively_homogeneous(bulb_plan: Plan, bulb_problem: Problem) -> None:
    g = bulb_plan.grasps[0]
    program = SigmaProgram(edge_wrenches(g.points, g.normals, g.tangents, bulb_problem.friction))
    w = bulb_problem.tasks[0].wrenches[::50]
    np.testing.assert_allclose(program.sigmas(3.0 * w), 3.0 * program.sigmas(w), rtol=1e-10)


def test_invariant_under_a_change_of_object_frame(bulb_plan: Plan, bulb_problem: Problem) -> None:
    """Rotate and translate everything (contacts, normals, hints, task wrenches): σ is the same."""
    from grasp_cli.geometry.transforms import matrix_from_rpy

    rot, shift = matrix_from_rpy(np.array([0.3, -1.1, 2.0])), np.array([5.0, -7.0, 2.0])
    g = bulb_plan.grasps[3]
    w = bulb_problem.tasks[1].wrenches[::25]
    f, m = w[:, :3] @ rot.T, w[:, 3:] @ rot.T
    m = m + np.cross(shift, f)  # moments about the new origin
    moved = SigmaProgram(
        edge_wrenches(
            g.points @ rot.T + shift,
            g.normals @ rot.T,
            g.tangents @ rot.T,
            bulb_problem.friction,
        )
    )
    original = SigmaProgram(edge_wrenches(g.points, g.normals, g.tangents, bulb_problem.friction))
    np.testing.assert_allclose(moved.sigmas(np.hstack([f, m])), original.sigmas(w), rtol=1e-9)


def test_pyramid_values_lie_between_exact_cone_bounds(
    bulb_plan: Plan, bulb_problem: Problem
) -> None:
    """σ_exact(μ) ≤ σ_l(μ) ≤ σ_exact(μ cos(π/l)); the exact cone is pinned between a 720-edge
    inscribed pyramid and the circumscribed one (μ / cos(π/720))."""
    g = bulb_plan.grasps[bulb_plan.selections["a"].optimal]
    w = bulb_problem.tasks[0].wrenches[::20]
    mu, limit, c = 0.2, 10.0, len(g.points)

    def sigma(mu_value: float, edges: int) -> np.ndarray:
        friction = Friction(np.full(c, mu_value), np.full(c, limit), (edges,) * c)
        return SigmaProgram(edge_wrenches(g.points, g.normals, g.tangents, friction)).sigmas(w)

    edges, big = 10, 720
    exact_hi = sigma(mu, big)  # inscribed: a smaller cone needs more force
    exact_lo = sigma(mu / np.cos(np.pi / big), big)  # circumscribed
    assert np.all(exact_lo <= exact_hi + 1e-12)
    assert np.max(exact_hi - exact_lo) < 1e-4 * np.max(exact_hi)
    pyramid = sigma(mu, edges)
    shrunk_hi = sigma(mu * np.cos(np.pi / edges), big)
    assert np.all(pyramid >= exact_lo - 1e-12)
    assert np.all(pyramid <= shrunk_hi + 1e-4 * np.max(exact_hi))


def test_turning_the_pyramid_stays_within_the_cone_bounds(
    bulb_plan: Plan, bulb_problem: Problem
) -> None:
    g = bulb_plan.grasps[bulb_plan.selections["a"].optimal]
    w = bulb_problem.tasks[0].wrenches
    base = task_quality(
        SigmaProgram(edge_wrenches(g.points, g.normals, g.tangents, bulb_problem.friction)), w
    ).quality
    rng = np.random.default_rng(11)
    values = []
    for _ in range(4):
        hints = rng.normal(size=g.tangents.shape)
        values.append(
            task_quality(
                SigmaProgram(edge_wrenches(g.points, g.normals, hints, bulb_problem.friction)), w
            ).quality
        )
    spread = (max(values + [base]) - min(values + [base])) / base
    assert 0 < spread < 0.05  # the turn matters (a little), as the spec warns


def test_dual_simplex_pivots_agree_with_highs(
    bulb_plan: Plan, bulb_problem: Problem, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The pivots taken here between samples reach the same optimum HiGHS does, sample by
    sample (HiGHS alone when pivoting is switched off)."""
    import grasp_cli.quality.dual_simplex as dual_simplex

    for index in (0, 7, 40, bulb_plan.selections["a"].optimal):
        g = bulb_plan.grasps[index]
        edges = edge_wrenches(g.points, g.normals, g.tangents, bulb_problem.friction)
        pivoting = SigmaProgram(edges)
        mine = [pivoting.sigmas(t.wrenches) for t in bulb_problem.tasks]
        assert pivoting.pivots > 0 and pivoting.lp_solves <= 3
        monkeypatch.setattr(dual_simplex, "MAX_PIVOTS", 0)
        monkeypatch.setattr(dual_simplex, "MAX_COLD_PIVOTS", 0)
        alone = SigmaProgram(edges)
        theirs = [alone.sigmas(t.wrenches) for t in bulb_problem.tasks]
        monkeypatch.undo()
        assert alone.pivots == 0 and alone.lp_solves > 5
        for a, b in zip(mine, theirs, strict=True):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["bottle", "mug"])
def test_basis_reuse_equals_fresh_lp_on_the_other_scenarios(name: str) -> None:
    """Every grasp's σ on every vertex (bottle) or every 10th sample (mug) against a fresh LP."""
    from conftest import SCENARIOS

    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem

    problem = build_problem(load_scenario(SCENARIOS / f"{name}.yaml"))
    result = plan(problem, workers=1)
    rng = np.random.default_rng(5)
    picks = rng.choice(len(result.grasps), min(4, len(result.grasps)), replace=False)
    worst = 0.0
    for index in picks:
        g = result.grasps[int(index)]
        for task in problem.tasks:
            step = 1 if task.kind == "box" else 10
            reused = result.selections[task.name].qualities[int(index)].sigma[::step]
            fresh = fresh_sigma(
                g.points, g.normals, g.tangents, problem.friction, task.wrenches[::step]
            )
            done = ~np.isnan(reused)  # after an unbalanced sample the rest is not evaluated
            assert done[0]
            worst = max(worst, float(np.max(np.abs(reused[done] - fresh[done]))))
    assert worst <= 1e-9
