"""Compliant pads: the patch of a pad pressed in by its compliance, against closed forms (a
strip on a cylinder, a disc on a ball, a face on a face), and planned patches scored as the
LP written out with scipy."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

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


def _cylinder(radius: float, length: float, sections: int) -> Faces:
    """A cylinder along y whose top line is z = 0 (a flat-sided prism of ``sections`` sides,
    one of them facing up)."""
    mesh = trimesh.creation.cylinder(radius=radius, height=length, sections=sections)
    turn = trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0])
    mesh.apply_transform(turn)
    top = float(mesh.vertices[:, 2].max())
    mesh.apply_translation([0.0, 0.0, -top])
    return _faces(mesh)


@pytest.mark.parametrize("depth", [0.2, 0.5, 1.0])
def test_a_flat_pad_pressed_into_a_cylinder_touches_along_a_strip(depth: float) -> None:
    """A 20 × 20 pad on a cylinder of radius 40 along y, pressed in by δ: a strip of half-width
    √(2Rδ − δ²) across the pad's whole length (a 1,024-sided prism: its width within 0.5 %)."""
    radius = 40.0
    cylinder = _cylinder(radius, 60.0, 1024)
    pad = _pad(np.array([0.0, 0.0, 2.0]), (10.0, 10.0, 2.0))
    patch = contact_patch(pad, cylinder, np.zeros(3), UP, PatchTolerance(0.01, None, depth))
    assert patch is not None
    half = np.sqrt(2 * radius * depth - depth**2)
    assert np.max(np.abs(patch[:, 0])) == pytest.approx(half, rel=5e-3)
    assert np.max(np.abs(patch[:, 1])) == pytest.approx(10.0, rel=1e-9)
    assert _area(patch[:, :2]) == pytest.approx(2 * half * 20.0, rel=1e-2)
    assert np.allclose(patch[:, 2], 0.0, atol=1e-12)  # on the contact plane


@pytest.mark.parametrize("depth", [0.3, 1.0])
def test_a_flat_pad_pressed_into_a_ball_touches_on_a_disc(depth: float) -> None:
    """A pad on a ball of radius 30, pressed in by δ: a disc of radius √(2Rδ − δ²), kept as an
    octagon inside it (its vertices on the circle within 2 %, its area at least the inscribed
    regular octagon's less 5 %: the cut keeps 8 of its many vertices greedily)."""
    radius = 30.0
    ball = trimesh.creation.icosphere(subdivisions=5, radius=radius)
    ball.apply_translation([0.0, 0.0, -radius])
    pad = _pad(np.array([0.0, 0.0, 2.0]), (10.0, 10.0, 2.0))
    patch = contact_patch(pad, _faces(ball), np.zeros(3), UP, PatchTolerance(0.01, None, depth))
    assert patch is not None and len(patch) == 8
    disc = np.sqrt(2 * radius * depth - depth**2)
    reach = np.linalg.norm(patch[:, :2], axis=1)
    assert np.all(reach <= disc * 1.001) and np.all(reach >= disc * 0.98)
    octagon = 2 * np.sqrt(2) * disc**2
    assert octagon * 0.95 <= _area(patch[:, :2]) <= np.pi * disc**2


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
    from tests.test_patches import _pads_scenario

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


def test_planned_compliant_pads_on_a_cylinder_touch_by_strips_scored_as_the_lp_written_out(
    tmp_path: Path,
) -> None:
    """Rigid pads on a 256-sided prism of radius 15 touch by its vertices within the gap (a
    strip under 2 mm wide); pads that give by 0.5 mm touch by a strip of half-width
    √(2Rδ − δ²) = 3.84 mm over their 8 mm (where the palm is off the middle, the pad
    covers less of it); σ under a twist about the jaws' axis (y: θ = 0
    only) is the one scipy's HiGHS finds for those vertices, and below the rigid pads'."""
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem
    from tests.test_patches import _independent_sigma

    rigid = plan(build_problem(load_scenario(_cylinder_pads(tmp_path, None))), workers=1)
    for g in rigid.grasps:
        for patch, normal in zip(g.patches, g.normals, strict=True):
            across = np.cross(normal, [0.0, 0.0, 1.0])
            assert patch is None or np.ptp(patch @ across) < 2.0
    path = _cylinder_pads(tmp_path, 0.5)
    soft = plan(build_problem(load_scenario(path)), workers=1)
    assert len(soft.grasps) == len(rigid.grasps)
    half = np.sqrt(2 * 15 * 0.5 - 0.25)
    friction = soft.problem.friction
    for index, g in enumerate(soft.grasps):
        assert len(g.patches) == 2
        for patch, normal in zip(g.patches, g.normals, strict=True):
            assert patch is not None and len(patch) == 4
            across = np.cross(normal, [0.0, 0.0, 1.0])
            width = np.ptp(patch @ across)  # the pad over the strip's side off the middle
            assert width == pytest.approx(2 * half, rel=5e-3) or width < 2 * half
            if g.placement["rho"] == 0:
                assert width == pytest.approx(2 * half, rel=5e-3)
            assert np.ptp(patch[:, 2]) == pytest.approx(8.0, rel=1e-6)  # the pad's height
        q = soft.selections["twist"].qualities[index].quality
        worst = max(
            _independent_sigma(
                [np.asarray(p) for p in g.patches if p is not None],
                g.normals,
                g.tangents,
                float(friction.mu[0]),
                float(friction.force_limit[0]),
                8,
                np.array(w),
            )  # fmt: skip
            for w in soft.problem.tasks[-1].wrenches
        )
        assert q == pytest.approx(worst, rel=1e-7)
        before = rigid.selections["twist"].qualities[index].quality
        assert 0 < q < before
