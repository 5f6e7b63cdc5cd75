"""Fingertips other than balls, end to end: the search through the set-to-set distance."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from conftest import SCENARIOS

from grasp_cli.errors import ScenarioError
from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.planner import plan
from grasp_cli.planning.problem import build_problem
from grasp_cli.search.feasible import search

HERE = Path(__file__).resolve().parent


def _bulb_with_tips(tmp_path: Path, tip: str) -> Path:
    """The bulb scenario on a smaller grid (φ ≤ π/8), with every fingertip replaced."""
    text = (SCENARIOS / "bulb.yaml").read_text()
    text = text.replace("tip: {kind: ball, center: [0, 0, L], radius: r}", tip)
    text = text.replace("from: 0, to: pi/2,   step: pi/8", "from: 0, to: pi/8,   step: pi/8")
    path = tmp_path / "bulb_tips.yaml"
    path.write_text(text)
    return path


def test_a_ball_made_as_an_ellipsoid_patch_plans_like_the_ball(tmp_path: Path) -> None:
    """The same round tip through GJK on an ellipsoid patch and through the closed-form point
    distance: the same grasps, joints, contacts and qualities."""
    ball = build_problem(
        load_scenario(_bulb_with_tips(tmp_path, "tip: {kind: ball, center: [0, 0, L], radius: r}"))
    )
    shaped = build_problem(
        load_scenario(
            _bulb_with_tips(
                tmp_path, "tip: {kind: ellipsoid_patch, a: r, b: r, pose: {position: [0, 0, L]}}"
            )
        )
    )
    assert shaped.hand.fingers[0].ball_radius is None  # really the general path
    plan_ball, plan_shaped = plan(ball, workers=1), plan(shaped, workers=1)
    assert len(plan_ball.grasps) == len(plan_shaped.grasps) >= 16
    for g, h in zip(plan_ball.grasps, plan_shaped.grasps, strict=True):
        assert g.placement == h.placement
        np.testing.assert_allclose(h.beta, g.beta, atol=1e-10)
        np.testing.assert_allclose(h.points, g.points, atol=1e-7)
        np.testing.assert_allclose(h.normals, g.normals, atol=1e-7)
        assert h.parts == g.parts
    for task in ball.tasks:
        for k in range(len(plan_ball.grasps)):
            a = plan_ball.selections[task.name].qualities.get(k)
            b = plan_shaped.selections[task.name].qualities.get(k)
            if a is not None and b is not None:
                assert b.quality == pytest.approx(a.quality, abs=1e-7)


@pytest.mark.slow
@pytest.mark.parametrize(
    "tip",
    [
        "tip: {kind: ellipsoid_patch, a: 1.5*r, b: r, pose: {position: [0, 0, L]}}",
        "tip: {kind: capsule, ends: [[0, -2, L], [0, 2, L]], radius: r}",
    ],
)
def test_the_descent_finds_the_grasps_gjk_finds(
    tmp_path: Path, tip: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Non-ball tips whose distances the certified descent now takes (the head through the
    ball-part closed form, the neck by descent): the same grasps, joints, contacts as the search
    with the descent allowed no steps, where GJK/EPA takes every pair."""
    import grasp_cli.geometry.pair_distance as pd
    from grasp_cli.geometry.surface_descent import descend

    problem = build_problem(load_scenario(_bulb_with_tips(tmp_path, tip)))
    args = (problem.object, problem.hand, problem.families, problem.joint_samples)
    fast, fast_stats = search(*args)
    with monkeypatch.context() as m:
        m.setattr(pd, "descend", lambda *a, **k: descend(*a, **{**k, "steps": 0}))
        slow, slow_stats = search(*args)
    assert len(fast) == len(slow) >= 8
    assert fast_stats.combinations == slow_stats.combinations
    assert any("neck" in g.parts for g in fast)  # the descent really served contacts
    for g, h in zip(fast, slow, strict=True):
        assert g.placement == h.placement and g.parts == h.parts
        np.testing.assert_allclose(g.beta, h.beta, atol=1e-9)
        # GJK's points on a curved tip are within its 1e-5 (combinations of support points)
        np.testing.assert_allclose(g.points, h.points, atol=1e-5)
        np.testing.assert_allclose(g.normals, h.normals, atol=1e-5)
        # the descent's are exact: on the object's surface, with its inward normal there
        fingers = [k for k, b in enumerate(g.bodies) if b != "palm"]
        sd, outward, _ = problem.object.signed_distance(g.points[fingers])
        np.testing.assert_allclose(sd, 0.0, atol=1e-10)
        np.testing.assert_allclose(-outward, g.normals[fingers], atol=1e-8)


def test_parallel_gripper_pads_close_on_the_faces() -> None:
    """Prismatic fingers with rounded box pads (core 2 mm thick, rounding 1 mm, centred 35 mm
    out) on a 40 × 30 box: they touch the x faces at β = 35 − 1 − 1 − 20 = 13 and the y faces
    at β = 18, flat on the face, at the middle of the face for a centred palm."""
    problem = build_problem(load_scenario(HERE / "gripper_pads.yaml"))
    grasps, stats = search(problem.object, problem.hand, problem.families, problem.joint_samples)
    assert stats.placements == 12
    centred = [g for g in grasps if g.placement["rho"] == 0.0]
    assert len(centred) == 4
    assert {round(float(g.beta[0]), 9) for g in centred} == {13.0, 18.0}
    for g in centred:
        across_x = abs(g.normals[0, 0]) > 0.5
        half = 20.0 if across_x else 15.0
        np.testing.assert_allclose(g.beta, 33.0 - half, atol=1e-10)
        axis = np.array([1.0, 0, 0]) if across_x else np.array([0, 1.0, 0])
        for point, normal in zip(g.points[:2], g.normals[:2], strict=True):
            side = np.sign(point @ axis)
            np.testing.assert_allclose(normal, -side * axis, atol=1e-12)  # inward
            np.testing.assert_allclose(point, side * half * axis + [0, 0, -10], atol=1e-9)
        np.testing.assert_allclose(g.points[2], [0, 0, 0], atol=1e-12)  # the palm
    # off-centre palms: the pads still lie flat; the contact point is in the patch
    for g in grasps:
        for point, normal in zip(g.points[:2], g.normals[:2], strict=True):
            assert abs(abs(point @ -normal) - (20.0 if abs(normal[0]) > 0.5 else 15.0)) < 1e-9
            assert -14.0 - 1e-9 <= point[2] <= -6.0 + 1e-9  # within the pad's 8 mm + rounding


def test_gripper_plans_end_to_end() -> None:
    problem = build_problem(load_scenario(HERE / "gripper_pads.yaml"))
    result = plan(problem)
    sel = result.selections["lift"]
    assert sel.optimal is not None and 0 < sel.quality < 1


@pytest.mark.parametrize(
    ("tip", "message"),
    [
        (
            "{kind: capsule, ends: [[0, 0, 0], [0, 0, 0]], radius: 1}",
            "the two ends must differ",
        ),
        ("{kind: cylinder, radius: 1}", "'ball', 'sphere', 'box', 'capsule'"),
        ("{kind: box, size: [1, 0, 1]}", "greater than 0"),
    ],
)
def test_bad_fingertips_are_reported(tmp_path: Path, tip: str, message: str) -> None:
    path = _bulb_with_tips(tmp_path, f"tip: {tip}")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    text = str(info.value)
    assert re.search(r"bulb_tips\.yaml:\d+:\d+: hand\.fingers\[0\]\.tip", text), text
    assert message in text
