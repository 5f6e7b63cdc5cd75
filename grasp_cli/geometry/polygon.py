"""Signed distance from points to a convex polygon in the plane (vectorised).

Used by the frustum, whose meridian section is a symmetric trapezoid.
"""

from __future__ import annotations

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.tolerances import tol


def polygon_signed_distance(
    vertices: FloatArray, points: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Signed distance (negative inside) and outward unit normal at the nearest boundary point.

    vertices : (k, 2) float, counter-clockwise, convex
    points   : (n, 2) float
    returns  : sd (n,) float, normal (n, 2) float
    """
    vx, vy = vertices[:, 0], vertices[:, 1]
    ex, ey = np.roll(vx, -1) - vx, np.roll(vy, -1) - vy  # edges (k,)
    length2 = ex * ex + ey * ey
    length = np.sqrt(length2)
    nx, ny = ey / length, -ex / length  # outward normals of a counter-clockwise polygon
    rx = points[:, 0, None] - vx  # (n, k)
    ry = points[:, 1, None] - vy
    side = rx * nx + ry * ny  # > 0 outside the edge's line
    frac = np.clip((rx * ex + ry * ey) / length2, 0.0, 1.0)
    ox, oy = rx - frac * ex, ry - frac * ey  # point minus nearest point on each edge
    dist2 = ox * ox + oy * oy
    rows = np.arange(len(points))
    nearest = np.argmin(dist2, axis=1)
    deepest = np.argmax(side, axis=1)
    d = np.sqrt(dist2[rows, nearest])
    inside = side[rows, deepest] <= 0.0
    # outside, nearest to the inside of an edge: that edge's normal and the distance to its line
    # (the difference to the nearest point has no direction to speak of when it is tiny)
    on_edge = ~inside & (frac[rows, nearest] > 0.0) & (frac[rows, nearest] < 1.0)
    edge = np.where(inside, deepest, nearest)
    sd = np.where(inside | on_edge, side[rows, edge], d)
    use_edge = inside | on_edge | (d < tol.zero_length)
    safe = np.where(use_edge, 1.0, d)
    normal = np.where(
        use_edge[:, None],
        np.stack([nx[edge], ny[edge]], axis=1),
        np.stack([ox[rows, nearest], oy[rows, nearest]], axis=1) / safe[:, None],
    )
    return sd, normal
