"""Borderline decisions: which are reported, and how two plans are compared with them set aside.

The decisions are checked where their value is known in closed form (a link pushed into a face
by exactly its tolerance, a coupling residual at its tolerance); the comparison on summaries
built by hand (a count moved at a borderline placement passes, anywhere else it fails and is
named; grasps after a borderline one are matched by order, not by id; a tie between optima is
not a change). The end-to-end check, plans with perturbed arithmetic against the goldens, is
tests/test_reproducible.py."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from grasp_cli.comparison import compare_plans
from grasp_cli.geometry.parts import Polytope
from grasp_cli.geometry.union import UnionObject
from grasp_cli.hand.chains import Body, Coupling, Hand
from grasp_cli.hand.collision import collision_hits
from grasp_cli.planning.problem import Problem
from grasp_cli.tolerances import tol, within_rounding

GOLDEN = Path(__file__).resolve().parent / "golden"
BOX = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
BLOCK = UnionObject(
    (Polytope(name="block", vertices=BOX * 10.0, position=np.array([0, 0, -10.0])),)
)


def test_within_rounding_is_relative_to_the_scale() -> None:
    scale = 0.1
    band = tol.borderline * scale
    values = np.array([0.5, 0.5 + 0.5 * band, 0.5 - 0.99 * band, 0.5 + 2 * band])
    assert within_rounding(values, 0.5, scale).tolist() == [True, True, True, False]


@pytest.mark.parametrize(("factor", "borderline"), [(1.0, True), (1.0 + 1e-12, True),
                                                    (1.01, False), (0.5, False)])  # fmt: skip
def test_a_link_at_its_tolerance_is_borderline(factor: float, borderline: bool) -> None:
    """A box link sunk ``factor`` × the tolerance into the block's top face (a depth known in
    closed form): borderline only where the depth is the tolerance to rounding."""
    limit = 0.05
    link = Polytope(vertices=BOX * [3.0, 2.0, 1.0])
    body = Body("palm", None, (), (link,))
    hand = Hand((), 0.0, False, Coupling(np.zeros((0, 0)), np.zeros(0), 0.0), bodies=(body,),
                collision_tolerance=limit)  # fmt: skip
    position = np.array([[0.5, -0.5, 1.0 - factor * limit]])
    hits, near = collision_hits(BLOCK, hand, np.zeros((1, 0)), np.eye(3)[None], position)
    assert near.tolist() == [borderline]
    if not borderline:  # at the tolerance itself, rounding takes it either way
        assert hits["palm"].tolist() == [factor > 1.0]


def _summary() -> dict:
    return json.loads((GOLDEN / "gripper.json").read_text())


def test_the_gripper_golden_reports_its_borderline_placements() -> None:
    summary = _summary()
    border = summary["counts"]["borderline"]
    assert border["relative_distance"] == tol.borderline
    assert border["placements"], "the gripper has borderline placements (march, part, patch)"
    total = sum(border["decisions"].values())
    assert total >= len(border["placements"])
    for key in ("placements", "feasible_grasps", "root_combinations"):
        share = sum(b["counts"][key] for b in border["placements"])
        assert 0 <= share <= summary["counts"][key]
    listed = [i for b in border["placements"] for i in b["grasps"]]
    assert len(listed) == sum(b["counts"]["feasible_grasps"] for b in border["placements"])
    assert set(listed) <= set(summary["ids"])


def test_a_count_that_moves_at_a_borderline_placement_passes() -> None:
    before, after = _summary(), _summary()
    place = next(b for b in after["counts"]["borderline"]["placements"] if not b["grasps"])
    place["counts"]["root_combinations"] += 1
    after["counts"]["root_combinations"] += 1
    assert compare_plans(before, after, "gripper") == []


def test_a_count_that_moves_elsewhere_fails_by_name() -> None:
    before, after = _summary(), _summary()
    after["counts"]["root_combinations"] += 1
    problems = compare_plans(before, after, "gripper")
    assert len(problems) == 1
    assert problems[0].startswith("gripper.counts.root_combinations: changed from")


def test_a_placement_borderline_on_one_side_only_is_a_change() -> None:
    before, after = _summary(), _summary()
    after["counts"]["borderline"]["placements"].pop()
    problems = compare_plans(before, after, "gripper")
    assert problems and "borderline in the golden results only" in problems[0]


def test_a_borderline_grasp_that_appears_shifts_ids_but_nothing_else() -> None:
    """One more grasp at a borderline placement: every later id moves by one, and the
    comparison matches the rest by order."""
    before = _summary()
    after = copy.deepcopy(before)
    place = next(b for b in after["counts"]["borderline"]["placements"] if b["grasps"])
    new_id = place["grasps"][-1] + 1
    after["ids"] = after["ids"] + [len(after["ids"]) + 1]
    for q in after["qualities"].values():
        q.insert(new_id - 1, 0.001)  # the new grasp: a better quality than any
    for b in after["counts"]["borderline"]["placements"]:  # later grasps' ids move by one
        b["grasps"] = [i + 1 if i >= new_id else i for i in b["grasps"]]
    place["grasps"].append(new_id)
    place["counts"]["feasible_grasps"] += 1
    after["counts"]["feasible_grasps"] += 1
    for task in after["tasks"].values():
        if task["optimal"] is not None and task["optimal"] >= new_id:
            task["optimal"] += 1
    assert compare_plans(before, after, "gripper") == []
    # the same, but a grasp elsewhere changes its quality: named by its golden id
    task = next(iter(after["qualities"]))
    after["qualities"][task][-1] += 0.5
    problems = compare_plans(before, after, "gripper")
    assert problems == [
        f"gripper.qualities.{task}[grasp {before['ids'][-1]}]: moved from "
        f"{before['qualities'][task][-1]!r} to {after['qualities'][task][-1]!r} "
        f"(by +0.5, tolerance {1e-9 * max(1.0, abs(before['qualities'][task][-1])):g})"
    ]


def test_an_optimum_that_changes_to_a_tie_passes_and_otherwise_fails() -> None:
    before = _summary()
    task = next(t for t, v in before["tasks"].items() if v["optimal"] is not None)
    best = before["tasks"][task]["optimal"]
    other = next(
        i
        for i in before["ids"]
        if i != best
        and i not in {g for b in before["counts"]["borderline"]["placements"] for g in b["grasps"]}
    )
    tie = copy.deepcopy(before)
    tie["tasks"][task]["optimal"] = other
    tie["qualities"][task][other - 1] = tie["tasks"][task]["quality"]
    before_tie = copy.deepcopy(before)
    before_tie["qualities"][task][other - 1] = before["tasks"][task]["quality"]
    assert compare_plans(before_tie, tie, "gripper") == []
    worse = copy.deepcopy(before_tie)
    worse["tasks"][task]["optimal"] = other
    worse["qualities"][task][best - 1] = before["tasks"][task]["quality"] - 0.1
    problems = compare_plans(before_tie, worse, "gripper")
    assert any(p.startswith(f"gripper.tasks.{task}.optimal: changed") for p in problems)


#: two 10 × 20 × 10 boxes side by side, sharing the plane z = 0 as their top face; the seam at
#: x = 0 (part 0 on the left, part 1 on the right)
SLABS = UnionObject(
    (
        Polytope(name="left", vertices=BOX * [5.0, 10.0, 5.0], position=np.array([-5, 0, -5.0])),
        Polytope(name="right", vertices=BOX * [5.0, 10.0, 5.0], position=np.array([5, 0, -5.0])),
    )
)


def _touch(finger: object, x: float) -> tuple[int, bool]:
    """The part a ball tip resting on the slabs' top face at x is said to touch, and whether
    that choice is borderline."""
    from grasp_cli.search.finger_roots import model_contacts

    beta = np.array([0.5 * (finger.beta_lo + finger.beta_hi)])  # type: ignore[attr-defined]
    centre_h, _ = finger.tip(beta)  # type: ignore[attr-defined]
    target = np.array([[x, 1.0, finger.ball_radius]])  # type: ignore[attr-defined]
    found = model_contacts(SLABS, finger, np.eye(3)[None], target - centre_h, beta)  # type: ignore[arg-type]
    return int(found.part[0]), bool(found.borderline[0])


def test_a_tip_on_a_shared_face_touches_the_lower_numbered_part(bulb_problem: Problem) -> None:
    """Over the seam both slabs are at the tip's distance to rounding: whichever rounding makes
    nearer, the part taken is the left one (0), and the choice is not borderline; a tip whose
    distance from the left slab lies between 0.5 and 2 times the band from the right's is
    borderline, one further off is the right slab's (closed form: a ball of radius r resting at
    x > 0 is x² / 2r + O(x⁴) from the left slab's edge)."""
    finger = bulb_problem.hand.fingers[0]
    r = finger.ball_radius
    band = tol.borderline * 2.0 * SLABS.bounding_radius
    for x in (-1e-12, 0.0, 1e-12, 2e-12):
        assert _touch(finger, x) == (0, False), x
    assert _touch(finger, np.sqrt(2 * r * 0.2 * band)) == (0, False)  # within the band: tied
    assert _touch(finger, np.sqrt(2 * r * 1.5 * band)) == (1, True)  # at the band's edge
    assert _touch(finger, np.sqrt(2 * r * 4.0 * band)) == (1, False)  # clearly the right one
    assert _touch(finger, -3.0) == (0, False)
    assert _touch(finger, 3.0) == (1, False)
