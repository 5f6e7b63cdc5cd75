"""Signed distance between two polytopes through coal (the C++ GJK/EPA of the coal library).

Polytope pairs (boxes, mesh pieces, hulls of vertices; rounded or not) are what link bodies and
pad fingertips bring, by the hundred thousand. coal answers one pair in a few microseconds with
the exact distance, the penetration depth and the nearest points, where the project's own
vectorised GJK (:mod:`grasp_cli.geometry.pair_distance`, kept for the curved parts coal does not
have: frustums and ellipsoid patches) pays numpy's overhead on every iteration and EPA row by row.
The spherical extensions come off first, as there, so both cores are plain convex hulls.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray
from grasp_cli.geometry.parts import Polytope
from grasp_cli.geometry.placed_support import support_gap

#: coal's GJK and EPA stop this close to the optimum (tighter, GJK may stop early and report 0)
COAL_TOLERANCE = 1e-12
#: a pair whose distance disagrees with the support functions along its own normal by more than
#: this (relative to the sets' size) is handed back to the project's own GJK
CHECK = 1e-9

#: coal hulls of the polytopes seen so far, by id (the polytope is kept alive with its hull)
_HULLS: dict[int, tuple[Polytope, Any]] = {}


def _hull(part: Polytope) -> Any:
    """The coal convex hull of a polytope's core, in the polytope's own frame."""
    known = _HULLS.get(id(part))
    if known is not None and known[0] is part:
        return known[1]
    import coal

    points = coal.StdVec_Vec3s()
    for vertex in part.hull_vertices:
        points.append(np.asarray(vertex, dtype=np.float64))
    hull = coal.Convex.convexHull(points, False, "")
    _HULLS[id(part)] = (part, hull)
    return hull


def _transform(rotation: FloatArray, translation: FloatArray) -> Any:
    import coal

    out = coal.Transform3s()
    out.setRotation(np.ascontiguousarray(rotation))
    out.setTranslation(np.ascontiguousarray(translation))
    return out


def polytope_distance(
    part: Polytope, tip: Polytope, rotation: FloatArray, position: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, BoolArray]:
    """Core signed distance of ``part`` (placed in O) and ``tip`` placed at n poses (its points
    are ``position + rotation @ x``), with the normal (out of the part, into the tip) and the
    nearest points, all in O; and whether each answer is confirmed: ρ equals the support-function
    value ``−(h_part(n) + h_tip(−n))`` along its own normal n (a lower bound on ρ for any n,
    attained at the optimum) and, apart, the nearest points' distance.

    rotation (n, 3, 3), position (n, 3) -> ρ (n,), normal (n, 3), part point, tip point (n, 3),
    confirmed (n,)
    """
    import coal

    n = len(position)
    solve = coal.ComputeDistance(_hull(part), _hull(tip))
    request = coal.DistanceRequest()
    request.gjk_tolerance = COAL_TOLERANCE
    request.epa_tolerance = COAL_TOLERANCE
    result = coal.DistanceResult()
    fixed = _transform(part.rotation, part.position)
    moving = coal.Transform3s()
    tip_rot = rotation @ tip.rotation
    tip_pos = position + rotation @ tip.position
    rho = np.empty(n)
    normal, a, b = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    for i in range(n):
        moving.setRotation(tip_rot[i])
        moving.setTranslation(tip_pos[i])
        result.clear()
        rho[i] = solve(fixed, moving, request, result)
        normal[i] = result.normal
        a[i] = result.getNearestPoint1()
        b[i] = result.getNearestPoint2()
    return rho, normal, a, b, _confirmed(part, tip, rotation, position, rho, normal, a, b)


def _confirmed(
    part: Polytope,
    tip: Polytope,
    rotation: FloatArray,
    position: FloatArray,
    rho: FloatArray,
    normal: FloatArray,
    a: FloatArray,
    b: FloatArray,
) -> BoolArray:
    """Which answers agree with the support functions (see :func:`polytope_distance`)."""
    size = float(np.ptp(part.hull_vertices, axis=0).max() + np.ptp(tip.hull_vertices, axis=0).max())
    unit = np.linalg.norm(normal, axis=1)
    ok = np.isfinite(rho) & (np.abs(unit - 1.0) < 1e-9)
    n = normal / np.where(ok, unit, 1.0)[:, None]
    # the support functions include the extensions, ρ here is the cores'
    gap = support_gap(part, tip, rotation, position, n) + part.extension + tip.extension
    ok &= np.abs(rho - gap) <= CHECK * size
    apart = rho > CHECK * size
    ok &= ~apart | (np.abs(np.linalg.norm(b - a, axis=1) - rho) <= CHECK * size)
    return np.asarray(ok)
