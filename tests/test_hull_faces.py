"""The largest flat faces of a hull (geometry/hull_faces.py) and the palm placements over them,
against closed forms on a box, trimesh's own facets, and a scanned-like noisy box."""

from __future__ import annotations

import numpy as np
import pytest

from grasp_cli.geometry.hull_faces import largest_faces
from grasp_cli.search.placement import face_placements

CORNERS = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)


def test_a_box_has_six_faces_largest_first() -> None:
    """A 40 × 30 × 20 box: ±z (1200) then ±y (800) then ±x (600), centres at the faces' middles,
    long axes along the longer side; the areas and normals are trimesh's facets'."""
    import trimesh

    half = np.array([20.0, 15.0, 10.0])
    faces = largest_faces(CORNERS * half, 10)
    assert len(faces.areas) == 6
    assert np.allclose(faces.areas, [1200, 1200, 800, 800, 600, 600], rtol=1e-12)
    for normal, centre, axis in zip(faces.normals, faces.centres, faces.axes, strict=True):
        k = int(np.argmax(np.abs(normal)))
        assert np.allclose(np.abs(normal), np.eye(3)[k], atol=1e-12)
        assert np.allclose(centre, normal * half[k], atol=1e-9)
        longer = max((j for j in range(3) if j != k), key=lambda j: half[j])
        assert np.allclose(np.abs(axis), np.eye(3)[longer], atol=1e-9)
    box = trimesh.creation.box(extents=2 * half)
    order = np.argsort(-box.facets_area, kind="stable")
    assert np.allclose(np.sort(box.facets_area[order]), np.sort(faces.areas), rtol=1e-12)
    assert {tuple(np.round(n, 9)) for n in box.facets_normal} == {
        tuple(np.round(n, 9)) for n in faces.normals
    }


def test_a_square_face_lines_up_with_its_sides() -> None:
    """A cube's faces are squares: the long axis is one of the sides, not a diagonal."""
    faces = largest_faces(CORNERS * 25.0, 6)
    for normal, axis in zip(faces.normals, faces.axes, strict=True):
        assert abs(axis @ normal) < 1e-12
        assert np.max(np.abs(axis)) == pytest.approx(1.0, abs=1e-9)


def test_a_scanned_box_keeps_its_six_faces() -> None:
    """Points on a 60 × 40 × 20 box's surface with 0.2 of noise along each face's normal (a scan):
    the hull has hundreds of triangles, yet its six largest faces are the box's within 1° and
    their centres within 1 of the faces' middles."""
    rng = np.random.default_rng(2)
    half = np.array([30.0, 20.0, 10.0])
    points = []
    for k in range(3):
        for sign in (-1.0, 1.0):
            p = rng.uniform(-1, 1, (1500, 3)) * half
            p[:, k] = sign * (half[k] + rng.normal(0, 0.2, 1500))
            points.append(p)
    faces = largest_faces(np.concatenate(points), 6)
    for normal, centre in zip(faces.normals, faces.centres, strict=True):
        k = int(np.argmax(np.abs(normal)))
        assert np.degrees(np.arccos(abs(normal[k]))) < 1.0
        middle = np.sign(normal[k]) * half[k] * np.eye(3)[k]
        assert np.linalg.norm((centre - middle)[[j for j in range(3) if j != k]]) < 1.0
        assert abs(centre[k] - middle[k]) < 1.0
    assert sorted({int(np.argmax(np.abs(n))) for n in faces.normals}) == [0, 1, 2]


def test_face_placements_stand_over_the_middle_lined_up() -> None:
    """Each placement's hand z points into the face, its x along the long axis turned by θ, and
    the palm touches the face's middle."""
    half = np.array([20.0, 15.0, 10.0])
    faces = largest_faces(CORNERS * half, 6)
    thetas = np.array([0.0, np.pi / 2])
    placed = face_placements(faces, thetas, ("lat", "lon", "theta"))
    rotation, position = placed.hand_poses(palm_offset=5.0)
    assert len(placed) == 12
    for i in range(len(placed)):
        face = i // 2
        assert np.allclose(rotation[i][:, 2], -faces.normals[face], atol=1e-12)
        x = rotation[i][:, 0]
        expected = (
            faces.axes[face]
            if thetas[i % 2] == 0
            else np.cross(-faces.normals[face], faces.axes[face])
        )
        assert np.allclose(x, expected, atol=1e-12)
        assert np.allclose(position[i] + 5.0 * rotation[i][:, 2], faces.centres[face], atol=1e-12)
        lat, lon = placed.values[i, :2]
        u = [np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)]
        assert np.allclose(u, faces.normals[face], atol=1e-12)
