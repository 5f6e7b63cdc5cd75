"""Compliant pads: the patch of a pad pressed in by its compliance, against closed forms (a
strip on a cylinder, a disc on a ball, a face on a face), and planned patches scored as the
LP written out with scipy."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh
from typer.testing import CliRunner

from grasp_cli.cli import app
from grasp_cli.geometry.patch import Faces, PatchTolerance, contact_patch

ROOT = Path(__file__).resolve().parent.parent
UP = np.array([0.0, 0.0, 1.0])


def _faces(mesh: trimesh.Trimesh) -> Faces:
    """A convex mesh's vertices and distinct facet normals."""
    normals = np.unique(np.round(mesh.face_normals, 12), axis=0)
    return Faces(np.asarray(mesh.vertices, dtype=np.float64), normals)


def _pad(centre: np.ndarray, half: tuple[float, float, float]) -> Faces:
    """A box pad (half sizes) at ``centre``, axis-aligned."""
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * half
    return Faces(centre + corners, np.vstack([np.eye(3), -np.eye(3)]))


def _area(vertices: np.ndarray) -> float:
    x, y = vertices[:, 0], vertices[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def _plane_area(vertices: np.ndarray) -> float:
    """The area of a flat polygon in space (its vertices in order). (k, 3)"""
    return 0.5 * float(np.linalg.norm(np.cross(vertices, np.roll(vertices, -1, axis=0)).sum(0)))


def _cylinder(radius: float, length: float, sections: int) -> Faces:
    """A cylinder along y whose top line is z = 0 (a flat-sided prism of ``sections`` sides,
    one of them facing up)."""
    mesh = trimesh.creation.cylinder(radius=radius, height=length, sections=sections)
    turn = trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0])
    mesh.apply_transform(turn)
    top = float(mesh.vertices[:, 2].max())
    mesh.apply_translation([0.0, 0.0, -top])
    return _faces(mesh)


def _sink_on_a_cylinder(radius: float, length: float, area: float, compliance: float) -> float:
    """A bed of springs on a cylinder's side: (4/3) L √(2R) s^(3/2) = δ A (the strip within
    the face, its gap the parabola x² / 2R)."""
    return float((compliance * area / (4.0 / 3.0 * length * np.sqrt(2 * radius))) ** (2 / 3))


def _sink_on_a_ball(radius: float, area: float, compliance: float) -> float:
    """A bed of springs on a ball: π R s² = δ A (the disc within the face)."""
    return float(np.sqrt(compliance * area / (np.pi * radius)))


@pytest.mark.parametrize("compliance", [0.1, 0.3, 0.5])
def test_a_flat_pad_pressed_into_a_cylinder_touches_along_a_strip(compliance: float) -> None:
    """A 20 × 20 pad that gives by δ on a face, pressed by its limit on a cylinder of radius 40
    along y: it sinks by s, (4/3) L √(2R) s^(3/2) = δ A, and touches along a strip of half-width
    √(2Rs − s²) across its whole length (a 1,024-sided prism; within 1 %)."""
    from grasp_cli.geometry.patch import pad_sink

    radius = 40.0
    cylinder = _cylinder(radius, 60.0, 1024)
    pad = _pad(np.array([0.0, 0.0, 2.0]), (10.0, 10.0, 2.0))
    sink = _sink_on_a_cylinder(radius, 20.0, 400.0, compliance)
    assert pad_sink(pad, cylinder, -UP, compliance) == pytest.approx(sink, rel=1e-2)
    patch = contact_patch(pad, cylinder, np.zeros(3), UP, PatchTolerance(0.01, None, compliance))
    assert patch is not None
    half = np.sqrt(2 * radius * sink - sink**2)
    assert np.max(np.abs(patch[:, 0])) == pytest.approx(half, rel=1e-2)
    assert np.max(np.abs(patch[:, 1])) == pytest.approx(10.0, rel=1e-9)
    assert _area(patch[:, :2]) == pytest.approx(2 * half * 20.0, rel=2e-2)
    assert np.allclose(patch[:, 2], 0.0, atol=1e-12)  # on the contact plane


@pytest.mark.parametrize("compliance", [0.1, 0.3])
def test_a_flat_pad_pressed_into_a_ball_touches_on_a_disc(compliance: float) -> None:
    """The pad on a ball of radius 30: it sinks by s, π R s² = δ A, and touches on a disc of
    radius √(2Rs − s²), kept as an octagon inside it (its vertices on the circle within 2 %,
    its area at least the inscribed regular octagon's less 5 %: the cut keeps 8 of its many
    vertices greedily)."""
    from grasp_cli.geometry.patch import pad_sink

    radius = 30.0
    mesh = trimesh.creation.icosphere(subdivisions=5, radius=radius)
    mesh.apply_translation([0.0, 0.0, -radius])
    ball = _faces(mesh)
    pad = _pad(np.array([0.0, 0.0, 2.0]), (10.0, 10.0, 2.0))
    sink = _sink_on_a_ball(radius, 400.0, compliance)
    assert pad_sink(pad, ball, -UP, compliance) == pytest.approx(sink, rel=2e-2)
    patch = contact_patch(pad, ball, np.zeros(3), UP, PatchTolerance(0.01, None, compliance))
    assert patch is not None and len(patch) == 8
    disc = np.sqrt(2 * radius * sink - sink**2)
    reach = np.linalg.norm(patch[:, :2], axis=1)
    assert np.all(reach <= disc * 1.02) and np.all(reach >= disc * 0.97)
    octagon = 2 * np.sqrt(2) * disc**2
    assert octagon * 0.95 <= _area(patch[:, :2]) <= np.pi * disc**2 * 1.02


def test_a_pad_sinks_by_its_compliance_on_a_face_from_wherever_it_stands() -> None:
    """On a flat face the springs all press alike: the pad sinks by δ past where its face
    meets the part, from touching, 1 short of it (a rounding) or 0.2 into it."""
    from grasp_cli.geometry.patch import pad_sink

    block = _pad(np.array([0.0, 0.0, -10.0]), (50.0, 50.0, 10.0))
    for gap in (0.0, 1.0, -0.2):
        pad = _pad(np.array([0.0, 0.0, 2.0 + gap]), (10.0, 10.0, 2.0))
        assert pad_sink(pad, block, -UP, 0.4) == pytest.approx(gap + 0.4, abs=1e-12)


def test_a_compliant_pad_on_a_flat_face_touches_as_a_rigid_one() -> None:
    """Pressed into a flat face, the overlap is the pads' face over the face: the rigid pad's
    patch (its square; its 15 × 20 rectangle over the edge), whatever the depth; a rounded pad
    (its core 1 away) too."""
    block = _pad(np.array([0.0, 0.0, -10.0]), (50.0, 50.0, 10.0))
    for depth in (0.1, 2.0):
        rule = PatchTolerance(0.2, None, depth)
        for lift in (2.0, 3.0):  # the core's face on the block, or 1 above it (a rounding)
            square = contact_patch(_pad(np.array([0, 0, lift]), (10, 10, 2)), block,
                                   np.zeros(3), UP, rule)  # fmt: skip
            assert square is not None and len(square) == 4
            assert np.allclose(np.sort(np.abs(square[:, :2]), axis=0), 10.0, atol=1e-9)
        edge = contact_patch(_pad(np.array([45, 0, 2.0]), (10, 10, 2)), block,
                             np.array([45.0, 0, 0]), UP, rule)  # fmt: skip
        assert edge is not None and _area(edge[:, :2]) == pytest.approx(300.0, rel=1e-9)
        hard = rule._replace(compliance=0.0)
        rigid = contact_patch(_pad(np.array([45, 0, 2.0]), (10, 10, 2)), block,
                              np.array([45.0, 0, 0]), UP, hard)  # fmt: skip
        assert rigid is not None and _area(rigid[:, :2]) == pytest.approx(300.0, rel=1e-9)


def test_a_pad_that_does_not_reach_the_part_makes_no_patch() -> None:
    """A pad beside the part, with no overlap once pressed in: no patch (a point contact)."""
    cylinder = _cylinder(40.0, 60.0, 256)
    beside = _pad(np.array([200.0, 0.0, 2.0]), (10.0, 10.0, 2.0))
    assert contact_patch(beside, cylinder, np.zeros(3), UP, PatchTolerance(0.01, None, 0.5)) is None


def _cylinder_pads(tmp_path: Path, compliance: float | None) -> Path:
    """tests/gripper_pads.yaml on a 256-sided prism of radius 15 standing on z (its top at
    z = 0, 20 tall), with the pads' compliance set in the default friction entry."""
    from test_patches import _pads_scenario

    angles = 2 * np.pi * (np.arange(256) + 0.5) / 256
    ring = np.c_[15 * np.cos(angles), 15 * np.sin(angles)]
    vertices = [[round(float(x), 9), round(float(y), 9), z] for x, y in ring for z in (0.0, -20.0)]
    placements = (
        "placements:\n  - kind: plane_polar\n    part: block\n    origin: [0, 0, 0]\n"
        "    outward_normal: [0, 0, 1]\n    x_axis: [1, 0, 0]\n"
        "    radius: {name: rho, from: 0, to: 2, step: 2}\n"
        "    angle: {name: psi, from: 0, to: pi, step: pi/2, endpoint: false}\n"
        "    rotation: {name: theta, from: 0, to: pi, step: pi, endpoint: false}\n\n"
    )
    path = _pads_scenario(tmp_path, placements, "")
    text = path.read_text().replace(
        "{name: block, kind: box, size: [40, 30, 20], pose: {position: [0, 0, -10]}}",
        f"{{name: block, kind: polytope, vertices: {vertices}}}",
    )
    if compliance is not None:
        text = text.replace("edges: 8}", f"edges: 8, compliance: {compliance}}}")
    text += "  - name: twist\n    kind: box\n    lower: [0, 0, 0, 0, -20, 0]\n"
    text += "    upper: [0, 0, 0, 0, 20, 0]\n"
    path.write_text(text)
    return path


def _pressed_sigma(grasp: object, friction: object, wrench: np.ndarray) -> float:
    """σ_min of a grasp whose two pads give, written out from scratch: each pad a normal force
    at each patch vertex and its shear the hull of an even pressure's friction against its
    pyramid's 8 directions at twist elevations 0 and ±45° and the two turns, integrated on a
    300 × 300 grid over the patch (shapely); the shear within the normal force; scipy's linprog."""
    import shapely
    from scipy.optimize import linprog

    from grasp_cli.geometry.transforms import tangent_frames

    mu, limit = float(friction.mu[0]), float(friction.force_limit[0])  # type: ignore[attr-defined]
    columns, rows = [], []
    for i, patch in enumerate(grasp.patches):  # type: ignore[attr-defined]
        n = grasp.normals[i]  # type: ignore[attr-defined]
        o, t = (v[0] for v in tangent_frames(n[None], grasp.tangents[i][None]))  # type: ignore[attr-defined]
        flat = np.c_[patch @ o, patch @ t]
        low, high = flat.min(axis=0), flat.max(axis=0)
        axes = [low[k] + (np.arange(300) + 0.5) * (high[k] - low[k]) / 300 for k in range(2)]
        grid = np.stack(np.meshgrid(*axes), axis=-1).reshape(-1, 2)
        grid = grid[shapely.contains_xy(shapely.MultiPoint(flat).convex_hull, *grid.T)]
        x = grid - grid.mean(axis=0)
        centre = patch.mean(axis=0) + (grid.mean(axis=0) - flat.mean(axis=0)) @ np.stack([o, t])
        arm = np.linalg.norm(x, axis=1).mean()
        turn = np.c_[-x[:, 1], x[:, 0]]
        motions = [
            (np.cos(lv) * np.cos(2 * np.pi * h / 8), np.cos(lv) * np.sin(2 * np.pi * h / 8),
             np.sin(lv) / arm)
            for lv in (0.0, np.pi / 4, -np.pi / 4) for h in range(1, 9)
        ] + [(0.0, 0.0, 1 / arm), (0.0, 0.0, -1 / arm)]  # fmt: skip
        for v in patch:
            f = limit * n
            columns.append(np.r_[f, np.cross(v, f)])
            rows.append((i, 1.0, -1.0))
        for m in motions:
            velocity = np.asarray(m[:2]) + m[2] * turn
            unit = velocity / np.maximum(np.linalg.norm(velocity, axis=1), 1e-300)[:, None]
            shear = limit * mu * unit.mean(axis=0)
            twist = limit * mu * (x[:, 0] * unit[:, 1] - x[:, 1] * unit[:, 0]).mean()
            f = shear[0] * o + shear[1] * t
            columns.append(np.r_[f, np.cross(centre, f) + twist * n])
            rows.append((i, 0.0, 1.0))
    count, pads = len(columns), len(grasp.patches)  # type: ignore[attr-defined]
    a_ub = np.zeros((2 * pads, count + 1))
    for j, (i, load, shear) in enumerate(rows):
        a_ub[i, j], a_ub[pads + i, j] = load, shear
    a_ub[:pads, count] = -1.0
    a_eq = np.c_[np.array(columns).T, np.zeros(6)]
    cost = np.r_[np.zeros(count), 1.0]
    found = linprog(cost, A_ub=a_ub, b_ub=np.zeros(2 * pads), A_eq=a_eq, b_eq=-np.asarray(wrench),
                    method="highs")  # fmt: skip
    return float(found.fun) if found.status == 0 else -1.0


def test_planned_compliant_pads_on_a_cylinder_touch_by_strips_scored_as_the_lp_written_out(
    tmp_path: Path,
) -> None:
    """Rigid pads on a 256-sided prism of radius 15 touch by its vertices within the gap (a
    strip under 2 mm wide); pads that give by 0.2 mm touch by a strip of half-width
    √(2Rs − s²) over their 8 mm (s their sink: (4/3) L √(2R) s^(3/2) = δ A; where the palm
    is off the middle, the pad covers less of it); σ under a twist about the jaws' axis (y: θ = 0
    only) is the one scipy's HiGHS finds for the same pads written out from scratch (an even
    pressure's shear integrated on a dense grid), at most 0.5 % above it (the planner's rule
    never gives more than the patch), above the vertex model's on the same patches (which
    twists by the corners), and above the rigid pads' (whose vertex model twists by its
    narrower strip's ends)."""
    from test_patches import worst_sigma

    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem

    rigid = plan(build_problem(load_scenario(_cylinder_pads(tmp_path, None))), workers=1)
    for g in rigid.grasps:
        for patch, normal in zip(g.patches, g.normals, strict=True):
            across = np.cross(normal, [0.0, 0.0, 1.0])
            assert patch is None or np.ptp(patch @ across) < 2.0
    path = _cylinder_pads(tmp_path, 0.2)
    soft = plan(build_problem(load_scenario(path)), workers=1)
    assert len(soft.grasps) == len(rigid.grasps)
    sink = _sink_on_a_cylinder(15.0, 8.0, 64.0, 0.2)  # past the pad core's rounding
    half = np.sqrt(2 * 15 * sink - sink**2)
    friction = soft.problem.friction
    qualities = []
    for index, g in enumerate(soft.grasps):
        assert len(g.patches) == 2
        for patch, normal in zip(g.patches, g.normals, strict=True):
            assert patch is not None and len(patch) == 4
            across = np.cross(normal, [0.0, 0.0, 1.0])
            width = np.ptp(patch @ across)  # the pad over the strip's side off the middle
            assert width == pytest.approx(2 * half, rel=1e-2) or width < 2 * half
            if g.placement["rho"] == 0:
                assert width == pytest.approx(2 * half, rel=1e-2)
            assert np.ptp(patch[:, 2]) == pytest.approx(8.0, rel=1e-6)  # the pad's height
        q = soft.selections["twist"].qualities[index].quality
        worst = max(_pressed_sigma(g, friction, w) for w in soft.problem.tasks[-1].wrenches)
        assert worst <= q <= worst * 1.005
        assert q > worst_sigma(g, friction, soft.problem.tasks[-1].wrenches)  # r_max's twist
        qualities.append(q)
    # the rigid pads' vertex model twists by its strip's ends, 4 mm out; an even pressure over
    # the wider strip by its mean distance, under 2 mm: the pads that give need more σ
    assert min(qualities) > max(q.quality for q in rigid.selections["twist"].qualities.values())


def test_a_planned_pad_sinks_into_a_cylinder_as_the_bed_of_springs_says(tmp_path: Path) -> None:
    """pressed_sink places each planned pad by the finger's own kinematics at its grasp: on the
    256-sided prism of radius 15, a pad centred on it (ρ = 0) sinks by the closed form
    (4/3) L √(2R) s^(3/2) = δ A, at every share of its limit (δ × the share), from where its
    rounded face first touches; and on the box's flat face by the compliance's share exactly."""
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.search.patches import pressed_sink

    result = plan(build_problem(load_scenario(_cylinder_pads(tmp_path, 0.2))), workers=1)
    hand, obj = result.problem.hand, result.problem.object
    centred = [g for g in result.grasps if g.placement["rho"] == 0]
    assert centred
    for g in centred:
        pose = hand.hand_in_object(g.hand_pose)
        for k, finger in enumerate(hand.fingers):
            for share in (1.0, 0.3):
                sink = pressed_sink(obj, finger, pose[:3, :3], pose[:3, 3], float(g.beta[k]),
                                    g.points[k], -g.normals[k], 0.2 * share)  # fmt: skip
                closed = _sink_on_a_cylinder(15.0, 8.0, 64.0, 0.2 * share)
                assert sink == pytest.approx(closed, rel=1e-2)
                assert sink > 0.2 * share
    path = tmp_path / "box_pads.yaml"  # the hand's own scenario: pads on a box's sides
    text = (ROOT / "tests" / "gripper_pads.yaml").read_text()
    path.write_text(text.replace("edges: 8}", "edges: 8, compliance: 0.2}"))
    box = plan(build_problem(load_scenario(path)), workers=1)
    assert box.grasps
    for g in box.grasps:
        pose = box.problem.hand.hand_in_object(g.hand_pose)
        for k, finger in enumerate(box.problem.hand.fingers):
            sink = pressed_sink(box.problem.object, finger, pose[:3, :3], pose[:3, 3],
                                float(g.beta[k]), g.points[k], -g.normals[k], 0.07)  # fmt: skip
            assert sink == pytest.approx(0.07, rel=1e-9)


@pytest.mark.slow
def test_the_tasks_protocol_presses_a_pad_that_gives_with_its_cap(tmp_path: Path) -> None:
    """Under the tasks protocol a pad that gives is pressed by force: after the settle each jaw
    on the prism's side (radius 15, where the pad sinks 0.36 mm rather than its 0.2 mm
    compliance) presses with its servo's cap times ``preload``, to 0.1 % (a servo aimed a
    position past the contact stalls wherever the simulated pad carries what it aims for)."""
    from dataclasses import replace

    import mujoco

    from grasp_cli.model.grasps_file import load_grasps
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.quality.contacts import contact_sets
    from grasp_cli.sim.scene import build_scene
    from grasp_cli.sim.settings import sim_settings
    from grasp_cli.sim.verify import grasp_cases

    path = _cylinder_pads(tmp_path, 0.2)
    out = tmp_path / "out"
    assert CliRunner().invoke(app, ["plan", str(path), "-o", str(out), "-q"]).exit_code == 0
    scn = load_scenario(path)
    problem = build_problem(scn)
    full, _ = sim_settings(scn)
    records = [g for g in load_grasps(out / "plan.json").grasps if g.placement["rho"] == 0]
    assert records
    caps: dict[float, list[float]] = {}
    for preload in (1.0, 0.5):
        settings = replace(full, preload=preload)
        for case in grasp_cases(problem, records, contact_sets(records, scn), "plan.json"):
            scene = build_scene(problem, case.contacts, case.pose, case.beta, settings)
            model, data = scene.model, mujoco.MjData(scene.model)
            data.qpos[:] = scene.qpos0
            for drive in scene.drives:
                data.ctrl[drive.actuator] = drive.target
            for _ in range(round(settings.settle / settings.timestep)):
                mujoco.mj_step(model, data)
            for drive in scene.drives:
                cap = float(model.actuator_forcerange[drive.actuator][1])
                caps.setdefault(preload, []).append(cap)
                assert abs(float(data.actuator_force[drive.actuator])) == pytest.approx(
                    cap, rel=1e-3
                )
    assert np.allclose(np.array(caps[0.5]), 0.5 * np.array(caps[1.0]), rtol=1e-12)


def test_the_pulls_squeeze_sinks_a_pad_on_a_bulge_by_the_bed_of_springs(tmp_path: Path) -> None:
    """The pulls protocol's squeeze targets of a pad that gives by 0.2 mm on the prism's side
    (radius 15) go further in than a rigid pad's by the cylinder's closed-form sink at the grip
    force's share of the limit (in metres: MuJoCo's slide joints), not by 0.2 mm × the share."""
    from grasp_cli.model.grasps_file import load_grasps
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.quality.contacts import contact_sets
    from grasp_cli.quality.grip import grip_forces
    from grasp_cli.sim.scene import build_scene
    from grasp_cli.sim.settings import sim_settings
    from grasp_cli.sim.verify import grasp_cases

    targets = {}
    for give in (None, 0.2):
        path = _cylinder_pads(tmp_path, give)
        path.write_text(path.read_text().replace("object:\n", "object:\n  density: 500\n", 1))
        out = tmp_path / f"out{give}"
        assert CliRunner().invoke(app, ["plan", str(path), "-o", str(out), "-q"]).exit_code == 0
        scn = load_scenario(path)
        problem = build_problem(scn)
        settings, _ = sim_settings(scn)
        assert settings.pulls is not None
        records = [g for g in load_grasps(out / "plan.json").grasps if g.placement["rho"] == 0]
        cases = grasp_cases(problem, records, contact_sets(records, scn), "plan.json")
        for case in cases:
            scene = build_scene(problem, case.contacts, case.pose, case.beta, settings,
                                settings.pulls)  # fmt: skip
            forces, _ = grip_forces(case.contacts, settings.pulls.mu, settings.pulls.grip)
            shares = np.einsum("ij,ij->i", forces, case.contacts.normals) / 20.0  # the limit
            targets.setdefault(case.record.id, []).append(
                ([d.target for d in scene.drives], shares)
            )
    assert targets
    for (rigid, _), (soft, shares) in targets.values():
        for r, s, share in zip(rigid, soft, shares, strict=True):
            sink = _sink_on_a_cylinder(15.0, 8.0, 64.0, 0.2 * share) * 1e-3
            assert abs(s - r) == pytest.approx(sink, rel=2e-2)
            assert abs(s - r) > 1.5 * 0.2e-3 * share


def test_the_squeeze_posture_sinks_a_pad_on_a_bulge_by_the_bed_of_springs(tmp_path: Path) -> None:
    """plan.json's squeeze on the prism's side (on a table) drives each jaw further in than a
    rigid pad's by the sink at its grip force's share of the limit: the closed form of the
    strip, (4/3) L √(2R) s^(3/2) = δ × share × A."""
    import json

    plans = {}
    for give in (None, 0.2):
        path = _cylinder_pads(tmp_path, give)
        path.write_text(path.read_text() + "scene: {table: {rests: true}}\n")
        out = tmp_path / f"out{give}"
        assert CliRunner().invoke(app, ["plan", str(path), "-o", str(out), "-q"]).exit_code == 0
        grasps = json.loads((out / "plan.json").read_text())["grasps"]
        plans[give] = {g["id"]: g for g in grasps if g["placement"]["rho"] == 0}
    assert plans[0.2] and set(plans[0.2]) == set(plans[None])
    for gid, soft in plans[0.2].items():
        rigid, grip = plans[None][gid]["squeeze"], soft["squeeze"]["grip"]
        sink = _sink_on_a_cylinder(15.0, 8.0, 64.0, 0.2 * grip)
        for joint in ("left_slide", "right_slide"):
            moved = soft["squeeze"]["joint_positions"][joint] - rigid["joint_positions"][joint]
            assert moved == pytest.approx(sink, rel=1e-2)


def _pressed_pad(mass: float, depth: float, limit: float, press: float, timestep: float,
                 mesh: bool, radius: float | None = None) -> float:  # fmt: skip
    """How far (m) a compliant 20 × 20 × 4 mm box pad of ``mass`` on a slide joint sinks into a
    fixed face (a box, or the same box as a convex mesh; with ``radius``, a cylinder's side)
    when pressed by ``press`` N (raised over 0.2 s, then held 0.4 s): MuJoCo's own answer."""
    import itertools

    import mujoco

    from grasp_cli.sim.compliance import Pad, soften, tiles
    from grasp_cli.sim.geoms import GeomShape

    spec = mujoco.MjSpec()
    spec.option.timestep = timestep
    spec.option.gravity = [0.0, 0.0, 0.0]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.solver = mujoco.mjtSolver.mjSOL_NEWTON
    spec.option.tolerance = 1e-10
    floor = spec.worldbody.add_body(name="object", pos=[0.0, 0.0, -0.01])
    if radius is not None:
        side = trimesh.creation.cylinder(radius=radius, height=0.1, sections=512)
        side.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
        side.apply_translation([0.0, 0.0, 0.01 - float(side.vertices[:, 2].max())])
        spec.add_mesh(name="face", uservert=np.asarray(side.vertices).ravel().tolist())
        floor.add_geom(name="face", type=mujoco.mjtGeom.mjGEOM_MESH, meshname="face")
    elif mesh:
        corners = np.array(list(itertools.product([-0.1, 0.1], [-0.1, 0.1], [-0.01, 0.01])))
        spec.add_mesh(name="face", uservert=corners.ravel().tolist())
        floor.add_geom(name="face", type=mujoco.mjtGeom.mjGEOM_MESH, meshname="face")
    else:
        floor.add_geom(name="face", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.1, 0.01])
    body = spec.worldbody.add_body(name="pad", pos=[0.0, 0.0, 0.002])
    body.add_joint(name="press", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0.0, 0.0, 1.0])
    pad = GeomShape("pad", "box", np.zeros(3), np.array([1.0, 0, 0, 0]),
                    np.array([0.01, 0.01, 0.002]), None, 1.6e-6, 0.004)  # fmt: skip
    pieces = tiles(pad)
    for piece in pieces:
        body.add_geom(name=piece.name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=piece.position,
                      size=piece.size, mass=mass / len(pieces), priority=1)  # fmt: skip
    model = spec.compile()
    soften(model, [Pad(tuple(p.name for p in pieces), depth, limit)], model.body("object").id)
    data = mujoco.MjData(model)
    ramp = round(0.2 / timestep)
    for k in range(3 * ramp):
        data.qfrc_applied[0] = -press * min(1.0, (k + 1) / ramp)
        mujoco.mj_step(model, data)
    return -float(data.qpos[0])


@pytest.mark.parametrize("timestep", [0.001, 0.004])
@pytest.mark.parametrize("mass", [0.02, 0.2, 2.0])
@pytest.mark.parametrize("mesh", [False, True])
def test_a_simulated_pad_pressed_with_its_limit_sinks_by_its_compliance(
    timestep: float, mass: float, mesh: bool
) -> None:
    """The calibration: a pad that gives 0.5 mm under 40 N, pressed flat on a face (a box, or a
    convex mesh: both touch each tile at its four corners) by 40 N sinks 0.5 mm, by 10 N a
    quarter of that (a spring), whatever its mass and the time step (MuJoCo's default contact
    sinks by 0.09 mm on a 0.2 kg pad and 0.009 mm on a 2 kg one: its softness is relative to
    the mass)."""
    full = _pressed_pad(mass, 5e-4, 40.0, 40.0, timestep, mesh)
    quarter = _pressed_pad(mass, 5e-4, 40.0, 10.0, timestep, mesh)
    assert full == pytest.approx(5e-4, rel=1e-3)
    assert quarter == pytest.approx(1.25e-4, rel=1e-3)


def test_a_simulated_pad_sinks_deeper_into_a_curved_face() -> None:
    """On a cylinder's side (radius 40 mm) fewer tiles touch, and the pad sinks deeper than on a
    face (a bed of springs): between 0.5 mm and the depth at which its whole face would touch."""
    curved = _pressed_pad(0.2, 5e-4, 40.0, 40.0, 0.002, True, radius=0.04)
    assert 5e-4 < curved < 0.04 - np.sqrt(0.04**2 - 0.01**2)


def _gripper_on_a_box(tmp_path: Path, compliance: float) -> Path:
    """The shipped gripper (URDF box pads) on a 40 × 60 × 80 mm box, faces placements only, its
    pads giving by ``compliance`` (m)."""
    import yaml

    scenario = yaml.safe_load((ROOT / "scenarios" / "gripper.yaml").read_text())
    scenario["object"] = {"parts": [{"name": "box", "kind": "box", "size": [0.04, 0.06, 0.08]}]}
    scenario["hand"]["urdf"]["file"] = str(ROOT / "scenarios" / "hands" / "parallel_gripper.urdf")
    scenario["friction"]["default"]["compliance"] = compliance
    scenario["placements"][0]["near_uniform"] = {"count": 2}
    scenario["placements"][0]["standoff"] = {
        "name": "depth",
        "from": 0.02,
        "to": 0.02,
        "step": 0.01,
    }
    path = tmp_path / "gripper_box.yaml"
    path.write_text(yaml.safe_dump(scenario, sort_keys=False))
    return path


@pytest.mark.slow
def test_the_verify_model_presses_a_compliant_pad_as_calibrated(tmp_path: Path) -> None:
    """In grasp verify's own model of a gripper grasp on a box, each pad is 5 × 5 tiles, and
    after the pulls protocol's squeeze each pad sinks into the box's face by its compliance
    times its normal force over its limit (a spring: 1 % here), and the grasp holds."""
    import mujoco

    from grasp_cli.model.grasps_file import load_grasps
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.quality.contacts import contact_sets
    from grasp_cli.sim.pulls import run_pulls, squeeze
    from grasp_cli.sim.scene import build_scene
    from grasp_cli.sim.settings import sim_settings
    from grasp_cli.sim.verify import grasp_cases

    path = _gripper_on_a_box(tmp_path, 0.001)
    out = tmp_path / "out"
    assert CliRunner().invoke(app, ["plan", str(path), "-o", str(out), "-q"]).exit_code == 0
    scn = load_scenario(path)
    problem = build_problem(scn)
    records = load_grasps(out / "plan.json").grasps[:3]
    settings, _ = sim_settings(scn)
    assert settings.pulls is not None and settings.pads == {"left": 0.001, "right": 0.001}
    for case in grasp_cases(problem, records, contact_sets(records, scn), "plan.json"):
        scene = build_scene(problem, case.contacts, case.pose, case.beta, settings, settings.pulls)
        model = scene.model
        tiles = [g for g in range(model.ngeom) if model.geom(g).name.startswith("left.tip.")]
        assert len(tiles) == 25 and all(model.geom_solref[g][0] < 0 for g in tiles)
        data = squeeze(scene, settings.pulls)
        for side in ("left", "right"):
            force, depths = 0.0, []
            wrench = np.zeros(6)
            for i in range(data.ncon):
                names = {
                    model.geom(data.contact[i].geom1).name,
                    model.geom(data.contact[i].geom2).name,
                }
                if any(n.startswith(f"{side}.tip.") for n in names):
                    mujoco.mj_contactForce(model, data, i, wrench)
                    force += wrench[0]
                    depths.append(-data.contact[i].dist)
            assert force > 1.0
            assert np.mean(depths) == pytest.approx(0.001 * force / 40.0, rel=0.1)
        assert run_pulls(scene, settings.pulls).held


def test_the_squeeze_posture_sinks_a_compliant_pad_by_its_share_of_the_limit(
    tmp_path: Path,
) -> None:
    """plan.json's squeeze (on a table) drives each jaw of a pad that gives by 1 mm further in
    than a rigid pad's by 1 mm times its normal force over its limit (the grip's share of it:
    the two jaws press alike) over the share of the 20 × 20 mm pad on the box's face (a bed of
    springs: those on the face carry it all), and deeper where it meets the face along its edge
    only; nothing else moves."""
    import json

    import yaml

    plans = {}
    for give in (0.0, 0.001):
        path = _gripper_on_a_box(tmp_path, give)
        scenario = yaml.safe_load(path.read_text())
        scenario["scene"] = {"table": {"rests": True}}
        path.write_text(yaml.safe_dump(scenario, sort_keys=False))
        out = tmp_path / f"out{give}"
        assert CliRunner().invoke(app, ["plan", str(path), "-o", str(out), "-q"]).exit_code == 0
        plans[give] = {g["id"]: g for g in json.loads((out / "plan.json").read_text())["grasps"]}
    common = set(plans[0.0]) & set(plans[0.001])
    assert len(common) >= 3
    kinds = set()
    for gid in common:
        rigid, soft = plans[0.0][gid]["squeeze"], plans[0.001][gid]["squeeze"]
        assert soft["grip"] == pytest.approx(rigid["grip"], rel=1e-12)
        patches = [np.array(c["patch"]) for c in plans[0.0][gid]["contacts"]]
        for joint, patch in zip(("finger_joint1", "finger_joint2"), patches, strict=True):
            moved = abs(soft["joint_positions"][joint] - rigid["joint_positions"][joint])
            if soft["grip"] == 0:
                assert moved == 0.0
            elif len(patch) > 2:  # the springs on the face carry it: its share of the pad's
                kinds.add("face")
                share = _plane_area(patch) / 0.02**2
                assert moved == pytest.approx(0.001 * soft["grip"] / share, rel=1e-2)
            else:  # the pad meets the face along its edge only: it sinks deeper
                kinds.add("edge")
                assert moved > 1.5 * 0.001 * soft["grip"]
    assert kinds == {"face", "edge"}


def test_a_rubber_pads_compliance_from_its_hardness() -> None:
    """Gent's relation at 30 Shore A (1.14 MPa) and the bonded block: the shipped gripper's
    20 × 4 × 20 mm pad (shape factor 400 / (2 · 4 · 40) = 1.25) gives 40 N · 4 mm /
    (E (1 + 2 · 0.9 · 1.25²) · 400 mm²) = 0.092 mm; a harder rubber gives less, a thicker pad
    more."""
    from grasp_cli.hand.pad import pad_compliance, young_modulus

    modulus = 0.0981e6 * (56 + 7.62336 * 30) / (0.137505 * (254 - 2.54 * 30))
    assert young_modulus(30.0) == pytest.approx(modulus, rel=1e-12)
    assert modulus == pytest.approx(1.1424e6, rel=1e-4)
    expected = 40.0 * 0.004 / (modulus * (1 + 2 * 0.9 * 1.25**2) * 0.02 * 0.02)
    assert pad_compliance(np.array([0.02, 0.004, 0.02]), 40.0) == pytest.approx(expected)
    assert expected == pytest.approx(9.18e-5, rel=1e-3)
    assert pad_compliance(np.array([0.02, 0.004, 0.02]), 40.0, 60.0) < expected
    assert pad_compliance(np.array([0.02, 0.008, 0.02]), 40.0) > expected


def test_grasp_init_writes_a_compliance_for_flat_pads(tmp_path: Path) -> None:
    """The shipped gripper's URDF (box pads): grasp init writes the pads' compliance at its own
    force limit (the URDF's 70 N effort of the jaws), marked GUESS, and the scenario's fingers
    make compliant patches."""
    from grasp_cli.hand.pad import pad_compliance
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.quality.friction import patch_rules

    path = tmp_path / "g.yaml"
    args = ["init", str(path), "--hand", str(ROOT / "scenarios/hands/parallel_gripper.urdf"),
            "--object", str(ROOT / "scenarios/meshes/mug.stl")]  # fmt: skip
    assert CliRunner().invoke(app, args).exit_code == 0
    text = path.read_text()
    assert "GUESS: flat pads of 30 Shore A silicone" in text
    rules = patch_rules(load_scenario(path), 1e-4)
    give = pad_compliance(np.array([0.02, 0.004, 0.02]), 70.0)  # the jaws' effort limit, 70 N
    assert all(r is not None and r.compliance == pytest.approx(give, rel=1e-2) for r in rules)


def test_the_pressed_overlap_against_trimesh_booleans() -> None:
    """The overlap of a pad moved on by its sink and the part, by the half-spaces (Qhull),
    against the same two solids intersected by trimesh's boolean (manifold3d) and moved onto
    the contact plane along the pad's normal: random convex parts and tilted pads, the patch's
    area at most the boolean's and at least 90 % of it (the 8-vertex cut only shrinks it)."""
    import shapely

    from grasp_cli.geometry.patch import pad_sink
    from grasp_cli.geometry.transforms import tangent_frames

    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(12):
        cloud = rng.normal(size=(60, 3)) * [30.0, 30.0, 12.0]
        part_mesh = trimesh.convex.convex_hull(cloud)
        part_mesh.apply_translation([0.0, 0.0, -float(part_mesh.vertices[:, 2].max())])
        part = _faces(part_mesh)
        tilt = trimesh.transformations.rotation_matrix(rng.uniform(0, 0.08), [1, 0, 0])[:3, :3]
        box = trimesh.creation.box(extents=[20.0, 20.0, 4.0])
        box.apply_transform(np.block([[tilt, np.zeros((3, 1))], [np.zeros((1, 3)), 1.0]]))
        box.apply_translation([rng.uniform(-5, 5), rng.uniform(-5, 5), 3.0])
        pad = _faces(box)
        compliance = float(rng.uniform(0.1, 0.6))
        up = UP
        press = pad.normals[int(np.argmax(pad.normals @ -up))]
        sink = pad_sink(pad, part, press, compliance)
        if sink is None:
            continue
        patch = contact_patch(pad, part, np.zeros(3), up, PatchTolerance(0.01, None, compliance))
        pressed = box.copy()
        pressed.apply_translation(sink * press)
        common = trimesh.boolean.intersection([pressed, part_mesh], engine="manifold")
        if patch is None:
            assert common.is_empty or common.volume < 1e-6
            continue
        frame = np.stack(tangent_frames(up[None, :], np.array([[1.0, 0.0, 0.0]])), axis=1)[0]
        along = np.asarray(common.vertices)  # onto the contact plane along the pad's normal
        along = along - ((along @ up) / float(press @ up))[:, None] * press
        full = shapely.MultiPoint(along @ frame.T).convex_hull.area
        planned = shapely.Polygon(patch @ frame.T).area
        assert 0.9 * full <= planned <= full * (1 + 1e-6)
        checked += 1
    assert checked >= 8


def _mean_distance(polygon: np.ndarray) -> float:
    """A convex polygon's mean distance from its centroid, in closed form: fanned from the
    centroid, a triangle with its far side at distance h gives ∫|x| dA = [h s ρ + h³ asinh(s/h)]
    / 6 between the side's ends (s along it from the foot of h, ρ = √(h² + s²)). (k, 3)"""
    nxt = np.roll(polygon, -1, axis=0)
    twice = np.linalg.norm(np.cross(polygon - polygon[0], nxt - polygon[0]), axis=1)
    centroid = (twice[:, None] * (polygon[0] + polygon + nxt)).sum(axis=0) / (3 * twice.sum())
    a, b = polygon - centroid, nxt - centroid
    along = (b - a) / np.linalg.norm(b - a, axis=1)[:, None]
    sa = np.einsum("ij,ij->i", a, along)
    sb = sa + np.linalg.norm(b - a, axis=1)
    h = np.linalg.norm(a - sa[:, None] * along, axis=1)

    def primitive(s: np.ndarray) -> np.ndarray:
        return (h * s * np.hypot(h, s) + h**3 * np.arcsinh(s / h)) / 6.0

    area = 0.5 * float(np.linalg.norm(np.cross(a, b), axis=1).sum())
    return float(np.abs(primitive(sb) - primitive(sa)).sum()) / area


def _even_support(
    polygon: np.ndarray, o: np.ndarray, t: np.ndarray, motions: np.ndarray
) -> np.ndarray:
    """The limit surface of an even pressure (μ f = 1) over a polygon, by its support function:
    h(v, ω) = mean over the polygon of |v + ω n × x| (x from the centroid), on a dense grid
    (400 × 400 cells of its bounding box, shapely's point-in-polygon). motions (s, 3) -> (s,)"""
    import shapely

    flat = np.c_[polygon @ o, polygon @ t]
    outline = shapely.Polygon(flat)
    low, high = flat.min(axis=0), flat.max(axis=0)
    axes = [low[k] + (np.arange(400) + 0.5) * (high[k] - low[k]) / 400 for k in range(2)]
    grid = np.stack(np.meshgrid(*axes), axis=-1).reshape(-1, 2)
    grid = grid[shapely.contains_xy(outline, grid[:, 0], grid[:, 1])]
    x = grid - grid.mean(axis=0)
    turn = np.c_[-x[:, 1], x[:, 0]]
    return np.array(
        [np.linalg.norm(m[:2] + m[2] * turn, axis=1).mean() for m in motions], dtype=np.float64
    )


def _square_pads(compliance: float, half: float = 10.0) -> tuple:
    """Two square pads (half side ``half``) pressing a box from ±x, 40 N, μ 0.8, 8 edges."""
    from grasp_cli.quality.friction import Friction

    square = np.array([[0, -1, -1], [0, 1, -1], [0, 1, 1], [0, -1, 1]], dtype=float) * half
    points = np.array([[20.0, 0, 0], [-20.0, 0, 0]])
    normals = np.array([[-1.0, 0, 0], [1.0, 0, 0]])
    hints = np.array([[0.0, 1, 0], [0.0, 1, 0]])
    patches = [square + points[0], (square + points[1])[::-1]]
    friction = Friction(
        np.full(2, 0.8), np.full(2, 40.0), (8, 8), ("left", "right"), np.zeros(2),
        np.full(2, compliance),
    )  # fmt: skip
    return points, normals, hints, friction, patches


def test_a_pad_that_gives_twists_as_an_even_pressure_does() -> None:
    """Two square pads (20 mm) on a box: rigid, a twist about the jaws' axis needs the σ of
    vertex forces at r_max; a pad that gives needs τ / (2 μ f_U r̄) (r̄ the square's mean
    distance from its centre in closed form, a/3 (√2 + asinh 1)) to 0.5 %, never less; a pull
    along the faces needs the same σ either way; a rigid pad's LP is unchanged bit for bit."""
    from test_patches import _independent_sigma

    from grasp_cli.quality.patches import patch_edge_wrenches
    from grasp_cli.quality.sigma import SigmaProgram

    twist = np.array([0, 0, 0, 100.0, 0, 0])  # N·mm about x
    pull = np.array([0, 0, -5.0, 0, 0, 0])
    r_bar = 10.0 * (np.sqrt(2) + np.arcsinh(1.0)) / 3
    assert _mean_distance(_square_pads(0.1)[4][0]) == pytest.approx(r_bar, rel=1e-12)
    sigmas = {}
    for give in (0.0, 0.1):
        points, normals, hints, friction, patches = _square_pads(give)
        program = SigmaProgram(patch_edge_wrenches(points, normals, hints, friction, patches))
        sigmas[give] = program.sigmas(np.stack([twist, pull]), stop_at_infeasible=False)
        if give == 0.0:
            for w, sigma in zip((twist, pull), sigmas[give], strict=True):
                assert sigma == pytest.approx(
                    _independent_sigma(patches, normals, hints, 0.8, 40.0, 8, w), rel=1e-9
                )
    closed = 100.0 / (2 * 0.8 * 40.0 * r_bar)
    assert closed <= sigmas[0.1][0] <= closed * 1.005
    assert sigmas[0.0][0] < 0.6 * closed  # the vertex model twists by its corners
    assert sigmas[0.1][1] == pytest.approx(sigmas[0.0][1], rel=1e-9)


def test_a_pads_shear_lies_within_the_limit_surface_of_an_even_pressure() -> None:
    """Every shear column of a pad that gives (on a square, a thin triangle and a random
    hexagon) is inside the limit surface of an even pressure over its patch: against that
    surface's support function on a dense grid, along 400 random sliding motions, no column
    reaches past it by more than the grid's error (0.3 %); and each column is on it to 1 %
    along its own motion (the columns are the surface's points, not an inner guess)."""
    from grasp_cli.geometry.transforms import tangent_frames
    from grasp_cli.quality.patches import SHEAR_LEVELS, _pressed_columns, _shear_count

    rng = np.random.default_rng(3)
    normal = np.array([0.0, 0.0, -1.0])
    o, t = (v[0] for v in tangent_frames(normal[None], np.array([[1.0, 0.2, 0.0]])))
    angles = np.sort(rng.uniform(0, 2 * np.pi, 6))
    shapes = [
        np.array([[-5, -5, 0], [5, -5, 0], [5, 5, 0], [-5, 5, 0]], dtype=float),
        np.array([[0, 0, 0], [12, 1, 0], [1, 2, 0]], dtype=float),
        np.c_[4 * np.cos(angles), 3 * np.sin(angles), np.zeros(6)],
    ]
    edges = 8
    for shape in shapes:
        patch = shape + [3.0, -2.0, 7.0]
        columns = _pressed_columns(patch, normal, o, 1.0, 1.0, edges)[:, len(patch) :]
        assert columns.shape[1] == _shear_count(edges) == edges * len(SHEAR_LEVELS) + 2
        nxt = np.roll(patch, -1, axis=0)
        twice = np.linalg.norm(np.cross(patch - patch[0], nxt - patch[0]), axis=1)
        centre = (twice[:, None] * (patch[0] + patch + nxt)).sum(axis=0) / (3 * twice.sum())
        force = columns[:3].T
        twist = (columns[3:].T - np.cross(centre, force)) @ normal  # about the centroid
        points = np.c_[force @ o, force @ t, twist]  # (s, 3): shear and twist
        assert np.allclose(force @ normal, 0.0, atol=1e-12)
        motions = rng.normal(size=(400, 3)) * [1.0, 1.0, 0.3]
        support = _even_support(patch, o, t, motions)
        assert np.max(points @ motions.T / support[None, :]) <= 1.003
        arm = _mean_distance(patch)
        own = np.vstack(
            [np.c_[np.cos(lv) * np.cos(a), np.cos(lv) * np.sin(a), np.full(edges, np.sin(lv) / arm)]
             for lv in SHEAR_LEVELS
             for a in [2 * np.pi * np.arange(1, edges + 1) / edges]]
            + [np.array([[0, 0, 1 / arm], [0, 0, -1 / arm]])]
        )  # fmt: skip
        along = np.einsum("ij,ij->i", points, own) / _even_support(patch, o, t, own)
        assert np.all(along >= 0.99) and np.all(along <= 1.003)
