"""What touches: fingers that touch nothing, checked against the closed-form fingers of the spec.

The hand is the bulb's (tip centre at radius R + L sin β from the axis, L cos β along it) over a
ball of radius 20 whose centre the hand's axis misses by up to 24 mm, so some fingers close past
it. Every idle finger's tip must clear the ball over its whole range (sampled densely here, in
closed form), every touching finger's tip must touch it, and every placement where the closed
form says exactly the idle fingers are free must give its grasp.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from grasp_cli.hand.chains import TouchRule
from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.planner import Plan, plan
from grasp_cli.planning.problem import Problem, build_problem
from grasp_cli.search.touch import IDLE, combinations

HERE = Path(__file__).resolve().parent
L, R, TIP, BALL = 60.0, 10.0, 5.0, 20.0
DENSE = np.linspace(0.0, np.pi / 2, 4001)


def _problem(tmp_path: Path, touch: str | None) -> Problem:
    text = (HERE / "touch_ball.yaml").read_text()
    line = next(x for x in text.splitlines() if x.startswith("  touch:"))
    path = tmp_path / "ball.yaml"
    path.write_text(text.replace(line, touch or ""))
    return build_problem(load_scenario(path))


@pytest.fixture(scope="module")
def plans(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Plan]:
    tmp = tmp_path_factory.mktemp("touch")
    rules = {
        "every": None,
        "at_least_3": "  touch: {at_least: 3}",
        "closed": "  touch: {at_least: 2}",
        "open": "  touch: {at_least: 2, idle: open}",
        "f1": "  touch: {at_least: 2, fingers: [f1]}",
    }
    out = {}
    for name, rule in rules.items():
        folder = tmp / name
        folder.mkdir()
        out[name] = plan(_problem(folder, rule))
    return out


def _gaps(finger: int, beta: np.ndarray, rotation: np.ndarray, position: np.ndarray) -> np.ndarray:
    """ρ of finger ``finger``'s tip at β (n,) with the hand frame at (rotation, position) in O,
    from the spec's closed form: the centre at R + L sin β from the axis, L cos β along it."""
    kappa = 2 * np.pi * finger / 3
    reach = L * np.sin(beta) + R
    local = np.stack([reach * np.cos(kappa), reach * np.sin(kappa), L * np.cos(beta)], 1)
    centre = local @ rotation.T + position
    return np.asarray(np.linalg.norm(centre, axis=1) - BALL - TIP)


def _tip_gaps(p: Plan, grasp_index: int, finger: int, beta: np.ndarray) -> np.ndarray:
    """ρ of finger ``finger``'s tip at β (n,) for one grasp (a chain hand: H is its root)."""
    pose = p.grasps[grasp_index].hand_pose
    return _gaps(finger, beta, pose[:3, :3], pose[:3, 3])


def _free(p: Plan, grasp_index: int, finger: int) -> bool:
    return bool(np.all(_tip_gaps(p, grasp_index, finger, DENSE) > 0.0))


def test_without_a_rule_and_with_every_finger_required_the_grasps_are_the_papers(
    plans: dict[str, Plan],
) -> None:
    every, three = plans["every"], plans["at_least_3"]
    assert len(every.grasps) == len(three.grasps) > 0
    for a, b in zip(every.grasps, three.grasps, strict=True):
        assert (a.family, a.index) == (b.family, b.index)
        np.testing.assert_array_equal(a.beta, b.beta)
        assert a.bodies == b.bodies == ("f1", "f2", "f3")


def test_idle_fingers_clear_the_ball_over_their_range_and_touching_ones_touch_it(
    plans: dict[str, Plan],
) -> None:
    p = plans["closed"]
    idle = 0
    for i, g in enumerate(p.grasps):
        assert len(g.touching) >= 2
        assert g.bodies == tuple(f"f{k + 1}" for k in g.touching)
        for k in range(3):
            if g.touches(k):
                assert abs(_tip_gaps(p, i, k, g.beta[k : k + 1])[0]) < 1e-7
            else:
                idle += 1
                assert g.stands[k] == "closed" and g.beta[k] == np.pi / 2
                assert _free(p, i, k)
    assert idle > 100


def test_every_placement_with_free_fingers_gives_its_grasp(plans: dict[str, Plan]) -> None:
    """The three-finger grasps are the paper's; each placement where the closed form finds one
    finger free over its range and the other two touching gives exactly one grasp more."""
    every, closed = plans["every"], plans["closed"]
    full = {(g.family, g.index): g for g in every.grasps}
    by_placement: dict[tuple[int, int], list[int]] = {}
    for i, g in enumerate(closed.grasps):
        by_placement.setdefault((g.family, g.index), []).append(i)
    for key, rows in by_placement.items():
        three = [i for i in rows if len(closed.grasps[i].touching) == 3]
        if key in full:
            assert len(three) == 1
            np.testing.assert_array_equal(closed.grasps[three[0]].beta, full[key].beta)
        for i in rows:  # the closed form agrees on which fingers are free
            g = closed.grasps[i]
            assert all(_free(closed, i, k) != g.touches(k) for k in range(3))
    # at every placement the search skipped, the closed form finds no finger pair that touches
    # with the third free (placements where two fingers are free make no grasp: at_least 2)
    problem = closed.problem
    rotation, position = problem.families[0].hand_poses(problem.hand.palm_offset)
    missing = 0
    for index in range(len(position)):
        if (0, index) in by_placement:
            continue
        free = [bool(np.all(_gaps(k, DENSE, rotation[index], position[index]) > 0.0))
                for k in range(3)]  # fmt: skip
        missing += sum(free) == 1
    assert missing == 0


def test_idle_open_fingers_stand_at_their_open_bound(plans: dict[str, Plan]) -> None:
    """Held open, a finger may stand idle wherever its tip clears the ball at β_lo (on this
    hand a tip that meets the ball as it closes starts inside it, so the grasps are those of
    ``closed`` with the idle fingers at the other bound)."""
    p, closed = plans["open"], plans["closed"]
    assert len(p.grasps) == len(closed.grasps)
    for i, (g, c) in enumerate(zip(p.grasps, closed.grasps, strict=True)):
        assert g.touching == c.touching
        for k in range(3):
            if not g.touches(k):
                assert g.stands[k] == "open" and g.beta[k] == 0.0
                assert _tip_gaps(p, i, k, np.zeros(1))[0] > 0.0


def test_a_required_finger_touches_in_every_grasp(plans: dict[str, Plan]) -> None:
    p, closed = plans["f1"], plans["closed"]
    assert all(g.touches(0) for g in p.grasps)
    assert len(p.grasps) == sum(g.touches(0) for g in closed.grasps) < len(closed.grasps)


def test_combinations_are_the_brute_force_product_filtered() -> None:
    rng = np.random.default_rng(3)
    for _ in range(200):
        m = int(rng.integers(1, 5))
        options = [np.arange(int(rng.integers(0, 3))) for _ in range(m)]
        idle = [bool(rng.integers(0, 2)) for _ in range(m)]
        palm = bool(rng.integers(0, 2))
        rule = TouchRule(
            at_least=int(rng.integers(1, m + 2)),
            required=tuple(k for k in range(m) if rng.random() < 0.3),
        )
        expected = []
        for combo in itertools.product(*[[*o.tolist(), IDLE] for o in options]):
            on = [c != IDLE for c in combo]
            if any(c == IDLE and not idle[k] for k, c in enumerate(combo)):
                continue
            if sum(on) and sum(on) + palm >= rule.at_least and all(on[k] for k in rule.required):
                expected.append(combo)
        assert sorted(combinations(rule, options, idle, palm)) == sorted(expected)
        every = list(combinations(TouchRule(), options, idle, palm))
        assert every == list(itertools.product(*[o.tolist() for o in options]))


def test_a_subset_of_placements_searches_as_those_placements_do(tmp_path: Path) -> None:
    """``Placements.take`` keeps each placement whole: the grasps found on every third placement
    are those the whole family finds there (the search's cost probe, planning/budget.py, runs on
    such a subset)."""
    from dataclasses import replace

    from grasp_cli.planning import budget
    from grasp_cli.planning.budget import measured_search_time
    from grasp_cli.search.feasible import search
    from grasp_cli.search.refine import Refine

    problem = _problem(tmp_path, "  touch: {at_least: 2}")
    family = problem.families[0]
    rows = np.arange(0, len(family), 3)
    whole, _ = search(problem.object, problem.hand, [family], problem.joint_samples)
    part, _ = search(problem.object, problem.hand, [family.take(rows)], problem.joint_samples)
    expected = [g for g in whole if g.index % 3 == 0]
    assert len(part) == len(expected) > 0
    for a, b in zip(part, expected, strict=True):
        assert rows[a.index] == b.index and a.stands == b.stands
        np.testing.assert_array_equal(a.beta, b.beta)
        np.testing.assert_array_equal(a.hand_pose, b.hand_pose)
    measured = measured_search_time(problem)
    assert 0.0 < measured.grid < 60.0 and measured.refine == measured.touching == 0
    # where it refines, the probe's placements with a grasp (at most PROBE_TOUCHING) are timed
    # again: those the whole family's search finds grasps at
    refining = replace(problem, refine=Refine(2, 0.12, 6, 4.0, (), 40))
    measured = measured_search_time(refining)
    spread = np.linspace(0, len(family) - 1, budget.PROBE_PLACEMENTS + budget.PROBE_WARMUP)
    timed = np.unique(spread.round().astype(int))[budget.PROBE_WARMUP :]
    with_grasp = {g.index for g in whole} & set(timed.tolist())
    assert measured.probed == len(timed)
    assert measured.touching == min(budget.PROBE_TOUCHING, len(with_grasp)) > 0
    assert 0.0 < measured.refine < 60.0 and measured.seconds == measured.grid + measured.refine


def test_perturbed_grasps_keep_idle_fingers_idle_while_they_clear_the_ball(
    plans: dict[str, Plan],
) -> None:
    """Robust quality's re-closing (planning/closing.py) keeps an idle finger's β and fails the
    perturbation exactly where the closed form finds its tip meeting the ball somewhere in its
    range at the moved pose; the touching fingers still touch (to the root tolerance)."""
    from collections import defaultdict

    from grasp_cli.hand.collision import CollisionCounts
    from grasp_cli.planning.closing import reclose

    p = plans["closed"]
    groups: dict[tuple[str, ...], list[int]] = defaultdict(list)
    for i, g in enumerate(p.grasps):
        if len(g.touching) == 2:
            groups[g.bodies].append(i)
    rng = np.random.default_rng(5)
    shift = rng.normal(size=(12, 3))
    shift *= rng.uniform(0.5, 6.0, (12, 1)) / np.linalg.norm(shift, axis=1, keepdims=True)
    turn = np.tile(np.eye(3), (12, 1, 1))
    failed = held = 0
    for members in groups.values():
        chosen = [p.grasps[i] for i in members[:6]]
        again = reclose(p.problem, chosen, shift, turn, CollisionCounts())
        for k, g in enumerate(chosen):
            (idle,) = [f for f in range(3) if not g.touches(f)]
            for s in range(len(shift)):
                row = k * len(shift) + s
                moved = g.hand_pose.copy()
                moved[:3, 3] += shift[s]
                clear = bool(np.all(_gaps(idle, DENSE, moved[:3, :3], moved[:3, 3]) > 0.0))
                why = again.failure[row] or ""
                assert ("idle, meets the object" in why) == (not clear), (row, why)
                assert again.beta[row, idle] == g.beta[idle]
                failed += not clear
                held += clear and bool(again.formed[row])
                for f in g.touching if again.formed[row] else ():
                    gap = _gaps(f, again.beta[row, f : f + 1], moved[:3, :3], moved[:3, 3])
                    assert abs(gap[0]) < 1e-6
    assert failed > 0 and held > 0


def test_validate_and_plan_say_what_touches(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from grasp_cli.cli import app

    shown = CliRunner().invoke(app, ["validate", str(HERE / "touch_ball.yaml")])
    assert shown.exit_code == 0, shown.output
    assert "touch: at least 2 contacts" in " ".join(shown.output.split())
    out = tmp_path / "out"
    planned = CliRunner().invoke(app, ["plan", str(HERE / "touch_ball.yaml"), "-o", str(out)])
    assert planned.exit_code == 0, planned.output
    assert "156 of them with a finger that touches nothing" in " ".join(planned.output.split())
    import json

    doc = json.loads((out / "plan.json").read_text())
    for g in doc["grasps"]:
        touching = [f for f, state in g["fingers"].items() if state == "touch"]
        assert [c["body"] for c in g["contacts"]] == touching
        assert all(state in ("touch", "closed") for state in g["fingers"].values())


def test_a_plan_with_fingers_off_rescores_to_its_qualities(tmp_path: Path) -> None:
    """plan.json (with its ``fingers``) read back as a grasps file: `grasp score` gives every
    grasp the plan's Q (the contacts are the touching fingers' alone)."""
    import json

    from typer.testing import CliRunner

    from grasp_cli.cli import app

    scenario = str(HERE / "touch_ball.yaml")
    runner = CliRunner()
    assert runner.invoke(app, ["plan", scenario, "-o", str(tmp_path / "p"), "-q"]).exit_code == 0
    plan_json = tmp_path / "p" / "plan.json"
    args = ["score", str(plan_json), "-s", scenario, "-o", str(tmp_path / "s")]
    scored = runner.invoke(app, args)
    assert scored.exit_code == 0, scored.output
    planned = {g["id"]: g["quality"]["push"] for g in json.loads(plan_json.read_text())["grasps"]}
    again = json.loads((tmp_path / "s" / "score.json").read_text())["grasps"]
    assert len(again) == len(planned)
    for g in again:
        assert g["quality"]["push"] == pytest.approx(planned[g["id"]], rel=1e-9, abs=1e-12)
