"""Signed distance between two convex sets that coal has (polytopes and cylinders) through coal
(the C++ GJK/EPA of the coal library).

Polytope pairs (boxes, mesh pieces, hulls of vertices; rounded or not) are what link bodies and
pad fingertips bring, by the hundred thousand, and URDF links bring cylinders beside them. coal
answers one pair in a few microseconds with the exact distance, the penetration depth and the
nearest points, where the project's own vectorised GJK (:mod:`grasp_cli.geometry.pair_distance`,
kept for the curved parts coal does not have: cones, frustums and ellipsoid patches) pays
numpy's overhead on every iteration and EPA row by row. The spherical extensions come off first,
as there, so both cores are plain convex sets. Every answer is checked against the project's own
support functions; where coal's normal does not confirm its value (a face pressed flat on a face,
where EPA's normal is loose), the directions that can be the optimum near it (facet normals and
edge cross products, for two polytopes) are tried before the answer is handed back.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray
from grasp_cli.geometry.parts import ConvexPart, Frustum, Polytope
from grasp_cli.geometry.placed_support import support_gap

#: coal's GJK and EPA stop this close to the optimum (tighter, GJK may stop early and report 0)
COAL_TOLERANCE = 1e-12
#: a pair whose distance disagrees with the support functions along its own normal by more than
#: this (relative to the sets' size) is handed back to the project's own GJK
CHECK = 1e-9

#: how far (rad) from coal's normal the candidate optima are sought where it does not confirm
CANDIDATE_ANGLE = 1e-2

#: coal shapes of the parts seen so far, by id (the part is kept alive with its shape), and the
#: point of the part's frame the shape is centred on
_SHAPES: dict[int, tuple[ConvexPart, Any, FloatArray]] = {}


def has_shape(part: ConvexPart) -> bool:
    """Whether coal has the part's core: a polytope, or a frustum of equal radii (a cylinder)."""
    if isinstance(part, Polytope):
        return True
    return isinstance(part, Frustum) and part.radii[0] == part.radii[1] > 0.0


def _shape(part: ConvexPart) -> tuple[Any, FloatArray]:
    """The coal shape of a part's core, and where in the part's frame it is centred (coal's
    cylinder stands on its middle)."""
    known = _SHAPES.get(id(part))
    if known is not None and known[0] is part:
        return known[1], known[2]
    import coal

    if isinstance(part, Polytope):
        points = coal.StdVec_Vec3s()
        for vertex in part.hull_vertices:
            points.append(np.asarray(vertex, dtype=np.float64))
        shape: Any = coal.Convex.convexHull(points, False, "")
        centre = np.zeros(3)
    else:
        assert isinstance(part, Frustum) and has_shape(part)
        low, high = part.heights
        shape = coal.Cylinder(float(part.radii[0]), float(abs(high - low)))
        centre = np.array([0.0, 0.0, 0.5 * (low + high)])
    _SHAPES[id(part)] = (part, shape, centre)
    return shape, centre


def _transform(rotation: FloatArray, translation: FloatArray) -> Any:
    import coal

    out = coal.Transform3s()
    out.setRotation(np.ascontiguousarray(rotation))
    out.setTranslation(np.ascontiguousarray(translation))
    return out


def polytope_distance(
    part: ConvexPart, tip: ConvexPart, rotation: FloatArray, position: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, BoolArray]:
    """Core signed distance of ``part`` (placed in O) and ``tip`` placed at n poses (its points
    are ``position + rotation @ x``), both sets coal has (:func:`has_shape`), with the normal
    (out of the part, into the tip) and the nearest points, all in O; and whether each answer is
    confirmed: ρ equals the support-function value ``−(h_part(n) + h_tip(−n))`` along its own
    normal n (a lower bound on ρ for any n, attained at the optimum) and, apart, the nearest
    points' distance (an upper bound). An overlap is confirmed only between two polytopes, where
    EPA is exact.

    rotation (n, 3, 3), position (n, 3) -> ρ (n,), normal (n, 3), part point, tip point (n, 3),
    confirmed (n,)
    """
    import coal

    n = len(position)
    (part_shape, part_centre), (tip_shape, tip_centre) = _shape(part), _shape(tip)
    solve = coal.ComputeDistance(part_shape, tip_shape)
    request = coal.DistanceRequest()
    request.gjk_tolerance = COAL_TOLERANCE
    request.epa_tolerance = COAL_TOLERANCE
    result = coal.DistanceResult()
    fixed = _transform(part.rotation, part.position + part.rotation @ part_centre)
    moving = coal.Transform3s()
    tip_rot = rotation @ tip.rotation
    tip_pos = position + rotation @ (tip.position + tip.rotation @ tip_centre)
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
    failed = ~(np.abs(rho) < np.finfo(np.float64).max)  # EPA gave up: −DBL_MAX, points unset
    rho[failed], normal[failed], a[failed], b[failed] = np.nan, np.nan, np.nan, np.nan
    ok = _confirmed(part, tip, rotation, position, rho, normal, a, b)
    again = np.flatnonzero(~ok & np.isfinite(rho))
    if len(again) and isinstance(part, Polytope) and isinstance(tip, Polytope):
        # EPA's normal is loose at a face pressed on a face: try the exact candidates
        better, found = _candidate_normals(part, tip, rotation[again], position[again],
                                           rho[again], normal[again])  # fmt: skip
        normal[again[found]] = better[found]
        ok[again] = _confirmed(part, tip, rotation[again], position[again], rho[again],
                               normal[again], a[again], b[again])  # fmt: skip
    return rho, normal, a, b, ok


def _candidate_normals(
    part: Polytope,
    tip: Polytope,
    rotation: FloatArray,
    position: FloatArray,
    rho: FloatArray,
    normal: FloatArray,
) -> tuple[FloatArray, BoolArray]:
    """Where coal's normal does not confirm its value, the best of the directions that can be
    the optimum: two polytopes' signed distance is attained along a facet normal of their
    Minkowski difference, which is a facet normal of either or the cross product of an edge of
    each. Those within ``CANDIDATE_ANGLE`` of coal's normal are tried (the support functions
    give each a lower bound on ρ; the best is kept where it is better than coal's own).
    rotation (n, 3, 3), position (n, 3), rho (n,), normal (n, 3) -> normals (n, 3), which
    improved (n,)"""
    cos, sin = np.cos(CANDIDATE_ANGLE), np.sin(CANDIDATE_ANGLE)
    out, improved = normal.copy(), np.zeros(len(rho), dtype=bool)
    part_normals = part.facet_planes[:, :3] @ part.rotation.T
    part_edges = _edges(part.triangles) @ part.rotation.T
    own_edges = _edges(tip.triangles)  # in the tip's frame, turned per row below
    for i in range(len(rho)):
        n = normal[i] / np.linalg.norm(normal[i])
        turn = rotation[i] @ tip.rotation
        tip_edges = own_edges @ turn.T
        # the tip's facets face out of it, so into the part: turned to point into the tip
        facets = np.vstack([part_normals, -(tip.facet_planes[:, :3] @ turn.T)])
        e_p = part_edges[np.abs(part_edges @ n) < sin]
        e_t = tip_edges[np.abs(tip_edges @ n) < sin]
        cross = np.cross(e_p[:, None, :], e_t[None, :, :]).reshape(-1, 3)
        length = np.linalg.norm(cross, axis=1)
        cross = cross[length > sin * sin] / length[length > sin * sin, None]
        cross *= np.where(cross @ n < 0.0, -1.0, 1.0)[:, None]
        u = np.vstack([facets, cross])
        u = u[u @ n > cos]
        if not len(u):
            continue
        count = len(u)
        gap = support_gap(part, tip, np.repeat(rotation[i : i + 1], count, axis=0),
                          np.repeat(position[i : i + 1], count, axis=0), u)  # fmt: skip
        own = support_gap(part, tip, rotation[i : i + 1], position[i : i + 1], n[None])[0]
        k = int(np.argmax(gap))
        if gap[k] > own:
            out[i], improved[i] = u[k], True
    return out, improved


def _edges(triangles: FloatArray) -> FloatArray:
    """The unit edge directions of a hull's triangles (each edge once per triangle). (t, 3, 3)
    -> (3t, 3)"""
    e = np.concatenate([triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 1],
                        triangles[:, 0] - triangles[:, 2]])  # fmt: skip
    return np.asarray(e / np.linalg.norm(e, axis=1, keepdims=True))


def _size(part: ConvexPart) -> float:
    """The longest side of the core's bounding box in its own frame."""
    if isinstance(part, Polytope):
        return float(np.ptp(part.hull_vertices, axis=0).max())
    assert isinstance(part, Frustum)
    return float(max(2.0 * max(part.radii), abs(part.heights[1] - part.heights[0])))


def _confirmed(
    part: ConvexPart,
    tip: ConvexPart,
    rotation: FloatArray,
    position: FloatArray,
    rho: FloatArray,
    normal: FloatArray,
    a: FloatArray,
    b: FloatArray,
) -> BoolArray:
    """Which answers agree with the support functions (see :func:`polytope_distance`)."""
    size = _size(part) + _size(tip)
    unit = np.linalg.norm(normal, axis=1)
    ok = np.isfinite(rho) & (np.abs(unit - 1.0) < 1e-9)
    n = normal / np.where(ok, unit, 1.0)[:, None]
    # the support functions include the extensions, ρ here is the cores'
    gap = support_gap(part, tip, rotation, position, n) + part.extension + tip.extension
    ok &= np.abs(rho - gap) <= CHECK * size
    apart = rho > CHECK * size
    ok &= ~apart | (np.abs(np.linalg.norm(b - a, axis=1) - rho) <= CHECK * size)
    if not (isinstance(part, Polytope) and isinstance(tip, Polytope)):
        # the support functions bound an overlap's ρ from below only; on a curved set EPA can
        # stop at a facet that is not the nearest (a deeper answer than the true one), so a
        # cylinder's overlaps are taken again
        ok &= apart
    return np.asarray(ok)
