"""search.refine: placements refined around the grasps that carry a task.

The neighbours are checked against their definition (angles measured back from the vectors),
the refined grasps against the same placements searched as a grid of their own, the grid's
grasps against a plan without refinement, and the rounds' counts against the grasps.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from grasp_cli import sizes
from grasp_cli.errors import InputError
from grasp_cli.model.scenario import load_scenario
from grasp_cli.picture import hand_pose
from grasp_cli.planning import budget
from grasp_cli.planning.planner import Plan, plan
from grasp_cli.planning.problem import build_problem
from grasp_cli.report import write_plan
from grasp_cli.search import refine
from grasp_cli.search.feasible import search
from grasp_cli.terminal import summary

HERE = Path(__file__).resolve().parent
SCENARIOS = HERE.parent / "scenarios"
ANGLE, DIRECTIONS = 0.1, 5


def _direction(values: np.ndarray) -> np.ndarray:
    lat, lon = values[..., 0], values[..., 1]
    return np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)], axis=-1)


def _gripper(tmp_path: Path, refine_entry: str | None, name: str = "gripper.yaml") -> Path:
    """The shipped gripper on the mug, on a coarse grid (16 directions, 3 turns, 2 standoffs)."""
    text = (SCENARIOS / "gripper.yaml").read_text()
    text = text.replace("near_uniform: {count: 60}", "near_uniform: {count: 16}")
    text = text.replace("    faces: 6", "    faces: 0")
    text = text.replace("step: pi/6, endpoint: false}", "step: pi/3, endpoint: false}")
    text = text.replace("from: 0.01, to: 0.04, step: 0.01}", "from: 0.02, to: 0.03, step: 0.01}")
    search_line = "search: {joint_samples: 64}"
    assert search_line in text
    if refine_entry is not None:
        text = text.replace(search_line, f"search: {{joint_samples: 64, refine: {refine_entry}}}")
    path = tmp_path / name
    path.write_text(
        text.replace("file: meshes/", f"file: {SCENARIOS}/meshes/").replace(
            "file: hands/", f"file: {SCENARIOS}/hands/"
        )
    )
    return path


@pytest.fixture(scope="module")
def plans(tmp_path_factory: pytest.TempPathFactory) -> tuple[Plan, Plan, Path]:
    tmp = tmp_path_factory.mktemp("refine")
    grid = plan(build_problem(load_scenario(_gripper(tmp, None, "grid.yaml"))), workers=1)
    path = _gripper(tmp, f"{{rounds: 2, angle: {ANGLE}, directions: {DIRECTIONS}, tasks: [lift]}}")
    refined = plan(build_problem(load_scenario(path)), workers=2)
    return grid, refined, path


def test_neighbours_are_turned_by_the_angle() -> None:
    rng = np.random.default_rng(3)
    values = np.column_stack([
        rng.uniform(-1.4, 1.4, 7), rng.uniform(0, 2 * np.pi, 7), rng.uniform(0, 6, 7),
        rng.uniform(0, 0.1, 7),
    ])  # fmt: skip
    out = refine.neighbour_values(values, 0.2, 6).reshape(7, 8, 4)
    u, v = _direction(values), _direction(out)
    np.testing.assert_allclose(np.einsum("kj,knj->kn", u, v[:, :6]), np.cos(0.2), atol=1e-12)
    np.testing.assert_allclose(v[:, 6:] - u[:, None], 0.0, atol=1e-12)  # the turns keep u
    # the ring is evenly spread: neighbours next to each other are equally far apart
    chord = np.linalg.norm(v[:, 1:6] - v[:, :5], axis=2)
    np.testing.assert_allclose(chord, 2 * np.sin(0.2) * np.sin(np.pi / 6), atol=1e-12)
    turn = np.angle(np.exp(1j * (out[:, 6:, 2] - values[:, None, 2])))
    np.testing.assert_allclose(turn, [[-0.2, 0.2]] * 7, atol=1e-12)
    np.testing.assert_array_equal(out[:, :6, 2], np.repeat(np.mod(values[:, 2:3], 2 * np.pi), 6, 1))
    np.testing.assert_array_equal(out[:, :, 3], np.repeat(values[:, 3:], 8, axis=1))


def test_keys_are_one_per_placement() -> None:
    a = np.array(
        [[0.3, 1.0, 0.5], [0.3, 1.0, 0.5 + 2 * np.pi], [0.3, 1.0 + 2 * np.pi - 2 * np.pi, -0.0]]
    )
    k = refine.keys(a)
    assert k[0] == k[1] and k[2] == (0.3, 1.0, 0.0)
    pole = np.array([[np.pi / 2, 0.4, 1.0], [np.pi / 2, 2.0, 1.0]])
    assert len(set(refine.keys(pole))) == 1  # every longitude at a pole is one direction
    seen = set(refine.keys(a))
    new = refine.new_neighbours(a, np.array([0, 1]), 0.1, 4, seen)
    assert len(new) == 6  # the two (equal) placements' neighbours, each once
    assert len(refine.new_neighbours(a, np.array([0]), 0.1, 4, seen)) == 0


def test_placements_rebuilt_from_their_values(tmp_path: Path) -> None:
    problem = build_problem(load_scenario(_gripper(tmp_path, None)))
    (family,) = problem.families
    again = refine.placements_at(problem.object, problem.owners, family, family.values)
    for name in ("values", "point", "normal", "o", "t", "theta", "standoff"):
        np.testing.assert_allclose(getattr(again, name), getattr(family, name), atol=1e-12)
    rot, pos = family.hand_poses(problem.hand.palm_offset)
    rot2, pos2 = again.hand_poses(problem.hand.palm_offset)
    np.testing.assert_allclose(rot2, rot, atol=1e-12)
    np.testing.assert_allclose(pos2, pos, atol=1e-12)
    # the palm plane touches the hull where its outward normal is u: no hull point stands past it
    u = -again.normal
    reach = np.max([
        np.max((p.position + p.vertices @ p.rotation.T) @ u.T, axis=0) + p.extension
        for p in problem.object.parts
    ], axis=0)  # fmt: skip
    np.testing.assert_allclose(np.einsum("kj,kj->k", again.point, u), reach, atol=1e-6)


def test_grid_grasps_stay_and_come_first(plans: tuple[Plan, Plan, Path]) -> None:
    grid, refined, _ = plans
    n = len(grid.grasps)
    assert len(refined.grasps) > n
    for a, b in zip(grid.grasps, refined.grasps[:n], strict=False):
        assert a.id == b.id and a.placement == b.placement
        np.testing.assert_array_equal(a.points, b.points)
    for name, sel in grid.selections.items():
        other = refined.selections[name]
        for i, q in sel.qualities.items():
            assert other.qualities[i].quality == q.quality


def test_refined_placements_are_neighbours_of_carrying_grasps(
    plans: tuple[Plan, Plan, Path],
) -> None:
    grid, refined, _ = plans
    problem = refined.problem
    names = problem.families[0].names
    lift = refined.selections["lift"].qualities
    rounds = refined.refined
    assert [r.angle for r in rounds] == [ANGLE, ANGLE / 2]
    start = 0
    ends = np.cumsum([len(grid.grasps)] + [r.grasps for r in rounds])
    seeds = {
        tuple(refined.grasps[i].placement[k] for k in names)
        for i in range(ends[0])
        if 0 <= lift[i].quality <= 1
    }
    assert rounds[0].around == len(seeds)
    family = 1
    for r, stop in zip(rounds, ends[1:], strict=True):
        added = problem.families[family]
        assert len(added) == r.placements
        seed = np.array(sorted(seeds))
        u, v = _direction(seed), _direction(added.values)
        turned = np.isclose(v @ u.T, np.cos(r.angle), atol=1e-9) & np.isclose(
            added.values[:, None, 2], np.mod(seed[None, :, 2], 2 * np.pi), atol=1e-9
        )
        spun = np.isclose(v @ u.T, 1.0, atol=1e-12) & np.isclose(
            np.abs(np.angle(np.exp(1j * (added.values[:, None, 2] - seed[None, :, 2])))),
            r.angle,
            atol=1e-9,
        )
        same_depth = np.isclose(added.values[:, None, 3], seed[None, :, 3])
        assert ((turned | spun) & same_depth).any(axis=1).all()
        found = refined.grasps[int(ends[family - 1]) : int(stop)]
        assert len(found) == r.grasps and all(g.family == family for g in found)
        carrying = [g for g in found if 0 <= lift[g.id - 1].quality <= 1]
        assert len(carrying) == r.carrying
        seeds = {tuple(g.placement[k] for k in names) for g in carrying}
        start, family = stop, family + 1
    # no placement searched twice, over the grid and every round
    every = np.concatenate([f.values for f in problem.families])
    assert len(set(refine.keys(every))) == len(every) == refined.stats.placements
    assert start == len(refined.grasps)


def test_refined_grasps_match_a_grid_of_their_own(plans: tuple[Plan, Plan, Path]) -> None:
    """Each round's placements, searched on their own as one family, give the same grasps."""
    _, refined, _ = plans
    problem = refined.problem
    for family in range(1, len(problem.families)):
        alone, _ = search(problem.object, problem.hand, [problem.families[family]],
                          problem.joint_samples, truth=problem.truth)  # fmt: skip
        mine = [g for g in refined.grasps if g.family == family]
        assert [g.index for g in alone] == [g.index for g in mine]
        for a, b in zip(alone, mine, strict=True):
            np.testing.assert_allclose(a.points, b.points, atol=1e-9)
            np.testing.assert_allclose(a.hand_pose, b.hand_pose, atol=1e-9)


def test_report_and_picture_of_a_refined_grasp(
    plans: tuple[Plan, Plan, Path], tmp_path: Path
) -> None:
    _, refined, path = plans
    write_plan(refined, tmp_path)
    doc = json.loads((tmp_path / "plan.json").read_text())
    entry = doc["search"]["refined"]
    assert entry["tasks"] == ["lift"] and entry["directions"] == DIRECTIONS
    assert [r["placements"] for r in entry["rounds"]] == [r.placements for r in refined.refined]
    assert doc["search"]["placements"] == sum(len(f) for f in refined.problem.families)
    head = " ".join(x for x in summary(refined, {}, 1.0) if isinstance(x, str))
    added = sum(r.placements for r in refined.refined)
    assert f"2 rounds of refinement added {added:,} of the placements" in head
    # the scenario's own problem knows only the grid: a refined grasp is rebuilt from its values
    problem = build_problem(load_scenario(path))
    g = refined.grasps[-1]
    record = next(r for r in doc["grasps"] if r["id"] == g.id)
    pose = hand_pose(problem, record["placement"], record["joints"])
    assert pose is not None
    np.testing.assert_allclose(pose.axle[0], g.hand_pose[:3, 3], atol=1e-9)


def test_same_plan_on_one_process_and_two(plans: tuple[Plan, Plan, Path], tmp_path: Path) -> None:
    _, refined, path = plans
    again = plan(build_problem(load_scenario(path)), workers=1)
    write_plan(refined, tmp_path / "two")
    write_plan(again, tmp_path / "one")
    assert (tmp_path / "one" / "plan.json").read_bytes() == (
        tmp_path / "two" / "plan.json"
    ).read_bytes()


def test_refine_needs_known_tasks_and_outward_normal_placements(tmp_path: Path) -> None:
    with pytest.raises(
        InputError, match=r"gripper.yaml:\d+:\d+: search.refine.tasks\[0\]: no task 'carry'"
    ):
        build_problem(load_scenario(_gripper(tmp_path, "{tasks: [carry]}")))
    bulb = tmp_path / "bulb.yaml"  # the paper's bulb: placements on a sphere part only
    bulb.write_text((SCENARIOS / "bulb.yaml").read_text() + "\nsearch: {refine: {}}\n")
    with pytest.raises(
        InputError, match="refines outward_normal placements, and this scenario has none"
    ):
        build_problem(load_scenario(bulb))


def test_a_round_chooses_its_processes_by_its_own_work(
    plans: tuple[Plan, Plan, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    _, refined, _ = plans
    p = refined.problem
    monkeypatch.setattr(budget, "available_cores", lambda: 7)
    last = len(p.families) - 1
    count = len(p.families[last])
    # a round of two chunks goes on every core, whatever the grid chose
    monkeypatch.setattr(sizes, "REFINE_CHUNK_MIN", count // 2)
    assert budget.search_workers(p, last) == 7
    monkeypatch.setattr(sizes, "REFINE_CHUNK_MIN", count // 2 + 1)
    assert budget.search_workers(p, last) == 1
    # the grid's own rule counts every family once, by its grid evaluations
    per = len(p.hand.fingers) * p.joint_samples * len(p.object.parts)
    monkeypatch.setattr(sizes, "PARALLEL_SEARCH", sum(len(f) for f in p.families) * per)
    assert budget.search_workers(p) == 7
    monkeypatch.setattr(sizes, "PARALLEL_SEARCH", sum(len(f) for f in p.families) * per + 1)
    assert budget.search_workers(p) == 1
