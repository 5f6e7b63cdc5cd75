"""The largest flat faces of a convex hull: where a palm or a parallel jaw meets a box squarely.

The hull's triangles (Qhull) are grouped into faces: largest triangle first, every triangle whose
normal is within :data:`FACE_ANGLE` of the group's first joins it (a scan's hull has many nearly
coplanar triangles on one side of a box). Each face has its area-weighted normal, and the centre
(on the hull's support plane along that normal) and long side of the smallest rectangle around
it and the hull's vertices just below its plane (:data:`RIM`), so a hand can stand over its
middle lined up with it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from grasp_cli.arrays import FloatArray, IntArray
from grasp_cli.geometry.parts import qhull
from grasp_cli.geometry.transforms import tangent_frames, unit

#: triangles whose normals are within this of a face's first (rad, 5°) belong to that face
FACE_ANGLE = 0.0873
#: a face's rectangle also holds the hull's vertices this close to its plane (a fraction of the
#: hull's diameter): a scan's rounded edges, whose triangles turn away from the face
RIM = 0.02


class Faces(NamedTuple):
    """k faces, largest first: outward unit normals, centres, unit long axes (k, 3); areas (k,)"""

    normals: FloatArray
    centres: FloatArray
    axes: FloatArray
    areas: FloatArray


def facet_groups(normals: FloatArray, areas: FloatArray, angle: float = FACE_ANGLE) -> IntArray:
    """Which face each of a hull's triangles belongs to: largest first, a triangle whose normal
    is within ``angle`` of a face's first triangle's joins that face, else starts one.

    normals (t, 3) unit, areas (t,) -> (t,) face index, faces numbered by their first triangle's
    place in the order of area"""
    label = np.full(len(areas), -1, dtype=np.intp)
    faces = 0
    for seed in np.argsort(-areas, kind="stable"):
        if label[seed] >= 0:
            continue
        label[(label < 0) & (normals @ normals[seed] >= np.cos(angle))] = faces
        faces += 1
    return label


def largest_faces(points: FloatArray, count: int) -> Faces:
    """The ``count`` largest flat faces of the hull of points (n, 3) (fewer if it has fewer)."""
    hull = qhull(points)
    triangles = points[hull.simplices]  # (t, 3, 3)
    normals = hull.equations[:, :3]
    areas = 0.5 * np.linalg.norm(
        np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]), axis=1
    )
    label = facet_groups(normals, areas)
    diameter = float(np.linalg.norm(np.ptp(points, axis=0)))
    found: list[tuple[float, FloatArray, FloatArray, FloatArray]] = []
    for face in range(int(label.max(initial=-1)) + 1):
        member = label == face
        area = float(areas[member].sum())
        normal = unit((areas[member, None] * normals[member]).sum(axis=0)[None, :])[0]
        height = points[hull.vertices] @ normal
        rim = points[hull.vertices][height >= height.max() - RIM * diameter]
        centre, axis = _rectangle(np.concatenate([triangles[member].reshape(-1, 3), rim]), normal)
        centre = centre + (float(np.max(points @ normal)) - centre @ normal) * normal
        found.append((area, normal, centre, axis))
    found.sort(key=lambda f: -f[0])
    chosen = found[:count]
    return Faces(
        np.array([f[1] for f in chosen]).reshape(-1, 3),
        np.array([f[2] for f in chosen]).reshape(-1, 3),
        np.array([f[3] for f in chosen]).reshape(-1, 3),
        np.array([f[0] for f in chosen]),
    )


def _rectangle(vertices: FloatArray, normal: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The smallest rectangle around vertices (k, 3) in the plane normal to ``normal`` (trimesh's
    rotating calipers): its centre (3,) and its long side (3,), a box face's middle and side,
    also for a square one or a scan's face whose edge triangles went to its neighbours."""
    from trimesh.bounds import oriented_bounds_2D

    hint = np.eye(3)[[int(np.argmin(np.abs(normal)))]]
    frame = np.stack(tangent_frames(normal[None, :], hint))[:, 0, :]  # (2, 3): two tangents
    flat = vertices @ frame.T
    transform, extents = oriented_bounds_2D(flat)  # type: ignore[no-untyped-call]
    middle = np.linalg.solve(transform, [0.0, 0.0, 1.0])[:2]
    side = transform[0, :2] if extents[0] >= extents[1] else transform[1, :2]
    axis = unit((side @ frame)[None, :])[0]
    centre = middle @ frame + float(np.mean(vertices @ normal)) * normal
    return np.asarray(centre), np.asarray(axis if axis[int(np.argmax(np.abs(axis)))] > 0 else -axis)
