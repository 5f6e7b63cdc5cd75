"""The batched dual simplex (dual_simplex.py) against fresh LPs, HiGHS alone, and itself alone."""

from __future__ import annotations

import numpy as np
import pytest
from test_quality import fresh_sigma

from grasp_cli.planning.planner import Plan
from grasp_cli.planning.problem import Problem
from grasp_cli.quality import INFEASIBLE, SigmaProgram, dual_simplex, lp_sigmas, task_qualities
from grasp_cli.quality.contacts import edge_wrenches
from grasp_cli.quality.friction import Friction


def random_grasp(rng: np.random.Generator, contacts: int, edges: int, mu: float) -> tuple:
    """Contacts on a sphere of radius 20 with inward normals (points, normals, hints, friction)."""
    normals = rng.normal(size=(contacts, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    points = -20.0 * normals
    hints = rng.normal(size=(contacts, 3))
    friction = Friction(np.full(contacts, mu), np.full(contacts, 10.0), (edges,) * contacts)
    return points, normals, hints, friction


def random_wrenches(rng: np.random.Generator, count: int) -> np.ndarray:
    """A smooth closed path of wrenches with a few jumps (so bases are reused and left)."""
    t = np.linspace(0.0, 2.0 * np.pi, count, endpoint=False)[:, None]
    a, b = rng.normal(size=(2, 6)) * np.array([4, 4, 4, 40, 40, 40])
    w = a * np.cos(t) + b * np.sin(3 * t)
    w[:: max(1, count // 5)] *= 2.5
    return w


def programs_of(grasps: list[tuple]) -> list[SigmaProgram]:
    return [SigmaProgram(edge_wrenches(*g)) for g in grasps]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_batched_sigmas_equal_fresh_lps_of_mixed_shapes(seed: int) -> None:
    """Grasps of 2 to 5 contacts and 4 to 8 edges (several LP shapes in one call), balanced and
    unbalanced samples: every σ_min against scipy's HiGHS solving each LP from scratch."""
    rng = np.random.default_rng(seed)
    grasps = [
        random_grasp(rng, int(rng.integers(2, 6)), int(rng.integers(4, 9)), rng.uniform(0.1, 0.8))
        for _ in range(12)
    ]
    wrenches = random_wrenches(rng, 40)
    programs = programs_of(grasps)
    found = lp_sigmas(programs, wrenches, stop_at_infeasible=False)
    unbalanced = 0
    for g, sigma in zip(grasps, found, strict=True):
        assert isinstance(sigma, np.ndarray)
        fresh = fresh_sigma(*g, wrenches)
        unbalanced += int(np.sum(fresh == INFEASIBLE))  # each one HiGHS's to confirm
        np.testing.assert_array_equal(sigma == INFEASIBLE, fresh == INFEASIBLE)
        np.testing.assert_allclose(sigma, fresh, rtol=1e-9, atol=1e-12)
    solves, samples = sum(p.lp_solves for p in programs), len(grasps) * len(wrenches)
    assert 0 < unbalanced <= solves  # two-contact grasps cannot balance everything
    assert solves - unbalanced < 0.2 * (samples - unbalanced)  # the pivots settle the rest


def test_a_grasp_gets_the_same_bits_alone_as_in_any_batch(
    bulb_plan: Plan, bulb_problem: Problem
) -> None:
    """Batched, in batches of 7, or alone: the same σ per sample, bit for bit, for every task."""
    grasps = bulb_plan.grasps[:60]
    friction = bulb_problem.friction

    def run(batch: int) -> list[np.ndarray]:
        programs = [
            SigmaProgram(edge_wrenches(g.points, g.normals, g.tangents, friction.of(g.bodies)))
            for g in grasps
        ]
        out: list[list[np.ndarray]] = [[] for _ in programs]
        for task in bulb_problem.tasks:
            for start in range(0, len(programs), batch):
                chunk = programs[start : start + batch]
                for i, q in enumerate(task_qualities(chunk, task.wrenches)):
                    out[start + i].append(q.sigma)
        return [np.concatenate(s) for s in out]

    together, sevens, alone = run(len(grasps)), run(7), run(1)
    for a, b, c in zip(together, sevens, alone, strict=True):
        assert a.tobytes() == b.tobytes() == c.tobytes()


def test_cold_bases_are_dual_feasible_and_factor(bulb_plan: Plan, bulb_problem: Problem) -> None:
    programs = [
        SigmaProgram(edge_wrenches(g.points, g.normals, g.tangents, bulb_problem.friction))
        for g in bulb_plan.grasps[:20]
    ]
    std = np.stack([p.std for p in programs])
    n = programs[0].sigma_column
    basic = dual_simplex.cold_bases(std, n)
    inverse, usable = dual_simplex.factor(std, basic)
    cold = dual_simplex.Bases(basic, inverse)
    assert usable.all()
    assert (cold.basic[:, :6] < n).all()  # six edge columns, σ nonbasic, every slack basic
    assert dual_simplex.dual_feasible(std, cold, n).all()
    cond = np.linalg.cond(dual_simplex.basis_matrices(std, cold.basic))
    assert cond.max() < 1e6


def test_contacts_on_a_line_fall_back_to_highs() -> None:
    """Two antipodal contacts: the edge wrenches span five dimensions, the cold basis is singular,
    HiGHS settles every sample (the moment about the line cannot be resisted)."""
    normals = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    points = -20.0 * normals
    friction = Friction(np.full(2, 0.5), np.full(2, 10.0), (6, 6))
    program = SigmaProgram(edge_wrenches(points, normals, normals[::-1] + [0, 1, 0], friction))
    wrenches = np.array([[0, 0, 1.0, 0, 0, 0], [0, 0, 0, 1.0, 0, 0], [0, 0, 2.0, 0, 0, 0]])
    sigma = program.sigmas(wrenches, stop_at_infeasible=False)
    fresh = fresh_sigma(points, normals, normals[::-1] + [0, 1, 0], friction, wrenches)
    np.testing.assert_allclose(sigma, fresh, rtol=1e-9, atol=1e-12)
    assert sigma[1] == INFEASIBLE and program.lp_solves >= 1


def test_stopping_at_the_first_unbalanced_sample() -> None:
    rng = np.random.default_rng(4)
    g = random_grasp(rng, 2, 6, 0.5)
    wrenches = random_wrenches(rng, 30)
    fresh = fresh_sigma(*g, wrenches)
    first = int(np.flatnonzero(fresh == INFEASIBLE)[0])
    sigma = SigmaProgram(edge_wrenches(*g)).sigmas(wrenches)
    assert sigma[first] == INFEASIBLE
    assert not np.any(sigma[first + 1 :] == INFEASIBLE)  # not evaluated after it
    np.testing.assert_allclose(sigma[:first], fresh[:first], rtol=1e-9, atol=1e-12)


def test_pivots_rejected_by_the_checks_go_to_highs(
    bulb_plan: Plan, bulb_problem: Problem, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With an impossible accuracy demand every pivoted basis fails its check: the values are
    HiGHS's, equal to those the pivots give."""
    g = bulb_plan.grasps[bulb_plan.selections["b"].optimal]
    edges = edge_wrenches(g.points, g.normals, g.tangents, bulb_problem.friction)
    w = bulb_problem.tasks[1].wrenches[::10]
    pivoted = SigmaProgram(edges)
    mine = pivoted.sigmas(w)
    monkeypatch.setattr(dual_simplex, "INVERSE_ACCURACY", -1.0)
    checked = SigmaProgram(edges)
    theirs = checked.sigmas(w)
    assert checked.lp_solves > pivoted.lp_solves
    np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-12)


def test_a_failing_solver_spoils_only_its_own_grasp(
    bulb_plan: Plan, bulb_problem: Problem, monkeypatch: pytest.MonkeyPatch
) -> None:
    """HiGHS failing for one grasp of a batch: that grasp's quality is not computed, with the
    reason; the others get the values they get alone."""
    from grasp_cli.errors import SolverError

    grasps = bulb_plan.grasps[:6]

    def programs() -> list[SigmaProgram]:
        return [
            SigmaProgram(edge_wrenches(g.points, g.normals, g.tangents, bulb_problem.friction))
            for g in grasps
        ]

    w = bulb_problem.tasks[0].wrenches
    alone = [task_qualities([p], w)[0] for p in programs()]
    batch = programs()
    original = SigmaProgram.settle

    def settle(self: SigmaProgram, rhs: np.ndarray) -> tuple:
        if self is batch[2]:
            raise SolverError("simulated")
        return original(self, rhs)

    monkeypatch.setattr(SigmaProgram, "settle", settle)
    monkeypatch.setattr(dual_simplex, "MAX_COLD_PIVOTS", 0)  # every grasp asks HiGHS first
    found = task_qualities(batch, w)
    assert np.isnan(found[2].quality) and "simulated" in (found[2].reason or "")
    for k in (0, 1, 3, 4, 5):
        assert found[k].quality == pytest.approx(alone[k].quality, abs=1e-12)
