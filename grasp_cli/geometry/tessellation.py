"""Triangle meshes of convex parts, from their support functions (for pictures and 3D scenes),
and of the scene around the object.

A convex set is the intersection of its support half-spaces ``z·x ≤ h(z)``; with a dense set of
directions z their intersection is a close outer approximation, whose hull gives the triangles.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.geometry.parts import ConvexPart
from grasp_cli.geometry.support_distance import fibonacci_directions

if TYPE_CHECKING:
    from grasp_cli.geometry.union import UnionObject
    from grasp_cli.search.scene import Scene


def part_mesh(part: ConvexPart, directions: int = 1500) -> tuple[FloatArray, FloatArray]:
    """Vertices (v, 3) and triangles (t, 3) int of a part, in the object frame."""
    from scipy.optimize import linprog
    from scipy.spatial import ConvexHull, HalfspaceIntersection

    z = fibonacci_directions(directions)
    h = part.support(z)
    # An interior point: the centre of the largest ball inside (Chebyshev centre), by LP.
    cost = np.r_[0.0, 0.0, 0.0, -1.0]
    res = linprog(
        cost,
        A_ub=np.hstack([z, np.ones((len(z), 1))]),
        b_ub=h,
        bounds=[(None, None)] * 3 + [(0, None)],
        method="highs",
    )
    centre = res.x[:3]
    spaces = np.hstack([z, -h[:, None]])
    vertices = HalfspaceIntersection(spaces, centre).intersections
    hull = ConvexHull(vertices)
    return np.asarray(vertices), np.asarray(hull.simplices)


def ball_mesh(centre: FloatArray, radius: float, n: int = 400) -> tuple[FloatArray, FloatArray]:
    """A ball as a triangulated sphere. returns vertices (v, 3), triangles (t, 3)"""
    from scipy.spatial import ConvexHull

    points = fibonacci_directions(n)
    return centre + radius * points, np.asarray(ConvexHull(points).simplices)


#: a drawn table reaches this many of the object's sizes from under its middle
TABLE_REACH = 0.8


def scene_meshes(scene: Scene, obj: UnionObject) -> dict[str, tuple[FloatArray, FloatArray]]:
    """What stands around the object, as meshes to draw, by name: the table as a square of its
    plane under the object (its parts' bounding boxes), each of the scene's bodies as its own
    mesh (:func:`part_mesh`)."""
    from grasp_cli.geometry.transforms import tangent_basis

    out = {}
    points = np.array([c for p in obj.parts for c in p.bounding_box()])
    if scene.table is not None and len(points):
        n = np.asarray(scene.table.normal, dtype=np.float64)
        middle = 0.5 * (points.min(axis=0) + points.max(axis=0))
        middle = middle - (middle @ n - scene.table.height) * n  # onto the plane
        reach = TABLE_REACH * float(np.max(np.ptp(points, axis=0)))
        e1, e2 = (e[0] for e in tangent_basis(n[None, :]))
        square = ((-1, -1), (1, -1), (1, 1), (-1, 1))
        corners = np.array([middle + reach * (a * e1 + b * e2) for a, b in square])
        out["table"] = (corners, np.array([[0, 1, 2], [0, 2, 3]]))
    if scene.bodies is not None:
        for part in scene.bodies.parts:
            out[f"body {part.name}"] = part_mesh(part)
    return out
