"""`grasp hand` and `grasp init`: what the tool reads in a URDF hand, checked on public hands
against what their descriptions say and against MuJoCo's own import of the same URDF."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from outside_fk import OutsideHand
from typer.testing import CliRunner

from grasp_cli.cli import app
from grasp_cli.errors import InputError
from grasp_cli.hand.anatomy import HandAnatomy, analyse

ROOT = Path(__file__).resolve().parent.parent
HANDS = ROOT / "scenarios" / "hands"
ALLEGRO = HANDS / "allegro" / "allegro_hand_right.urdf"
ABILITY = HANDS / "ability" / "ability_hand_right.urdf"
GRIPPER = HANDS / "parallel_gripper.urdf"
TWO_LINK = HANDS / "two_link_hand.urdf"
MUG = ROOT / "scenarios" / "meshes" / "mug.stl"


def _roles(hand: HandAnatomy) -> dict[str, dict[str, str]]:
    return {f.name: {j.name: j.role for j in f.joints} for f in hand.fingers}


def test_allegro_fingers_thumb_and_palm() -> None:
    """The Allegro hand (SimLab's description): three fingers and a thumb; each finger's joint 0
    spreads it (about the finger's length) and joints 1-3 bend it (parallel axes); the thumb's
    joints 12 and 13 turn it to oppose, 14 and 15 bend it. The palm faces the root's +x."""
    hand = analyse(ALLEGRO)
    assert hand.root == "base_link" and hand.palm_links == ("base_link",)
    roles = _roles(hand)
    assert list(roles) == ["link_3.0_tip", "link_7.0_tip", "link_11.0_tip", "link_15.0_tip"]
    for first, tip in zip((0, 4, 8), roles, strict=False):
        assert roles[tip] == {
            f"joint_{first}.0": "held",
            f"joint_{first + 1}.0": "closes",
            f"joint_{first + 2}.0": "closes",
            f"joint_{first + 3}.0": "closes",
        }
    assert roles["link_15.0_tip"] == {
        "joint_12.0": "held", "joint_13.0": "held", "joint_14.0": "closes", "joint_15.0": "closes"
    }  # fmt: skip
    assert [f.opposes for f in hand.fingers] == [False, False, False, True]
    np.testing.assert_array_equal(hand.normal, [1.0, 0.0, 0.0])
    np.testing.assert_array_equal(hand.T_root_H[:3, 0], [0.0, 0.0, 1.0])  # along the fingers
    # each closing joint meets its limit at the end of the stroke
    for finger in hand.fingers:
        for joint in finger.closing:
            end = joint.value + joint.gain * finger.beta_hi
            assert joint.lower - 1e-9 <= end <= joint.upper + 1e-9
            assert min(abs(end - joint.upper), abs(end - joint.lower)) < 2e-6
        assert max(abs(j.gain) for j in finger.closing) == 1.0
    # the held thumb joints lie within their limits, away from rest
    for joint in hand.fingers[3].joints:
        if joint.role == "held":
            assert joint.lower <= joint.value <= joint.upper and joint.value != 0.0


def test_ability_mimic_joints_follow_their_leaders() -> None:
    """PSYONIC's Ability hand: each finger's second joint mimics its first (the URDF's linear
    approximation of the four-bar linkage); the thumb's first joint turns it into opposition as
    it closes (held opposed, its open tip would stand over the palm), its second bends it."""
    hand = analyse(ABILITY)
    roles = _roles(hand)
    for name in ("index", "middle", "ring", "pinky"):
        assert roles[f"{name}_L2"] == {f"{name}_q1": "closes", f"{name}_q2": "mimics"}
        (mimic,) = [j for f in hand.fingers for j in f.joints if j.name == f"{name}_q2"]
        assert mimic.leader == f"{name}_q1" and mimic.multiplier == pytest.approx(1.05851325)
    assert roles["thumb_L2"] == {"thumb_q1": "turns", "thumb_q2": "closes"}
    assert [f.name for f in hand.fingers if f.opposes] == ["thumb_L2"]


def test_a_thumb_that_would_open_over_the_palm_turns_in_from_beside_it() -> None:
    """MuJoCo's import of the Ability hand: with the thumb's turning joint held where the
    closing thumb ends (the plain opposition rule), the open thumb's tip stands in front of the
    palm face inside the palm's outline seen along the normal, where an object held against the
    palm is; turned from rest instead, the open tip is outside that outline, and at the end of
    the stroke the joint stands at its opposing value, inside its limits. The Allegro's thumb,
    which opens beside the palm, stays held."""
    from scipy.spatial import Delaunay

    hand = analyse(ABILITY)
    thumb = next(f for f in hand.fingers if f.opposes)
    (turning,) = [j for j in thumb.joints if j.role == "turns"]
    end = turning.value + turning.gain * thumb.beta_hi
    assert turning.value == 0.0 and turning.lower <= end <= turning.upper and end != 0.0
    n = hand.normal
    u, v = hand.T_root_H[:3, 0], hand.T_root_H[:3, 1]
    outside = OutsideHand(ABILITY)
    try:
        rest = {j.name: j.value for f in hand.fingers for j in f.joints if j.role != "mimics"}
        outside.set_joints(_with_mimics(hand, rest))
        palm = np.vstack([
            g.pose[:3, :3] @ g.hull.points[g.hull.vertices].T + g.pose[:3, 3:]
            for link in hand.palm_links
            for g in outside.geometry_in_object(link, hand.root, np.eye(4))
        ]).T  # fmt: skip
        outline = Delaunay(np.column_stack([palm @ u, palm @ v]))
        face = float(np.max(palm @ n))

        def over_palm(values: dict[str, float]) -> bool:
            outside.set_joints(_with_mimics(hand, values))
            tip = _tip_centre(outside, thumb.tip_link, hand.root)
            inside = outline.find_simplex(np.array([[tip @ u, tip @ v]]))[0] >= 0
            return bool(inside and tip @ n > face)

        assert not over_palm(rest)
        assert over_palm({**rest, turning.name: end})
    finally:
        outside.close()
    assert "turns" not in {j.role for f in analyse(ALLEGRO).fingers for j in f.joints}


def test_a_gripper_whose_jaws_mimic_each_other_becomes_a_coupling() -> None:
    """The shipped parallel gripper: the right jaw's joint mimics the left's, so it is driven too
    and the two β are coupled; both jaws open at 40 mm and close toward each other (gain -1),
    and the palm normal is the root's +z, as gripper.yaml says by hand."""
    hand = analyse(GRIPPER)
    (left,), (right,) = (f.closing for f in hand.fingers)
    assert (left.gain, left.value) == (-1.0, 0.04) and (right.gain, right.value) == (-1.0, 0.04)
    assert right.leader == "finger_joint1"
    np.testing.assert_array_equal(hand.normal, [0.0, 0.0, 1.0])
    assert [f.beta_hi for f in hand.fingers] == [0.04, 0.04]


def test_a_claw_hand_faces_along_its_fingers() -> None:
    """The two-link hand's fingers stand along the palm normal (+z) at rest and curl toward its
    axis as the flexion grows (mug_two_link.yaml, written by hand, says the same); the spread
    joint is held, the distal joints mimic."""
    hand = analyse(TWO_LINK)
    np.testing.assert_array_equal(hand.normal, [0.0, 0.0, 1.0])
    face = hand.T_root_H[:3, 3] + hand.palm_offset * hand.normal
    assert face[2] == pytest.approx(0.0, abs=1e-9)  # the palm cylinder's top, as the URDF says
    for finger in hand.fingers:
        (closing,) = finger.closing
        assert closing.name.endswith("_proximal") and closing.gain == 1.0
        assert finger.beta_hi == pytest.approx(2.2)


@pytest.mark.parametrize("urdf", [ALLEGRO, ABILITY, GRIPPER, TWO_LINK], ids=lambda p: p.stem)
def test_closing_moves_each_tip_toward_the_palm_normal_in_mujoco(urdf: Path) -> None:
    """MuJoCo's import of the URDF, posed by the proposed drives: over the first tenth of each
    finger's stroke its tip link moves forward along the palm normal or toward the axis through
    the fingertips' mean, never away from both (the tip: the centre of its collision geometry)."""
    hand = analyse(urdf)
    outside = OutsideHand(urdf)
    try:
        tips = {}
        for fraction in (0.0, 0.1):
            values = {}
            for finger in hand.fingers:
                for joint in finger.joints:
                    if joint.role != "mimics":
                        values[joint.name] = joint.value + joint.gain * fraction * finger.beta_hi
            outside.set_joints(_with_mimics(hand, values))
            tips[fraction] = {
                f.name: _tip_centre(outside, f.tip_link, hand.root) for f in hand.fingers
            }
        n = hand.normal
        centre = np.mean(list(tips[0.0].values()), axis=0)
        for name, start in tips[0.0].items():
            move = tips[0.1][name] - start
            forward = float(move @ n)
            off = [
                np.linalg.norm((p - centre) - ((p - centre) @ n) * n)
                for p in (start, tips[0.1][name])
            ]
            assert forward + (off[0] - off[1]) > 0, (name, forward, off)
    finally:
        outside.close()


def _tip_centre(outside: OutsideHand, link: str, root: str) -> np.ndarray:
    centres = []
    for geom in outside.geometry_in_object(link, root, np.eye(4)):
        local = (
            np.zeros(3) if geom.hull is None else geom.hull.points[geom.hull.vertices].mean(axis=0)
        )
        centres.append(geom.pose[:3, :3] @ local + geom.pose[:3, 3])
    return np.asarray(np.mean(centres, axis=0))


def _with_mimics(hand: HandAnatomy, values: dict[str, float]) -> dict[str, float]:
    out = dict(values)
    for finger in hand.fingers:
        for joint in finger.joints:
            if joint.role == "mimics" and joint.leader is not None:
                out[joint.name] = joint.multiplier * values[joint.leader] + joint.mimic_offset
    return out


def test_init_writes_a_scenario_that_validates(tmp_path: Path) -> None:
    from grasp_cli.model.scenario import load_scenario

    out = tmp_path / "allegro_mug.yaml"
    result = CliRunner().invoke(
        app, ["init", str(out), "--hand", str(ALLEGRO), "--object", str(MUG)]
    )
    assert result.exit_code == 0, result.output
    # the grid's time, and the refinement's bound apart (the probe finds grasps on the mug)
    assert "will take about" in result.output
    assert "refining around its best grasps adds up to" in result.output
    text = out.read_text()
    scn = load_scenario(out)
    assert "GUESS" in text and "read as mm" in text
    assert scn.object.parts[0].scale == 0.001  # type: ignore[union-attr]
    data = yaml.safe_load(text)
    from grasp_cli.geometry.transforms import matrix_from_rpy

    rotation = matrix_from_rpy(np.array(scn.hand.frame.rpy))  # type: ignore[union-attr]
    np.testing.assert_allclose(rotation[:, 2], [1.0, 0.0, 0.0], atol=1e-15)  # +x, exactly
    assert "rpy: [pi, -pi/2, 0]" in text
    # four fingers: three contacts of the thumb, any link and the palm make a grasp, a finger
    # may close past the mug; the palm touches where a placement sets it on the mug
    assert data["hand"]["palm"]["contact"] is True
    assert data["hand"]["touch"] == {
        "at_least": 3,
        "fingers": ["link_15.0_tip"],
        "idle": "closed",
        "links": True,
    }
    assert data["placements"][0]["standoff"]["from"] == 0
    # over the six largest flat faces too; a full circle of turns (no half-turn symmetry), the
    # fingertips' 10 N, and no re-centring (the fingers are not coupled)
    assert data["placements"][0]["faces"] == 6
    assert data["placements"][0]["rotation"]["to"] == "2*pi"
    assert data["friction"]["default"]["force_limit"] == 10
    assert "recentre" not in data["search"]
    # refined around the grid's best grasps for hold, at most an eighth of its placements a
    # round; the large-plan estimate counts every round at its cap
    from grasp_cli.planning import budget
    from grasp_cli.planning.problem import build_problem

    problem = build_problem(scn)
    grid = sum(len(f) for f in problem.families)
    cap = max(32, -(-grid // 8))
    assert data["search"]["refine"] == {"tasks": ["hold"], "quality": 4, "placements": cap}
    assert problem.refine is not None and problem.refine.rounds == 2
    assert budget.estimate(problem).refined == 2 * cap
    # the weight of the mug at 500 kg/m³ along -z, and a push in every direction
    (task,) = data["tasks"]
    assert task["lower"][2] < task["upper"][2] < 0
    # the table is offered as a comment: uncommented, it is the scene's table under the mug
    assert "scene" not in data
    on_table = tmp_path / "on_table.yaml"
    on_table.write_text(text.replace("# scene:\n#   table:", "scene:\n  table:"))
    assert yaml.safe_load(on_table.read_text())["scene"] == {
        "table": {"normal": [0, 0, 1], "rests": True}
    }
    assert load_scenario(on_table).scene is not None
    # a second run refuses to replace it; --force does, with the same bytes
    again = CliRunner().invoke(
        app, ["init", str(out), "--hand", str(ALLEGRO), "--object", str(MUG)]
    )
    assert again.exit_code == 2 and "--force" in again.output
    forced = CliRunner().invoke(
        app, ["init", str(out), "--hand", str(ALLEGRO), "--object", str(MUG), "--force"]
    )
    assert forced.exit_code == 0 and out.read_text() == text


def test_init_holds_the_mass_given(tmp_path: Path) -> None:
    """--mass sets the weight the task holds: the object's mass is written as given, and the
    task's force box is centred on m·g straight down."""
    out = tmp_path / "mug.yaml"
    result = CliRunner().invoke(
        app, ["init", str(out), "--hand", str(ALLEGRO), "--object", str(MUG), "--mass", "0.35"]
    )
    assert result.exit_code == 0, result.output
    data = yaml.safe_load(out.read_text())
    assert data["object"]["mass"] == 0.35 and "density" not in data["object"]
    (task,) = data["tasks"]
    centre = 0.5 * (np.array(task["lower"]) + np.array(task["upper"]))
    np.testing.assert_allclose(centre[:3], [0.0, 0.0, -0.35 * 9.81], rtol=1e-6, atol=1e-12)
    for bad in ("0", "-1", "nan"):
        refused = CliRunner().invoke(
            app, ["init", str(tmp_path / "no.yaml"), "--hand", str(ALLEGRO), "--object",
                  str(MUG), "--mass", bad],
        )  # fmt: skip
        assert refused.exit_code == 2 and "positive number of kg" in refused.output, bad
        assert not (tmp_path / "no.yaml").exists()


def test_init_reads_the_mass_of_a_urdf_beside_the_mesh(tmp_path: Path) -> None:
    """An asset pack's URDF beside the mesh gives the mass (marked GUESS) when it names that
    mesh; one that names another mesh (or another file of the same name), gives no positive
    mass, or is not XML, is passed over; --mass wins over it."""
    import shutil

    from grasp_cli.commands.init import init_scenario

    mesh = tmp_path / "mug.stl"
    shutil.copy(MUG, mesh)
    shutil.copytree(MUG.parent / ".grasp-cache", tmp_path / ".grasp-cache")  # its pieces
    link = (
        '<robot name="r"><link name="base"><inertial><mass value="{m}"/></inertial>'
        '<visual><geometry><mesh filename="package://pack/{f}" scale="1 1 1"/></geometry>'
        "</visual></link></robot>"
    )
    (tmp_path / "a_broken.urdf").write_text("<robot><link")
    (tmp_path / "a_negative.urdf").write_text(link.format(m=-3.0, f="mug.stl"))
    (tmp_path / "b_other.urdf").write_text(link.format(m=9.0, f="other.stl"))
    (tmp_path / "b_same_name.urdf").write_text(
        link.format(m=8.0, f="mug.stl").replace("package://pack/mug.stl", "meshes/mug.stl")
    )  # another file of the same name, in meshes/
    (tmp_path / "c_model.urdf").write_text(link.format(m=0.27, f="mug.stl"))

    def task_mass(mass: float | None = None) -> tuple[str, float]:
        out = tmp_path / "mug.yaml"
        init_scenario(out, ALLEGRO, mesh, force=True, mass=mass)
        text = out.read_text()
        (task,) = yaml.safe_load(text)["tasks"]
        line = next(x for x in text.splitlines() if x.startswith("  mass:"))
        return line, -0.5 * (task["lower"][2] + task["upper"][2]) / 9.81

    line, mass = task_mass()
    assert "GUESS" in line and "c_model.urdf" in line
    np.testing.assert_allclose(mass, 0.27, rtol=1e-6)
    line, mass = task_mass(0.5)
    assert "GUESS" not in line
    np.testing.assert_allclose(mass, 0.5, rtol=1e-6)


def test_init_lets_a_gripper_close_every_finger_on_the_object(tmp_path: Path) -> None:
    out = tmp_path / "gripper_mug.yaml"
    result = CliRunner().invoke(
        app, ["init", str(out), "--hand", str(GRIPPER), "--object", str(MUG)]
    )
    assert result.exit_code == 0, result.output
    text = out.read_text()
    scenario = yaml.safe_load(text)
    hand = scenario["hand"]
    assert "touch" not in hand and hand["palm"]["contact"] is False
    # jaws that close together (<mimic>) centre the object, are placed over flat faces too and
    # turn over half a circle (their pads are each other's half-turn image); the force limit is
    # the prismatic joints' effort (70 N in the URDF)
    assert scenario["search"]["recentre"] is True
    family = scenario["placements"][0]
    assert family["faces"] == 6
    assert family["rotation"]["to"] == "pi" and family["rotation"]["step"] == "pi/6"
    assert scenario["friction"]["default"]["force_limit"] == 70
    assert "the effort limit of finger_joint1" in text


def _tip_vertices(finger: object, beta: float) -> np.ndarray:
    """A polytope fingertip's hull vertices placed in the hand frame at β. (n, 3)"""
    rot, pos = finger.link_poses(np.array([beta]))  # type: ignore[attr-defined]
    tip = finger.tip_shape  # type: ignore[attr-defined]
    local = tip.position + tip.hull_vertices @ tip.rotation.T
    return np.asarray(pos[0] + local @ rot[0].T)


@pytest.mark.parametrize("offset", [0.0, 0.003])
def test_half_turn_symmetry_against_the_pads_vertices(tmp_path: Path, offset: float) -> None:
    """grasp init's half-turn test (support functions) against the pads' own box vertices: the
    shipped gripper's pads are each other's image turned half a turn about an axis along z (the
    vertex sets, one turned, within 1e-12 of each other); with one pad set 3 mm further out
    along z they are not, about any axis, and the test says so."""
    from scipy.spatial.distance import cdist

    from grasp_cli.commands.init import HALF_TURN, half_turn
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem

    urdf = tmp_path / "gripper.urdf"
    text = GRIPPER.read_text()
    if offset:
        mount = '<child link="right_pad"/>\n    <origin xyz="0 0 0.038"'
        assert mount in text
        text = text.replace(mount, mount.replace("0.038", f"{0.038 + offset:g}"))
    urdf.write_text(text)
    out = tmp_path / "g.yaml"
    result = CliRunner().invoke(app, ["init", str(out), "--hand", str(urdf), "--object", str(MUG)])
    assert result.exit_code == 0, result.output
    problem = build_problem(load_scenario(out))
    left, right = problem.hand.fingers
    worst = 0.0
    for beta in np.linspace(left.beta_lo, left.beta_hi, 5):
        a, b = _tip_vertices(left, beta), _tip_vertices(right, beta) @ HALF_TURN
        b = b - np.r_[b.mean(axis=0)[:2] - a.mean(axis=0)[:2], 0.0]  # the axis anywhere along z
        worst = max(worst, float(cdist(a, b).min(axis=1).max()))
    assert half_turn(problem) is (offset == 0.0)
    assert ("to: pi, step: pi/6" in out.read_text()) is (offset == 0.0)
    if offset:
        assert worst > 0.002
    else:
        assert worst < 1e-12


def test_bad_hands_and_objects_are_refused_and_nothing_is_written(tmp_path: Path) -> None:
    no_collisions = tmp_path / "bare.urdf"
    no_collisions.write_text(
        '<robot name="bare"><link name="palm"/><link name="f"/>'
        '<joint name="j" type="revolute"><parent link="palm"/><child link="f"/>'
        '<axis xyz="0 1 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>'
    )
    flat = tmp_path / "flat.stl"
    import trimesh

    trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], [[0, 1, 2], [1, 3, 2]]).export(
        flat
    )
    cases = [
        (["--hand", str(no_collisions), "--object", str(MUG)], "no finger found"),
        (["--hand", str(ALLEGRO), "--root", "palmm", "--object", str(MUG)], "did you mean"),
        (["--hand", str(ALLEGRO), "--object", str(flat)], "not a solid"),
    ]
    for args, message in cases:
        out = tmp_path / "out.yaml"
        result = CliRunner().invoke(app, ["init", str(out), *args])
        assert result.exit_code == 2, result.output
        assert message in result.output and "Traceback" not in result.output
        assert not out.exists()
        assert not list(tmp_path.glob(".out.yaml*"))


def test_two_hands_on_one_robot_need_a_root(tmp_path: Path) -> None:
    """Two copies of the gripper under one base: the tool names both palm links."""
    text = GRIPPER.read_text()
    body = text[text.index(">", text.index("<robot")) + 1 : text.rindex("</robot>")]
    both = "".join(
        body.replace('name="', f'name="{side}_')
        .replace('link="', f'link="{side}_')
        .replace('joint="', f'joint="{side}_')
        for side in ("a", "b")
    )
    joints = "".join(
        f'<joint name="{s}_mount" type="fixed"><parent link="base"/><child link="{s}_hand_link"/>'
        f'<origin xyz="{x} 0 0"/></joint>'
        for s, x in (("a", 0), ("b", 1))
    )
    urdf = tmp_path / "two.urdf"
    urdf.write_text(f'<robot name="two"><link name="base"/>{both}{joints}</robot>')
    with pytest.raises(InputError, match="several hands") as caught:
        analyse(urdf)
    assert "'a_hand_link'" in str(caught.value) and "'b_hand_link'" in str(caught.value)
    assert analyse(urdf, "b_hand_link").root == "b_hand_link"


def test_hand_command_prints_the_fingers(tmp_path: Path) -> None:
    result = CliRunner().invoke(app, ["hand", str(ABILITY)], env={"COLUMNS": "160"})
    assert result.exit_code == 0, result.output
    for word in ("thumb_L2 (thumb)", "mimics index_q1", "closes", "turns", "hand frame"):
        assert word in result.output
    assert math.isfinite(float(result.output.split("reach ")[1].split()[0]))


@pytest.mark.slow
@pytest.mark.parametrize(
    "urdf", [ALLEGRO, ABILITY, GRIPPER], ids=lambda p: p.stem.split("_hand")[0]
)
def test_an_initialised_scenario_plans_and_its_contacts_are_on_the_links_they_name(
    urdf: Path, tmp_path: Path
) -> None:
    """`grasp init` for the hand on the shipped mug, its placements cut to 40 directions (the
    comment says where): the plan has feasible grasps, and MuJoCo's own import of the URDF,
    posed by plan.json's hand_pose and joint_positions, puts each contact on the collision
    geometry of the link it names (a fingertip, another link of a finger, or the palm, whose
    slide is in the hand pose): within 1e-6 of the hand's size (MuJoCo keeps mesh vertices in
    single precision, and a mesh is placed by the frame it computes from them; box pads agree
    to rounding)."""
    import json
    import re

    from outside_fk import pose_from_plan

    scenario = tmp_path / "scenario.yaml"
    mug = tmp_path / "mug.stl"
    mug.write_bytes(MUG.read_bytes())
    (tmp_path / ".grasp-cache").mkdir()
    for cached in (MUG.parent / ".grasp-cache").glob("mug.*"):
        (tmp_path / ".grasp-cache" / cached.name).write_bytes(cached.read_bytes())
    result = CliRunner().invoke(
        app, ["init", str(scenario), "--hand", str(urdf), "--object", str(mug)]
    )
    assert result.exit_code == 0, result.output
    text = re.sub(
        r"near_uniform: \{count: \d+\}", "near_uniform: {count: 40}", scenario.read_text()
    )
    scenario.write_text(text)
    out = tmp_path / "out"
    planned = CliRunner().invoke(app, ["plan", str(scenario), "-o", str(out), "-q"])
    assert planned.exit_code in (0, 1), planned.output
    document = json.loads((out / "plan.json").read_text())
    assert document["search"]["feasible_grasps"] >= 1
    root = yaml.safe_load(text)["hand"]["urdf"]["root"]
    hand = analyse(urdf)
    outside = OutsideHand(urdf)
    try:
        for g in document["grasps"][:20]:
            outside.set_joints(g["joint_positions"])
            T_O_root = pose_from_plan(g)
            for contact in g["contacts"]:
                geoms = outside.geometry_in_object(contact["link"], root, T_O_root)
                point = np.array([contact["point"]])
                gap = min(abs(float(geom.distance(point)[0])) for geom in geoms)
                assert gap <= 1e-6 * hand.size, (g["id"], contact["link"], gap)
    finally:
        outside.close()


def test_init_says_the_grid_time_and_the_refinement_bound_apart() -> None:
    from grasp_cli.commands.init import time_message
    from grasp_cli.planning.budget import SearchTime

    alone = time_message(SearchTime(12.4, 0.0, 256, 0), 864)
    assert alone.startswith("its search of 864 placements will take about 12 s here (timed on 256")
    assert "refin" not in alone
    both = time_message(SearchTime(12.4, 9.6, 256, 16), 864)
    assert both.startswith(alone) and "adds up to 10 s more (timed on the 16 of them" in both
