"""The paper's second example: an ellipsoid patch and a rounded hexahedron, wrench-box tasks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.planner import Plan, plan
from grasp_cli.planning.problem import Problem, build_problem

BOTTLE = Path(__file__).resolve().parent.parent / "scenarios" / "bottle.yaml"


@pytest.fixture(scope="module")
def bottle_problem() -> Problem:
    return build_problem(load_scenario(BOTTLE))


@pytest.fixture(scope="module")
def bottle_plan(bottle_problem: Problem) -> Plan:
    return plan(bottle_problem)


def test_grid_and_tasks_are_the_papers(bottle_problem: Problem) -> None:
    assert sum(len(f) for f in bottle_problem.families) == 640  # 5 radii × 16 angles × 8 turns
    for task in bottle_problem.tasks:
        assert task.wrenches.shape == (64, 6)  # the vertices of a 6-D box
    a, b = (t.wrenches for t in bottle_problem.tasks)
    assert a[:, 0].min() == -2 and a[:, 0].max() == 1
    assert b[:, 0].min() == -1 and b[:, 0].max() == 2


def test_optima_are_at_the_papers_placements(bottle_plan: Plan) -> None:
    expected = {"a": (4.0, np.pi, np.pi / 2), "b": (4.0, 0.0, np.pi / 6)}
    for task, place in expected.items():
        g = bottle_plan.grasps[bottle_plan.selections[task].optimal]
        got = (g.placement["rho"], g.placement["psi"], g.placement["theta"])
        np.testing.assert_allclose(got, place, atol=1e-12)
        assert g.parts[-1] == "shoulder" and g.bodies[-1] == "palm"
        np.testing.assert_allclose(
            g.points[-1],
            [place[0] * np.cos(place[1]), place[0] * np.sin(place[1]), 10.0],
            atol=1e-12,
        )
    qa = bottle_plan.selections["a"].quality
    qb = bottle_plan.selections["b"].quality
    assert qa == pytest.approx(qb, abs=1e-9)  # the tasks and optima mirror each other in x


def test_contacts_touch_the_rounded_surface(bottle_plan: Plan, bottle_problem: Problem) -> None:
    for g in bottle_plan.grasps:
        sd, _, _ = bottle_problem.object.signed_distance(g.points)
        np.testing.assert_allclose(sd, 0.0, atol=1e-9)


def test_fingers_close_at_different_angles(bottle_plan: Plan) -> None:
    """At the paper's optimum the three fingers do not reach the bottle at one β (so the paper's
    β = 0.0614π for all fingers does not follow from the printed geometry)."""
    g = bottle_plan.grasps[bottle_plan.selections["a"].optimal]
    np.testing.assert_allclose(g.beta / np.pi, [0.06589, 0.07438, 0.07438], atol=1e-5)
