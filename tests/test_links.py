"""Links that touch (search/staged.py): GraspIt!'s closing checked against a dense closing in
closed form, the fingertip rule it reduces to, and a URDF hand rebuilt by MuJoCo."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.problem import Problem, build_problem
from grasp_cli.search.staged import close_finger, touchers

HERE = Path(__file__).parent
BALL = 20.0  # tests/links_ball.yaml's ball, at the origin
R0, L1, L2, RC, R_TIP = 27.0, 30.0, 25.0, 4.0, 5.0
#: a palm of its own geometry for links_ball.yaml: a ball 8 mm behind the face, 3 mm off centre
PALM_BALL = (
    "palm: {offset: 0, contact: true, shapes: "
    "[{kind: sphere, pose: {position: [3, 0, -8]}, radius: 6}]}"
)


def _segment_distance(a: np.ndarray, b: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Distance from ``point`` (3,) to the segments a–b (n, 3) each."""
    ab = b - a
    s = np.clip(np.einsum("ni,ni->n", point - a, ab) / np.einsum("ni,ni->n", ab, ab), 0, 1)
    return np.asarray(np.linalg.norm(a + s[:, None] * ab - point, axis=1))


def _dense_closing(
    rotation: np.ndarray, position: np.ndarray, yaw: float, step: float, floor: float | None = None
) -> tuple:
    """The finger at ``yaw`` closed on the ball in closed form, every ``step`` of β: its two
    joints' holds, and where it cannot close (a link in the ball when open). Each link's
    distance to the ball is a segment's (the capsules) or a point's (the tip ball). With a table
    at z = ``floor``, a link stops where it first meets the ball or reaches down to the table
    (its lowest point: a capsule's lower end less its radius, the tip ball's centre less its)."""
    t = np.arange(0.0, 1.2 + step / 2, step)
    frame = rotation @ Rotation.from_euler("z", yaw).as_matrix()
    base = position + frame @ np.array([R0, 0.0, 0.0])
    axis = frame @ np.array([0.0, -1.0, 0.0])
    centre = np.zeros(3)

    def links(t1: np.ndarray, t2: np.ndarray) -> list[np.ndarray]:
        d1 = Rotation.from_rotvec(np.outer(t1, axis)).apply(frame[:, 2])
        d2 = Rotation.from_rotvec(np.outer(t1 + t2, axis)).apply(frame[:, 2])
        j2 = base + L1 * d1
        end, tip = j2 + (L2 - R_TIP - 1) * d2, j2 + L2 * d2
        gaps = [
            _segment_distance(np.broadcast_to(base, j2.shape), j2, centre) - RC - BALL,
            _segment_distance(j2, end, centre) - RC - BALL,
            np.linalg.norm(tip - centre, axis=1) - R_TIP - BALL,
        ]
        if floor is None:
            return gaps
        heights = [
            np.minimum(base[2], j2[:, 2]) - RC - floor,
            np.minimum(j2[:, 2], end[:, 2]) - RC - floor,
            tip[:, 2] - R_TIP - floor,
        ]
        return [np.minimum(g, h) for g, h in zip(gaps, heights, strict=True)]

    def crossing(f: object, grid: np.ndarray, first: int) -> float:  # Brent's method on it
        return float(brentq(lambda x: f(np.array([x]))[0], grid[first - 1], grid[first],
                            xtol=1e-13))  # fmt: skip

    first = [np.argmax(d <= 0) if (d <= 0).any() else len(t) for d in links(t, t)]
    if min(first) == 0:
        return None, True
    k = int(np.argmin(first))
    if first[k] == len(t):
        return np.array([1.2, 1.2]), False
    held = crossing(lambda x: links(x, x)[k], t, first[k])
    if k > 0:  # the second link or the tip: both joints stop
        return np.array([held, held]), False
    rest = np.r_[held, t[t > held]]
    again = links(np.full(len(rest), held), rest)[1:]
    stop = [np.argmax(d <= 0) if (d[1:] <= 0).any() else len(rest) for d in again]
    j = int(np.argmin(stop))
    if stop[j] == len(rest):
        return np.array([held, 1.2]), False
    end = crossing(lambda x: links(np.full(len(x), held), x)[1 + j], rest, stop[j])
    return np.array([held, end]), False


@pytest.fixture(scope="module")
def problem() -> Problem:
    return build_problem(load_scenario(HERE / "links_ball.yaml"))


def test_closing_matches_dense_closed_form(problem: Problem) -> None:
    """Every placement: each finger's holds (where its links stopped its joints) and whether it
    can close at all, against the same closing in closed form (found on 4,000 steps of β,
    refined by Brent's method)."""
    rotation, position = problem.families[0].hand_poses(problem.hand.palm_offset)
    step = 1.2 / 4000
    checked = links_first = 0
    for k, yaw in enumerate((0.0, np.pi)):
        closed = close_finger(problem.object, problem.hand.fingers[k], touchers(problem.hand, k),
                              rotation, position, problem.joint_samples)  # fmt: skip
        for p in range(len(position)):
            holds, blocked = _dense_closing(rotation[p], position[p], yaw, step)
            assert closed.formed[p] == (not blocked), p
            if blocked:
                continue
            np.testing.assert_allclose(closed.holds[p], holds, atol=1e-7)
            links_first += int(holds[0] < holds[1] - 1e-3)
            checked += 1
    assert checked > 1000 and links_first > 100


def test_links_stop_where_they_reach_the_table_in_closed_form(tmp_path: Path) -> None:
    """With the ball resting on a table (z = −20) and the hand placed all around it, a link
    that reaches down to the table before it meets the ball stops there as if it had touched,
    without a contact, and the joints after it close on: each finger's holds at every
    placement whose open finger is above the table match the closed form with the table to
    1e−7, and at some the table decided."""
    from test_scene import _ball_on_a_table

    problem = build_problem(load_scenario(_ball_on_a_table(tmp_path, "{count: 64, reachable: "
                                                           "false}", palm=False)))  # fmt: skip
    assert problem.scene.table is not None and problem.scene.table.height == pytest.approx(-BALL)
    rotation, position = problem.families[0].hand_poses(problem.hand.palm_offset)
    step = 1.2 / 4000
    checked = decided = 0
    for k, yaw in enumerate((0.0, np.pi)):
        closed = close_finger(problem.object, problem.hand.fingers[k], touchers(problem.hand, k),
                              rotation, position, problem.joint_samples,
                              table=problem.scene.table)  # fmt: skip
        for p in range(len(position)):
            free, _ = _dense_closing(rotation[p], position[p], yaw, step)
            if free is None:  # a link in the ball where it opens: blocked either way
                assert not closed.formed[p]
                continue
            holds, blocked = _dense_closing(rotation[p], position[p], yaw, step, floor=-BALL)
            if blocked:  # below the table where it opens: the scene's checks rule it out
                continue
            assert closed.formed[p], p
            np.testing.assert_allclose(closed.holds[p], holds, atol=1e-7)
            checked += 1
            decided += int(np.abs(holds - free).max() > 1e-3)
    assert checked > 300 and decided > 10


def _ball_problem(tmp_path: Path, touch: str) -> Problem:
    """tests/touch_ball.yaml (three one-joint fingers, no link bodies) under ``touch``, its
    fingers driven the other way (β = −q from −π/2 to 0), so that they close as β grows."""
    text = (HERE / "touch_ball.yaml").read_text()
    line = next(x for x in text.splitlines() if x.startswith("  touch:"))
    text = text.replace(line, touch).replace("type: revolute, ", "type: revolute, gain: -1, ")
    path = tmp_path / "ball.yaml"
    path.write_text(text.replace("beta: {lo: 0, hi: pi/2}", "beta: {lo: -pi/2, hi: 0}"))
    return build_problem(load_scenario(path))


def test_without_link_bodies_links_are_the_fingertip_rule(tmp_path: Path) -> None:
    """A hand whose only touchers are its tips closes each finger to its tip's first facing
    root: on a ball (one root per finger) the grasps are those of the fingertip rule, to the
    last bit, and every finger idle in one is idle in the other."""
    from grasp_cli.planning.planner import plan

    tips = plan(_ball_problem(tmp_path, "  touch: {at_least: 2}"))
    links = plan(_ball_problem(tmp_path, "  touch: {at_least: 2, links: true}"))
    assert len(tips.grasps) == len(links.grasps) > 100
    for a, b in zip(tips.grasps, links.grasps, strict=True):
        assert (a.family, a.index, a.stands) == (b.family, b.index, b.stands)
        np.testing.assert_array_equal(a.beta, b.beta)
        np.testing.assert_array_equal(a.points, b.points)
        assert b.links == tuple(f"{n}.link1" for n in a.bodies)


def test_contacts_lie_on_the_links_they_name(problem: Problem) -> None:
    """Each contact of a plan lies on the ball and on the link it names, that link posed in
    closed form from the grasp's joint positions and hand pose (not the planner's chains)."""
    from grasp_cli.planning.planner import plan

    done = plan(problem)
    assert len(done.grasps) > 300
    seen = set()
    for g in done.grasps:
        np.testing.assert_allclose(np.linalg.norm(g.points, axis=1), BALL, atol=1e-7)
        for point, body, link in zip(g.points, g.bodies, g.links, strict=True):
            yaw = 0.0 if body == "f1" else np.pi
            frame = g.hand_pose[:3, :3] @ Rotation.from_euler("z", yaw).as_matrix()
            axis = frame @ np.array([0.0, -1.0, 0.0])
            t1, t2 = g.joint_positions[f"{body}_base"], g.joint_positions[f"{body}_end"]
            base = g.hand_pose[:3, 3] + frame @ np.array([R0, 0.0, 0.0])
            d1 = Rotation.from_rotvec(t1 * axis).apply(frame[:, 2])
            d2 = Rotation.from_rotvec((t1 + t2) * axis).apply(frame[:, 2])
            j2 = base + L1 * d1
            if link.endswith("link1"):
                gap = _segment_distance(base[None], j2[None], point)[0] - RC
            else:  # the second link: its capsule or the tip ball on it
                capsule = _segment_distance(j2[None], (j2 + (L2 - R_TIP - 1) * d2)[None], point)
                gap = min(capsule[0] - RC, np.linalg.norm(j2 + L2 * d2 - point) - R_TIP)
            assert abs(gap) < 1e-6, (g.id, link, gap)
            seen.add(link[-5:])
    assert seen == {"link1", "link2"}


def test_the_palm_seats_on_the_ball_in_closed_form(tmp_path: Path) -> None:
    """A palm of its own geometry (a ball of radius 6 mm, 8 mm behind the palm face and 3 mm
    off its centre, so it stops short of the face): at every placement that sets the face on
    the object (standoff 0) the hand slides along its z until that ball touches the object's
    ball, which in closed form is where the centres are 26 mm apart, the contact on the line
    between them; every grasp there has that palm contact and records the slide as its shift
    (its hand pose moved by it), and no grasp at a standoff has one."""
    from grasp_cli.search.feasible import search

    text = (
        (HERE / "links_ball.yaml")
        .read_text()
        .replace(
            "palm: {offset: 0, contact: false}",
            "palm: {offset: 0, contact: true, shapes: "
            "[{kind: sphere, pose: {position: [3, 0, -8]}, radius: 6}]}",
        )
    )
    assert "shapes" in text
    (tmp_path / "palm.yaml").write_text(text)
    problem = build_problem(load_scenario(tmp_path / "palm.yaml"))
    grasps = search(problem.object, problem.hand, problem.families, problem.joint_samples)[0]
    rotation, position = problem.families[0].hand_poses(problem.hand.palm_offset)
    seated = [g for g in grasps if g.placement["h"] == 0.0]
    assert len(seated) >= 100 and len(grasps) > len(seated)
    for g in grasps:
        if g.placement["h"] != 0.0:
            assert "palm" not in g.bodies and g.shift is None
            continue
        r, p = rotation[g.index], position[g.index]
        centre = p + r @ np.array([3.0, 0.0, -8.0])
        z = r[:, 2]  # into the ball: the centre moves by s z
        # |centre + s z| = 26, the first touch as s grows
        b = float(centre @ z)
        s = -b - np.sqrt(b * b - (centre @ centre - 26.0**2))
        moved = centre + s * z
        (k,) = [i for i, body in enumerate(g.bodies) if body == "palm"]
        assert g.links[k] == "palm"
        np.testing.assert_allclose(g.shift, s * z, atol=1e-6)
        np.testing.assert_allclose(g.points[k], BALL * moved / 26.0, atol=1e-6)
        np.testing.assert_allclose(g.normals[k], -moved / 26.0, atol=1e-6)
        np.testing.assert_allclose(g.hand_pose[:3, 3], p + s * z, atol=1e-6)


def _closed_form_contacts(
    rotation: np.ndarray, position: np.ndarray, step: float
) -> tuple[np.ndarray, np.ndarray] | None:
    """Both fingers closed on the ball in closed form at the hand pose (rotation, position):
    the contacts (points on the ball, inward normals), or None where a finger is blocked."""
    points = []
    for yaw in (0.0, np.pi):
        holds, blocked = _dense_closing(rotation, position, yaw, step)
        if blocked:
            return None
        frame = rotation @ Rotation.from_euler("z", yaw).as_matrix()
        base = position + frame @ np.array([R0, 0.0, 0.0])
        axis = frame @ np.array([0.0, -1.0, 0.0])
        d1 = Rotation.from_rotvec(holds[0] * axis).apply(frame[:, 2])
        d2 = Rotation.from_rotvec((holds[0] + holds[1]) * axis).apply(frame[:, 2])
        j2 = base + L1 * d1
        # each link's point nearest the ball's centre, and its distance to the ball
        for a, b, radius in ((base, j2, RC), (j2, j2 + (L2 - R_TIP - 1) * d2, RC),
                             (j2 + L2 * d2, j2 + L2 * d2, R_TIP)):  # fmt: skip
            ab = b - a
            t = np.clip(-a @ ab / max(ab @ ab, 1e-300), 0.0, 1.0)
            nearest = a + t * ab
            if abs(np.linalg.norm(nearest) - radius - BALL) < 1e-6:
                points.append(BALL * nearest / np.linalg.norm(nearest))
    if not points:
        return np.zeros((0, 3)), np.zeros((0, 3))
    out = np.array(points)
    return out, -out / BALL


def test_robust_quality_closes_the_hand_again_link_by_link(problem: Problem) -> None:
    """Robust quality where links touch: at each perturbed pose (3 mm, 0.05 rad, six samples)
    the hand closes again as the search closes it. Checked against the same closing in closed
    form (holds by Brent's method, each link's contact where its capsule or ball meets the
    ball) and σ by a fresh scipy LP per wrench: for each of ten grasps, the worst Q over
    the samples, or −1 exactly where a finger is blocked or the push cannot be balanced at one
    of them; with no perturbation every grasp keeps its Q bit for bit."""
    from test_quality import fresh_sigma

    from grasp_cli.planning.closing import perturbed_poses, planned_poses
    from grasp_cli.planning.perturbations import Perturbations
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.robustness import robust_qualities

    done = plan(problem, workers=1)
    task = problem.tasks[0]
    quality = {i: q.quality for i, q in done.selections[task.name].qualities.items()}
    ranked = sorted((i for i in quality if quality[i] >= 0), key=lambda i: quality[i])
    best = ranked[:4] + ranked[4 :: max(1, (len(ranked) - 4) // 6)][:6]  # the best, and others
    grasps = [done.grasps[i] for i in best]
    still = Perturbations(translation=0.0, rotation=0.0, samples=2, seed=0)
    nominal = robust_qualities(problem, grasps, still)[task.name]
    assert [r.quality for r in nominal] == [quality[i] for i in best]
    moved = Perturbations(translation=3.0, rotation=0.05, samples=6, seed=3)
    robust = robust_qualities(problem, grasps, moved)[task.name]
    shift, turn = moved.draws()
    rot, pos = perturbed_poses(*planned_poses(problem, grasps), shift, turn)
    failed = 0
    for k, i in enumerate(best):
        values = [quality[i]]
        for j in range(1, len(shift)):
            r = k * len(shift) + j
            found = _closed_form_contacts(rot[r], pos[r], 1.2 / 4000)
            if found is None or not len(found[0]):
                values.append(-1.0)
                continue
            points, normals = found
            hint = rot[r][:, 2] - (normals @ rot[r][:, 2])[:, None] * normals
            hint /= np.linalg.norm(hint, axis=1, keepdims=True)
            friction = problem.friction.of(("f1",) * len(points))  # one entry for all
            sigma = fresh_sigma(points, normals, hint, friction, task.wrenches)
            values.append(-1.0 if np.any(sigma < 0) else float(np.max(sigma)))
        expected = -1.0 if min(values) < 0 else max(values)
        failed += expected < 0
        assert robust[k].quality == pytest.approx(expected, abs=1e-6), (i, values)
    assert 0 < failed < len(best)  # the samples both keep and lose grasps here


def test_a_touching_element_spares_only_itself_from_the_link_checks(problem: Problem) -> None:
    """A body of two elements whose first touches the object (its contact) while the second is
    sunk into it: the link check skips the touching element only and rules the grasp out by the
    other. The palm is checked that way (it slides until one element meets the pieces, and on a
    mesh another may still reach into the true surface, which the grown pieces hold: the palm
    of the public Inspire hand sank 4 mm into the mustard bottle's scan), a finger's link whole
    (it closed until its first element met the object)."""
    from dataclasses import replace

    from grasp_cli.geometry.parts import Sphere
    from grasp_cli.hand.collision import collision_hits

    hand = problem.hand
    body = hand.bodies[0]  # f1's proximal link: a capsule along its z
    sunk = Sphere(radius=2.0, position=np.array([-14.5, 0.0, 25.0]))
    two = replace(hand, bodies=(replace(body, shapes=(*body.shapes, sunk)), *hand.bodies[1:]))
    # the link's frame at (24.5, 0, −25): its capsule 0.5 mm off the object's ball, the small
    # ball's centre 10 mm inside it
    rotation = np.eye(3)[None]
    position = np.array([[24.5 - R0, 0.0, -25.0]])
    beta = np.zeros((1, len(hand.fingers)))
    holds = tuple(np.zeros((1, f.moving)) for f in hand.fingers)
    for touched, hit in (([True, False], True), ([False, True], False), ([True, True], False)):
        marks = {b.name: np.zeros((1, len(b.shapes)), dtype=bool) for b in two.bodies}
        marks[body.name][0] = touched
        marks = {**marks, **{b.name: np.ones((1, len(b.shapes)), dtype=bool)
                             for b in two.bodies[1:]}}  # fmt: skip
        hits, _ = collision_hits(problem.object, replace(two, check_fingers=False), beta,
                                 rotation, position, None, holds, marks)  # fmt: skip
        assert bool(hits[body.name][0]) == hit, touched


def test_pictures_draw_the_held_joints(problem: Problem) -> None:
    """`grasp show`'s hand (and the viewer's) from a grasp whose links held joints: the holds
    read back from plan.json's joint positions are the grasp's own, and the drawn chain's
    second joint stands where the closed form puts it (the first joint at its hold)."""
    from grasp_cli.picture import hand_pose
    from grasp_cli.planning.planner import plan

    held = [g for g in plan(problem).grasps if "f1.link1" in g.links]
    assert held
    for g in held[:20]:
        again = problem.hand.holds_from(g.beta, g.joint_positions)
        for a, b in zip(again, g.holds, strict=True):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
        joints = dict(zip(problem.hand.finger_names, map(float, g.beta), strict=True))
        pose = hand_pose(problem, g.placement, joints, None, g.holds)
        assert pose is not None
        frame = g.hand_pose[:3, :3]
        axis = frame @ np.array([0.0, -1.0, 0.0])
        d1 = Rotation.from_rotvec(g.joint_positions["f1_base"] * axis).apply(frame[:, 2])
        j2 = g.hand_pose[:3, 3] + frame @ np.array([R0, 0.0, 0.0]) + L1 * d1
        np.testing.assert_allclose(pose.chains[0][1], j2, atol=1e-9)


def test_link_force_limits_and_rescoring(tmp_path: Path) -> None:
    """A link's own friction entry (here f1's proximal link, at half the force limit) is taken
    by the contacts on that link alone; plan.json read back by `grasp score` gives each grasp
    its planned Q again, the contacts' links picking the same entries."""
    from typer.testing import CliRunner

    from grasp_cli.cli import app

    text = (HERE / "links_ball.yaml").read_text()
    own = text.replace(
        "  default: {mu: 0.5, force_limit: 10, edges: 8}",
        "  default: {mu: 0.5, force_limit: 10, edges: 8}\n  contacts: {f1.link1: {force_limit: 5}}",
    )
    runner = CliRunner()
    docs = {}
    for name, body in (("same", text), ("own", own)):
        scenario = tmp_path / f"{name}.yaml"
        scenario.write_text(body)
        out = tmp_path / name
        done = runner.invoke(app, ["plan", str(scenario), "-o", str(out), "-q"])
        assert done.exit_code == 0, done.output
        docs[name] = json.loads((out / "plan.json").read_text())["grasps"]
        args = ["score", str(out / "plan.json"), "-s", str(scenario), "-o", str(out / "s")]
        scored = runner.invoke(app, args)
        assert scored.exit_code == 0, scored.output
        again = json.loads((out / "s" / "score.json").read_text())["grasps"]
        planned = {g["id"]: g["quality"]["push"] for g in docs[name]}
        assert len(again) == len(planned) > 300
        for g in again:
            assert g["quality"]["push"] == pytest.approx(planned[g["id"]], rel=1e-9, abs=1e-12)
    moved = 0
    for a, b in zip(docs["same"], docs["own"], strict=True):
        on_link = any(c["link"] == "f1.link1" for c in a["contacts"])
        qa, qb = a["quality"]["push"], b["quality"]["push"]
        if on_link:
            assert qb >= qa - 1e-12  # a lower limit on one contact: never a better grasp
            moved += qb > qa * (1 + 1e-9)
        else:
            assert qb == qa
    assert moved > 10


@pytest.mark.slow
def test_urdf_links_touch_where_mujoco_puts_them(tmp_path: Path) -> None:
    """The shipped two-link URDF hand on the mug with links touching: MuJoCo's own import of
    the URDF, posed from plan.json's hand_pose and joint_positions alone, puts every contact on
    a collision element of the link it names (within 1e-9 of the mug's size), and power grasps
    (a proximal link and the palm among the contacts) are found."""
    import sys

    from typer.testing import CliRunner

    from grasp_cli.cli import app

    sys.path.insert(0, str(HERE))
    from outside_fk import OutsideHand, pose_from_plan

    shipped = HERE.parent / "scenarios"
    text = (shipped / "mug_two_link.yaml").read_text()
    text = text.replace(
        "  palm: {offset: 0, contact: true}",
        "  palm: {offset: 0, contact: true}\n  touch: {links: true}",
    )
    text = text.replace("file: meshes/", f"file: {shipped}/meshes/")
    text = text.replace("file: hands/", f"file: {shipped}/hands/")
    scenario = tmp_path / "two_link_links.yaml"
    scenario.write_text(text)
    done = CliRunner().invoke(app, ["plan", str(scenario), "-o", str(tmp_path / "out"), "-q"])
    assert done.exit_code == 0, done.output
    grasps = json.loads((tmp_path / "out" / "plan.json").read_text())["grasps"]
    assert grasps
    hand = OutsideHand(shipped / "hands" / "two_link_hand.urdf")
    links = set()
    for g in grasps:
        hand.set_joints(g["joint_positions"])
        pose = pose_from_plan(g)
        for c in g["contacts"]:
            shapes = hand.geometry_in_object(c["link"], "palm", pose)
            gap = min(abs(float(s.distance(np.array([c["point"]]))[0])) for s in shapes)
            assert gap < 1e-9 * 36.0 * 1e3, (g["id"], c["link"], gap)
            links.add(c["link"])
    # the palm's contacts are on its own cylinder, where its slide along z put it
    assert any("proximal" in name for name in links) and "palm" in links


def test_a_tip_of_curved_elements_loads_where_links_touch(tmp_path: Path) -> None:
    """A URDF tip link of a ball and a box (as public hands have): under the fingertip rule
    their hull is no convex shape the tool has, and the scenario is refused with the fix; where
    links touch each element touches on its own, so it loads, both elements are touchers and
    the tip stands for the hull of their support points."""
    from grasp_cli.errors import InputError
    from grasp_cli.search.staged import touchers

    shipped = HERE.parent / "scenarios"
    urdf = (shipped / "hands" / "two_link_hand.urdf").read_text()
    ball = (
        '<link name="f1_tip">\n    <collision><geometry><sphere radius="5"/></geometry></collision>'
    )
    assert ball in urdf
    extra = '<collision><origin xyz="0 0 4"/><geometry><box size="3 3 3"/></geometry></collision>'
    (tmp_path / "hand.urdf").write_text(urdf.replace(ball, ball + "\n    " + extra))
    text = (shipped / "mug_two_link.yaml").read_text()
    text = text.replace("file: meshes/", f"file: {shipped}/meshes/")
    text = text.replace("file: hands/two_link_hand.urdf", f"file: {tmp_path / 'hand.urdf'}")
    (tmp_path / "tips.yaml").write_text(text)
    with pytest.raises(InputError, match="give the fingertip with tip:"):
        build_problem(load_scenario(tmp_path / "tips.yaml"))
    links = text.replace(
        "  palm: {offset: 0, contact: true}",
        "  palm: {offset: 0, contact: true}\n  touch: {links: true}",
    )
    (tmp_path / "links.yaml").write_text(links)
    hand = build_problem(load_scenario(tmp_path / "links.yaml")).hand
    shapes = [type(t.shape).__name__ for t in touchers(hand, 0) if t.link == "f1_tip"]
    assert sorted(shapes) == ["Polytope", "Sphere"]
    # the ball's samples and the box's far corners (5.9 from the link origin, past the ball)
    far = np.linalg.norm(hand.fingers[0].tip_shape.hull_vertices, axis=1)  # type: ignore[attr-defined]
    assert 5.8 < float(np.max(far)) < 5.95


@pytest.mark.parametrize("palm", [False, True], ids=["fingers", "seated palm"])
def test_pulls_protocol_starts_from_the_held_joints(tmp_path: Path, palm: bool) -> None:
    """`grasp verify --protocol pulls` on grasps whose links touch: MuJoCo's model starts every
    joint at plan.json's joint_positions (the held ones too); at that configuration each
    contact point lies on a geom of the link it names (MuJoCo's own distance, no contact deeper
    than the collision tolerance); and the three best grasps hold the six pulls. The tasks
    protocol refuses them with the way out. With a palm that seats by its own geometry (the
    ball of :func:`test_the_palm_seats_on_the_ball_in_closed_form`) the model has that ball,
    not the pad a palm plane touches with (which would stand in the object where the palm's
    geometry stops short of its face), and its contacts lie on it too."""
    import mujoco
    from typer.testing import CliRunner

    from grasp_cli.cli import app
    from grasp_cli.model.grasps_file import GraspRecord
    from grasp_cli.quality.contacts import contact_sets
    from grasp_cli.sim.scene import build_scene, hand_frame
    from grasp_cli.sim.settings import sim_settings

    scenario = HERE / "links_ball.yaml"
    if palm:
        text = scenario.read_text().replace("palm: {offset: 0, contact: false}", PALM_BALL)
        scenario = tmp_path / "palm.yaml"
        scenario.write_text(text)
    runner = CliRunner()
    done = runner.invoke(app, ["plan", str(scenario), "-o", str(tmp_path / "p"), "-q"])
    assert done.exit_code == 0, done.output
    plan_json = tmp_path / "p" / "plan.json"
    args = ["verify", str(plan_json), "-s", str(scenario), "--protocol", "pulls", "--top", "3",
            "-o", str(tmp_path / "v")]  # fmt: skip
    verified = runner.invoke(app, args)
    assert verified.exit_code == 0, verified.output
    trials = json.loads((tmp_path / "v" / "verify.json").read_text())["results"]
    assert len(trials) == 3 and all(t["held"] for t in trials)
    refused = runner.invoke(app, args[:4] + ["-o", str(tmp_path / "t")])
    assert refused.exit_code != 0 and "--protocol pulls" in refused.output

    scn = load_scenario(scenario)
    problem = build_problem(scn)
    settings, _ = sim_settings(scn)
    doc = json.loads(plan_json.read_text())
    chosen = [
        g for g in doc["grasps"] if not palm or any(c["body"] == "palm" for c in g["contacts"])
    ]
    assert len(chosen) >= 40
    records = [GraspRecord.model_validate(g) for g in chosen[:40]]
    for record, contacts in zip(records, contact_sets(records, scn), strict=True):
        pose = hand_frame(problem.hand, np.array(record.hand_pose["matrix"]).reshape(4, 4))
        beta = np.array([record.joints[n] for n in problem.hand.finger_names])
        scene = build_scene(problem, contacts, pose, beta, settings, settings.pulls,
                            record.joint_positions)  # fmt: skip
        model = scene.model
        assert "palm" not in {model.geom(g).name for g in range(model.ngeom)}  # no pad
        for name, value in record.joint_positions.items():
            for finger in problem.hand.finger_names:
                if name.startswith(finger):
                    adr = model.jnt_qposadr[model.joint(f"{finger}.{name}").id]
                    assert scene.qpos0[adr] == pytest.approx(value, abs=1e-12)
        data = mujoco.MjData(model)
        data.qpos[:] = scene.qpos0
        mujoco.mj_forward(model, data)
        s = settings.length_scale
        for point, link in zip(contacts.points, contacts.links, strict=True):
            geoms = [g for g in range(model.ngeom)
                     if model.geom(g).name == link or model.geom(g).name.startswith(link + ".")
                     or (link.endswith("link2") and model.geom(g).name
                         == f"{link.split('.')[0]}.tip")]  # fmt: skip
            assert geoms, link
            gap = min(_geom_gap(model, data, g, point * s) for g in geoms)
            assert abs(gap) < 1e-6 * s * 40.0, (record.id, link, gap)


def _geom_gap(model: object, data: object, geom: int, point: np.ndarray) -> float:
    """A point's signed distance to a sphere or capsule geom where MuJoCo placed it."""
    import mujoco

    centre = data.geom_xpos[geom]  # type: ignore[attr-defined]
    axis = data.geom_xmat[geom].reshape(3, 3)[:, 2]  # type: ignore[attr-defined]
    radius, half = model.geom_size[geom][:2]  # type: ignore[attr-defined]
    kind = model.geom_type[geom]  # type: ignore[attr-defined]
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        return float(np.linalg.norm(point - centre) - radius)
    assert kind == mujoco.mjtGeom.mjGEOM_CAPSULE, kind
    a, b = centre - half * axis, centre + half * axis
    return float(_segment_distance(a[None], b[None], point)[0] - radius)


def test_a_finger_that_opens_as_beta_grows_is_pointed_out(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """Links touch as a finger closes from beta.lo: the bulb's fingers open as β grows (their
    tips leave the axis), so with links each is named with the fix; the planar fingers of
    tests/links_ball.yaml, which close, are not."""
    import logging

    text = (HERE.parent / "scenarios" / "bulb.yaml").read_text()
    text = text.replace("\nhand:\n", "\nhand:\n  touch: {links: true}\n", 1)
    (tmp_path / "bulb.yaml").write_text(text)
    with caplog.at_level(logging.WARNING, logger="grasp_cli.planning.problem"):
        build_problem(load_scenario(tmp_path / "bulb.yaml"))
        opened = [r.getMessage() for r in caplog.records if "seems to open" in r.getMessage()]
        caplog.clear()
        build_problem(load_scenario(HERE / "links_ball.yaml"))
        closed = [r.getMessage() for r in caplog.records if "seems to open" in r.getMessage()]
    assert len(opened) == 3 and all("negate its joints' gains" in m for m in opened)
    assert closed == []
