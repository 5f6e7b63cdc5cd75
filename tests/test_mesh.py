"""Mesh parts (hull and cached CoACD decomposition), support points, and palm placement by
outward normal on any part."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import trimesh
from test_geometry import PART_COUNT, parts_under_test
from typer.testing import CliRunner

from grasp_cli.cli import app
from grasp_cli.geometry import mesh as mesh_module
from grasp_cli.geometry.parts import Polytope
from grasp_cli.geometry.support_distance import fibonacci_directions
from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.problem import build_problem

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


@pytest.mark.parametrize("index", range(PART_COUNT))
def test_support_points_touch_the_support_plane(index: int) -> None:
    part = parts_under_test(np.random.default_rng(400 + index))[index]
    z = fibonacci_directions(200) * 3.0
    x = part.support_point(z)
    np.testing.assert_allclose(np.sum(x * z, axis=1), part.support(z), atol=1e-9)
    np.testing.assert_allclose(part.signed_distance(x)[0], 0.0, atol=1e-9)


def test_box_face_support_point_is_the_face_centre() -> None:
    box = Polytope(
        vertices=np.array([[x, y, z] for x in (-1, 1) for y in (-2, 2) for z in (-3, 3)], float)
    )
    np.testing.assert_allclose(box.support_point(np.array([[0, 0, 1.0]])), [[0, 0, 3.0]])


def test_mesh_hull_matches_trimesh(tmp_path: Path) -> None:
    """A convex mesh used as its hull: distances agree with dense samples of the mesh's surface
    (trimesh), with the sign from a Delaunay inside test."""
    from scipy.spatial import Delaunay

    shape = trimesh.creation.icosphere(subdivisions=2, radius=10.0)
    shape.apply_scale([1.0, 0.7, 0.5])
    path = tmp_path / "blob.stl"
    shape.export(path)
    pieces, report = mesh_module.convex_pieces(path, 1.0, False, {}, max_vertices=200)
    assert report.error == 0.0 and report.hull_vertices == 162  # the exact hull
    part = Polytope(vertices=pieces[0][0])
    rng = np.random.default_rng(2)
    points = rng.uniform(-14, 14, size=(300, 3))
    ours = part.signed_distance(points)[0]
    surface, _ = trimesh.sample.sample_surface_even(shape, 60000, seed=3)
    brute = np.array([np.min(np.linalg.norm(surface - p, axis=1)) for p in points])
    inside = Delaunay(shape.vertices).find_simplex(points) >= 0
    theirs = np.where(inside, -brute, brute)
    assert np.all(np.abs(ours) <= np.abs(theirs) + 1e-9)
    np.testing.assert_allclose(ours, theirs, atol=0.15)


def test_decomposition_is_cached(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    ring = trimesh.creation.annulus(r_min=6.0, r_max=10.0, height=4.0)
    path = tmp_path / "ring.stl"
    ring.export(path)
    settings = {
        "threshold": 0.1,
        "max_hulls": 8,
        "resolution": 30,
        "max_vertices": 16,
        "iterations": 20,
        "seed": 0,
    }
    first, report = mesh_module.convex_pieces(path, 1.0, True, settings)
    assert report.decomposition_seconds is not None  # decomposed, not read
    assert len(first) >= 3  # a ring is not convex
    cached = list((tmp_path / ".grasp-cache").glob("ring.coacd-*.npz"))
    assert len(cached) == 1

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("decomposed again instead of reading the cache")

    monkeypatch.setattr(mesh_module, "_coacd_in_child", refuse)
    second, again = mesh_module.convex_pieces(path, 1.0, True, settings)
    assert again.decomposition_seconds is None
    assert again.faces == report.faces == len(ring.faces)
    assert all(np.array_equal(a[0], b[0]) for a, b in zip(first, second, strict=True))
    # Grown to hold the mesh: every vertex and surface point lies in (or on) the union of the
    # pieces; the pieces fill the ring.
    parts = [Polytope(vertices=v) for v, _, _ in second]
    stored = trimesh.load(path, force="mesh")  # as the file has it (STL: single precision)
    surface, _ = trimesh.sample.sample_surface(stored, 5000, seed=1)
    points = np.vstack([stored.vertices, surface])
    sd = np.min([p.signed_distance(points)[0] for p in parts], axis=0)
    assert np.max(sd) <= 1e-9
    centre = np.min([p.signed_distance(np.array([[0.0, 0.0, 0.0]]))[0] for p in parts])
    assert centre > 3.0  # the hole stays a hole


RING_SETTINGS = {"threshold": 0.1, "max_hulls": 8, "resolution": 30, "max_vertices": 16,
                 "iterations": 20, "seed": 0}  # fmt: skip


def _decomposed_ring(tmp_path: Path) -> tuple[trimesh.Trimesh, Path, dict[str, float], list, Path]:
    """A ring mesh decomposed once (CoACD, small settings): the mesh, its file, the settings,
    the pieces and the cache file."""
    ring = trimesh.creation.annulus(r_min=6.0, r_max=10.0, height=4.0)
    path = tmp_path / "ring.stl"
    ring.export(path)
    first, _ = mesh_module.convex_pieces(path, 1.0, True, RING_SETTINGS)
    (cached,) = (tmp_path / ".grasp-cache").glob("ring.coacd-*.npz")
    return ring, path, dict(RING_SETTINGS), first, cached


def test_an_older_cache_file_learns_the_mesh_size(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A cache file written before the face count and the pieces' hulls were recorded is used
    (read with the mesh) and then upgraded in place, same pieces, so the next run runs neither
    the mesh reader, CoACD nor Qhull, and builds the same polytopes."""
    ring, path, settings, first, cached = _decomposed_ring(tmp_path)
    with np.load(cached) as data:  # rewrite it as the older format: pieces only
        pieces = {k: data[k] for k in data.files if k.isdigit()}
    np.savez(cached, **pieces)
    monkeypatch.setattr(mesh_module, "_coacd_in_child", lambda *a, **k: pytest.fail("CoACD"))
    second, report = mesh_module.convex_pieces(path, 1.0, True, settings)  # reads the mesh
    assert report.faces == len(ring.faces)
    with np.load(cached) as data:
        assert int(data["faces"]) == len(ring.faces)
        assert all(np.array_equal(data[k], v) for k, v in pieces.items())
        assert all(f"s{k}" in data.files and f"e{k}" in data.files for k in pieces)  # hulls
    # the pieces are grown with the mesh's triangles, so the mesh is read; CoACD is not run
    third, _ = mesh_module.convex_pieces(path, 1.0, True, settings)
    for a, b, c in zip(first, second, third, strict=True):
        assert np.array_equal(a[0], b[0]) and np.array_equal(b[0], c[0])
        # the cached hull builds the same polytope as Qhull on the same points
        cached_part, fresh = Polytope(vertices=c[0], hull=c[2]), Polytope(vertices=c[0])
        np.testing.assert_array_equal(cached_part.triangles, fresh.triangles)
        np.testing.assert_array_equal(cached_part.facet_planes, fresh.facet_planes)
        np.testing.assert_array_equal(cached_part.hull_vertices, fresh.hull_vertices)


def test_a_planning_model_is_read_whole_from_its_cache(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The second time, a mesh part's model (pieces grown, bounded, their hulls, the mesh's own
    triangles and the surface error) comes from one file: no mesh reader, CoACD, Qhull or
    sampling; the same pieces, triangles and report."""
    ring, path, settings, _, _ = _decomposed_ring(tmp_path)
    first = mesh_module.mesh_model(path, 1.0, True, settings, None, None)
    assert first.report.surface_error is not None and first.report.fidelity is not None
    assert first.report.surface_error.outside <= 1e-9  # grown: the mesh is inside the model
    # another fidelity is another model
    other = mesh_module.mesh_model(path, 1.0, True, settings, None, 1e-6)
    assert other.report.fidelity == 1e-6
    monkeypatch.setattr(mesh_module, "load_vertices_faces", lambda *a: pytest.fail("read"))
    monkeypatch.setattr(mesh_module, "qhull", lambda *a: pytest.fail("Qhull ran"))
    monkeypatch.setattr(mesh_module, "_coacd_in_child", lambda *a, **k: pytest.fail("CoACD"))
    monkeypatch.setattr(mesh_module, "surface_error", lambda *a, **k: pytest.fail("sampled"))
    second = mesh_module.mesh_model(path, 1.0, True, settings, None, None)
    assert second.report == replace(first.report, decomposition_seconds=None)
    np.testing.assert_array_equal(second.vertices, first.vertices)
    np.testing.assert_array_equal(second.faces, first.faces)
    for (v1, r1, _), (v2, r2, h2) in zip(first.pieces, second.pieces, strict=True):
        np.testing.assert_array_equal(v1, v2)
        assert r1 == r2 and h2 is not None


@pytest.mark.parametrize("damage", ["garbage", "hull indices", "no pieces"])
def test_a_damaged_cache_file_is_made_again(
    tmp_path: Path, damage: str, caplog: pytest.LogCaptureFixture
) -> None:
    """A truncated or edited cache file is not trusted: a warning names it, CoACD runs again and
    the file is replaced; the pieces are the first run's (CoACD is seeded)."""
    ring, path, settings, first, cached = _decomposed_ring(tmp_path)
    if damage == "garbage":
        cached.write_bytes(b"not a cache")
    else:
        with np.load(cached) as data:
            arrays = {k: data[k] for k in data.files}
        if damage == "hull indices":
            arrays["s0"] = arrays["s0"] + 1000
        else:
            arrays = {k: v for k, v in arrays.items() if not k.isdigit()}
        np.savez(cached, **arrays)
    second, report = mesh_module.convex_pieces(path, 1.0, True, settings)
    assert report.decomposition_seconds is not None  # decomposed again
    assert "damaged decomposition cache" in caplog.text and cached.name in caplog.text
    assert all(np.array_equal(a[0], b[0]) for a, b in zip(first, second, strict=True))
    assert mesh_module._read(cached) is not None  # replaced by a good one


def test_polytope_distance_shortcuts_match_the_full_search() -> None:
    """The two shortcuts of the polytope distance: a point over its farthest facet takes that
    plane (checked against every visible triangle's nearest point), and a point whose farthest
    plane is beyond the cutoff stops there (a lower bound ≥ the cutoff; exact below it)."""
    from grasp_cli.geometry.parts import hull_signed_distance
    from grasp_cli.geometry.triangles import closest_points_on_triangles

    rng = np.random.default_rng(8)
    part = Polytope(vertices=rng.normal(size=(40, 3)) * 10)
    points = rng.normal(size=(3000, 3)) * 14
    planes, triangles = part._planes, part._triangles
    sd, normal = hull_signed_distance(points, planes, triangles)
    # the full search: nearest point over all triangles, sign from the planes
    brute = np.array(
        [
            np.min(np.linalg.norm(closest_points_on_triangles(np.tile(x, (len(triangles), 1)),
                                                              triangles) - x, axis=1))
            for x in points
        ]
    )  # fmt: skip
    inside = np.max(points @ planes[:, :3].T + planes[:, 3], axis=1) <= 0
    np.testing.assert_allclose(sd, np.where(inside, sd, brute), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(normal, axis=1), 1.0, atol=1e-12)
    cut, _ = hull_signed_distance(points, planes, triangles, 3.0)
    below = sd < 3.0
    np.testing.assert_allclose(cut[below], sd[below], atol=1e-13)
    assert np.all(cut[~below] >= 3.0) and np.all(cut <= sd + 1e-12)
    # per-point cutoffs, as the union passes them
    limits = rng.uniform(-1, 6, len(points))
    cut, _ = hull_signed_distance(points, planes, triangles, limits)
    below = sd < limits
    np.testing.assert_allclose(cut[below], sd[below], atol=1e-13)
    assert np.all(cut[~below] >= limits[~below])


def test_mug_scenario_uses_the_shipped_decomposition(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(mesh_module, "_coacd_in_child", lambda *a, **k: pytest.fail("not cached"))
    problem = build_problem(load_scenario(SCENARIOS / "mug.yaml"))
    assert len(problem.object.parts) > 5
    assert all(p.name.startswith("mug.") for p in problem.object.parts)
    (family,) = problem.families
    # The palm touches the mug's hull where its outward normal is −n_p; tangents are orthonormal.
    hull = trimesh.load(SCENARIOS / "meshes" / "mug.stl").convex_hull
    hull.apply_scale(0.6)
    np.testing.assert_allclose(np.cross(family.o, family.t), family.normal, atol=1e-12)
    support = np.max(-family.normal @ hull.vertices.T, axis=1)
    reached = np.sum(-family.normal * family.point, axis=1)
    # the pieces are approximate (and simplified to 32 vertices each): they reach the mesh's hull
    # to within 1.5 mm
    np.testing.assert_allclose(reached, support, atol=1.5)


def test_missing_mesh_is_a_located_error(tmp_path: Path) -> None:
    text = (SCENARIOS / "mug.yaml").read_text().replace("meshes/mug.stl", "meshes/cup.stl")
    path = tmp_path / "s.yaml"
    path.write_text(text)
    result = CliRunner().invoke(app, ["validate", str(path)])
    assert result.exit_code == 2
    assert "object.parts[0]: mesh file" in result.output and "cup.stl" in result.output


@pytest.mark.slow
@pytest.mark.parametrize("cutoff", [np.inf, 0.5, 5.0])
def test_stacked_pieces_answer_as_the_per_piece_route(cutoff: float) -> None:
    """A union of polytopes (the mug's 16 pieces, which share cut planes) queried with all
    pieces' facets at once gives the per-piece route's values, pieces and normals, bit for bit:
    far and near points, inside, and within 1e-9 of a surface (there the normal is one of the
    surface's); below the cutoff exactly, above it a bound at least the cutoff."""
    obj = build_problem(load_scenario(SCENARIOS / "mug.yaml")).object
    assert obj._stack is not None
    rng = np.random.default_rng(12)
    lo = np.min([p.bounding_box()[0] for p in obj.parts], axis=0)
    hi = np.max([p.bounding_box()[1] for p in obj.parts], axis=0)
    far = rng.uniform(lo - 10, hi + 10, size=(20000, 3))
    on = obj.parts[3].support_point(rng.normal(size=(2000, 3)))
    near = on + 1e-9 * rng.normal(size=on.shape)
    points = np.concatenate([far, near, on])
    stacked = obj.signed_distance(points, cutoff)
    per_piece = replace(obj)  # a copy, then made to take the per-piece route
    object.__setattr__(per_piece, "_stack", None)
    expected = per_piece.signed_distance(points, cutoff)
    below = expected[0] < cutoff
    np.testing.assert_array_equal(stacked[0][below], expected[0][below])
    # the same piece, but where two pieces tie exactly (grown pieces share the mesh's vertices,
    # so a point's nearest point can be a vertex of both): then the value is each one's own
    other = np.flatnonzero(below & (stacked[2] != expected[2]))
    assert len(other) <= 0.001 * len(points)
    for k in other:
        for part in (stacked[2][k], expected[2][k]):
            own = obj.parts[part].signed_distance(points[k : k + 1])[0][0]
            assert own == pytest.approx(expected[0][k], abs=1e-12)
    agree = below.copy()
    agree[other] = False
    # the normal too, except where the two differ on the surface: at a vertex or an edge several
    # facets' normals are right and rounding picks one (then it is a support plane there)
    # (and to rounding where the nearest point lies on an edge of coplanar facets: the routes
    # may take it from either facet's triangle)
    clear = agree & (np.abs(expected[0]) > 1e-6)
    np.testing.assert_allclose(stacked[1][clear], expected[1][clear], rtol=0, atol=1e-12)
    for k in np.flatnonzero(agree & ~clear):
        if np.array_equal(stacked[1][k], expected[1][k]):
            continue
        piece, n = obj.parts[stacked[2][k]], stacked[1][k][None, :]
        assert piece.support(n)[0] == pytest.approx(float(n[0] @ points[k]), abs=1e-8)
    assert np.all(stacked[0][~below] >= cutoff)
    exact = per_piece.signed_distance(points)[0]
    assert np.all(stacked[0] <= exact + 1e-12)  # a bound never above the distance


def test_a_damaged_model_cache_is_made_again(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """A truncated planning-model file is named in a warning and made again, the same model
    (from the same decomposition, the mesh read anew)."""
    _, path, settings, _, _ = _decomposed_ring(tmp_path)
    first = mesh_module.mesh_model(path, 1.0, True, settings, None, None)
    (cached,) = (tmp_path / ".grasp-cache").glob("ring.model-*.npz")
    cached.write_bytes(cached.read_bytes()[:200])
    second = mesh_module.mesh_model(path, 1.0, True, settings, None, None)
    assert "damaged model cache" in caplog.text and cached.name in caplog.text
    assert second.report.surface_error == first.report.surface_error
    for (v1, _, _), (v2, _, _) in zip(first.pieces, second.pieces, strict=True):
        np.testing.assert_array_equal(v1, v2)
    assert mesh_module._read_model(cached) is not None  # replaced by a good one
