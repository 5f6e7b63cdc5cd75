"""Hands from URDF files: the same grasps as the hand written as chains, forward kinematics against
yourdfpy's own, and clean errors for broken descriptions."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from grasp_cli.cli import app
from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.planner import plan
from grasp_cli.planning.problem import build_problem
from grasp_cli.report import plan_document

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"
runner = CliRunner()

#: every shipped scenario with a URDF hand
URDF_SCENARIOS = sorted(
    p.name for p in SCENARIOS.glob("*.yaml") if "urdf:" in p.read_text(encoding="utf-8")
)


def _plan(name: str) -> dict:  # type: ignore[type-arg]
    return plan_document(plan(build_problem(load_scenario(SCENARIOS / name))))


def test_urdf_bulb_gives_the_chain_bulbs_grasps_and_qualities() -> None:
    chain, urdf = _plan("bulb.yaml"), _plan("bulb_urdf.yaml")
    assert chain["search"] == urdf["search"]
    assert len(chain["grasps"]) == len(urdf["grasps"]) == 144
    for a, b in zip(chain["grasps"], urdf["grasps"], strict=True):
        assert a["placement"] == b["placement"]
        assert a["joints"] == pytest.approx(b["joints"], abs=1e-12)
        assert a["joint_positions"] == pytest.approx(b["joint_positions"], abs=1e-12)
        assert a["hand_pose"]["matrix"] == pytest.approx(b["hand_pose"]["matrix"], abs=1e-12)
        for ca, cb in zip(a["contacts"], b["contacts"], strict=True):
            assert ca["body"] == cb["body"]
            assert ca["point"] == pytest.approx(cb["point"], abs=1e-9)
            assert ca["normal"] == pytest.approx(cb["normal"], abs=1e-9)
        for task in ("a", "b"):
            assert a["quality"][task] == pytest.approx(b["quality"][task], abs=1e-9)
    for task in ("a", "b"):
        assert chain["tasks"][task]["optimal"] == urdf["tasks"][task]["optimal"]


def _yourdfpy_pose(urdf: object, link: str, root: str, values: dict[str, float]) -> np.ndarray:
    urdf.update_cfg(values)  # type: ignore[attr-defined]
    return np.asarray(urdf.get_transform(link, root))  # type: ignore[attr-defined]


@pytest.mark.parametrize("name", URDF_SCENARIOS)
def test_forward_kinematics_matches_yourdfpy(name: str) -> None:
    """Every link body's pose in H at random β, against yourdfpy's scene graph (which applies
    the URDF's mimic joints itself)."""
    import yourdfpy

    scn = load_scenario(SCENARIOS / name)
    hand = build_problem(scn).hand
    model = scn.hand
    # a joint the scenario drives follows the scenario, not its <mimic>: yourdfpy must see it
    # as actuated to be given its value
    from lxml import etree

    tree = etree.parse(str(scn.base_dir / model.urdf.file))  # type: ignore[union-attr]
    driven = {j for f in model.fingers for j in f.joints}  # type: ignore[union-attr]
    for joint in tree.getroot().iter("joint"):
        for mimic in joint.findall("mimic"):
            if joint.get("name") in driven:
                joint.remove(mimic)
    urdf = yourdfpy.URDF(
        robot=yourdfpy.URDF._parse_robot(xml_element=tree.getroot()),
        build_scene_graph=True,
        load_meshes=False,
    )
    root = model.urdf.root  # type: ignore[union-attr]
    rng = np.random.default_rng(7)
    actuated = set(urdf.actuated_joint_names)
    assert hand.bodies, "a shipped URDF hand has link bodies"
    for _ in range(20):
        beta = np.array([rng.uniform(f.beta_lo, f.beta_hi) for f in hand.fingers])
        values = {k: v for k, v in hand.joint_positions(beta).items() if k in actuated}
        for body in hand.bodies:
            col = beta[body.finger] if body.finger is not None else 0.0
            rot, pos = body.poses(np.array([col]))
            ours = np.eye(4)
            ours[:3, :3], ours[:3, 3] = rot[0], pos[0]
            theirs = hand.T_H_root @ _yourdfpy_pose(urdf, body.name, root, values)
            assert ours == pytest.approx(theirs, abs=1e-9), body.name
        for finger in hand.fingers:
            rot, pos = finger.link_poses(np.array([beta[hand.finger_names.index(finger.name)]]))
            tip = [m for m in scn.hand.fingers if m.name == finger.name][0].tip_link  # type: ignore[union-attr]
            theirs = hand.T_H_root @ _yourdfpy_pose(urdf, tip, root, values)
            assert pos[0] == pytest.approx(theirs[:3, 3], abs=1e-9)
            assert rot[0] == pytest.approx(theirs[:3, :3], abs=1e-9)


def test_hand_pose_is_the_root_link_in_the_object_frame() -> None:
    """The reported pose maps the root link's frame into O: a fingertip centre computed from it
    and the joint positions is the contact point plus the tip radius along the outward normal."""
    doc = _plan("bulb_urdf.yaml")
    for g in doc["grasps"][:20]:
        pose = np.array(g["hand_pose"]["matrix"]).reshape(4, 4)
        q = np.array(g["hand_pose"]["quaternion"])
        w, x, y, z = q
        rotation = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
        )
        assert rotation == pytest.approx(pose[:3, :3], abs=1e-12)
        assert g["hand_pose"]["position"] == pytest.approx(pose[:3, 3].tolist(), abs=1e-12)
        for k, c in enumerate(g["contacts"][:3]):
            kappa, beta = 2 * np.pi * k / 3, g["joint_positions"][f"f{k + 1}_hinge"]
            local = np.array(
                [
                    (60 * np.sin(beta) + 10) * np.cos(kappa),
                    (60 * np.sin(beta) + 10) * np.sin(kappa),
                    60 * np.cos(beta),
                ]
            )
            centre = pose[:3, :3] @ local + pose[:3, 3]
            expected = np.array(c["point"]) - 5.0 * np.array(c["normal"])
            assert centre == pytest.approx(expected, abs=1e-9)


# --- bad URDFs and hand sections -------------------------------------------------------------

GOOD_URDF = """<?xml version="1.0"?>
<robot name="pinch">
  <link name="base"/>
  <joint name="mount" type="fixed">
    <parent link="base"/><child link="palm"/>
    <origin xyz="0 0 1" rpy="0 0 0"/>
  </joint>
  <link name="palm">
    <collision><origin xyz="0 0 -2"/><geometry><box size="30 30 4"/></geometry></collision>
  </link>
  <joint name="slide_l" type="prismatic">
    <parent link="palm"/><child link="left"/>
    <origin xyz="0 0 20"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="20" effort="1" velocity="1"/>
  </joint>
  <link name="left">
    <collision><geometry><box size="2 6 6"/></geometry></collision>
  </link>
  <joint name="slide_r" type="prismatic">
    <parent link="palm"/><child link="right"/>
    <origin xyz="0 0 20"/><axis xyz="-1 0 0"/>
    <limit lower="0" upper="20" effort="1" velocity="1"/>
    <mimic joint="slide_l" multiplier="1" offset="0"/>
  </joint>
  <link name="right">
    <collision><geometry><box size="2 6 6"/></geometry></collision>
  </link>
</robot>
"""

GOOD_SCENARIO = """name: pinch
object:
  parts:
    - {name: block, kind: box, size: [10, 10, 10], pose: {position: [0, 0, -5]}}
hand:
  urdf: {file: pinch.urdf, root: base}
  frame: {position: [0, 0, 0]}
  palm: {offset: 0, contact: false}
  fingers:
    - {name: left, tip_link: left, joints: {slide_l: {gain: -1, offset: 20}},
       beta: {lo: 0, hi: 20}}
    - {name: right, tip_link: right, joints: {slide_r: {gain: -1, offset: 20}},
       beta: {lo: 0, hi: 20}}
  coupling: {equal: [left, right], tolerance: 0.001}
friction:
  default: {mu: 0.5, force_limit: 20, edges: 8}
placements:
  - kind: plane_polar
    part: block
    origin: [0, 0, 0]
    outward_normal: [0, 0, 1]
    x_axis: [1, 0, 0]
    radius: {name: rho, from: 0, to: 0, step: 1}
    angle: {name: psi, from: 0, to: 0, step: 1}
    rotation: {name: theta, from: 0, to: pi, step: pi/2, endpoint: false}
    standoff: {name: d, from: 0, to: 10, step: 5}
tasks:
  - {name: lift, kind: box, lower: [-1, -1, -1, -1, -1, -1], upper: [1, 1, 1, 1, 1, 1]}
"""


def _write(tmp_path: Path, urdf: str = GOOD_URDF, scenario: str = GOOD_SCENARIO) -> Path:
    (tmp_path / "pinch.urdf").write_text(urdf)
    path = tmp_path / "pinch.yaml"
    path.write_text(scenario)
    return path


def test_the_good_pinch_plans(tmp_path: Path) -> None:
    result = runner.invoke(app, ["plan", str(_write(tmp_path)), "-o", str(tmp_path / "o"), "-q"])
    assert result.exit_code in (0, 1), result.output
    problem = build_problem(load_scenario(tmp_path / "pinch.yaml"))
    # the right slide follows the left one through its <mimic>; both follow β
    assert problem.hand.joint_positions(np.array([5.0, 5.0])) == {"slide_l": 15.0, "slide_r": 15.0}


AUX_LOOP = """  <link name="aux1"/><link name="aux2"/>
  <joint name="aux_a" type="revolute">
    <parent link="palm"/><child link="aux1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="aux_b"/>
  </joint>
  <joint name="aux_b" type="revolute">
    <parent link="palm"/><child link="aux2"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="aux_a"/>
  </joint>
</robot>"""


def _sub(old: str, new: str, count: int = -1) -> Callable[[str], str]:
    return lambda text: text.replace(old, new, count)


LEFT_LINK = '<link name="left">'
LEFT_BOX = '<link name="left">\n    <collision><geometry><box size="2 6 6"/></geometry></collision>'
BAD: dict[str, tuple[Callable[[str], str] | None, Callable[[str], str] | None, str]] = {
    "xml syntax": (
        _sub(LEFT_LINK, '<link name="left"'),
        None,
        r"pinch\.urdf:\d+:\d+: XML syntax error",
    ),
    "unknown tip link": (
        None,
        _sub("tip_link: left,", "tip_link: lefft,"),
        r"pinch\.yaml:\d+:\d+: hand\.fingers\[0\]\.tip_link: .* no link named 'lefft'; "
        r"did you mean 'left'\?",
    ),
    "unknown joint": (
        None,
        _sub("slide_l: {gain", "slide_1: {gain"),
        r"pinch\.yaml:\d+:\d+: hand\.fingers\[0\]\.joints\.slide_1: .*no joint named "
        r"'slide_1'; did you mean .*'slide_l'",
    ),
    "unknown root": (
        None,
        _sub("root: base", "root: bse"),
        r"hand\.urdf\.root: .* no link named 'bse'; did you mean 'base'\?",
    ),
    "root not above tip": (
        None,
        _sub("root: base", "root: left"),
        r"root link 'left' is not above link 'right'",
    ),
    "tip without collision": (
        _sub(LEFT_BOX + "\n  </link>", '<link name="left"/>'),
        None,
        r"tip link 'left' of finger 'left' has no collision geometry",
    ),
    "mimic loop": (
        _sub("</robot>", AUX_LOOP),
        None,
        r"mimic joints follow each other in a loop: aux_a -> aux_b -> aux_a",
    ),
    "beta outside limits": (
        None,
        _sub("beta: {lo: 0, hi: 20}}", "beta: {lo: 0, hi: 25}}", 1),
        r"joint 'slide_l' takes, over finger 'left'.*outside its limits",
    ),
    "nan origin": (
        _sub('<origin xyz="0 0 1" rpy="0 0 0"/>', '<origin xyz="0 nan 1" rpy="0 0 0"/>'),
        None,
        r"pinch\.urdf:\d+: the origin of joint 'mount' has a non-finite value",
    ),
    "missing mesh": (
        _sub('<box size="2 6 6"/>', '<mesh filename="pads/left.stl"/>', 1),
        None,
        r"pinch\.urdf:\d+: mesh 'pads/left\.stl' of link 'left' not found",
    ),
    "missing urdf": (
        None,
        _sub("file: pinch.urdf", "file: nothere.urdf"),
        r"pinch\.yaml:\d+:\d+: hand\.urdf: the URDF file .*nothere\.urdf' does not exist",
    ),
    "fixed joint driven": (
        None,
        _sub("slide_l: {gain: -1, offset: 20}", "mount: {}"),
        r"joint 'mount' \(.*pinch\.urdf:\d+\) is fixed; only revolute, continuous and prismatic",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_urdf_gives_a_clean_error(case: str, tmp_path: Path) -> None:
    edit_urdf, edit_scenario, pattern = BAD[case]
    urdf = edit_urdf(GOOD_URDF) if edit_urdf else GOOD_URDF
    scenario = edit_scenario(GOOD_SCENARIO) if edit_scenario else GOOD_SCENARIO
    path = _write(tmp_path, urdf, scenario)
    out = tmp_path / "out"
    result = runner.invoke(app, ["plan", str(path), "-o", str(out)])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    assert re.search(pattern, " ".join(result.output.split())), result.output
    assert not out.exists()


def test_mesh_tips_resolve_package_paths_and_scale(tmp_path: Path) -> None:
    """A tip link whose collision is a mesh (package:// path, per-axis scale) becomes the convex
    hull of the scaled mesh; the package folder comes from hand.urdf.packages."""
    import trimesh

    (tmp_path / "pads" / "meshes").mkdir(parents=True)
    trimesh.creation.box(extents=[2.0, 6.0, 6.0]).export(tmp_path / "pads" / "meshes" / "pad.stl")
    urdf = GOOD_URDF.replace(
        '<box size="2 6 6"/>',
        '<mesh filename="package://pads/meshes/pad.stl" scale="1 0.5 2"/>',
        1,
    )
    scenario = GOOD_SCENARIO.replace(
        "urdf: {file: pinch.urdf, root: base}",
        "urdf: {file: pinch.urdf, root: base, packages: {pads: pads}}",
    )
    problem = build_problem(load_scenario(_write(tmp_path, urdf, scenario)))
    left = problem.hand.fingers[0].tip_shape
    h = left.support(np.vstack([np.eye(3), -np.eye(3)]))
    assert h == pytest.approx([1.0, 1.5, 6.0, 1.0, 1.5, 6.0])  # the box scaled by (1, 0.5, 2)
    right = problem.hand.fingers[1].tip_shape  # still the URDF's box primitive
    assert right.support(np.eye(3)) == pytest.approx([1.0, 3.0, 3.0])
    # without the packages entry the package is searched beside the URDF: found there too
    plain = GOOD_SCENARIO  # pads/ is beside pinch.urdf
    problem = build_problem(load_scenario(_write(tmp_path, urdf, plain)))
    assert problem.hand.fingers[0].tip_shape.support(np.eye(3)) == pytest.approx([1.0, 1.5, 6.0])


def test_links_above_the_root_stand_where_the_urdf_puts_them(tmp_path: Path) -> None:
    """The shipped gripper mounted under an arm link (a wrist joint turned and shifted above
    its root, the arm with a box and a sphere of its own, a sensor hanging off the arm): with
    the root still the gripper's, the arm and the sensor are bodies rigid with the palm, posed
    as MuJoCo's own URDF import poses them with the wrist at 0, in the object frame of a grasp's
    hand pose; and the gripper's own links stay where they were."""
    from outside_fk import OutsideHand

    from grasp_cli.geometry.transforms import matrix_from_rpy
    from grasp_cli.planning.problem import build_problem

    source = (SCENARIOS / "hands" / "parallel_gripper.urdf").read_text()
    arm = """<link name="arm">
    <collision><origin xyz="0 0 -0.1" rpy="0 0.2 0"/>
      <geometry><box size="0.05 0.06 0.2"/></geometry></collision>
    <collision><origin xyz="0.02 0 -0.2" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry></collision>
  </link>
  <link name="sensor">
    <collision><geometry><box size="0.01 0.01 0.01"/></geometry></collision>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="arm"/><child link="hand_link"/>
    <origin xyz="0.01 -0.02 0.03" rpy="0.3 -0.1 0.5"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="sensor_mount" type="fixed">
    <parent link="arm"/><child link="sensor"/><origin xyz="0 0.05 -0.15" rpy="0 0 1"/>
  </joint>
  <link name="hand_link">"""
    (tmp_path / "mounted.urdf").write_text(source.replace('<link name="hand_link">', arm, 1))
    text = (SCENARIOS / "gripper.yaml").read_text()
    text = text.replace("hands/parallel_gripper.urdf", str(tmp_path / "mounted.urdf"))
    (tmp_path / "meshes").symlink_to(SCENARIOS / "meshes")
    (tmp_path / "s.yaml").write_text(text)
    hand = build_problem(load_scenario(tmp_path / "s.yaml")).hand
    shipped = build_problem(load_scenario(SCENARIOS / "gripper.yaml")).hand
    bodies = {b.name: b for b in hand.bodies}
    assert set(bodies) == {b.name for b in shipped.bodies} | {"arm", "sensor"}
    assert bodies["arm"].finger is None and len(bodies["arm"].shapes) == 2
    outside = OutsideHand(tmp_path / "mounted.urdf")
    outside.set_joints({"wrist": 0.0})
    rng = np.random.default_rng(5)
    for _ in range(5):
        T_O_root = np.eye(4)
        T_O_root[:3, :3] = matrix_from_rpy(rng.uniform(-3, 3, 3))
        T_O_root[:3, 3] = rng.uniform(-0.2, 0.2, 3)
        T_O_H = hand.hand_in_object(T_O_root)
        for name in ("arm", "sensor"):
            rot, pos = bodies[name].poses(np.zeros(1))
            planner = np.eye(4)
            planner[:3, :3], planner[:3, 3] = (
                T_O_H[:3, :3] @ rot[0],
                T_O_H[:3, :3] @ pos[0] + T_O_H[:3, 3],
            )
            np.testing.assert_allclose(planner, outside.link_in_object(name, "hand_link", T_O_root),
                                       atol=1e-12)  # fmt: skip
    for b in shipped.bodies:  # the gripper's own links are where they were
        np.testing.assert_allclose(bodies[b.name].poses(np.full(1, 0.02))[1],
                                   b.poses(np.full(1, 0.02))[1], atol=1e-15)  # fmt: skip
