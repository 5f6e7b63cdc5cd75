"""Convex parts as MuJoCo geoms: the simulator's own primitive where it is exact, a convex mesh
otherwise.

Exact primitives: a ball (sphere), a rounded segment (capsule), a whole unrounded ellipsoid, an
unrounded box. A polytope without rounding becomes a mesh of its own vertices (exact). Every other
part (frustums, ellipsoid patches, rounded polytopes) becomes the hull of its support points over
``MESH_DIRECTIONS`` near-uniform directions: an inscribed approximation whose gap to the part is at
most about ``1 − cos(θ/2)`` of its size, θ the spacing of the directions (about 3e-4 for 2000).
MuJoCo collides a mesh through its convex hull, which is what these are.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import InputError
from grasp_cli.geometry.parts import ConvexPart, EllipsoidPatch, Polytope, Segment, Sphere
from grasp_cli.geometry.support_distance import fibonacci_directions
from grasp_cli.geometry.transforms import quaternion_from_matrix

#: directions sampled for a part that has no exact MuJoCo counterpart
MESH_DIRECTIONS = 800


@dataclass(frozen=True)
class GeomShape:
    """One MuJoCo geom, in SI units, in the frame of the body that carries it.

    ``kind`` is ``sphere``, ``capsule``, ``ellipsoid``, ``box`` or ``mesh``; ``size`` is MuJoCo's
    size vector for the primitive (radius; radius and half length; semi-axes; half sizes);
    ``vertices`` (v, 3) the mesh's points (their hull is the geom), in the geom's frame."""

    name: str
    kind: str
    position: FloatArray  # (3,)
    quaternion: FloatArray  # (4,) w, x, y, z
    size: FloatArray  # (3,)
    vertices: FloatArray | None
    volume: float
    width: float  # the least distance between two parallel planes enclosing the geom


def geom_shape(part: ConvexPart, name: str, scale: float) -> GeomShape:
    """The geom of ``part`` (placed in its body's frame), lengths multiplied by ``scale``."""
    exact = _primitive(part, name, scale)
    if exact is not None:
        return exact
    if isinstance(part, Polytope) and part.extension == 0.0:
        points = part.position + part.hull_vertices @ part.rotation.T
    else:
        points = part.support_point(fibonacci_directions(MESH_DIRECTIONS))
    return _mesh(name, np.asarray(points) * scale, part)


def _primitive(part: ConvexPart, name: str, scale: float) -> GeomShape | None:
    """The exact MuJoCo primitive for ``part``, or None when it has none."""
    quat = quaternion_from_matrix(part.rotation)
    pos = part.position * scale
    r = part.extension * scale
    if isinstance(part, Sphere):
        radius = part.radius * scale + r
        return GeomShape(
            name,
            "sphere",
            pos,
            _unit_quat(),
            np.array([radius, 0, 0]),
            None,
            _ball(radius),
            2.0 * radius,
        )
    if isinstance(part, Segment):
        if r <= 0.0:
            raise InputError(
                f"{part.name or name} is a segment without thickness: the simulator needs a "
                "solid; give it a radius (a capsule)"
            )
        a, b = (part.position + np.asarray(part.ends) @ part.rotation.T) * scale
        return _capsule(name, a, b, r)
    if isinstance(part, EllipsoidPatch) and r == 0.0 and _whole(part):
        axes = np.array([part.a, part.a if part.a_y is None else part.a_y, part.b]) * scale
        volume = float(4.0 / 3.0 * np.pi * np.prod(axes))
        return GeomShape(name, "ellipsoid", pos, quat, axes, None, volume, 2.0 * float(axes.min()))
    if isinstance(part, Polytope) and r == 0.0:
        half = _box_half_sizes(part.hull_vertices)
        if half is not None:
            sides = half * scale
            volume = float(8.0 * np.prod(sides))
            return GeomShape(name, "box", pos, quat, sides, None, volume, 2.0 * float(sides.min()))
    return None


def _whole(patch: EllipsoidPatch) -> bool:
    lo, hi = patch.latitudes
    return bool(lo <= -np.pi / 2 + 1e-12 and hi >= np.pi / 2 - 1e-12)


def _box_half_sizes(vertices: FloatArray) -> FloatArray | None:
    """Half sizes when the 8 vertices are an axis-aligned box about the origin, else None."""
    if len(vertices) != 8:
        return None
    half = np.max(np.abs(vertices), axis=0)
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * half
    matched = np.min(np.linalg.norm(vertices[:, None] - corners[None], axis=2), axis=1)
    return half if np.all(matched <= 1e-9 * max(float(half.max()), 1e-300)) else None


def _capsule(name: str, a: FloatArray, b: FloatArray, radius: float) -> GeomShape:
    axis = b - a
    length = float(np.linalg.norm(axis))
    volume = _ball(radius) + np.pi * radius**2 * length
    if length <= 1e-12 * radius:
        size = np.array([radius, 0.0, 0.0])
        return GeomShape(name, "sphere", a, _unit_quat(), size, None, volume, 2.0 * radius)
    return GeomShape(
        name,
        "capsule",
        0.5 * (a + b),
        _quat_z_to(axis / length),
        np.array([radius, 0.5 * length, 0.0]),
        None,
        volume,
        2.0 * radius,
    )


def _mesh(name: str, points: FloatArray, part: ConvexPart) -> GeomShape:
    """A convex mesh geom of ``points`` (SI, in the body frame); MuJoCo takes their hull."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(points)
    except QhullError:
        raise InputError(
            f"{part.name or name} is flat or degenerate: the simulator needs a solid with volume"
        ) from None
    vertices = points[hull.vertices]
    # the width is the least extent along a facet normal (exact for a polytope's hull)
    extents = vertices @ hull.equations[:, :3].T
    width = float(np.min(extents.max(axis=0) - extents.min(axis=0)))
    return GeomShape(
        name, "mesh", np.zeros(3), _unit_quat(), np.zeros(3), vertices, float(hull.volume), width
    )


def _ball(radius: float) -> float:
    return float(4.0 / 3.0 * np.pi * radius**3)


def _unit_quat() -> FloatArray:
    return np.array([1.0, 0.0, 0.0, 0.0])


def _quat_z_to(direction: FloatArray) -> FloatArray:
    """The quaternion turning +z onto the unit ``direction`` (shortest arc)."""
    w = 1.0 + float(direction[2])
    if w < 1e-12:
        return np.array([0.0, 1.0, 0.0, 0.0])
    q = np.array([w, -direction[1], direction[0], 0.0])
    return np.asarray(q / np.linalg.norm(q))
