"""A mesh part's own triangles: nearest points, inside tests and the model's surface error against
independent routes, contacts settled on the triangles, and plans on a public mesh checked from
the outside (trimesh's exact closest points, MuJoCo's kinematics of the hand's URDF)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import trimesh
import yaml
from outside_fk import OutsideHand, pose_from_plan

from grasp_cli.geometry.parts import Polytope
from grasp_cli.geometry.triangles import closest_points_on_triangles
from grasp_cli.geometry.true_surface import TrueSurface, closed_surface, surface_error
from grasp_cli.geometry.union import UnionObject
from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.planner import plan
from grasp_cli.planning.problem import build_problem
from grasp_cli.report import plan_document

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"


def _surface(mesh: trimesh.Trimesh) -> TrueSurface:
    return TrueSurface("m", np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces))


def _brute_nearest(mesh: trimesh.Trimesh, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance and nearest point over every triangle."""
    triangles = np.asarray(mesh.triangles)
    out_d, out_p = np.empty(len(points)), np.empty((len(points), 3))
    for i, p in enumerate(points):
        closest = closest_points_on_triangles(np.tile(p, (len(triangles), 1)), triangles)
        d = np.linalg.norm(closest - p, axis=1)
        out_d[i], out_p[i] = d.min(), closest[np.argmin(d)]
    return out_d, out_p


def test_nearest_points_agree_with_every_triangle() -> None:
    mesh = trimesh.creation.icosphere(3, radius=10.0)
    mesh.vertices *= [1.0, 0.6, 0.8]
    rng = np.random.default_rng(3)
    points = rng.normal(size=(300, 3)) * 8.0
    distance, nearest, triangle = _surface(mesh).nearest(points)
    brute, closest = _brute_nearest(mesh, points)
    np.testing.assert_allclose(distance, brute, atol=1e-12)
    np.testing.assert_allclose(nearest, closest, atol=1e-9)
    # the triangle named holds the point
    own = closest_points_on_triangles(nearest, np.asarray(mesh.triangles)[triangle])
    np.testing.assert_allclose(own, nearest, atol=1e-9)


@pytest.mark.parametrize("kind", ["sphere", "box", "annulus"])
def test_inside_by_pseudonormals_agrees_with_trimeshs_ray_test(kind: str) -> None:
    """Points anywhere, and within 1e-3 of every vertex (where the pseudonormal is the
    angle-weighted vertex normal) and of every edge's middle."""
    mesh = {
        "sphere": lambda: trimesh.creation.icosphere(2),
        "box": lambda: trimesh.creation.box((1.0, 2.0, 3.0)),
        "annulus": lambda: trimesh.creation.annulus(0.5, 1.0, 1.0),
    }[kind]()
    rng = np.random.default_rng(4)
    edges = mesh.vertices[mesh.edges_unique].mean(axis=1)
    points = np.vstack(
        [
            rng.uniform(-1.7, 1.7, size=(3000, 3)),
            mesh.vertices + 1e-3 * rng.normal(size=mesh.vertices.shape),
            edges + 1e-3 * rng.normal(size=edges.shape),
        ]
    )
    surface = _surface(mesh)
    assert surface.closed
    np.testing.assert_array_equal(surface.contains(points), mesh.contains(points))


def test_an_open_mesh_is_not_closed_and_its_inside_is_its_hulls() -> None:
    mesh = trimesh.creation.icosphere(2)
    open_faces = np.asarray(mesh.faces)[mesh.face_normals[:, 2] < 0.9]  # a hole at the top
    assert not closed_surface(open_faces)
    assert not closed_surface(np.asarray(mesh.faces)[:, ::-1][: len(mesh.faces) // 2])
    assert closed_surface(np.asarray(mesh.faces))
    flipped = np.asarray(mesh.faces).copy()
    flipped[0] = flipped[0, ::-1]  # one face wound the wrong way
    assert not closed_surface(flipped)
    surface = TrueSurface("shell", np.asarray(mesh.vertices), open_faces)
    points = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.95], [0.0, 0.0, 1.5]])
    np.testing.assert_array_equal(surface.contains(points), [True, True, False])


def test_surface_error_of_known_models() -> None:
    """A cube's own hull: no error either way. A ring's hull bridges the hole: nothing of the
    ring is outside it, and its surface stands off the ring by up to the hole's radius (at the
    middle of the caps over the hole), as the dense route says."""
    cube = trimesh.creation.box((2.0, 2.0, 2.0))
    hull = [Polytope(vertices=np.asarray(cube.vertices))]
    error = surface_error(_surface(cube), UnionObject(tuple(hull)), hull)
    assert error.outside <= 1e-12 and error.inside <= 1e-12
    ring = trimesh.creation.annulus(r_min=6.0, r_max=10.0, height=4.0, sections=64)
    hull = [Polytope(vertices=np.asarray(ring.vertices))]
    error = surface_error(_surface(ring), UnionObject(tuple(hull)), hull)
    assert error.outside <= 1e-9
    # the caps' middle is 6 (the inner radius, less its polygon's sagitta) from the ring
    assert 5.8 < error.inside <= 6.0 + 1e-9


def _public_mesh(name: str, folder: Path) -> Path:
    """A mesh from pybullet's data (zlib licence), copied so its cache is written beside it."""
    import pybullet_data

    source = Path(pybullet_data.getDataPath()) / name
    target = folder / Path(name).name
    shutil.copy(source, target)
    return target


def _duck_scenario(folder: Path, hand: str) -> tuple[Path, dict[str, Any]]:
    """The shipped hand of ``hand`` (two_link: mm, gripper: m) on pybullet's duck, decomposed
    with small CoACD settings, scaled to 50 mm."""
    mesh = _public_mesh("duck.obj", folder)
    extent = float(np.max(trimesh.load(mesh, force="mesh").extents))
    template = "mug_two_link.yaml" if hand == "two_link" else "gripper.yaml"
    data = yaml.safe_load((SCENARIOS / template).read_text(encoding="utf-8"))
    size = 50.0 if hand == "two_link" else 0.05
    data["object"] = {"parts": [{
        "name": "duck", "kind": "mesh", "file": mesh.name, "scale": size / extent,
        "convex": "decompose",
        "decomposition": {"threshold": 0.08, "max_hulls": 16, "max_vertices": 32,
                          "resolution": 30, "iterations": 20, "seed": 0},
    }]}  # fmt: skip
    urdf = Path(data["hand"]["urdf"]["file"]).name
    data["hand"]["urdf"]["file"] = str(SCENARIOS / "hands" / urdf)
    for p in data["placements"]:
        p["near_uniform"]["count"] = 30
    path = folder / f"{hand}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path, data


@pytest.fixture(scope="module")
def duck_plans(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    folder = tmp_path_factory.mktemp("duck")
    out = {}
    for hand in ("two_link", "gripper"):
        path, data = _duck_scenario(folder, hand)
        problem = build_problem(load_scenario(path))
        out[hand] = (problem, plan_document(plan(problem, workers=1)), data, folder)
    return out


@pytest.mark.parametrize("hand", ["two_link", "gripper"])
@pytest.mark.slow
def test_plans_on_a_public_mesh_touch_the_mesh_itself(
    duck_plans: dict[str, Any], hand: str
) -> None:
    """Every contact on the duck's own triangles (exact closest point over all of them) with
    the triangles' normal there, every tip touching them without sinking in, no link body in
    them deeper than the collision tolerance (the hand rebuilt by MuJoCo from its URDF at
    plan.json's pose), and the model holding the whole mesh."""
    problem, doc, data, folder = duck_plans[hand]
    meshes = doc["settings"]["meshes"]["duck"]
    assert meshes["surface_error"]["outside"] <= 1e-12 * 50
    assert meshes["closed"] is problem.surfaces["duck"].closed
    assert doc["grasps"], "grasps to check"
    mesh = trimesh.Trimesh(problem.surfaces["duck"].vertices, problem.surfaces["duck"].faces)
    size = float(np.linalg.norm(mesh.extents))
    points = np.array([c["point"] for g in doc["grasps"] for c in g["contacts"]])
    normals = np.array([c["normal"] for g in doc["grasps"] for c in g["contacts"]])
    gap, _ = _brute_nearest(mesh, points)
    assert gap.max() <= 1e-9 * size
    assert np.all(np.isfinite(normals)) and np.allclose(np.linalg.norm(normals, axis=1), 1.0)
    urdf = Path(data["hand"]["urdf"]["file"])
    root = data["hand"]["urdf"]["root"]
    tips = {f["name"]: f["tip_link"] for f in data["hand"]["fingers"]}
    outside = OutsideHand(urdf)
    tolerance = doc["settings"]["collision_tolerance"]
    grid = np.stack(np.meshgrid(*[np.linspace(-1, 1, 9)] * 3, indexing="ij"), -1).reshape(-1, 3)
    deepest = 0.0
    for g in doc["grasps"]:
        T_O_root = pose_from_plan(g)
        outside.set_joints(g["joint_positions"])
        for body in problem.hand.bodies:
            for geom in outside.geometry_in_object(body.name, root, T_O_root):
                if geom.kind == "box":
                    local = grid * geom.size
                elif geom.kind == "sphere":
                    local = grid[np.linalg.norm(grid, axis=1) <= 1] * geom.size[0]
                else:
                    continue
                cloud = local @ geom.pose[:3, :3].T + geom.pose[:3, 3]
                depth = _depth(mesh, cloud)
                for c in g["contacts"]:
                    if c["body"] != "palm" and tips[c["body"]] == body.name:
                        # the tip lies beyond the contact's tangent plane (the normal is one
                        # that separates it from the mesh there)
                        side = (cloud - np.array(c["point"])) @ -np.array(c["normal"])
                        assert side.min() >= -1e-9 * size, (g["id"], c["body"], side.min())
                deepest = max(deepest, depth)
                if body.name in tips.values():
                    assert depth <= 1e-9 * size, (g["id"], body.name, depth)
    assert deepest <= tolerance * (1 + 1e-9), deepest


def _depth(mesh: trimesh.Trimesh, cloud: np.ndarray) -> float:
    """How deep the deepest of the points lies inside the mesh's solid (its hull's, for an open
    mesh: the rule the planner states), by trimesh."""
    solid = mesh if mesh.is_watertight else mesh.convex_hull
    inside = solid.contains(cloud)
    if not inside.any():
        return 0.0
    _, distance, _ = trimesh.proximity.closest_point(mesh, cloud[inside])
    return float(distance.max())


@pytest.mark.slow
def test_settled_ball_roots_are_where_the_tip_touches_the_mesh(
    duck_plans: dict[str, Any],
) -> None:
    """Every root of each finger over a family of placements, settled: the contact on the
    duck's triangles, the ball's centre at the radius along the outward normal from it, and
    along the closing motion the tip centre's exact distance from every triangle, less the
    radius, changing sign at the reported β (a dense scan on either side)."""
    from grasp_cli.search.finger_roots import finger_roots

    problem, _, _, _ = duck_plans["two_link"]
    mesh = trimesh.Trimesh(problem.surfaces["duck"].vertices, problem.surfaces["duck"].faces)
    family = problem.families[0]
    rotation, position = family.hand_poses(problem.hand.palm_offset)
    rows = np.arange(0, len(family), 7)
    checked = 0
    for finger in problem.hand.fingers:
        roots, _, lost = finger_roots(
            problem.object, finger, rotation[rows], position[rows], problem.joint_samples,
            problem.truth,
        )  # fmt: skip
        radius = finger.ball_radius
        assert radius is not None and len(roots.beta)
        gap, _ = _brute_nearest(mesh, roots.contact)
        assert gap.max() <= 1e-9
        for k in range(0, len(roots.beta), max(1, len(roots.beta) // 15)):
            r, p = rotation[rows][roots.placement[k]], position[rows][roots.placement[k]]
            offsets = np.linspace(-2e-3, 2e-3, 9)
            centres = finger.tip(roots.beta[k] + offsets)[0] @ r.T + p
            np.testing.assert_allclose(
                centres[4], roots.contact[k] + radius * roots.normal[k], atol=1e-9
            )
            f = _brute_nearest(mesh, centres)[0] - radius
            assert abs(f[4]) <= 1e-9
            assert np.sign(f[0]) != np.sign(f[-1]), f  # a crossing, not a graze
            checked += 1
    assert checked >= 10


def test_the_gripper_closes_its_pads_on_a_mesh_box_where_the_box_is(tmp_path: Path) -> None:
    """Box pads on a box given as a mesh (decomposed, so the model is grown pieces): every
    contact settles on a face of the box, with that face's normal."""
    box = trimesh.creation.box((0.04, 0.03, 0.05))
    box.export(tmp_path / "box.stl")
    data = yaml.safe_load((SCENARIOS / "gripper.yaml").read_text(encoding="utf-8"))
    data["object"] = {"parts": [{
        "name": "box", "kind": "mesh", "file": "box.stl", "convex": "decompose",
        "decomposition": {"threshold": 0.05, "max_hulls": 4, "resolution": 30,
                          "iterations": 20, "seed": 0},
    }]}  # fmt: skip
    data["hand"]["urdf"]["file"] = str(SCENARIOS / "hands" / "parallel_gripper.urdf")
    data["placements"][0]["near_uniform"]["count"] = 24
    path = tmp_path / "box.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    problem = build_problem(load_scenario(path))
    doc = plan_document(plan(problem, workers=1))
    assert doc["grasps"]
    half = np.abs(problem.surfaces["box"].vertices).max(axis=0)  # as stored: single precision
    faces = 0
    for g in doc["grasps"]:
        for c in g["contacts"]:
            point, outward = np.array(c["point"]), -np.array(c["normal"])
            on = np.isclose(np.abs(point), half, rtol=0, atol=1e-12)
            assert on.any() and np.all(np.abs(point) <= half + 1e-12), point
            # the outward normal is in the box's normal cone there: along the faces it is on
            assert np.all(np.where(on, outward * np.sign(point) >= -1e-9, np.abs(outward) <= 1e-9))
            faces += int(on.sum() == 1)
    assert faces > 0


def test_plan_json_reports_the_surface_error(tmp_path: Path) -> None:
    """settings.meshes gives the fidelity, the surface error both ways and whether the mesh is
    closed; the terminal warns where the error is beyond the fidelity."""
    from typer.testing import CliRunner

    from grasp_cli.cli import app

    result = CliRunner().invoke(app, ["plan", str(SCENARIOS / "mug.yaml"), "-o", str(tmp_path)])
    assert result.exit_code == 0, result.output
    mug = json.loads((tmp_path / "plan.json").read_text())["settings"]["meshes"]["mug"]
    assert set(mug["surface_error"]) == {"outside", "inside"} and mug["closed"] is True
    assert mug["surface_error"]["outside"] <= 1e-9
    surface = build_problem(load_scenario(SCENARIOS / "mug.yaml")).surfaces["mug"]
    diagonal = float(np.linalg.norm(np.ptp(surface.vertices, axis=0)))
    assert mug["fidelity"] == pytest.approx(0.005 * diagonal, rel=1e-12)
    warned = mug["surface_error"]["inside"] > mug["fidelity"]
    assert ("beyond the" in " ".join(result.output.split())) == warned


def test_a_flat_decomposition_piece_is_dropped_and_its_triangles_go_to_the_others() -> None:
    """CoACD can cut off a flat piece (all its points in one plane, no hull); it holds no
    volume, so it is dropped and the remaining pieces grow to hold every triangle, checked by
    the exact point-to-hull test on every triangle's corners. Only flat pieces: a clear error."""
    from grasp_cli.errors import InputError
    from grasp_cli.geometry.mesh import contain_mesh
    from grasp_cli.geometry.parts import qhull

    box = trimesh.creation.box((2.0, 1.0, 1.0))
    vertices, faces = np.asarray(box.vertices), np.asarray(box.faces)
    left = np.array([[x, y, z] for x in (-1.0, 0.0) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
    left = left * 0.9  # a piece inside the box's left half
    flat = np.array([[0.0, -0.5, -0.5], [0.0, 0.5, -0.5], [0.0, 0.5, 0.5], [0.0, -0.5, 0.5]])
    pieces, hulls = contain_mesh([left, flat], [None, None], vertices, faces)
    assert len(pieces) == 1 and hulls == [None]
    equations = qhull(pieces[0]).equations
    corners = vertices[faces].reshape(-1, 3)
    assert np.max(corners @ equations[:, :3].T + equations[:, 3]) <= 1e-12
    with pytest.raises(InputError, match="every piece of the decomposition is flat"):
        contain_mesh([flat], [None], vertices, faces)
