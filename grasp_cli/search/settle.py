"""Contacts settled on a mesh's own triangles.

A mesh part is searched on convex pieces grown to hold its triangles (see
:func:`grasp_cli.geometry.mesh.contain_mesh`), so where a fingertip first touches the pieces it
has not yet reached the true surface: the true contact lies further along the finger's closing
motion, by up to the model's ``inside`` surface error. Each such root moves there: the finger
closes on ``f(β)``, the distance from the tip to the triangles (a ball's from its centre less its
radius; any other tip's from its core less its rounding, by coal), positive while the tip is
apart from the true surface. Newton steps (the rate is ``n · v``, n the outward normal at the
nearest points and v the velocity of the tip's nearest point), each capped so that no point of
the tip moves more than ``|f|`` and a quarter of the tip's rounding (or a fortieth of its size),
so it never passes through the surface, until ``f`` is within ``tol.root_residual``; a step that
lands in overlap brackets the root, which the Illinois method
(:func:`grasp_cli.roots.refine_roots`) closes. The contact is then the surface's nearest point and
the normal the outward one there: on the mesh, exactly.

A root whose finger closes past the model's surface error without touching the triangles (it
slid through a bridge of the pieces, or grazed them) is dropped: the finger does not meet the
object there.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple, Protocol

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray, IntArray
from grasp_cli.geometry.parts import ConvexPart, Polytope, Segment, Sphere
from grasp_cli.geometry.support_distance import fibonacci_directions
from grasp_cli.geometry.true_surface import TrueSurface
from grasp_cli.geometry.union import UnionObject
from grasp_cli.hand.chains import Finger
from grasp_cli.roots import refine_roots
from grasp_cli.tolerances import tol, within_rounding

#: Newton steps from the free side before a root is given up
MAX_STEPS = 60
#: support directions of the hull that stands for a curved tip's core (frustum, ellipsoid)
CORE_DIRECTIONS = 2562


@dataclass(frozen=True)
class TrueObject:
    """The true surfaces of an object's mesh parts, and which convex part stands for which
    (``surface[k]``: the index of part k's surface, −1 for a part that is its own truth)."""

    surfaces: tuple[TrueSurface, ...]
    surface: IntArray  # (parts,)
    reach: FloatArray  # (surfaces,) how far past the model a true contact may lie
    #: (surfaces,) how far the model stands out of each surface at most (its surface_error's
    #: inside); None: not measured
    stands_out: FloatArray | None = None

    def any(self) -> bool:
        return bool(len(self.surfaces))


def settle_roots(
    truth: TrueObject,
    finger: Finger,
    rotation: FloatArray,
    position: FloatArray,
    beta: FloatArray,
    part: IntArray,
    extra: FloatArray | None = None,
) -> Marched:
    """Roots of a finger on the model moved to the true surfaces of the parts they touch.

    rotation (n, 3, 3), position (n, 3) hand poses; beta (n,) the model's roots; part (n,) the
    convex part touched; extra (n,) how much further than the model's error each may travel
    -> :class:`Marched`: β, contact point, outward normal, which roots are kept (those on a part
    that is its own truth are unchanged; their point and normal NaN) and which are borderline
    """
    n = len(beta)
    out_beta = beta.copy()
    point = np.full((n, 3), np.nan)
    normal = np.full((n, 3), np.nan)
    kept = np.ones(n, dtype=bool)
    borderline = np.zeros(n, dtype=bool)
    which = truth.surface[part] if n else np.zeros(0, dtype=np.intp)
    for s, surface in enumerate(truth.surfaces):
        rows = np.flatnonzero(which == s)
        if not len(rows):
            continue
        query = _TipQuery(finger.tip_shape, surface)
        reach = truth.reach[s] if extra is None else truth.reach[s] + extra[rows]
        m = march(query, finger, rotation[rows], position[rows], beta[rows], reach)
        out_beta[rows], point[rows], normal[rows], kept[rows] = m.beta, m.point, m.normal, m.touches
        borderline[rows] = m.borderline
    return Marched(out_beta, point, normal, kept, borderline)


def _rounding_and_size(tip: ConvexPart) -> tuple[float, float]:
    """A tip's spherical rounding (a ball's radius and extension) and the diagonal of its
    bounding box."""
    rounding = float(tip.extension) + (float(tip.radius) if isinstance(tip, Sphere) else 0.0)
    lo, hi = tip.bounding_box()
    return rounding, float(np.linalg.norm(hi - lo))


class _TipQuery:
    """The distance from a fingertip (placed by its link's pose in O) to a true surface: for a
    ball, from its centre (the point query of :class:`TrueSurface`); for any other tip, from its
    core (a convex hull: exact for polytopes, a capsule for a capsule, the hull of 2,562 support
    points for a frustum or an ellipsoid patch, within 1e−3 of its size) by coal's distance to
    the triangles' hierarchy; the tip's rounding comes off the core's distance."""

    def __init__(self, tip: ConvexPart, surface: TrueSurface) -> None:
        self.surface = surface
        self.ball = isinstance(tip, Sphere)
        self.rounding, self.size = _rounding_and_size(tip)
        self.centre = np.asarray(tip.position, dtype=np.float64)  # in the link's frame
        self.offset = np.eye(4)  # the coal shape's frame in the link's frame
        if not self.ball:
            self.geometry = _coal_core(tip, self.offset)
        self.scale = max(surface.diameter, self.size)  # lengths converge relative to it

    def __call__(
        self, rotation: FloatArray, position: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Tip links at n poses in O -> f (n,) (distance less the rounding), the surface's
        nearest point (n, 3), the outward normal there (n, 3), the tip's nearest core point"""
        if self.ball:
            centre = position + np.einsum("nij,j->ni", rotation, self.centre)
            distance, nearest, _ = self.surface.nearest(centre)
            u = (centre - nearest) / np.maximum(distance, 1e-300)[:, None]
            return distance - self.rounding, nearest, u, centre
        import coal

        n = len(position)
        distance, nearest, normal, tip_point = (
            np.empty(n), np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
        )  # fmt: skip
        placed = coal.Transform3s()
        tip = coal.CollisionObject(self.geometry, placed)
        mesh = coal.CollisionObject(self.surface.bvh, self.surface.placement())
        request, result = coal.DistanceRequest(), coal.DistanceResult()
        request.gjk_tolerance = 1e-12
        rot = rotation @ self.offset[:3, :3]
        pos = position + rotation @ self.offset[:3, 3]
        for i in range(n):
            placed.setRotation(np.ascontiguousarray(rot[i]))
            placed.setTranslation(np.ascontiguousarray(pos[i]))
            tip.setTransform(placed)
            result.clear()
            distance[i] = coal.distance(tip, mesh, request, result)
            tip_point[i] = result.getNearestPoint1()
            nearest[i] = result.getNearestPoint2()
            normal[i] = -np.asarray(result.normal)  # coal's points from the tip to the mesh
        return distance - self.rounding, nearest, normal, tip_point


def _coal_core(tip: ConvexPart, offset: FloatArray) -> Any:
    """coal's shape of a tip's core in the tip link's frame (``offset`` is set to where the
    shape's own frame is, for shapes coal builds about their centre)."""
    import coal

    if isinstance(tip, Segment):
        a, b = (tip.position + e @ tip.rotation.T for e in np.asarray(tip.ends))
        axis = b - a
        length = float(np.linalg.norm(axis))
        if length > 0.0:
            z = axis / length
            x = np.cross(z, np.eye(3)[int(np.argmin(np.abs(z)))])
            x /= np.linalg.norm(x)
            offset[:3, :3] = np.column_stack([x, np.cross(z, x), z])
        offset[:3, 3] = 0.5 * (a + b)
        return coal.Capsule(0.0, 0.5 * length)
    if isinstance(tip, Polytope):
        points = tip.position + tip.hull_vertices @ tip.rotation.T
    else:
        points = tip.core_support_point(fibonacci_directions(CORE_DIRECTIONS))
    vertices = coal.StdVec_Vec3s()
    for v in points:
        vertices.append(np.asarray(v, dtype=np.float64))
    return coal.Convex.convexHull(vertices, False, "")


def _link_poses(
    finger: Finger, rotation: FloatArray, position: FloatArray, beta: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The tip link's pose in O at each β. -> (n, 3, 3), (n, 3)"""
    link_rot, link_pos = finger.link_poses(beta)
    return rotation @ link_rot, position + np.einsum("nij,nj->ni", rotation, link_pos)


def _speeds(
    finger: Finger,
    rotation: FloatArray,
    position: FloatArray,
    beta: FloatArray,
    points: FloatArray,
    size: float,
) -> tuple[FloatArray, FloatArray]:
    """How points fixed to the tip link (in O) move as β grows, and the most any point of the
    tip does (|dp/dβ| + ‖dR/dβ‖_F · size). -> (n, 3), (n,)"""
    step = 1e-7 * max(finger.beta_hi - finger.beta_lo, 1e-300)
    rot0, pos0 = _link_poses(finger, rotation, position, beta)
    local = np.einsum("nji,nj->ni", rot0, points - pos0)
    ends = [_link_poses(finger, rotation, position, beta + d) for d in (step, -step)]
    (r1, p1), (r2, p2) = ends
    velocity = (
        p1 + np.einsum("nij,nj->ni", r1, local) - p2 - np.einsum("nij,nj->ni", r2, local)
    ) / (2.0 * step)
    bound = (np.linalg.norm(p1 - p2, axis=1) + np.linalg.norm(r1 - r2, axis=(1, 2)) * size) / (
        2.0 * step
    )
    return velocity, np.maximum(bound, np.linalg.norm(velocity, axis=1))


class TipQuery(Protocol):
    """A fingertip's distance to a surface, as :func:`march` needs it: called with the tip
    link's poses in O, it gives f (n,) (apart > 0), the surface's nearest point (n, 3), the
    outward normal there (n, 3) and the tip's nearest point (n, 3); ``size`` is the tip's,
    ``rounding`` its spherical extension, ``scale`` the length f converges relative to."""

    size: float
    rounding: float
    scale: float

    def __call__(
        self, rotation: FloatArray, position: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]: ...


class ModelQuery:
    """A fingertip's signed distance to the planning model, as :func:`march` needs it."""

    def __init__(self, obj: UnionObject, tip: ConvexPart) -> None:
        self.obj, self.tip = obj, tip
        self.ball = isinstance(tip, Sphere)
        self.rounding, self.size = _rounding_and_size(tip)
        self.scale = max(2.0 * obj.bounding_radius, self.size)

    def __call__(
        self, rotation: FloatArray, position: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        if self.ball:
            centre = position + np.einsum("nij,j->ni", rotation, self.tip.position)
            sd, normal, _ = self.obj.signed_distance(centre)
            return (
                sd - self.rounding,
                centre - sd[:, None] * normal,
                normal,
                (centre - self.rounding * normal),
            )
        rho, normal, point, _ = self.obj.tip_distance(self.tip, rotation, position)
        return rho, point, normal, point + rho[:, None] * normal


def march(
    query: TipQuery,
    finger: Finger,
    rotation: FloatArray,
    position: FloatArray,
    beta0: FloatArray,
    reach: float | FloatArray,
) -> Marched:
    """A finger closed (or opened) from β0 until its tip touches the surface of ``query``, at n
    hand poses, as the module's docstring says; a tip whose link moves more than ``reach`` (n,)
    or a scalar, plus twice the tip's size, or leaves the finger's bounds, is lost.

    A march is borderline (:mod:`grasp_cli.search.borderline`) where its first step's direction
    is taken on a rate within rounding of 0 (the closing motion tangent to the surface: either
    way may be taken, and they end far apart), where it comes within rounding of the finger's
    bounds or of the distance at which it is given up, or where it runs out of steps.
    rotation (n, 3, 3), position (n, 3), beta0 (n,) -> see :class:`Marched`"""
    n = len(beta0)
    scale = query.scale
    thickness = 0.25 * max(query.rounding, 0.1 * query.size)  # a step's overshoot at most
    beta = beta0.copy()
    _, start = _link_poses(finger, rotation, position, beta0)
    limit = np.broadcast_to(np.asarray(reach, dtype=np.float64), (n,)) + 2.0 * query.size
    closing = np.zeros(n)  # the sign of the β step that moves the tip into the object
    state = np.zeros(n, dtype=np.int8)  # 0 marching, 1 converged, 2 bracketed, 3 lost
    last_beta, last_f = beta.copy(), np.full(n, np.nan)
    # the surface's nearest point and normal where each march last asked the query: every
    # march ends at a β it asked (a step is taken only after a query; a bracket ends at its last
    # guess), but one that ran out of steps, which is asked again
    at_point, at_normal = np.full((n, 3), np.nan), np.full((n, 3), np.nan)
    borderline = np.zeros(n, dtype=bool)
    span = finger.beta_hi - finger.beta_lo
    for step in range(MAX_STEPS):
        rows = np.flatnonzero(state == 0)
        if not len(rows):
            break
        link_rot, link_pos = _link_poses(finger, rotation[rows], position[rows], beta[rows])
        f, nearest, normal, tip_point = query(link_rot, link_pos)
        at_point[rows], at_normal[rows] = nearest, normal
        velocity, fastest = _speeds(
            finger, rotation[rows], position[rows], beta[rows], tip_point, query.size
        )
        rate = np.sum(normal * velocity, axis=1)  # df/dβ
        if step == 0:
            closing[rows] = np.where(rate < 0.0, 1.0, -1.0)
            borderline[rows] |= within_rounding(rate / np.maximum(fastest, 1e-300), 0.0, 1.0)
        converged = np.abs(f) <= tol.root_residual * max(1.0, scale)
        crossed = np.isfinite(last_f[rows]) & (np.sign(f) != np.sign(last_f[rows])) & ~converged
        travel = np.linalg.norm(link_pos - start[rows], axis=1)
        low, high = finger.beta_lo - tol.root, finger.beta_hi + tol.root
        gone = ((travel > limit[rows]) | (beta[rows] < low) | (beta[rows] > high)) & ~(
            converged | crossed
        )
        borderline[rows] |= ~(converged | crossed) & (
            within_rounding(travel, limit[rows], scale) | within_rounding(beta[rows], low, span)
            | within_rounding(beta[rows], high, span)
        )  # fmt: skip
        state[rows[converged]] = 1
        state[rows[crossed]] = 2
        state[rows[gone]] = 3
        go = state[rows] == 0
        r = rows[go]
        last_beta[r], last_f[r] = beta[r], f[go]
        # toward f = 0: closing while apart, opening while overlapping; Newton's step where it
        # points that way, capped so no point of the tip moves more than |f| + a quarter of it
        direction = closing[r] * np.sign(f[go])
        with np.errstate(divide="ignore", invalid="ignore"):
            toward = -f[go] / rate[go]
        newton = np.where(np.sign(toward) == direction, np.abs(toward), np.inf)
        cap = (np.abs(f[go]) + thickness) / np.maximum(fastest[go], 1e-300)
        beta[r] = beta[r] + direction * np.minimum(np.nan_to_num(newton, nan=np.inf), cap)
    borderline |= state == 0  # out of steps: one step more or less could have ended it
    stale = np.flatnonzero(state == 0)
    state[stale] = 3
    idx = np.flatnonzero(state == 2)
    if len(idx):

        def f_of(b: FloatArray, rows: IntArray) -> FloatArray:
            at = idx[rows]
            f, at_point[at], at_normal[at], _ = query(
                *_link_poses(finger, rotation[at], position[at], b)
            )
            return f

        f_now = f_of(beta[idx], np.arange(len(idx)))
        low_is_now = beta[idx] <= last_beta[idx]
        lo = np.where(low_is_now, beta[idx], last_beta[idx])
        hi = np.where(low_is_now, last_beta[idx], beta[idx])
        f_lo = np.where(low_is_now, f_now, last_f[idx])
        f_hi = np.where(low_is_now, last_f[idx], f_now)
        beta[idx] = refine_roots(f_of, lo, hi, f_lo, f_hi)
    if len(stale):
        _, at_point[stale], at_normal[stale], _ = query(
            *_link_poses(finger, rotation[stale], position[stale], beta[stale])
        )
    return Marched(beta, at_point, at_normal, state != 3, borderline)


class Marched(NamedTuple):
    """Where n fingers closing on a surface stopped: β (n,), the surface's contact point
    (n, 3), the outward normal there (n, 3), which touch it (n,), and which marches took a
    borderline decision (n,)."""

    beta: FloatArray
    point: FloatArray
    normal: FloatArray
    touches: BoolArray
    borderline: BoolArray
