"""Work spread over processes gives the single-process results, bit for bit, in order."""

from __future__ import annotations

import numpy as np

from grasp_cli.planning.planner import plan
from grasp_cli.planning.problem import Problem
from grasp_cli.report import plan_document


def test_two_workers_equal_one(bulb_problem: Problem) -> None:
    one = plan_document(plan(bulb_problem, workers=1))
    two = plan_document(plan(bulb_problem, workers=2))
    assert one == two


def test_parallel_search_equals_serial(bulb_problem: Problem) -> None:
    from grasp_cli.search.feasible import search

    args = (
        bulb_problem.object,
        bulb_problem.hand,
        bulb_problem.families,
        bulb_problem.joint_samples,
    )
    serial, s1 = search(*args, workers=1)
    parallel, s2 = search(*args, workers=2)
    assert [g.id for g in serial] == [g.id for g in parallel] == list(range(1, len(serial) + 1))
    for a, b in zip(serial, parallel, strict=True):
        assert a.placement == b.placement
        np.testing.assert_array_equal(a.beta, b.beta)
        np.testing.assert_array_equal(a.points, b.points)
    assert s1.spreads == s2.spreads and s1.combinations == s2.combinations
