"""What a robot executes: a plan's ``hand_pose`` and ``joint_positions`` given to another forward
kinematics (MuJoCo's URDF import, see ``outside_fk.py``) put every fingertip's collision
geometry on its contact and every link where the planner checked it, for hand frames turned about
each axis and shifted, roots that are and are not the URDF's base, shipped hands and a public one.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from outside_fk import OutsideHand, pose_from_plan

import grasp_cli.search.feasible as feasible
from grasp_cli.hand.collision import body_poses
from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.planner import plan
from grasp_cli.planning.problem import Problem, build_problem
from grasp_cli.report import plan_document

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"

#: the shipped URDF scenarios, with fewer placements where they have many (same kinds of grasps)
SHIPPED = {"bulb_urdf.yaml": None, "gripper.yaml": 12, "mug_two_link.yaml": 24}

#: turned (and shifted) mounts of a hand: rpy, and position in units of the hand's size
MOUNTS = {
    "about-x": ((np.pi / 2, 0.0, 0.0), (0.0, 0.0, 0.0)),
    "about-y": ((0.0, np.pi / 2, 0.0), (0.0, 0.0, 0.0)),
    "about-z": ((0.0, 0.0, np.pi / 2), (0.0, 0.0, 0.0)),
    "shifted": ((0.0, 0.0, 0.0), (0.3, -0.2, 0.5)),
    "turned-shifted": ((0.3, -0.7, 1.1), (-0.4, 0.25, 0.1)),
}


def _reduced(data: dict[str, Any], count: int | None) -> dict[str, Any]:
    for p in data["placements"]:
        if count is not None and "near_uniform" in p:
            p["near_uniform"]["count"] = count
    return data


def _write_scenario(data: dict[str, Any], folder: Path, name: str) -> Path:
    path = folder / name
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _copy_scenario(name: str, folder: Path) -> tuple[dict[str, Any], Path]:
    """The shipped scenario's data and a copy of its hands and meshes beside ``folder``."""
    for sub in ("hands", "meshes"):
        if not (folder / sub).exists():
            shutil.copytree(SCENARIOS / sub, folder / sub)
    data = yaml.safe_load((SCENARIOS / name).read_text(encoding="utf-8"))
    return _reduced(data, SHIPPED[name]), folder


def _mounted_urdf(urdf: Path, root: str, rpy: Any, xyz: Any, out: Path) -> None:
    """The URDF with a new base link ``mount`` holding the old root by a fixed joint at (xyz, rpy):
    the hand is untouched, only carried by a turned and shifted frame."""
    text = urdf.read_text(encoding="utf-8")
    robot_open = text.index("<robot")
    robot_end = text.index(">", robot_open) + 1
    mount = (
        '\n  <link name="mount"><inertial><mass value="1"/>'
        '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>\n'
        f'  <joint name="mount_joint" type="fixed"><parent link="mount"/><child link="{root}"/>'
        f'<origin xyz="{" ".join(repr(float(v)) for v in xyz)}" '
        f'rpy="{" ".join(repr(float(v)) for v in rpy)}"/></joint>\n'
    )
    out.write_text(text[:robot_end] + mount + text[robot_end:], encoding="utf-8")


def _capture_checks(monkeypatch: pytest.MonkeyPatch) -> list[tuple[np.ndarray, ...]]:
    """Record every call of the link check: (β, rotation, position) of the candidates and which
    passed, in the order the grasps are made."""
    calls: list[tuple[np.ndarray, ...]] = []
    original = feasible.collision_hits

    def recording(
        obj: Any, hand: Any, beta: Any, rotation: Any, position: Any, idle: Any = None
    ) -> Any:
        hits, near = original(obj, hand, beta, rotation, position, idle)
        free = ~np.any(list(hits.values()), axis=0) if hits else np.ones(len(beta), bool)
        calls.append((beta[free], rotation[free], position[free]))
        return hits, near

    monkeypatch.setattr(feasible, "collision_hits", recording)
    return calls


def _planned(
    scenario: Path, monkeypatch: pytest.MonkeyPatch
) -> tuple[Problem, dict[str, Any], list[Any]]:
    calls = _capture_checks(monkeypatch)
    problem = build_problem(load_scenario(scenario))
    document = plan_document(plan(problem, workers=1))
    return problem, document, calls


def _hand_size(problem: Problem) -> float:
    points = [np.zeros(3)]
    for body in problem.hand.bodies:
        for shape in body.shapes:
            lo, hi = shape.bounding_box()
            points += [lo, hi]
    return float(np.ptp(np.array(points), axis=0).max())


def _check_executes(
    problem: Problem,
    document: dict[str, Any],
    calls: list[Any],
    urdf: Path,
    root: str,
    tip_links: dict[str, str],
    limit: int = 40,
) -> int:
    """Every grasp (up to ``limit``) through MuJoCo: contacts on the tip links' collision
    geometry, link frames where the planner checked them. Returns the grasps checked."""
    hand = problem.hand
    size = _hand_size(problem)
    outside = OutsideHand(urdf)
    checked = [(b, r, p) for b, r, p in calls if len(b)]
    betas = np.vstack([b for b, _, _ in checked]) if checked else np.zeros((0, len(hand.fingers)))
    rots = np.vstack([r for _, r, _ in checked]) if checked else np.zeros((0, 3, 3))
    poss = np.vstack([p for _, _, p in checked]) if checked else np.zeros((0, 3))
    grasps = document["grasps"]
    assert grasps, "the scenario has grasps to check"
    if hand.bodies:
        assert len(betas) == len(grasps), "every grasp passed the link check once"
    try:
        for k, g in enumerate(grasps[:limit]):
            T_O_root = pose_from_plan(g)
            assert T_O_root == pytest.approx(
                np.array(g["hand_pose"]["matrix"]).reshape(4, 4), abs=1e-12
            )
            outside.set_joints(g["joint_positions"])
            for contact in g["contacts"]:
                if contact["body"] == "palm":
                    continue
                link = tip_links[contact["body"]]
                geoms = outside.geometry_in_object(link, root, T_O_root)
                point = np.array([contact["point"]])
                gap = min(abs(float(geom.distance(point)[0])) for geom in geoms)
                assert gap <= 1e-9 * size, (g["id"], contact["body"], gap)
            if not hand.bodies:
                continue
            assert np.array([g["joints"][f] for f in hand.finger_names]) == pytest.approx(
                betas[k], abs=0
            )
            for body in hand.bodies:
                rot, pos = body_poses(body, betas[k : k + 1], rots[k : k + 1], poss[k : k + 1])
                ours = np.eye(4)
                ours[:3, :3], ours[:3, 3] = rot[0], pos[0]
                theirs = outside.link_in_object(body.name, root, T_O_root)
                assert ours == pytest.approx(theirs, abs=1e-9 * size), (g["id"], body.name)
    finally:
        outside.close()
    return min(limit, len(grasps))


def _tip_links(data: dict[str, Any]) -> dict[str, str]:
    return {f["name"]: f["tip_link"] for f in data["hand"]["fingers"]}


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_urdf_plans_execute_as_planned(
    name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    data, folder = _copy_scenario(name, tmp_path)
    scenario = _write_scenario(data, folder, name)
    problem, document, calls = _planned(scenario, monkeypatch)
    urdf = folder / data["hand"]["urdf"]["file"]
    root = data["hand"]["urdf"]["root"]
    assert _check_executes(problem, document, calls, urdf, root, _tip_links(data)) > 0


@pytest.mark.slow
@pytest.mark.parametrize("mount", sorted(MOUNTS))
@pytest.mark.parametrize("name", ["bulb_urdf.yaml", "mug_two_link.yaml"])
def test_turned_and_shifted_frames_execute_as_planned(
    name: str, mount: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The hand carried by a mount link turned and shifted: the scenario's frame says where H is
    in the mount (the root), the grasps are the same as the unmounted hand's, and MuJoCo puts
    the mounted hand's tips on their contacts from the reported mount pose."""
    data, folder = _copy_scenario(name, tmp_path)
    plain_problem, plain, _ = _planned(_write_scenario(data, folder, "plain.yaml"), monkeypatch)
    rpy, shift = MOUNTS[mount]
    size = _hand_size(plain_problem)
    xyz = np.array(shift) * size
    urdf = folder / data["hand"]["urdf"]["file"]
    old_root = data["hand"]["urdf"]["root"]
    mounted = urdf.with_name("mounted.urdf")
    _mounted_urdf(urdf, old_root, rpy, xyz, mounted)
    data["hand"]["urdf"]["file"] = str(mounted.relative_to(folder))
    data["hand"]["urdf"]["root"] = "mount"
    data["hand"]["frame"] = {"position": xyz.tolist(), "rpy": list(rpy)}
    problem, document, calls = _planned(_write_scenario(data, folder, "mounted.yaml"), monkeypatch)
    assert len(document["grasps"]) == len(plain["grasps"])
    T_mount_root = np.eye(4)
    from grasp_cli.geometry.transforms import matrix_from_rpy

    T_mount_root[:3, :3], T_mount_root[:3, 3] = matrix_from_rpy(np.array(rpy)), xyz
    for a, b in zip(plain["grasps"], document["grasps"], strict=True):
        assert a["placement"] == b["placement"]
        for ca, cb in zip(a["contacts"], b["contacts"], strict=True):
            assert ca["point"] == pytest.approx(cb["point"], abs=1e-9 * size)
        # the mount's pose carries the old root exactly where the unmounted plan put it
        T_O_mount = np.array(b["hand_pose"]["matrix"]).reshape(4, 4)
        T_O_old = np.array(a["hand_pose"]["matrix"]).reshape(4, 4)
        assert T_O_mount @ T_mount_root == pytest.approx(T_O_old, abs=1e-9 * size)
    assert _check_executes(problem, document, calls, mounted, "mount", _tip_links(data)) > 0
    # the same mounted URDF with the old root as the hand's root (not the URDF's base)
    data["hand"]["urdf"]["root"] = old_root
    data["hand"]["frame"] = {"position": [0, 0, 0], "rpy": [0, 0, 0]}
    problem, document, calls = _planned(_write_scenario(data, folder, "below.yaml"), monkeypatch)
    assert _check_executes(problem, document, calls, mounted, old_root, _tip_links(data)) > 0


def test_a_public_hand_with_a_turned_shifted_frame_executes_as_planned(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Franka's hand as pybullet ships it (URDF and meshes untouched), rooted at the arm's last
    link: the hand frame is 0.107 m along it and turned −45° about it; mesh fingers."""
    import pybullet_data

    urdf = Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"
    data = {
        "name": "franka",
        "units": {"length": "m", "force": "N", "moment": "N*m", "angle": "rad"},
        "object": {"parts": [{"name": "ball", "kind": "sphere", "radius": 0.025}]},
        "hand": {
            "urdf": {"file": str(urdf), "root": "panda_link7"},
            "frame": {"position": [0, 0, 0.107], "rpy": [0, 0, "-pi/4"]},
            "palm": {"offset": 0.0584, "contact": False},
            "fingers": [
                {"name": "left", "tip_link": "panda_leftfinger",
                 "joints": {"panda_finger_joint1": {"gain": -1, "offset": 0.04}},
                 "beta": {"lo": 0, "hi": 0.04}},
                {"name": "right", "tip_link": "panda_rightfinger",
                 "joints": {"panda_finger_joint2": {"gain": -1, "offset": 0.04}},
                 "beta": {"lo": 0, "hi": 0.04}},
            ],
            "coupling": {"equal": ["left", "right"], "tolerance": 0.002},
            "collision": {"fingers": False},
        },
        "friction": {"default": {"mu": 0.8, "force_limit": 40, "edges": 8}},
        "placements": [{
            "kind": "outward_normal", "near_uniform": {"count": 8}, "names": ["lat", "lon"],
            "rotation": {"name": "theta", "from": 0, "to": "pi", "step": "pi/2",
                         "endpoint": False},
            "standoff": {"name": "d", "from": 0.0, "to": 0.02, "step": 0.01},
        }],
        "search": {"joint_samples": 32},
        "tasks": [{"name": "lift", "kind": "box", "lower": [-1, -1, -5, -0.1, -0.1, -0.1],
                   "upper": [1, 1, 5, 0.1, 0.1, 0.1]}],
    }  # fmt: skip
    scenario = _write_scenario(data, tmp_path, "franka.yaml")
    problem, document, calls = _planned(scenario, monkeypatch)
    assert _check_executes(problem, document, calls, urdf, "panda_link7", _tip_links(data)) > 0


def _chain_mjcf(scn: Any) -> str:
    """A hand written as chains, as MJCF of its own: a body per joint at its origin (URDF rpy:
    MuJoCo's extrinsic xyz Euler sequence), a site at each fingertip's centre. The numbers are
    the validated scenario's; the kinematics are MuJoCo's."""

    def vec(vs: Any) -> str:
        return " ".join(repr(float(v)) for v in vs)

    bodies = []
    for f in scn.hand.fingers:
        opened, closed = "", ""
        for j in f.joints:
            kind = {"revolute": "hinge", "prismatic": "slide"}.get(j.type)
            joint = f'<joint name="{j.name}" type="{kind}" axis="{vec(j.axis)}"/>' if kind else ""
            opened += f'<body pos="{vec(j.origin.position)}" euler="{vec(j.origin.rpy)}">{joint}'
            closed += "</body>"
        site = f'<site name="{f.name}_tip" pos="{vec(f.tip.center)}"/>'
        bodies.append(opened + site + closed)
    return (
        '<mujoco><compiler angle="radian" eulerseq="xyz" boundmass="1e-6" boundinertia="1e-12"/>'
        "<worldbody>"
        '<body name="hand">' + "".join(bodies) + "</body></worldbody></mujoco>"
    )


@pytest.mark.parametrize("name", ["bulb.yaml", "mug.yaml"])
def test_chain_hand_poses_put_the_tip_centres_where_the_planner_did(name: str) -> None:
    """A hand written as chains has no URDF: its hand_pose is H itself, and the chain's joints at
    joint_positions put each ball tip's centre at its contact plus the radius along the outward
    normal (MuJoCo's kinematics of an MJCF written from the scenario's numbers)."""
    import mujoco

    scn = load_scenario(SCENARIOS / name)
    model = mujoco.MjModel.from_xml_string(_chain_mjcf(scn))
    state = mujoco.MjData(model)
    document = plan_document(plan(build_problem(scn), workers=1))
    radius = {f.name: f.tip.radius for f in scn.hand.fingers}  # type: ignore[union-attr]
    assert document["grasps"]
    for g in document["grasps"][:60]:
        T_O_H = pose_from_plan(g)
        for joint, value in g["joint_positions"].items():
            state.qpos[model.jnt_qposadr[model.joint(joint).id]] = value
        mujoco.mj_kinematics(model, state)
        for contact in g["contacts"]:
            if contact["body"] == "palm":
                continue
            site = state.site_xpos[model.site(f"{contact['body']}_tip").id]
            centre = T_O_H[:3, :3] @ site + T_O_H[:3, 3]
            expected = np.array(contact["point"]) - radius[contact["body"]] * np.array(
                contact["normal"]
            )
            assert centre == pytest.approx(expected, abs=1e-7), (g["id"], contact["body"])


def test_verify_puts_the_hand_where_the_robot_would(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``grasp verify`` builds its scene from plan.json's hand_pose: on a hand mounted at a
    turned, shifted frame, its fingertip geoms at the planned configuration sit where MuJoCo's
    import of the URDF puts the tip links' collision spheres."""
    import json

    import mujoco

    from grasp_cli.model.grasps_file import load_grasps
    from grasp_cli.quality.contacts import contact_sets
    from grasp_cli.report import write_plan
    from grasp_cli.sim.scene import build_scene
    from grasp_cli.sim.settings import sim_settings
    from grasp_cli.sim.verify import grasp_cases

    data, folder = _copy_scenario("bulb_urdf.yaml", tmp_path)
    rpy, shift = MOUNTS["turned-shifted"]
    xyz = np.array(shift) * 100.0
    urdf = folder / data["hand"]["urdf"]["file"]
    mounted = urdf.with_name("mounted.urdf")
    _mounted_urdf(urdf, data["hand"]["urdf"]["root"], rpy, xyz, mounted)
    data["hand"]["urdf"] = {"file": str(mounted.relative_to(folder)), "root": "mount"}
    data["hand"]["frame"] = {"position": xyz.tolist(), "rpy": list(rpy)}
    scenario = _write_scenario(data, folder, "mounted.yaml")
    scn = load_scenario(scenario)
    problem = build_problem(scn)
    planned = plan(problem, workers=1)
    path = write_plan(planned, tmp_path / "out")["plan"]
    records = load_grasps(path).grasps[:5]
    cases = grasp_cases(problem, records, contact_sets(records, scn), str(path))
    settings, _ = sim_settings(scn)
    outside = OutsideHand(mounted)
    entries = {g["id"]: g for g in json.loads(path.read_text())["grasps"]}
    for case in cases:
        scene = build_scene(problem, case.contacts, case.pose, case.beta, settings)
        state = mujoco.MjData(scene.model)
        state.qpos[:] = scene.qpos0
        mujoco.mj_kinematics(scene.model, state)
        entry = entries[case.record.id]
        outside.set_joints(entry["joint_positions"])
        for finger in problem.hand.finger_names:
            geom = scene.model.geom(f"{finger}.tip").id
            simulated = state.geom_xpos[geom] / settings.length_scale
            tip = outside.geometry_in_object(
                {"f1": "f1_link", "f2": "f2_link", "f3": "f3_link"}[finger],
                "mount",
                pose_from_plan(entry),
            )[0]
            assert simulated == pytest.approx(tip.pose[:3, 3], abs=1e-9 * 100), finger


@pytest.mark.parametrize(
    ("rpy", "message"),
    [
        ("[.nan, 0, 0]", "hand.frame.rpy[0]: expected a finite number, found nan"),
        ("[0, 1e400, 0]", "hand.frame.rpy[1]: evaluates to inf, not a finite number"),
        ("[0, 0]", "hand.frame.rpy[2]: required field is missing"),
    ],
)
def test_a_broken_hand_frame_is_refused_with_its_place(
    rpy: str, message: str, tmp_path: Path
) -> None:
    """A frame's angles must be three finite numbers (any three make a rotation: roll, pitch and
    yaw cannot be other than orthonormal); the error names the line and the field."""
    from typer.testing import CliRunner

    from grasp_cli.cli import app

    data, folder = _copy_scenario("gripper.yaml", tmp_path)
    text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
    plain = "frame:\n    position: [0, 0, 0]\n    rpy: [0, 0, 0]"
    text = text.replace(plain, f"frame: {{rpy: {rpy}}}")
    assert f"frame: {{rpy: {rpy}}}" in text
    path = folder / "broken.yaml"
    path.write_text(text, encoding="utf-8")
    result = CliRunner().invoke(app, ["plan", str(path), "-o", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert message in " ".join(result.output.split())
    assert "Traceback" not in result.output and not (tmp_path / "out").exists()


@pytest.mark.parametrize("recentre", [False, True])
def test_patches_lie_on_the_pads_a_robot_puts_there(recentre: bool, tmp_path: Path) -> None:
    """The shipped gripper on a 60 × 50 × 40 mm box mesh (``faces: 6``; with and without
    re-centring): at plan.json's hand pose and joints, posed by the outside kinematics, every
    patch vertex lies on its pad's box (within 1e−6 m) and on the box's surface (trimesh, within
    the 0.2 mm the pad may be pressed in); re-centred grasps carry their shift and still do.
    The pads are rigid here: a pad that gives lies where it is pressed in, past the surface."""
    import trimesh

    data, folder = _copy_scenario("gripper.yaml", tmp_path)
    data["friction"]["default"].pop("compliance")
    box = trimesh.creation.box(extents=[0.06, 0.05, 0.04])
    box.export(folder / "box.stl")
    data["object"] = {"parts": [{"name": "box", "kind": "mesh", "file": "box.stl",
                                 "convex": "hull"}]}  # fmt: skip
    data["placements"][0]["near_uniform"]["count"] = 8
    data["search"]["recentre"] = recentre
    scenario = _write_scenario(data, folder, "box.yaml")
    problem = build_problem(load_scenario(scenario))
    document = plan_document(plan(problem, workers=1))
    hand = OutsideHand(folder / data["hand"]["urdf"]["file"])
    root, tips = data["hand"]["urdf"]["root"], _tip_links(data)
    vertices = shifted = 0
    for g in document["grasps"]:
        shifted += "shift" in g
        hand.set_joints(g["joint_positions"])
        T_O_root = pose_from_plan(g)
        for c in g["contacts"]:
            if "patch" not in c:
                continue
            patch = np.array(c["patch"])
            pads = hand.geometry_in_object(tips[c["body"]], root, T_O_root)
            on_pad = np.min([p.distance(patch) for p in pads], axis=0)
            assert np.all(np.abs(on_pad) <= 1e-6)
            on_box = trimesh.proximity.signed_distance(box, patch)
            assert np.all(np.abs(on_box) <= 2e-4 + 1e-9)
            vertices += len(patch)
    assert vertices >= 16
    assert (shifted > 0) == recentre


def test_the_search_time_probe_recentres_on_its_own_placements(tmp_path: Path) -> None:
    """grasp init's cost probe (planning/budget.py) runs the search and the re-centring on a
    subset of a family: the re-centred grasps found on every third placement of the shipped
    gripper's box plan are those the whole family's re-centring finds there (the same hand pose
    and β, bit for bit), so the probe times the same work the plan does."""
    from dataclasses import replace

    import trimesh

    from grasp_cli.planning.budget import measured_search_time
    from grasp_cli.planning.closing import recentre
    from grasp_cli.search.feasible import search

    data, folder = _copy_scenario("gripper.yaml", tmp_path)
    trimesh.creation.box(extents=[0.06, 0.05, 0.04]).export(folder / "box.stl")
    data["object"] = {"parts": [{"name": "box", "kind": "mesh", "file": "box.stl",
                                 "convex": "hull"}]}  # fmt: skip
    data["placements"][0]["near_uniform"]["count"] = 8
    data["search"]["recentre"] = True
    problem = build_problem(load_scenario(_write_scenario(data, folder, "box.yaml")))

    def recentred(p: Problem) -> list[Any]:
        _, stats = search(p.object, p.hand, p.families, p.joint_samples, truth=p.truth,
                          patch_rules=p.patch_rules, recentre=True)  # fmt: skip
        return recentre(p, stats.misses, stats.collisions)

    family = max(problem.families, key=len)
    rows = np.arange(0, len(family), 3)
    whole = recentred(replace(problem, families=[family]))
    part = recentred(replace(problem, families=[family.take(rows)]))
    expected = [g for g in whole if g.index % 3 == 0]
    assert len(part) == len(expected) > 0
    for a, b in zip(part, expected, strict=True):
        assert rows[a.index] == b.index
        np.testing.assert_array_equal(a.beta, b.beta)
        np.testing.assert_array_equal(a.hand_pose, b.hand_pose)
    assert 0.0 < measured_search_time(problem).seconds < 60.0
