"""The feasibility search against independent computations."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.optimize import brentq

from grasp_cli.hand.chains import Coupling, Hand
from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.planner import Plan
from grasp_cli.planning.problem import Problem, build_problem
from grasp_cli.search.feasible import search
from grasp_cli.search.placement import sphere_latlong

PAPER_CONTACTS_A = np.array(
    [[6.764, 0, 18.820], [6.764, -16.299, -9.410], [6.764, 16.299, -9.410], [-20, 0, 0]]
)


def _find(plan: Plan, phi: float, psi: float, theta: float):
    for g in plan.grasps:
        p = g.placement
        if np.allclose([p["phi"], p["psi"], p["theta"]], [phi, psi, theta], atol=1e-12):
            return g
    raise AssertionError("placement not among the feasible grasps")


def test_optimum_a_geometry_matches_the_paper(bulb_plan: Plan) -> None:
    g = _find(bulb_plan, 0.0, np.pi, 0.0)
    # Independent: finger 1 lies in the x-z plane, its tip centre at distance R0 + r from O:
    # (60 cos β − 50)² + (60 sin β + 10)² = 25²  ⇔  6000 cos β − 1200 sin β = 5575.
    beta = brentq(lambda b: 6000 * np.cos(b) - 1200 * np.sin(b) - 5575, 0, np.pi / 2, xtol=1e-15)
    np.testing.assert_allclose(g.beta, beta, atol=1e-11)
    assert abs(beta / np.pi - 0.0724) < 0.0002
    np.testing.assert_allclose(g.points, PAPER_CONTACTS_A, atol=0.01)
    assert g.bodies == ("f1", "f2", "f3", "palm")
    np.testing.assert_allclose(g.normals[:3], -g.points[:3] / 20.0, atol=1e-9)  # sphere: inward


def test_optimum_b_is_the_mirror_image(bulb_plan: Plan) -> None:
    g = _find(bulb_plan, 0.0, 0.0, 0.0)
    mirrored = PAPER_CONTACTS_A * np.array([-1, 1, 1])
    # The mirror in x swaps which finger touches where; compare as sets of points.
    for p in mirrored:
        assert np.min(np.linalg.norm(g.points - p, axis=1)) < 0.01


def test_every_contact_is_on_the_surface_and_every_tip_touches(
    bulb_plan: Plan, bulb_problem: Problem
) -> None:
    obj = bulb_problem.object
    for g in bulb_plan.grasps:
        sd, normal, _ = obj.signed_distance(g.points)
        np.testing.assert_allclose(sd, 0.0, atol=1e-9)
        np.testing.assert_allclose(-normal[:3], g.normals[:3], atol=1e-7)


def test_roots_agree_with_a_dense_scan(bulb_problem: Problem) -> None:
    """Count sign changes of ρ(β) on a 20,000-point grid per finger and placement: the search
    (256-point bracketing, facing test disabled by comparing before it) finds the same roots."""
    from grasp_cli.search.finger_roots import finger_roots

    (family,) = bulb_problem.families
    rotation, position = family.hand_poses(bulb_problem.hand.palm_offset)
    rng = np.random.default_rng(5)
    pick = rng.choice(len(family), 24, replace=False)
    for finger in bulb_problem.hand.fingers:
        roots, rejected, _ = finger_roots(
            bulb_problem.object, finger, rotation[pick], position[pick], bulb_problem.joint_samples
        )
        grid = np.linspace(finger.beta_lo, finger.beta_hi, 20000)
        centre, _ = finger.tip(grid)
        for k, idx in enumerate(pick):
            c = position[idx] + centre @ rotation[idx].T
            rho = bulb_problem.object.signed_distance(c)[0] - finger.ball_radius
            changes = np.nonzero(np.sign(rho[:-1]) != np.sign(rho[1:]))[0]
            found = roots.beta[roots.placement == k]
            assert len(found) <= len(changes)
            for b in found:
                assert np.min(np.abs(grid[changes] - b)) < 2 * (grid[1] - grid[0])
        assert rejected >= 0


def test_count_grows_with_the_coupling_tolerance(bulb_problem: Problem) -> None:
    counts = []
    for tolerance in (1e-9, 1e-6, 1e-3, 0.01, 0.02, 0.05, 0.2):
        hand = Hand(
            bulb_problem.hand.fingers,
            bulb_problem.hand.palm_offset,
            True,
            Coupling.all_equal(3, [0, 1, 2], tolerance),
        )
        grasps, stats = search(
            bulb_problem.object, hand, bulb_problem.families, bulb_problem.joint_samples
        )
        counts.append(len(grasps))
        assert stats.placements == 320
    assert counts == sorted(counts)
    # Equal β (to rounding) happens only where the three fingers meet the bulb symmetrically.
    assert counts[0] == counts[1] == counts[2] == 80
    assert counts[-1] == 320


def test_palm_on_the_pole_is_symmetric(bulb_problem: Problem) -> None:
    """Palm at the pole (φ = π/2): the hand's axis is the bulb's axis of revolution, so every finger
    meets the same profile and all three close at the same β, for every ψ and θ."""
    hand = Hand(
        bulb_problem.hand.fingers,
        bulb_problem.hand.palm_offset,
        True,
        Coupling.all_equal(3, [0, 1, 2], 1e-9),
    )
    fam = sphere_latlong(
        np.zeros(3),
        np.eye(3),
        20.0,
        np.array([np.pi / 2]),
        np.arange(8) * np.pi / 4,
        np.arange(8) * np.pi / 12,
        ("phi", "psi", "theta"),
    )
    grasps, _ = search(bulb_problem.object, hand, [fam], bulb_problem.joint_samples)
    assert len(grasps) == 64
    assert np.ptp([g.beta for g in grasps]) < 1e-12


@pytest.mark.parametrize("samples", [64, 1024])
def test_result_does_not_depend_on_the_bracketing_grid(
    bulb_problem: Problem, samples: int, bulb_plan: Plan
) -> None:
    grasps, _ = search(bulb_problem.object, bulb_problem.hand, bulb_problem.families, samples)
    assert len(grasps) == len(bulb_plan.grasps)
    np.testing.assert_allclose(
        [g.beta for g in grasps], [g.beta for g in bulb_plan.grasps], atol=1e-11
    )


def _brackets(rho: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    sign = np.sign(rho)
    return np.nonzero(sign[:, :-1] * sign[:, 1:] < 0)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_coarse_to_fine_grid_has_the_brackets_of_the_full_grid(seed: int) -> None:
    """Random tip paths (wiggly curves) past a ball: the grid evaluated only where its sign is
    unknown has the full grid's sign everywhere, its values at every bracket end, and far fewer
    evaluations."""
    from grasp_cli.search.finger_roots import grid_values

    rng = np.random.default_rng(seed)
    count, samples = 40, 301
    t = np.linspace(0.0, 1.0, samples)
    freq = rng.uniform(0.5, 4.0, (count, 1, 3))
    phase = rng.uniform(0, 2 * np.pi, (count, 1, 3))
    path = 30.0 * np.sin(2 * np.pi * freq * t[None, :, None] + phase)  # (count, samples, 3)
    rho_full = np.linalg.norm(path, axis=2) - 12.0
    calls = []

    def evaluate(p: np.ndarray, g: np.ndarray) -> np.ndarray:
        calls.append(len(p))
        return rho_full[p, g]

    # the farthest any path moves between two samples (the hand frame's reach)
    def reach(g: np.ndarray, h: np.ndarray) -> np.ndarray:
        return np.linalg.norm(path[:, g] - path[:, h], axis=2).max(axis=0)

    found = grid_values(evaluate, reach, count, samples)
    np.testing.assert_array_equal(np.sign(found), np.sign(rho_full))
    p, g = _brackets(rho_full)
    assert len(p) > 20
    for q, h in ((p, g), (p, g + 1)):
        assert (found[q, h] == rho_full[q, h]).all()
    assert sum(calls) < 0.5 * count * samples


def test_an_overlap_known_by_its_sign_only_settles_nothing() -> None:
    """−inf (a deep overlap whose depth is unknown) is no certificate: its neighbours are
    evaluated, and a sign change next to it is found."""
    from grasp_cli.search.finger_roots import grid_values

    rho = np.full((1, 33), 5.0)
    rho[0, :16] = -np.inf
    rho[0, 16] = -0.5  # the surface crossing, between samples 16 and 17

    found = grid_values(
        lambda p, g: rho[p, g], lambda g, h: 0.1 * np.abs(g - h).astype(float), 1, 33
    )
    np.testing.assert_array_equal(np.sign(found), np.sign(rho))
    assert found[0, 16] == -0.5 and found[0, 17] == 5.0


@pytest.mark.parametrize(
    "tip",
    [
        "tip: {kind: ball, center: [0, 0, L], radius: r}",
        "tip: {kind: ellipsoid_patch, a: 1.5*r, b: r, pose: {position: [0, 0, L]}}",
        "tip: {kind: capsule, ends: [[0, -2, L], [0, 2, L]], radius: r}",
    ],
)
def test_skipping_grid_samples_finds_the_same_grasps_bit_for_bit(
    tmp_path: Path, tip: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The search with the coarse-to-fine grid and with every grid sample evaluated (one
    level): the same grasps, joints and contacts, to the last bit."""
    from conftest import SCENARIOS

    import grasp_cli.search.finger_roots as finger_roots
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem

    text = (SCENARIOS / "bulb.yaml").read_text()
    text = text.replace("tip: {kind: ball, center: [0, 0, L], radius: r}", tip)
    text = text.replace("from: 0, to: pi/2,   step: pi/8", "from: 0, to: pi/4,   step: pi/8")
    (tmp_path / "bulb.yaml").write_text(text)
    problem = build_problem(load_scenario(tmp_path / "bulb.yaml"))
    args = (problem.object, problem.hand, problem.families, problem.joint_samples)
    fast, _ = search(*args)
    monkeypatch.setattr(finger_roots, "GRID_STRIDES", (1,))
    full, _ = search(*args)
    assert len(fast) == len(full) >= 16
    for a, b in zip(fast, full, strict=True):
        assert a.placement == b.placement
        assert a.beta.tobytes() == b.beta.tobytes()
        assert a.points.tobytes() == b.points.tobytes()
        assert a.normals.tobytes() == b.normals.tobytes()


def test_the_reach_of_a_tip_bounds_how_far_its_points_move(tmp_path: Path) -> None:
    """The set-tip grid's reach against the largest move, between joint samples, of points
    spread over an ellipsoid patch tip (its support points in many directions)."""
    from conftest import SCENARIOS

    from grasp_cli.geometry.transforms import unit
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.search.finger_roots import tip_reach

    text = (
        (SCENARIOS / "bulb.yaml")
        .read_text()
        .replace(
            "tip: {kind: ball, center: [0, 0, L], radius: r}",
            "tip: {kind: ellipsoid_patch, a: 1.5*r, b: r, pose: {position: [0, 0, L]}}",
        )
    )
    (tmp_path / "bulb.yaml").write_text(text)
    finger = build_problem(load_scenario(tmp_path / "bulb.yaml")).hand.fingers[0]
    grid = np.linspace(finger.beta_lo, finger.beta_hi, 33)
    rot, pos = finger.link_poses(grid)
    points = finger.tip_shape.support_point(unit(np.random.default_rng(0).normal(size=(500, 3))))
    reach = tip_reach(finger.tip_shape, rot, pos)
    g, h = np.array([0, 0, 5, 31]), np.array([1, 16, 32, 32])
    bound = reach(g, h)
    for k in range(len(g)):
        moved = points @ rot[g[k]].T + pos[g[k]] - (points @ rot[h[k]].T + pos[h[k]])
        largest = np.linalg.norm(moved, axis=1).max()
        assert largest <= bound[k] * (1 + 1e-12)
        assert bound[k] < 2.0 * largest  # and not loose by much


@pytest.mark.slow
def test_finger_by_finger_search_finds_what_every_finger_everywhere_finds() -> None:
    """The search settles a finger's roots on the mesh only where every finger has roots so far.
    Against the exhaustive route (every finger's settled roots on every placement, in the
    search's batches, then every combination through the coupling and the link check), on the
    gripper's mug: the same grasps, bit for bit."""
    from conftest import SCENARIOS

    from grasp_cli.search.finger_roots import finger_roots
    from grasp_cli.sizes import SEARCH_CHUNK as CHUNK

    problem = build_problem(load_scenario(SCENARIOS / "gripper.yaml"))
    grasps, stats = search(
        problem.object, problem.hand, problem.families, problem.joint_samples,
        truth=problem.truth,
    )  # fmt: skip
    found = {(g.family, tuple(g.placement.values()), tuple(g.beta)) for g in grasps}
    expected: set[tuple[int, tuple[float, ...], tuple[float, ...]]] = set()
    for f, family in enumerate(problem.families):
        rotations, positions = family.hand_poses(problem.hand.palm_offset)
        for start in range(0, len(family), CHUNK):
            rot, pos = rotations[start : start + CHUNK], positions[start : start + CHUNK]
            roots = [
                finger_roots(problem.object, finger, rot, pos, problem.joint_samples,
                             problem.truth)[0]
                for finger in problem.hand.fingers
            ]  # fmt: skip
            for p in range(len(pos)):
                for beta in _feasible_combinations(problem, roots, p, rot[p], pos[p]):
                    expected.add((f, tuple(float(v) for v in family.values[start + p]), beta))
    assert stats.feasible == len(grasps) > 20
    assert found == expected


def _feasible_combinations(
    problem: Problem, roots: list[Any], p: int, rotation: np.ndarray, position: np.ndarray
) -> list[tuple[float, ...]]:
    """Every choice of one root per finger at placement p that meets the coupling and clears
    the link check."""
    import itertools

    from grasp_cli.hand.collision import CollisionCounts, collision_free

    out = []
    for beta in itertools.product(*[r.beta[r.placement == p] for r in roots]):
        b = np.array(beta)
        if not problem.hand.coupling.satisfied(b[None])[0]:
            continue
        free = collision_free(
            problem.object, problem.hand, b[None], rotation[None], position[None],
            CollisionCounts(),
        )  # fmt: skip
        if free[0]:
            out.append(beta)
    return out
