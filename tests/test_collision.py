"""Link bodies against the object and each other, checked by independent means: closed-form
depths of boxes pushed into a face, and dense surface sampling of the link shapes against the
object's point signed distance (a sampled point's depth never exceeds the penetration depth, so
an accepted grasp has no sample deeper than the tolerance, and a sample deeper than it proves a
rejection)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from grasp_cli.geometry.parts import Polytope, Segment, Sphere
from grasp_cli.geometry.transforms import matrix_from_rpy
from grasp_cli.geometry.union import UnionObject
from grasp_cli.hand.chains import Body, Coupling, Finger, Hand, Joint
from grasp_cli.hand.collision import CollisionCounts, body_poses, collision_free
from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.problem import build_problem
from grasp_cli.search.feasible import search

ROOT = Path(__file__).resolve().parent.parent
BOX = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
TOL = 0.05

#: the object: a 20 × 20 × 20 box, its top face at z = 0
BLOCK = UnionObject(
    (Polytope(name="block", vertices=BOX * 10.0, position=np.array([0, 0, -10.0])),)
)

LINKS = {
    "box": Polytope(vertices=BOX * [3.0, 2.0, 1.0]),
    "rounded box": Polytope(vertices=BOX * [3.0, 2.0, 0.5], extension=0.5),
    "capsule": Segment(ends=np.array([[-3.0, 0, 0], [3.0, 0, 0]]), extension=1.0),
    "ball": Sphere(radius=1.0),
}


def _palm_hand(shape: object, tolerance: float = TOL) -> Hand:
    """A hand whose only body is ``shape`` rigid with the palm, its frame at H's origin."""
    body = Body("palm", None, (), (shape,))  # type: ignore[arg-type]
    coupling = Coupling(np.zeros((0, 0)), np.zeros(0), 0.0)
    return Hand((), 0.0, False, coupling, bodies=(body,), collision_tolerance=tolerance)


@pytest.mark.parametrize("link", sorted(LINKS))
@pytest.mark.parametrize("factor", [0.5, 0.999, 1.001, 2.0, 40.0])
def test_a_link_pushed_into_a_face_is_rejected_beyond_the_tolerance(
    link: str, factor: float
) -> None:
    """Each shape's lowest point is put ``factor × tolerance`` below the top face (its half
    height is known in closed form), turned about z at random: accepted iff factor ≤ 1."""
    shape = LINKS[link]
    half = float(shape.support(np.array([[0.0, 0.0, -1.0]]))[0])
    depth = factor * TOL
    rng = np.random.default_rng(1)
    n = 6
    rotation = np.stack([matrix_from_rpy([0.0, 0.0, a]) for a in rng.uniform(0, 6, n)])
    position = np.column_stack([rng.uniform(-4, 4, (n, 2)), np.full(n, half - depth)])
    counts = CollisionCounts()
    ok = collision_free(BLOCK, _palm_hand(shape), np.zeros((n, 0)), rotation, position, counts)
    assert np.all(ok == (factor <= 1.0)), (link, factor)
    assert counts.rejected == (0 if factor <= 1.0 else n)


def test_a_tilted_box_corner_sinks_as_deep_as_the_closed_form() -> None:
    """A box turned so one corner points down: the corner's depth below the face is the
    penetration depth (a corner into a large face); accepted just above, rejected just below."""
    shape = LINKS["box"]
    rotation = matrix_from_rpy([0.6, 0.5, 0.2])
    lowest = float(np.min((BOX * [3.0, 2.0, 1.0]) @ rotation.T, axis=0)[2])
    for factor, expected in ((0.9, True), (1.1, False)):
        position = np.array([[0.0, 0.0, -lowest - factor * TOL]])
        ok = collision_free(
            BLOCK, _palm_hand(shape), np.zeros((1, 0)), rotation[None], position, CollisionCounts()
        )
        assert bool(ok[0]) is expected


def _slider(name: str, x: float, sign: float, pad: Polytope) -> Finger:
    joint = Joint(
        f"{name}_slide", "prismatic", np.array([x, 0.0, 0.0]), np.eye(3), np.array([sign, 0, 0])
    )
    return Finger(name, (joint,), pad, None, 0.0, 10.0)


def test_two_fingers_that_overlap_are_rejected() -> None:
    """Two pads 2 wide sliding toward each other from x = ±5: at β each pad's face is at
    ±(4 − β), so they overlap by 2β − 8 (a closed form) for β in [4, 5]."""
    pad = Polytope(vertices=BOX * [1.0, 1.0, 1.0])
    left, right = _slider("left", 5.0, -1.0, pad), _slider("right", -5.0, 1.0, pad)
    bodies = (Body("left", 0, left.joints, (pad,)), Body("right", 1, right.joints, (pad,)))
    coupling = Coupling(np.zeros((0, 2)), np.zeros(0), 0.0)
    hand = Hand((left, right), 0.0, False, coupling, bodies=bodies, collision_tolerance=TOL)
    beta = np.array([3.9, 4.0, 4.0 + 0.49 * TOL, 4.0 + 0.51 * TOL, 5.0])
    far = np.array([0.0, 0.0, 100.0])  # the hands far above the block: only the fingers meet
    n = len(beta)
    counts = CollisionCounts()
    ok = collision_free(
        BLOCK, hand, np.column_stack([beta, beta]), np.tile(np.eye(3), (n, 1, 1)),
        np.tile(far, (n, 1)), counts,
    )  # fmt: skip
    assert ok.tolist() == [True, True, True, False, False]
    assert counts.by_body == {"left × right": 2}


def test_an_idle_fingers_tip_link_is_checked_against_the_object() -> None:
    """A pad that is its finger's tip sinks into the block's top face by 2 × the tolerance
    (closed form: its half height 1 below its centre): a touching tip is its contact and is
    not a collision, an idle one (search/touch.py) is rejected, counted under its link."""
    pad = Polytope(vertices=BOX * [1.0, 1.0, 1.0])
    joint = Joint("drop", "prismatic", np.zeros(3), np.eye(3), np.array([0.0, 0, 1]))
    finger = replace(Finger("f", (joint,), pad, None, 0.0, 10.0), tip_body="f.tip")
    body = Body("f.tip", 0, finger.joints, (pad,))
    coupling = Coupling(np.zeros((0, 1)), np.zeros(0), 0.0)
    hand = Hand((finger,), 0.0, False, coupling, bodies=(body,), collision_tolerance=TOL)
    n = 2
    rotation, position = np.tile(np.eye(3), (n, 1, 1)), np.zeros((n, 3))
    beta = np.full((n, 1), 1.0 - 2.0 * TOL)  # the pad's lowest face 2 × TOL below z = 0
    counts = CollisionCounts()
    idle = np.array([[False], [True]])
    ok = collision_free(BLOCK, hand, beta, rotation, position, counts, idle)
    assert ok.tolist() == [True, False]
    assert counts.by_body == {"f.tip": 1}
    assert collision_free(BLOCK, hand, beta, rotation, position, CollisionCounts()).all()


def _capsule_bulb(tmp_path: Path) -> Path:
    """The bulb with capsules along the fingers (from the hinge to just short of the tip ball)
    and a disc for the palm."""
    text = (ROOT / "scenarios" / "bulb.yaml").read_text()
    capsule = "link: [{kind: capsule, ends: [[0, 0, 0], [0, 0, L - r - 3]], radius: 1}]"
    for k in (1, 2, 3):
        text = text.replace(
            f"{{name: f{k}_hinge, type: revolute, axis: [0, 1, 0],",
            f"{{name: f{k}_hinge, type: revolute, axis: [0, 1, 0], {capsule},",
        )
    text = text.replace(
        "    contact: true\n",
        "    contact: true\n    shapes: [{kind: frustum, circles: [{z: 24, radius: 14}, "
        "{z: 30, radius: 14}]}]\n",
        1,
    )
    text = text.replace("tolerance: 0.01         # rad", "tolerance: 0.05         # rad")
    path = tmp_path / "bulb_capsules.yaml"
    path.write_text(text)
    return path


def _samples(shape: object, rng: np.random.Generator, count: int = 8000) -> np.ndarray:
    """Points of a convex shape (its frame), from its closed-form point distance alone: random
    points of its bounding box projected on its surface (x − sd · n), and those inside."""
    axes = np.vstack([np.eye(3), -np.eye(3)])
    h = shape.support(axes)  # type: ignore[attr-defined]
    points = rng.uniform(-h[3:], h[:3], (count, 3))
    sd, normal = shape.signed_distance(points)  # type: ignore[attr-defined]
    return np.vstack([points - sd[:, None] * normal, points[sd <= 0]])


def _sampled_depths(problem, grasps, count: int = 8000) -> np.ndarray:  # type: ignore[no-untyped-def]
    """The deepest sampled point of any body in the object, per grasp."""
    hand = problem.hand
    poses = np.array([hand.hand_in_object(g.hand_pose) for g in grasps])
    beta = np.array([g.beta for g in grasps])
    rng = np.random.default_rng(0)
    depth = np.zeros(len(grasps))
    for body in hand.bodies:
        rot, pos = body_poses(body, beta, poses[:, :3, :3], poses[:, :3, 3])
        for shape in body.shapes:
            samples = _samples(shape, rng, count)
            for i in range(len(grasps)):
                sd = problem.object.signed_distance(pos[i] + samples @ rot[i].T)[0]
                depth[i] = max(depth[i], -float(sd.min()))
    return depth


def test_collision_checks_agree_with_dense_sampling_on_the_bulb(tmp_path: Path) -> None:
    problem = build_problem(load_scenario(_capsule_bulb(tmp_path)))
    hand = problem.hand
    assert [b.name for b in hand.bodies] == ["f1.link1", "f2.link1", "f3.link1", "palm"]
    grasps, _ = search(problem.object, replace(hand, bodies=()), problem.families, 256)
    kept, stats = search(problem.object, hand, problem.families, 256)
    kept_ids = {(tuple(g.placement.values()), tuple(g.beta)) for g in kept}
    accepted = np.array([(tuple(g.placement.values()), tuple(g.beta)) in kept_ids for g in grasps])
    assert stats.collisions.rejected == len(grasps) - len(kept) > 0
    assert np.count_nonzero(accepted) == len(kept) > 0
    depth = _sampled_depths(problem, grasps)
    assert np.all(depth[accepted] <= hand.collision_tolerance + 1e-9)
    assert np.all(~accepted[depth > hand.collision_tolerance + 1e-9])
    # and here the samples find every rejected link inside the bulb beyond the tolerance
    assert np.all(depth[~accepted] > hand.collision_tolerance)


@pytest.mark.slow
def test_gripper_links_against_dense_sampling_of_the_mug() -> None:
    """The parallel-jaw gripper's boxes (coal's path) against the decomposed mug: the grasps
    the search finds without bodies, checked by collision_free and by sampling (every rejected
    one and as many accepted ones, to keep the sampling short)."""
    problem = build_problem(load_scenario(ROOT / "scenarios" / "gripper.yaml"))
    hand = problem.hand
    grasps, _ = search(problem.object, replace(hand, bodies=()), problem.families, 64)
    assert len(grasps) > 50
    poses = np.array([hand.hand_in_object(g.hand_pose) for g in grasps])
    beta = np.array([g.beta for g in grasps])
    ok = collision_free(
        problem.object, hand, beta, poses[:, :3, :3], poses[:, :3, 3], CollisionCounts()
    )
    assert 0 < np.count_nonzero(~ok) < len(grasps)
    rejected = np.flatnonzero(~ok)
    chosen = np.r_[rejected, np.flatnonzero(ok)[: max(len(rejected), 8)]]
    depth = _sampled_depths(problem, [grasps[i] for i in chosen], count=1500)
    assert np.all(depth[ok[chosen]] <= hand.collision_tolerance + 1e-12)
    assert np.all(~ok[chosen][depth > hand.collision_tolerance + 1e-12])
