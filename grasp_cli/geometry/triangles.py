"""Closest points on triangles to query points (vectorised over points and triangles)."""

from __future__ import annotations

import numpy as np

from grasp_cli.arrays import FloatArray


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.asarray(np.sum(a * b, axis=-1), dtype=np.float64)


def closest_points_on_triangles(points: FloatArray, triangles: FloatArray) -> FloatArray:
    """Closest point of triangle i to point i, by the Voronoi regions of the triangle.

    points    : (k, 3) float
    triangles : (k, 3, 3) float, corners a, b, c
    returns   : (k, 3) float
    """
    p = points
    a, b, c = (triangles[:, k, :] for k in range(3))
    ab, ac = b - a, c - a
    ap, bp, cp = p - a, p - b, p - c
    d1, d2 = _dot(ab, ap), _dot(ac, ap)
    d3, d4 = _dot(ab, bp), _dot(ac, bp)
    d5, d6 = _dot(ab, cp), _dot(ac, cp)
    vc = d1 * d4 - d3 * d2
    vb = d5 * d2 - d1 * d6
    va = d3 * d6 - d5 * d4
    with np.errstate(divide="ignore", invalid="ignore"):
        on_ab = a + (d1 / (d1 - d3))[..., None] * ab
        on_ac = a + (d2 / (d2 - d6))[..., None] * ac
        on_bc = b + ((d4 - d3) / ((d4 - d3) + (d5 - d6)))[..., None] * (c - b)
        denom = va + vb + vc
        face = a + (vb / denom)[..., None] * ab + (vc / denom)[..., None] * ac
    shape = d1.shape
    conditions = [
        (d1 <= 0) & (d2 <= 0),
        (d3 >= 0) & (d4 <= d3),
        (vc <= 0) & (d1 >= 0) & (d3 <= 0),
        (d6 >= 0) & (d5 <= d6),
        (vb <= 0) & (d2 >= 0) & (d6 <= 0),
        (va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0),
    ]
    choices = [np.broadcast_to(x, shape + (3,)) for x in (a, b, on_ab, c, on_ac, on_bc)]
    out = np.broadcast_to(face, shape + (3,)).copy()
    chosen = np.zeros(shape, dtype=bool)
    for cond, value in zip(conditions, choices, strict=True):
        take = cond & ~chosen
        out[take] = value[take]
        chosen |= take
    return out
