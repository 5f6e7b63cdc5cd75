"""The scene: a table under the object, checked from the outside.

The shipped gripper on the mug (whose lowest point is z = 0), planned with and without
``scene: {table: {normal: [0, 0, 1], rests: true}}``. Each grasp of the plan without a table is
rebuilt by MuJoCo's own import of the URDF (tests/outside_fk.py: nothing of the planner's but
plan.json's pose and joint values), and the lowest point of every link's collision geometry is
taken in closed form (a box's corner, a sphere's or cylinder's rim, a mesh's hull vertices), at
the grasp and with the jaws open at both ends of the way in. The grasps the table keeps are
those whose hand stays above it.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from grasp_cli.cli import app

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"


def _lowest(geometry: object) -> float:
    """The least z of one collision element posed in O (outside_fk.Geometry)."""
    kind, pose, size = geometry.kind, geometry.pose, geometry.size  # type: ignore[attr-defined]
    down = pose[:3, :3].T @ np.array([0.0, 0.0, 1.0])  # O's z in the element's frame
    centre = pose[2, 3]
    if kind == "sphere":
        return float(centre - size[0])
    if kind == "box":
        return float(centre - np.abs(down) @ size[:3])
    if kind == "cylinder":
        half, radius = size
        return float(centre - abs(down[2]) * half - radius * np.hypot(down[0], down[1]))
    vertices = geometry.hull.points[geometry.hull.vertices]  # type: ignore[attr-defined]
    return float(np.min(vertices @ pose[:3, :3].T[:, 2] + centre))


@pytest.mark.slow
def test_a_table_under_the_mug_keeps_exactly_the_grasps_above_it(tmp_path: Path) -> None:
    from outside_fk import OutsideHand, pose_from_plan

    text = (SCENARIOS / "gripper.yaml").read_text()
    scene = "\nscene:\n  table: {normal: [0, 0, 1], rests: true}\n"
    table = text.replace("\ntasks:", scene + "\ntasks:", 1)
    # the same directions as without the table (by default they spread over the reachable)
    table = table.replace(
        "near_uniform: {count: 60}", "near_uniform: {count: 60, reachable: false}"
    )
    assert "reachable: false" in table
    (tmp_path / "table.yaml").write_text(table)
    for name in ("hands", "meshes"):
        (tmp_path / name).symlink_to(SCENARIOS / name)
    runner = CliRunner()
    for scenario, out in ((SCENARIOS / "gripper.yaml", "free"), (tmp_path / "table.yaml", "on")):
        result = runner.invoke(app, ["plan", str(scenario), "-o", str(tmp_path / out), "-q"])
        assert result.exit_code == 0, result.output
    free = json.loads((tmp_path / "free" / "plan.json").read_text())
    on = json.loads((tmp_path / "on" / "plan.json").read_text())
    tolerance = free["settings"]["collision_tolerance"]
    hand = OutsideHand(SCENARIOS / "hands" / "parallel_gripper.urdf")
    links = [hand.model.body(i).name for i in range(1, hand.model.nbody)]
    opened = {"finger_joint1": 0.04, "finger_joint2": 0.04}  # β = 0: the jaws open

    def lowest(joints: dict[str, float], pose: np.ndarray) -> float:
        hand.set_joints(joints)
        return min(
            _lowest(g) for link in links for g in hand.geometry_in_object(link, "hand_link", pose)
        )

    expected = []
    below_at_grasp = 0
    for g in free["grasps"]:
        pose = pose_from_plan(g)
        back = pose.copy()
        back[:3, 3] -= 0.1 * pose[:3, 2]  # the open hand 0.1 m back along its z
        at_grasp = lowest(g["joint_positions"], pose)
        way = min(lowest(opened, pose), lowest(opened, back))
        below_at_grasp += at_grasp < -tolerance
        if min(at_grasp, way) >= -tolerance:
            expected.append(g["placement"])
    kept = [g["placement"] for g in on["grasps"]]
    # the table keeps the grasps above it but those whose open hand meets the mug on its way
    # in (test_the_way_in_and_the_lift_against_mujoco checks those from the outside)
    assert set(map(str, kept)) <= set(map(str, expected))
    assert 0 < len(kept) < len(free["grasps"])
    assert on["search"]["rejected_by_scene"]["table"] == below_at_grasp > 0
    assert (
        on["search"]["feasible_grasps"] + sum(on["search"]["rejected_by_scene"].values())
        == (free["search"]["feasible_grasps"])
    )


def test_the_lowest_point_of_posed_shapes_is_their_closed_form() -> None:
    """``lowest`` (support functions) against closed forms at random poses: a box's lowest
    corner, a capsule's lowest end less its radius, a ball's centre less its radius; along a
    tilted table normal too. And the way in: a table the open hand meets only at the start of
    its travel is found, one it passes above is not."""
    from grasp_cli.geometry.parts import Polytope, Segment, Sphere
    from grasp_cli.geometry.transforms import matrix_from_rpy
    from grasp_cli.geometry.union import UnionObject
    from grasp_cli.hand.chains import Body, Coupling, Hand
    from grasp_cli.search.scene import Scene, Table, lowest, scene_hits

    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    box = Polytope(vertices=corners * [3.0, 2.0, 1.0], position=np.array([1.0, 0, 0]))
    capsule = Segment(ends=np.array([[-3.0, 0, 0], [3.0, 0, 0]]), extension=1.0)
    ball = Sphere(radius=1.5, position=np.array([0.0, 4.0, 0.0]))
    coupling = Coupling(np.zeros((0, 0)), np.zeros(0), 0.0)
    rng = np.random.default_rng(2)
    n = 50
    rotation = np.stack([matrix_from_rpy(rng.uniform(-3, 3, 3)) for _ in range(n)])
    position = rng.uniform(-10, 10, (n, 3))
    for normal in (np.array([0.0, 0.0, 1.0]), np.array([0.6, 0.0, 0.8])):
        for shape, points, radius in (
            (box, corners * [3.0, 2.0, 1.0] + [1.0, 0, 0], 0.0),
            (capsule, np.array([[-3.0, 0, 0], [3.0, 0, 0]]), 1.0),
            (ball, np.array([[0.0, 4.0, 0.0]]), 1.5),
        ):
            hand = Hand((), 0.0, False, coupling, bodies=(Body("palm", None, (), (shape,)),))
            found = lowest(hand, normal, np.zeros((n, 0)), rotation, position)
            placed = np.einsum("nij,kj->nki", rotation, points) + position[:, None]
            expected = np.min(placed @ normal, axis=1) - radius
            np.testing.assert_allclose(found, expected, atol=1e-12)
    # the way in: the hand (a ball at H's origin) comes in 10 along its z, which points down
    hand = Hand((), 0.0, False, coupling, bodies=(Body("palm", None, (), (Sphere(radius=1.0),)),))
    down = matrix_from_rpy(np.array([np.pi, 0.0, 0.0]))[None]
    at = np.array([[0.0, 0.0, 5.0]])  # at the grasp 4 above the table at 0; it starts at 15
    far = UnionObject((Sphere(radius=1.0, position=np.array([100.0, 0.0, 0.0])),))
    for height, table, way in ((0.0, False, False), (4.5, True, False), (-20.0, False, False)):
        hits = scene_hits(Scene(Table(np.array([0, 0, 1.0]), height), 10.0), far, hand,
                          np.zeros((1, 0)), down, at, 0.0)  # fmt: skip
        assert (bool(hits["table"][0]), bool(hits["approach"][0])) == (table, way)
    up = np.eye(3)[None]  # z up: it comes in from below, 10 under the grasp
    hits = scene_hits(Scene(Table(np.array([0, 0, 1.0]), 0.0), 10.0), far, hand,
                      np.zeros((1, 0)), up, at, 0.0)  # fmt: skip
    assert (bool(hits["table"][0]), bool(hits["approach"][0])) == (False, True)


def _box_distance(points: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Signed distance of points (n, 3) to the box |x| ≤ half (closed form)."""
    q = np.abs(points) - half
    return np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)


def test_a_swept_ball_meets_what_its_path_meets() -> None:
    """Conservative advancement (swept_hits) against closed forms: a ball of radius r travelling
    a segment meets a ball obstacle where the segment comes within r + R of its centre less the
    tolerance, and a box where the segment's least distance to it (dense samples of the closed
    point–box distance, 20,001 along the way) is below r less the tolerance. The verdicts agree
    wherever the true depth is outside the guarantee's band (tolerance to 1.25 × it), whether
    each path has its own direction (advancement) or all share one (the swept capsule first)."""
    from grasp_cli.geometry.parts import Polytope, Sphere
    from grasp_cli.geometry.transforms import unit
    from grasp_cli.geometry.union import UnionObject
    from grasp_cli.search.scene import LEAST_STEP, swept_hits

    rng = np.random.default_rng(7)
    half = np.array([2.0, 1.0, 0.5])
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    obstacles = {
        "box": (
            UnionObject((Polytope(vertices=corners * half),)),
            lambda p: _box_distance(p, half),
        ),
        "ball": (UnionObject((Sphere(radius=1.5),)), lambda p: np.linalg.norm(p, axis=1) - 1.5),
    }
    n, r, tolerance, length = 400, 0.5, 0.05, 10.0
    start = rng.uniform(-6, 6, (n, 3))
    start[:, 0] = -7.0  # every path starts clear, left of the obstacle
    direction = rng.normal(size=(n, 3))
    direction[:, 0] = np.abs(direction[:, 0]) + 0.5
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    ball = Sphere(radius=r)
    eye = np.broadcast_to(np.eye(3), (n, 3, 3))
    along = np.linspace(0.0, length, 20001)
    shared = np.broadcast_to(unit(np.array([1.0, 0.3, -0.2])), (n, 3))
    # each its own direction: by advancement; one direction for all: the swept capsule first
    for way in (direction, shared):
        for name, (union, distance) in obstacles.items():
            found = swept_hits(union, [(ball, eye, start)], way, length, tolerance)
            path = start[:, None, :] + along[None, :, None] * way[:, None, :]
            depth = -(distance(path.reshape(-1, 3)).reshape(n, -1).min(axis=1) - r)
            sure = (depth > (1 + LEAST_STEP) * tolerance + 1e-3) | (depth < tolerance - 1e-3)
            assert np.count_nonzero(sure) > 0.9 * n
            assert np.array_equal(found[sure], depth[sure] > tolerance), name
            assert 0 < np.count_nonzero(found) < n, name


def _mujoco_hand_with(urdf: Path, box: tuple[list[float], list[float]]):  # type: ignore[no-untyped-def]
    """MuJoCo's own import of the URDF, its root on a free joint, with a fixed box (centre,
    half sizes) beside it: (model, data, the box's geom, the hand's geoms)."""
    import mujoco

    spec = mujoco.MjSpec.from_file(str(urdf))
    spec.compiler.fusestatic = False
    spec.compiler.discardvisual = True
    spec.body("hand_link").add_freejoint(name="root")
    spec.worldbody.add_geom(name="box", type=mujoco.mjtGeom.mjGEOM_BOX, pos=box[0], size=box[1])
    model = spec.compile()
    hand = [g for g in range(model.ngeom) if model.geom(g).name != "box"]
    return model, mujoco.MjData(model), model.geom("box").id, hand


@pytest.mark.slow
def test_a_neighbour_rules_out_the_grasps_whose_hand_meets_it(tmp_path: Path) -> None:
    """The gripper on the mug with a box standing 2 cm beside it, against the same plan with
    only the way in checked: the grasps the box rules out are those whose hand MuJoCo (its own
    URDF import and box–box distance, nothing of the planner's) finds inside the box by more
    than the tolerance at the grasp, as the jaws close (17 values) or on the way in (0.5 mm
    steps), and every grasp kept stays out of it by the guarantee's 1.25 × the tolerance."""
    import mujoco
    from outside_fk import pose_from_plan

    centre, half = [-0.065, 0.0, 0.06], [0.015, 0.1, 0.06]  # x from −0.08 to −0.05: 2 cm off
    box = (f"{{name: neighbour, kind: box, size: [{2 * half[0]}, {2 * half[1]}, {2 * half[2]}],"
           f" pose: {{position: [{centre[0]}, {centre[1]}, {centre[2]}]}}}}")  # fmt: skip
    text = (SCENARIOS / "gripper.yaml").read_text()
    for name in ("hands", "meshes"):
        (tmp_path / name).symlink_to(SCENARIOS / name)
    plans = {}
    for key, scene in (("way", "{approach: 0.1, lift: 0}"),
                       ("box", f"{{bodies: [{box}], approach: 0.1, lift: 0}}")):  # fmt: skip
        path = tmp_path / f"{key}.yaml"
        path.write_text(text.replace("\ntasks:", f"\nscene: {scene}\n\ntasks:", 1))
        done = CliRunner().invoke(app, ["plan", str(path), "-o", str(tmp_path / key), "-q"])
        assert done.exit_code == 0, done.output
        plans[key] = json.loads((tmp_path / key / "plan.json").read_text())
    tolerance = plans["box"]["settings"]["collision_tolerance"]
    model, data, box_geom, hand = _mujoco_hand_with(
        SCENARIOS / "hands" / "parallel_gripper.urdf", (centre, half)
    )

    def depth(pose: np.ndarray, joints: dict[str, float]) -> float:
        data.qpos[:3] = pose[:3, 3]
        mujoco.mju_mat2Quat(data.qpos[3:7], pose[:3, :3].ravel())
        for name, value in joints.items():
            data.qpos[model.jnt_qposadr[model.joint(name).id]] = value
        mujoco.mj_kinematics(model, data)
        return -min(mujoco.mj_geomDistance(model, data, g, box_geom, 0.05, None) for g in hand)

    def deepest(g: dict) -> float:
        grasp, start = pose_from_plan(g), pose_from_plan(g["pregrasp"])
        opened, closed = g["pregrasp"]["joint_positions"], g["joint_positions"]
        worst = depth(grasp, closed)
        for t in np.linspace(0.0, 1.0, 201):  # the travel, 0.5 mm steps
            pose = start.copy()
            pose[:3, 3] += t * (grasp[:3, 3] - start[:3, 3])
            worst = max(worst, depth(pose, opened))
        for t in np.linspace(0.0, 1.0, 17):  # the closing
            joints = {k: opened[k] + t * (closed[k] - opened[k]) for k in closed}
            worst = max(worst, depth(grasp, joints))
        return worst

    kept = {json.dumps(g["placement"]) for g in plans["box"]["grasps"]}
    ruled = 0
    for g in plans["way"]["grasps"]:
        d = deepest(g)
        if json.dumps(g["placement"]) in kept:
            assert d <= 1.25 * tolerance + 1e-9, (g["id"], d)
        else:
            ruled += 1
            assert d > tolerance - 1e-9, (g["id"], d)
    assert ruled == sum(plans["box"]["search"]["rejected_by_scene"].values()) - sum(
        plans["way"]["search"]["rejected_by_scene"].values()
    )
    assert 0 < ruled < len(plans["way"]["grasps"])
    assert plans["box"]["search"]["rejected_by_scene"]["obstacle"] > 0


@pytest.mark.slow
def test_a_shelf_above_rules_out_the_lifts_that_meet_it(tmp_path: Path) -> None:
    """A shelf 6 cm above the mug (its underside at z = 0.14): a lift of 0.1 m takes the mug
    (0.08 tall) into it, so every grasp that clears the shelf at the grasp and on the way in is
    ruled out by the lift; a lift of 0.05 m rules out exactly the grasps whose hand MuJoCo finds
    in the shelf at some 0.5 mm step of the rise (the mug's vertices stay below it)."""
    import mujoco
    from outside_fk import pose_from_plan

    centre, half = [0.0, 0.0, 0.15], [0.2, 0.2, 0.01]
    shelf = "{name: shelf, kind: box, size: [0.4, 0.4, 0.02], pose: {position: [0, 0, 0.15]}}"
    text = (SCENARIOS / "gripper.yaml").read_text()
    for name in ("hands", "meshes"):
        (tmp_path / name).symlink_to(SCENARIOS / name)
    plans = {}
    for key, lift in (("high", 0.1), ("low", 0.05)):
        path = tmp_path / f"{key}.yaml"
        scene = f"{{bodies: [{shelf}], approach: 0.1, lift: {lift}}}"
        path.write_text(text.replace("\ntasks:", f"\nscene: {scene}\n\ntasks:", 1))
        CliRunner().invoke(app, ["plan", str(path), "-o", str(tmp_path / key), "-q"])
        plans[key] = json.loads((tmp_path / key / "plan.json").read_text())
    high = plans["high"]["search"]
    assert high["feasible_grasps"] == 0 and high["rejected_by_scene"]["lift"] > 0
    low = plans["low"]
    tolerance = low["settings"]["collision_tolerance"]
    model, data, box_geom, hand = _mujoco_hand_with(
        SCENARIOS / "hands" / "parallel_gripper.urdf", (centre, half)
    )
    lifted = 0
    for g in low["grasps"]:  # those kept: the hand clears the shelf all the way up
        pose = pose_from_plan(g)
        for name, value in g["joint_positions"].items():
            data.qpos[model.jnt_qposadr[model.joint(name).id]] = value
        for rise in np.linspace(0.0, 0.05, 101):
            data.qpos[:3] = pose[:3, 3] + [0.0, 0.0, rise]
            mujoco.mju_mat2Quat(data.qpos[3:7], pose[:3, :3].ravel())
            mujoco.mj_kinematics(model, data)
            depth = -min(mujoco.mj_geomDistance(model, data, h, box_geom, 0.05, None)
                         for h in hand)  # fmt: skip
            assert depth <= 1.25 * tolerance + 1e-9, (g["id"], rise, depth)
        lifted += 1
    ruled = low["search"]["rejected_by_scene"]
    assert lifted > 0 and ruled["lift"] > 0
    assert lifted + sum(ruled.values()) == high["feasible_grasps"] + sum(
        high["rejected_by_scene"].values()
    )


def _face_share(a: float, b: float, c: float) -> float:
    """The share of all directions from a box's centre through its face of half-sides a, b at
    distance c: the rectangle's solid angle 4 asin(ab / √((a² + c²)(b² + c²))) over 4π."""
    return float(4 * np.arcsin(a * b / np.sqrt((a * a + c * c) * (b * b + c * c))) / (4 * np.pi))


def test_a_boxs_stable_poses_are_its_faces_by_their_solid_angles() -> None:
    """A 40 × 30 × 20 box rests on each of its six faces, as likely as the face's solid angle
    from its centre (a drop ends on the face it falls toward); ties are ordered by the normal,
    so the ranks are the same on every machine."""
    from grasp_cli.geometry.parts import Polytope
    from grasp_cli.geometry.stable_poses import stable_poses
    from grasp_cli.geometry.union import UnionObject

    corners = np.array([[x, y, z] for x in (-20, 20) for y in (-15, 15) for z in (-10, 10)])
    normals, shares = stable_poses(UnionObject((Polytope(name="box", vertices=corners + 5.0),)))
    assert np.allclose(normals, [[0, 0, -1], [0, 0, 1], [0, -1, 0], [0, 1, 0], [-1, 0, 0],
                                 [1, 0, 0]], atol=1e-9)  # fmt: skip
    expected = [_face_share(20, 15, 10)] * 2 + [_face_share(20, 10, 15)] * 2
    expected += [_face_share(15, 10, 20)] * 2
    assert shares == pytest.approx(expected, rel=1e-6)


def test_a_table_under_a_stable_pose_rests_the_object_on_that_face(tmp_path: Path) -> None:
    """``table: {stable_pose: 2}`` under the pads' 40 × 30 × 20 block (its top face at z = 0) is
    the plane of its side y = 15 (normal −y, height −15), as plan.json says; a rank past the
    last pose, or one given with a normal, is refused with the file, line and field."""
    text = (ROOT / "tests" / "gripper_pads.yaml").read_text()
    path = tmp_path / "posed.yaml"
    path.write_text(text + "scene:\n  table: {stable_pose: 2}\n")
    out = tmp_path / "out"
    assert CliRunner().invoke(app, ["plan", str(path), "-o", str(out), "-q"]).exit_code == 0
    table = json.loads((out / "plan.json").read_text())["settings"]["scene"]["table"]
    assert table["normal"] == pytest.approx([0.0, -1.0, 0.0], abs=1e-9)
    assert table["height"] == pytest.approx(-15.0, abs=1e-9)
    lines = len(text.splitlines())
    for table_text, message in (
        ("{stable_pose: 6}", f"posed.yaml:{lines + 2}:24: scene.table.stable_pose: the object "
                             "has 6 stable poses"),
        ("{stable_pose: 0, normal: [0, 0, 1]}", "stable_pose sets the table's normal and "
                                                "height: drop normal"),
    ):  # fmt: skip
        path.write_text(text + f"scene:\n  table: {table_text}\n")
        done = CliRunner().invoke(app, ["plan", str(path), "-o", str(tmp_path / "bad"), "-q"])
        assert done.exit_code == 2 and message in done.output, done.output
        assert not (tmp_path / "bad").exists()


def test_a_pre_shape_comes_in_as_the_scene_says(tmp_path: Path) -> None:
    """The pads' jaws (35 mm from the axis open, the block's sides at ±20 along x for θ = 0)
    brought in 30 mm from above: open, or at β 5 (30 mm out), they clear the block and every
    grasp is kept; at β 15 (20 mm out: the pads over the block's top where the jaws close
    along its 40 mm) some are ruled out on the way in. plan.json's pregrasp posture carries
    the pre-shape, and its scene settings name it; a finger the hand has not, or a β past its
    bounds, is refused with file, line and field."""
    text = (ROOT / "tests" / "gripper_pads.yaml").read_text() + "scene:\n  approach: 30\n"
    found = {}
    for shape in ("", "  pregrasp: {left: 5, right: 5}\n", "  pregrasp: {left: 15, right: 15}\n"):
        path = tmp_path / "pre.yaml"
        path.write_text(text + shape)
        out = tmp_path / f"out{len(found)}"
        assert CliRunner().invoke(app, ["plan", str(path), "-o", str(out), "-q"]).exit_code == 0
        found[shape] = json.loads((out / "plan.json").read_text())
    open_, five = (found[k] for k in list(found)[:2])
    ids = [{tuple(sorted(g["placement"].items())) for g in d["grasps"]} for d in found.values()]
    assert ids[1] == ids[0] and ids[2] < ids[0] and ids[2]  # the jaws along x are ruled out
    for g in five["grasps"]:
        assert g["pregrasp"]["joint_positions"] == {"left_slide": 5.0, "right_slide": 5.0}
    for g in open_["grasps"]:
        assert g["pregrasp"]["joint_positions"] == {"left_slide": 0.0, "right_slide": 0.0}
    assert five["settings"]["scene"]["pregrasp"] == {"left": 5.0, "right": 5.0}
    lines = len(text.splitlines())
    for shape, message in (
        ("{thumb: 5}", f"pre.yaml:{lines + 1}:21: scene.pregrasp.thumb: the hand has no finger"),
        ("{left: 50}", "finger 'left' comes in at β 50, outside its bounds [0, 30]"),
    ):
        path.write_text(text + f"  pregrasp: {shape}\n")
        done = CliRunner().invoke(app, ["plan", str(path), "-o", str(tmp_path / "bad"), "-q"])
        assert done.exit_code == 2 and message in done.output, done.output
        assert not (tmp_path / "bad").exists()


def _ball_on_a_table(tmp_path: Path, directions: str, palm: bool = True) -> Path:
    """tests/links_ball.yaml's two-link hand, its palm a ball of its own that seats (``palm``),
    placed by the ball's outward normal at ``directions`` (a near_uniform mapping) and at
    standoffs, with the ball resting on a table and a way in of 40 mm."""
    from test_links import PALM_BALL

    text = (ROOT / "tests" / "links_ball.yaml").read_text()
    if palm:
        text = text.replace("palm: {offset: 0, contact: false}", PALM_BALL)
    head, _ = text.split("placements:")
    placements = (
        "placements:\n"
        "  - kind: outward_normal\n"
        f"    near_uniform: {directions}\n"
        "    rotation: {name: theta, from: 0, to: pi, step: pi/4, endpoint: false}\n"
        "    standoff: {name: h, from: 0, to: 12, step: 6}\n"
        "search: {joint_samples: 64}\n"
        "tasks:\n"
        "  - {name: push, kind: box, lower: [-1, -1, -1, 0, 0, 0], upper: [1, 1, 1, 0, 0, 0]}\n"
        "scene:\n  table: {normal: [0, 0, 1], rests: true}\n  approach: 40\n"
    )
    path = tmp_path / f"ball{len(list(tmp_path.iterdir()))}.yaml"
    path.write_text(head + placements)
    return path


def _searched(path: Path) -> tuple[object, set[tuple[float, ...]]]:
    """The problem of a scenario, and the placements (lat, lon, θ, standoff) of its grasps."""
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.search.feasible import search

    problem = build_problem(load_scenario(path))
    grasps, _ = search(problem.object, problem.hand, problem.families, problem.joint_samples,
                       scene=problem.scene)  # fmt: skip
    return problem, {tuple(g.placement.values()) for g in grasps}


def test_directions_spread_over_what_the_table_leaves_lose_no_grasp(tmp_path: Path) -> None:
    """Under a table, 24 near-uniform directions are spread over those from which the open hand
    can clear it: a Fibonacci sphere of m points of which at least 24 are kept. Every grasp of
    the whole sphere of m points (the same directions, none passed over) comes from a kept
    direction, and the kept directions give exactly those grasps: the directions passed over
    would give none. With the 24 spread over the whole sphere the table leaves fewer grasps."""
    thinned, kept = _searched(_ball_on_a_table(tmp_path, "{count: 24}"))
    count, sphere = thinned.families[0].thinned  # type: ignore[attr-defined]
    assert count >= 24 and sphere > count
    _, whole = _searched(_ball_on_a_table(tmp_path, f"{{count: {sphere}, reachable: false}}"))
    assert kept == whole and len(kept) > 0
    _, plain = _searched(_ball_on_a_table(tmp_path, "{count: 24, reachable: false}"))
    assert len(plain) < len(kept)


def test_the_open_hand_clears_the_table_at_the_best_slide() -> None:
    """:func:`may_clear_table` against a dense slide: a placement may clear the table when, at
    some of 201 slides within its range along H's z, the open hand is above the table at the
    grasp pose and 40 mm back along its z (the lowest point of each posed shape is checked
    against its closed form in test_the_lowest_point_of_posed_shapes_is_their_closed_form)."""
    import tempfile

    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.search.scene import lowest, may_clear_table

    with tempfile.TemporaryDirectory() as folder:
        problem = build_problem(load_scenario(_ball_on_a_table(Path(folder), "{count: 40, "
                                                               "reachable: false}")))  # fmt: skip
    hand, scene = problem.hand, problem.scene
    assert scene.table is not None
    rot, pos = problem.families[0].hand_poses(hand.palm_offset)
    slide = np.linspace(0.0, 14.0, len(pos))
    got = may_clear_table(scene, hand, rot, pos, slide, hand.collision_tolerance)
    open_beta = np.tile(scene.open_beta(hand), (len(pos), 1))
    z = rot[:, :, 2]
    best = np.full(len(pos), -np.inf)
    for s in np.linspace(-1.0, 1.0, 201):
        at = pos + (s * slide)[:, None] * z
        up = scene.table.normal
        low = np.minimum(lowest(hand, up, open_beta, rot, at),
                         lowest(hand, up, open_beta, rot, at - 40.0 * z))  # fmt: skip
        best = np.maximum(best, low)
    expected = best >= scene.table.height - hand.collision_tolerance
    np.testing.assert_array_equal(got, expected)
    assert 0 < got.sum() < len(got)
