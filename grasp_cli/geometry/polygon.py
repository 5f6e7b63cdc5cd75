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
    start = vertices
    edge = np.roll(vertices, -1, axis=0) - vertices  # (k, 2)
    length2 = np.sum(edge**2, axis=1)
    outward = np.stack([edge[:, 1], -edge[:, 0]], axis=1) / np.sqrt(length2)[:, None]
    rel = points[:, None, :] - start[None, :, :]  # (n, k, 2)
    side = np.einsum("nkd,kd->nk", rel, outward)  # > 0 outside the edge's line
    frac = np.clip(np.einsum("nkd,kd->nk", rel, edge) / length2, 0.0, 1.0)
    offset = rel - frac[..., None] * edge[None]  # point minus nearest point on each edge
    dist = np.linalg.norm(offset, axis=2)
    nearest = np.argmin(dist, axis=1)
    rows = np.arange(len(points))
    inside = np.all(side <= 0.0, axis=1)
    deepest = np.argmax(side, axis=1)
    sd = np.where(inside, side[rows, deepest], dist[rows, nearest])
    d = dist[rows, nearest][:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        from_point = offset[rows, nearest] / d
    use_edge = inside | (d[:, 0] < tol.zero_length)
    normal = np.where(use_edge[:, None], outward[deepest], from_point)
    return sd, normal
