"""Pruned selection against exhaustive evaluation."""

from __future__ import annotations

import numpy as np
import pytest

from grasp_cli import sizes
from grasp_cli.planning.planner import Plan, make_programs
from grasp_cli.quality.optimal import best_of, select_pruned


def test_best_of_skips_unbalanced_and_breaks_ties_by_order() -> None:
    assert best_of([-1.0, 0.9, 0.8, 0.8, -1.0]) == 2
    assert best_of([-1.0, -1.0]) is None
    assert best_of([]) is None
    assert best_of([0.0, 0.5]) == 0


def test_pruned_optimum_equals_exhaustive(bulb_plan: Plan) -> None:
    programs = make_programs(bulb_plan.problem, bulb_plan.grasps)
    for task in bulb_plan.problem.tasks:
        exhaustive = bulb_plan.selections[task.name]
        expected = best_of([exhaustive.qualities[i].quality for i in range(len(bulb_plan.grasps))])
        assert exhaustive.optimal == expected
        pruned = select_pruned(programs, task.wrenches)
        assert pruned.optimal == exhaustive.optimal
        assert abs(pruned.quality - exhaustive.quality) <= 1e-12
        assert len(pruned.lower_bounds) > len(bulb_plan.grasps) / 2  # pruning does prune
        for i, bound in pruned.lower_bounds.items():
            true_q = exhaustive.qualities[i].quality
            assert bound <= true_q + 1e-12  # a lower bound of the grasp's quality ...
            assert bound >= exhaustive.quality  # ... that already rules it out
        for i, q in pruned.qualities.items():
            # σ at a sample may come from another optimal basis: equal to rounding.
            assert abs(q.quality - exhaustive.qualities[i].quality) <= 1e-12


def test_pruned_matches_exhaustive_on_shuffled_orders(bulb_plan: Plan) -> None:
    """Whatever the order of the candidates, the pruned search finds the exhaustive optimum."""
    rng = np.random.default_rng(1)
    task = bulb_plan.problem.tasks[0]
    q = np.array(
        [bulb_plan.selections[task.name].qualities[i].quality for i in range(len(bulb_plan.grasps))]
    )
    programs = make_programs(bulb_plan.problem, bulb_plan.grasps)
    for _ in range(3):
        order = rng.permutation(len(programs))
        pruned = select_pruned([programs[i] for i in order], task.wrenches)
        assert pruned.optimal is not None
        assert q[order[pruned.optimal]] == q[order][best_of(q[order])]


def test_pruning_in_units_finds_the_exhaustive_optimum(
    bulb_plan: Plan, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Units with their own incumbents, over two processes: same optimum, valid bounds."""
    from grasp_cli.planning import planner

    monkeypatch.setattr(sizes, "PRUNE_UNIT", 16)
    pruned = planner.plan(bulb_plan.problem, best_only=True, workers=2)
    for name, full in bulb_plan.selections.items():
        sel = pruned.selections[name]
        assert sel.optimal == full.optimal
        for i, bound in sel.lower_bounds.items():
            assert full.quality <= bound <= full.qualities[i].quality + 1e-12


@pytest.mark.parametrize(("first", "largest", "peaks"), [(1, 1, 1), (2, 7, 1), (4, 64, 3)])
def test_pruned_batches_of_any_size_with_unbalanced_grasps(
    bulb_plan: Plan, monkeypatch: pytest.MonkeyPatch, first: int, largest: int, peaks: int
) -> None:
    """Batches from one grasp to many, bounds at one to three peaks, and two-contact grasps
    (most samples unbalanced) mixed in: the exhaustive optimum, and every unbalanced grasp
    reported as −1 with a reason, never as the optimum."""
    from test_dual_simplex import random_grasp

    from grasp_cli.quality import SigmaProgram, optimal, task_qualities
    from grasp_cli.quality.contacts import edge_wrenches

    monkeypatch.setattr(sizes, "PRUNE_FIRST", first)
    monkeypatch.setattr(sizes, "PRUNE_BATCH", largest)
    monkeypatch.setattr(optimal, "PRUNE_PEAKS", peaks)
    rng = np.random.default_rng(7)
    programs = make_programs(bulb_plan.problem, bulb_plan.grasps[:60])
    for k in (0, 9, 30, 31, 50):
        programs.insert(k, SigmaProgram(edge_wrenches(*random_grasp(rng, 2, 6, 0.3))))
    task = bulb_plan.problem.tasks[1]
    exhaustive = [q.quality for q in task_qualities(programs, task.wrenches)]
    pruned = select_pruned(programs, task.wrenches)
    assert pruned.optimal == best_of(exhaustive)
    assert len(pruned.lower_bounds) > 0
    for k in (0, 9, 30, 31, 50):  # the two-contact grasps (inserted in increasing order)
        assert exhaustive[k] == -1
        if k in pruned.qualities:
            assert pruned.qualities[k].quality == -1 and pruned.qualities[k].reason
        else:
            assert pruned.lower_bounds[k] >= pruned.quality
