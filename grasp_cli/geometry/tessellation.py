"""Triangle meshes of convex parts, from their support functions (for pictures and 3D scenes).

A convex set is the intersection of its support half-spaces ``z·x ≤ h(z)``; with a dense set of
directions z their intersection is a close outer approximation, whose hull gives the triangles.
"""

from __future__ import annotations

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.geometry.parts import ConvexPart
from grasp_cli.geometry.support_distance import fibonacci_directions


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
