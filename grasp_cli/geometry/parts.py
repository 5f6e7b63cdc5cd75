"""Convex parts: support functions and closed-form signed distances from points.

Every part is a compact convex set given in its own frame, placed in the object frame by a rigid
pose ``x_O = position + rotation @ x_part``, and optionally rounded by a spherical extension
(the Minkowski sum with a ball of radius ``extension``). Its support function and the signed
distance from points follow the rules of the support-function calculus:

- placement:  ``h(z) = position·z + h_part(rotationᵀ z)``
- extension:  ``h(z) + r|z|`` and ``sd(x) - r``

Signed distances are positive outside, the negated depth inside; normals are outward unit vectors at
the nearest boundary point (the maximiser of ``z·x - h(z)`` over unit z).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from grasp_cli.arrays import FloatArray, IntArray, first_of_runs, row_chunks
from grasp_cli.errors import InputError
from grasp_cli.geometry.ellipse import nearest_on_ellipse, nearest_on_ellipsoid
from grasp_cli.geometry.polygon import polygon_signed_distance
from grasp_cli.geometry.triangles import closest_points_on_triangles
from grasp_cli.tolerances import tol


@dataclass(frozen=True, kw_only=True)
class ConvexPart(ABC):
    """A placed, optionally rounded convex part of an object."""

    name: str = ""
    position: FloatArray = field(default_factory=lambda: np.zeros(3))
    rotation: FloatArray = field(default_factory=lambda: np.eye(3))
    extension: float = 0.0

    kind: str = "part"

    def support(self, z: FloatArray) -> FloatArray:
        """Support function in the object frame. z : (n, 3) -> (n,)"""
        local = z @ self.rotation  # rows are rotationᵀ z
        h = z @ self.position + self._local_support(local)
        return np.asarray(h + self.extension * np.linalg.norm(z, axis=1), dtype=np.float64)

    def bounding_box(self) -> tuple[FloatArray, FloatArray]:
        """The axis-aligned bounding box (from the support function in ±x, ±y, ±z), in the
        part's frame of reference. returns lo (3,), hi (3,)"""
        h = self.support(np.vstack([np.eye(3), -np.eye(3)]))
        return -h[3:], h[:3]

    def support_point(self, z: FloatArray) -> FloatArray:
        """A point of the part where ``z·x`` is largest (the middle of a face or edge when the
        maximum is not unique). z : (n, 3) nonzero -> (n, 3), object frame"""
        unit_z = z / np.linalg.norm(z, axis=1, keepdims=True)
        return np.asarray(self.core_support_point(unit_z) + self.extension * unit_z)

    def core_support_point(self, z: FloatArray) -> FloatArray:
        """Support point of the placed part without its spherical extension.

        z : (n, 3) nonzero -> (n, 3), object frame"""
        unit_z = z / np.linalg.norm(z, axis=1, keepdims=True)
        local = self._local_support_point(unit_z @ self.rotation)
        return np.asarray(self.position + local @ self.rotation.T)

    def _local_support_point(self, z: FloatArray) -> FloatArray:
        """Support points of the unplaced, unrounded part, for unit z. (n, 3) -> (n, 3)"""
        raise NotImplementedError(f"{self.kind} parts have no support points")

    def signed_distance(
        self, points: FloatArray, cutoff: float | FloatArray = np.inf
    ) -> tuple[FloatArray, FloatArray]:
        """Signed distance and outward normal. Where the distance is at least ``cutoff`` (scalar
        or per point) a part may stop at a lower bound that is itself at least ``cutoff`` (the
        normal is then that bound's direction). points : (n, 3) -> sd (n,), normal (n, 3)"""
        local = (points - self.position) @ self.rotation
        limit = np.broadcast_to(np.asarray(cutoff, dtype=np.float64) + self.extension, len(local))
        sd, normal = self._local_signed_distance_below(local, limit)
        return sd - self.extension, normal @ self.rotation.T

    def _local_signed_distance_below(
        self, points: FloatArray, cutoff: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """:meth:`_local_signed_distance`, which may stop at lower bounds ≥ ``cutoff`` (n,)."""
        return self._local_signed_distance(points)

    @abstractmethod
    def _local_support(self, z: FloatArray) -> FloatArray:
        """Support function of the unplaced, unrounded part. z : (n, 3) -> (n,)"""

    @abstractmethod
    def _local_signed_distance(self, points: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Signed distance of the unplaced, unrounded part. points : (n, 3) -> (n,), (n, 3)"""


@dataclass(frozen=True, kw_only=True)
class Sphere(ConvexPart):
    """A ball of ``radius`` centred at the part's origin."""

    radius: float
    kind: str = "sphere"

    def _local_support(self, z: FloatArray) -> FloatArray:
        return np.asarray(self.radius * np.linalg.norm(z, axis=1), dtype=np.float64)

    def _local_support_point(self, z: FloatArray) -> FloatArray:
        return self.radius * z

    def _local_signed_distance(self, points: FloatArray) -> tuple[FloatArray, FloatArray]:
        dist = np.linalg.norm(points, axis=1)
        safe = np.where(dist > tol.zero_length, dist, 1.0)
        normal = np.where(
            (dist > tol.zero_length)[:, None], points / safe[:, None], [0.0, 0.0, 1.0]
        )
        return dist - self.radius, normal


@dataclass(frozen=True, kw_only=True)
class Segment(ConvexPart):
    """The segment between ``ends[0]`` and ``ends[1]`` (part frame); rounded, a capsule."""

    ends: FloatArray  # (2, 3)
    kind: str = "segment"

    def _local_support(self, z: FloatArray) -> FloatArray:
        return np.asarray(np.max(z @ np.asarray(self.ends).T, axis=1), dtype=np.float64)

    def _local_support_point(self, z: FloatArray) -> FloatArray:
        ends = np.asarray(self.ends)
        values = z @ ends.T  # (n, 2)
        top = values >= values.max(axis=1, keepdims=True) - tol.vertex_merge
        return np.asarray((top @ ends) / top.sum(axis=1, keepdims=True))

    def _local_signed_distance(self, points: FloatArray) -> tuple[FloatArray, FloatArray]:
        a, b = np.asarray(self.ends)
        ab = b - a
        t = np.clip((points - a) @ ab / (ab @ ab), 0.0, 1.0)
        offset = points - (a + t[:, None] * ab)
        dist = np.linalg.norm(offset, axis=1)
        # on the segment itself: any direction normal to it
        side = np.eye(3)[int(np.argmin(np.abs(ab)))]
        side = side - (side @ ab) / (ab @ ab) * ab
        side /= np.linalg.norm(side)
        far = dist > tol.zero_length
        safe = np.where(far, dist, 1.0)
        return dist, np.where(far[:, None], offset / safe[:, None], side)


@dataclass(frozen=True, kw_only=True)
class Frustum(ConvexPart):
    """Convex hull of two circles on the part's z axis: radius ``radii[k]`` at ``heights[k]``.

    A cone when one radius is 0.
    """

    heights: tuple[float, float]
    radii: tuple[float, float]
    kind: str = "frustum"

    @property
    def section(self) -> FloatArray:
        """The meridian section (a symmetric trapezoid or triangle), counter-clockwise in (ρ, z).

        returns : (k, 2) float
        """
        (z_lo, r_lo), (z_hi, r_hi) = sorted(zip(self.heights, self.radii, strict=True))
        bottom = [(-r_lo, z_lo), (r_lo, z_lo)] if r_lo > 0 else [(0.0, z_lo)]
        top = [(r_hi, z_hi), (-r_hi, z_hi)] if r_hi > 0 else [(0.0, z_hi)]
        return np.array(bottom + top, dtype=np.float64)

    def _local_support(self, z: FloatArray) -> FloatArray:
        rho = np.hypot(z[:, 0], z[:, 1])
        return np.asarray(
            np.max(
                [h * z[:, 2] + r * rho for h, r in zip(self.heights, self.radii, strict=True)],
                axis=0,
            ),
            dtype=np.float64,
        )

    def _local_support_point(self, z: FloatArray) -> FloatArray:
        rho = np.hypot(z[:, 0], z[:, 1])
        values = np.stack(
            [h * z[:, 2] + r * rho for h, r in zip(self.heights, self.radii, strict=True)]
        )
        k = np.argmax(values, axis=0)
        radius, height = np.asarray(self.radii)[k], np.asarray(self.heights)[k]
        safe = np.where(rho > 1e-12, rho, 1.0)
        scale = np.where(rho > 1e-12, radius / safe, 0.0)  # along the axis: the cap's centre
        return np.stack([z[:, 0] * scale, z[:, 1] * scale, height], axis=1)

    def _local_signed_distance(self, points: FloatArray) -> tuple[FloatArray, FloatArray]:
        # The nearest boundary point lies in the meridian half-plane through the point.
        rho = np.hypot(points[:, 0], points[:, 1])
        sd, n2 = polygon_signed_distance(self.section, np.stack([rho, points[:, 2]], axis=1))
        on_axis = rho <= tol.zero_length
        safe = np.where(on_axis, 1.0, rho)
        ex = np.where(on_axis, 1.0, points[:, 0] / safe)  # on the axis any radial direction serves
        ey = np.where(on_axis, 0.0, points[:, 1] / safe)
        normal = np.stack([n2[:, 0] * ex, n2[:, 0] * ey, n2[:, 1]], axis=1)
        return sd, normal


@dataclass(frozen=True)
class Hull:
    """A convex hull as Qhull gives it: its vertices (indices into the points, Qhull's order),
    its triangles (index triples) and their planes (outward unit normal, offset).

    vertices (v,), simplices (t, 3) int, equations (t, 4)
    """

    vertices: IntArray
    simplices: IntArray
    equations: FloatArray


def qhull(points: FloatArray) -> Hull:
    """The convex hull of points (n, 3) by Qhull (scipy, imported only here: it is slow to
    import, and a cached mesh decomposition brings its hulls along)."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(points)
    except QhullError as exc:
        raise InputError(f"Qhull failed: {exc}") from exc
    return Hull(
        np.asarray(hull.vertices, dtype=np.intp),
        np.asarray(hull.simplices, dtype=np.intp),
        np.asarray(hull.equations, dtype=np.float64),
    )


@dataclass(frozen=True, kw_only=True)
class Polytope(ConvexPart):
    """Convex hull of ``vertices`` (part frame), computed once with Qhull."""

    vertices: FloatArray
    kind: str = "polytope"
    #: the hull of ``vertices`` when already known (:func:`qhull`'s answer, kept in a mesh's
    #: decomposition cache), so Qhull need not run again
    hull: Hull | None = field(default=None, repr=False, compare=False)
    _triangles: FloatArray = field(init=False, repr=False)
    _planes: FloatArray = field(init=False, repr=False)
    _hull_vertices: FloatArray = field(init=False, repr=False)
    _edges: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        verts = np.asarray(self.vertices, dtype=np.float64)
        if verts.ndim != 2 or verts.shape[1] != 3 or len(verts) < 4:
            raise InputError(
                f"polytope {self.name!r} needs at least 4 vertices of 3 coordinates, got shape "
                f"{verts.shape}"
            )
        centred = verts - verts.mean(axis=0)
        scale = max(float(np.abs(centred).max()), 1.0)
        if np.linalg.matrix_rank(centred, tol=tol.vertex_merge * scale) < 3:
            raise InputError(
                f"polytope {self.name!r}: its vertices lie in a plane or on a line, so they "
                "span no "
                "volume; give at least 4 affinely independent vertices"
            )
        hull = self.hull
        if hull is None:
            try:
                hull = qhull(verts)
            except InputError as exc:  # pragma: no cover - the rank check catches the usual ones
                raise InputError(f"polytope {self.name!r}: {exc}") from exc
        object.__setattr__(self, "_triangles", verts[hull.simplices])
        object.__setattr__(self, "_planes", hull.equations)
        object.__setattr__(self, "_hull_vertices", verts[hull.vertices])
        object.__setattr__(self, "_edges", edge_planes(self._triangles, self._planes))

    @property
    def hull_vertices(self) -> FloatArray:
        """The vertices of the hull (part frame). (v, 3)"""
        return self._hull_vertices

    @property
    def triangles(self) -> FloatArray:
        """The hull's triangles (part frame). (t, 3, 3)"""
        return self._triangles

    @property
    def facet_planes(self) -> FloatArray:
        """The triangles' planes (part frame): outward unit normal, offset. (t, 4)"""
        return self._planes

    @property
    def facet_edges(self) -> FloatArray:
        """Each triangle's in-plane edge planes, facing inward (:func:`edge_planes`). (t, 3, 4)"""
        return self._edges

    def _local_support(self, z: FloatArray) -> FloatArray:
        out = np.empty(len(z))
        for rows in row_chunks(len(z), len(self._hull_vertices)):
            out[rows] = np.max(z[rows] @ self._hull_vertices.T, axis=1)
        return out

    def _local_support_point(self, z: FloatArray) -> FloatArray:
        out = np.empty((len(z), 3))
        for rows in row_chunks(len(z), len(self._hull_vertices)):
            values = z[rows] @ self._hull_vertices.T  # (n, v)
            top = values >= values.max(axis=1, keepdims=True) - tol.vertex_merge
            out[rows] = (top @ self._hull_vertices) / top.sum(axis=1, keepdims=True)
        return out

    def _local_signed_distance(self, points: FloatArray) -> tuple[FloatArray, FloatArray]:
        return self._local_signed_distance_below(points, np.full(len(points), np.inf))

    def _local_signed_distance_below(
        self, points: FloatArray, cutoff: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """In row blocks, so no array grows with points × facets at once."""
        sd, normal = np.empty(len(points)), np.empty((len(points), 3))
        for rows in row_chunks(len(points), len(self._planes)):
            sd[rows], normal[rows] = hull_signed_distance(
                points[rows], self._planes, self._triangles, cutoff[rows], self._edges
            )
        return sd, normal


@dataclass(frozen=True, kw_only=True)
class EllipsoidPatch(ConvexPart):
    """The part of the ellipsoid x²/a² + y²/a_y² + z²/b² ≤ 1 between the parametric latitudes
    ``latitudes[0] ≤ γ ≤ latitudes[1]`` (the planes z = b sin γ), i.e. the convex hull of that band
    of the ellipsoid's surface: a barrel with flat ends when the cuts are inside (−π/2, π/2).
    Without ``a_y`` (the paper's case) the ellipsoid is one of revolution, a_y = a."""

    a: float  # semi-axis in x (and y when a_y is None)
    b: float  # semi-axis in z
    latitudes: tuple[float, float] = (-np.pi / 2, np.pi / 2)
    a_y: float | None = None  # semi-axis in y, when it differs from a
    kind: str = "ellipsoid_patch"

    @property
    def triaxial(self) -> bool:
        return self.a_y is not None and self.a_y != self.a

    def _xy_norm(self, z: FloatArray) -> FloatArray:
        """sqrt(a² z_x² + a_y² z_y²): the in-plane part of the support. z : (n, 3) -> (n,)"""
        a_y = self.a if self.a_y is None else self.a_y
        return np.asarray(np.hypot(self.a * z[:, 0], a_y * z[:, 1]), dtype=np.float64)

    @property
    def cuts(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """(height, rim radius) of the lower and upper cut."""
        lo, hi = self.latitudes
        return (self.b * np.sin(lo), self.a * np.cos(lo)), (
            self.b * np.sin(hi),
            self.a * np.cos(hi),
        )

    def _local_support(self, z: FloatArray) -> FloatArray:
        if self.triaxial:
            return self._triaxial_support(z)
        rho = np.hypot(z[:, 0], z[:, 1])
        a, b = self.a, self.b
        norm = np.sqrt((a * rho) ** 2 + (b * z[:, 2]) ** 2)
        with np.errstate(divide="ignore", invalid="ignore"):
            height = np.where(norm > 0, b * b * z[:, 2] / norm, 0.0)  # of the ellipsoid's point
        (z_lo, r_lo), (z_hi, r_hi) = self.cuts
        on_band = (height >= z_lo) & (height <= z_hi)
        rims = np.maximum(r_lo * rho + z_lo * z[:, 2], r_hi * rho + z_hi * z[:, 2])
        return np.asarray(np.where(on_band, norm, rims), dtype=np.float64)

    def _local_support_point(self, z: FloatArray) -> FloatArray:
        if self.triaxial:
            return self._triaxial_support_point(z)
        rho = np.hypot(z[:, 0], z[:, 1])
        a, b = self.a, self.b
        norm = np.sqrt((a * rho) ** 2 + (b * z[:, 2]) ** 2)
        safe = np.where(rho > 1e-12, rho, 1.0)
        ex, ey = (
            np.where(rho > 1e-12, z[:, 0] / safe, 0.0),
            np.where(rho > 1e-12, z[:, 1] / safe, 0.0),
        )
        r_band, z_band = a * a * rho / norm, b * b * z[:, 2] / norm
        (z_lo, r_lo), (z_hi, r_hi) = self.cuts
        on_band = (z_band >= z_lo) & (z_band <= z_hi)
        upper = r_hi * rho + z_hi * z[:, 2] >= r_lo * rho + z_lo * z[:, 2]
        r_rim, z_rim = np.where(upper, r_hi, r_lo), np.where(upper, z_hi, z_lo)
        r_pt = np.where(on_band, r_band, np.where(rho > 1e-12, r_rim, 0.0))
        z_pt = np.where(on_band, z_band, z_rim)
        return np.stack([r_pt * ex, r_pt * ey, z_pt], axis=1)

    def _local_signed_distance(self, points: FloatArray) -> tuple[FloatArray, FloatArray]:
        if self.triaxial:
            return self._triaxial_signed_distance(points)
        rho = np.hypot(points[:, 0], points[:, 1])
        z = points[:, 2]
        a, b = self.a, self.b
        (z_lo, r_lo), (z_hi, r_hi) = self.cuts
        q = nearest_on_ellipse(a, b, rho, np.abs(z))
        q_z = np.where(z < 0, -q[:, 1], q[:, 1])
        d_e = np.hypot(rho - q[:, 0], z - q_z)
        grad = np.stack([q[:, 0] / a**2, q_z / b**2], axis=1)
        grad /= np.linalg.norm(grad, axis=1, keepdims=True)
        inside_e = (rho / a) ** 2 + (z / b) ** 2 <= 1.0
        in_strip = (z >= z_lo) & (z <= z_hi)
        # Inside: the depth is the least of the depths in the ellipsoid and in the slab.
        depths = np.stack([d_e, z - z_lo, z_hi - z], axis=1)
        which = np.argmin(depths, axis=1)
        inner_normals = np.stack(
            [grad, np.tile([0.0, -1.0], (len(z), 1)), np.tile([0.0, 1.0], (len(z), 1))], axis=1
        )
        rows = np.arange(len(z))
        # Outside: the nearest of the arc (where its nearest point lies on the band) and the caps.
        cap_lo = np.stack([np.minimum(rho, r_lo), np.full_like(z, z_lo)], axis=1)
        cap_hi = np.stack([np.minimum(rho, r_hi), np.full_like(z, z_hi)], axis=1)
        p2 = np.stack([rho, z], axis=1)
        arc_ok = ~inside_e & (q_z >= z_lo) & (q_z <= z_hi)
        cand = np.stack(
            [
                np.where(arc_ok, d_e, np.inf),
                np.linalg.norm(p2 - cap_lo, axis=1),
                np.linalg.norm(p2 - cap_hi, axis=1),
            ],
            axis=1,
        )
        nearest = np.stack([np.stack([q[:, 0], q_z], axis=1), cap_lo, cap_hi], axis=1)
        pick = np.argmin(cand, axis=1)
        d_out = cand[rows, pick]
        offset = p2 - nearest[rows, pick]
        safe = np.where(d_out > tol.zero_length, d_out, 1.0)
        # on the arc or inside a cap the surface's own normal (exact however near the point);
        # only a rim's normal comes from the offset
        smooth = (pick == 0) | ((pick == 1) & (rho < r_lo)) | ((pick == 2) & (rho < r_hi))
        out_normals = np.where(
            ((d_out > tol.zero_length) & ~smooth)[:, None],
            offset / safe[:, None],
            inner_normals[rows, pick],
        )
        inside = inside_e & in_strip
        sd = np.where(inside, -depths[rows, which], d_out)
        n2 = np.where(inside[:, None], inner_normals[rows, which], out_normals)
        on_axis = rho <= tol.zero_length
        safe_rho = np.where(on_axis, 1.0, rho)
        ex = np.where(on_axis, 1.0, points[:, 0] / safe_rho)
        ey = np.where(on_axis, 0.0, points[:, 1] / safe_rho)
        return sd, np.stack([n2[:, 0] * ex, n2[:, 0] * ey, n2[:, 1]], axis=1)

    # --- three distinct semi-axes: the same formulas without the meridian-plane reduction ---

    def _triaxial_support(self, z: FloatArray) -> FloatArray:
        xy = self._xy_norm(z)
        norm = np.hypot(xy, self.b * z[:, 2])
        with np.errstate(divide="ignore", invalid="ignore"):
            height = np.where(norm > 0, self.b * self.b * z[:, 2] / norm, 0.0)
        lo, hi = self.latitudes
        (z_lo, _), (z_hi, _) = self.cuts
        rims = np.maximum(np.cos(lo) * xy + z_lo * z[:, 2], np.cos(hi) * xy + z_hi * z[:, 2])
        on_band = (height >= z_lo) & (height <= z_hi)
        return np.asarray(np.where(on_band, norm, rims), dtype=np.float64)

    def _triaxial_support_point(self, z: FloatArray) -> FloatArray:
        a_y = self.a if self.a_y is None else self.a_y
        scaled = np.stack([self.a**2 * z[:, 0], a_y**2 * z[:, 1], self.b**2 * z[:, 2]], axis=1)
        xy = self._xy_norm(z)
        norm = np.hypot(xy, self.b * z[:, 2])
        band = scaled / np.where(norm > 0, norm, 1.0)[:, None]
        lo, hi = self.latitudes
        (z_lo, _), (z_hi, _) = self.cuts
        upper = np.cos(hi) * xy + z_hi * z[:, 2] >= np.cos(lo) * xy + z_lo * z[:, 2]
        cos_g, z_rim = np.where(upper, np.cos(hi), np.cos(lo)), np.where(upper, z_hi, z_lo)
        safe = np.where(xy > 1e-12, xy, 1.0)
        scale = np.where(xy > 1e-12, cos_g / safe, 0.0)  # straight up or down: the cap's centre
        rim = np.stack([scaled[:, 0] * scale, scaled[:, 1] * scale, z_rim], axis=1)
        on_band = (band[:, 2] >= z_lo) & (band[:, 2] <= z_hi)
        return np.asarray(np.where(on_band[:, None], band, rim))

    def _triaxial_signed_distance(self, points: FloatArray) -> tuple[FloatArray, FloatArray]:
        semi = np.array([self.a, self.a if self.a_y is None else self.a_y, self.b])
        order = np.argsort(-semi, kind="stable")  # Eberly's method wants e0 ≥ e1 ≥ e2
        e = tuple(float(v) for v in semi[order])
        near = np.empty_like(points)
        near[:, order] = nearest_on_ellipsoid(e, np.abs(points[:, order]))  # type: ignore[arg-type]
        near = np.copysign(near, points)
        offset = points - near
        d_e = np.linalg.norm(offset, axis=1)
        grad = near / semi**2
        grad /= np.maximum(np.linalg.norm(grad, axis=1, keepdims=True), 1e-300)
        z = points[:, 2]
        inside_e = np.sum((points / semi) ** 2, axis=1) <= 1.0
        (z_lo, _), (z_hi, _) = self.cuts
        n = len(points)
        rows = np.arange(n)
        up, down = np.tile([0.0, 0.0, 1.0], (n, 1)), np.tile([0.0, 0.0, -1.0], (n, 1))
        # inside: the least of the depths in the ellipsoid and in the slab
        depths = np.stack([d_e, z - z_lo, z_hi - z], axis=1)
        which = np.argmin(depths, axis=1)
        inner = np.stack([grad, down, up], axis=1)[rows, which]
        # outside: the nearest of the band (where the ellipsoid's nearest point lies on it) and
        # the two caps (filled ellipses)
        candidates, nearest = (
            [np.where(~inside_e & (near[:, 2] >= z_lo) & (near[:, 2] <= z_hi), d_e, np.inf)],
            [near],
        )
        for (z_k, _), gamma in zip(self.cuts, self.latitudes, strict=True):
            cap = self._cap_nearest(points, z_k, float(np.cos(gamma)), semi)
            candidates.append(np.linalg.norm(points - cap, axis=1))
            nearest.append(cap)
        cand = np.stack(candidates, axis=1)
        pick = np.argmin(cand, axis=1)
        d_out = cand[rows, pick]
        off = points - np.stack(nearest, axis=1)[rows, pick]
        surface = np.stack([grad, down, up], axis=1)[rows, pick]
        # on the band or inside a cap the surface's own normal; a rim's from the offset
        x, y = points[:, 0], points[:, 1]
        cap_inside = [
            (x / (c * semi[0])) ** 2 + (y / (c * semi[1])) ** 2 < 1.0
            if c > 0
            else np.zeros(n, dtype=bool)
            for c in (float(np.cos(g)) for g in self.latitudes)
        ]
        smooth = (pick == 0) | ((pick == 1) & cap_inside[0]) | ((pick == 2) & cap_inside[1])
        far = (d_out > tol.zero_length) & ~smooth
        out_normal = np.where(far[:, None], off / np.where(far, d_out, 1.0)[:, None], surface)
        inside = inside_e & (z >= z_lo) & (z <= z_hi)
        sd = np.where(inside, -depths[rows, which], d_out)
        return sd, np.where(inside[:, None], inner, out_normal)

    def _cap_nearest(
        self, points: FloatArray, z_k: float, cos_g: float, semi: FloatArray
    ) -> FloatArray:
        """Nearest points of the cap at height z_k: the filled ellipse with semi-axes
        cos γ·(a, a_y). points : (n, 3) -> (n, 3)"""
        ex, ey = cos_g * semi[0], cos_g * semi[1]
        x, y = points[:, 0], points[:, 1]
        if ex <= 0 or ey <= 0:  # a cut at a pole: the cap is a point
            return np.tile([0.0, 0.0, z_k], (len(points), 1))
        inside = (x / ex) ** 2 + (y / ey) ** 2 <= 1.0
        edge = nearest_on_ellipse(ex, ey, np.abs(x), np.abs(y))
        px = np.where(inside, x, np.copysign(edge[:, 0], x))
        py = np.where(inside, y, np.copysign(edge[:, 1], y))
        return np.stack([px, py, np.full(len(points), z_k)], axis=1)


def edge_planes(triangles: FloatArray, planes: FloatArray) -> FloatArray:
    """For each facet, the three planes through its edges normal to it, facing inward (unit
    normal, offset): a point is over the facet when all three are ≥ 0. (t, 3, 3), (t, 4) ->
    (t, 3, 4)"""
    normal = planes[:, :3]
    out = np.empty((len(triangles), 3, 4))
    for k in range(3):
        a, b, c = triangles[:, k], triangles[:, (k + 1) % 3], triangles[:, (k + 2) % 3]
        m = np.cross(normal, b - a)
        m /= np.maximum(np.linalg.norm(m, axis=1, keepdims=True), 1e-300)
        m *= np.where(np.einsum("ni,ni->n", m, c - a) < 0, -1.0, 1.0)[:, None]
        out[:, k, :3], out[:, k, 3] = m, -np.einsum("ni,ni->n", m, a)
    return out


def hull_signed_distance(
    points: FloatArray,
    planes: FloatArray,
    triangles: FloatArray,
    cutoff: FloatArray | float = np.inf,
    edges: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Signed distance to a convex hull given by its facet planes (f, 4) (outward normal,
    offset) and triangles (t, 3, 3), and the outward normal there; exact, except that where the
    farthest plane is already at least ``cutoff`` (scalar or (n,)) away that plane's distance
    (a lower bound) is the answer. ``edges`` (:func:`edge_planes`) are computed when not given.
    points : (n, 3) -> (n,), (n, 3). Memory grows with n × f: callers pass row blocks
    (:func:`row_chunks`)."""
    side = points @ planes[:, :3].T + planes[:, 3]  # (n, facets), > 0 outside
    rows = np.arange(len(points))
    deepest = np.argmax(side, axis=1)
    sd = side[rows, deepest].copy()  # exact inside: the nearest facet plane
    normal = planes[deepest, :3].copy()
    limit = np.broadcast_to(cutoff, len(points))
    outside = np.flatnonzero((sd > 0.0) & (sd < limit))
    if len(outside) == 0:
        return sd, normal
    # where the point is over its farthest facet (its foot on the plane lies in the facet),
    # that plane is exact
    if edges is None:
        edges = edge_planes(triangles, planes)
    over = np.einsum("nkj,nj->nk", edges[deepest[outside], :, :3], points[outside])
    over += edges[deepest[outside], :, 3]
    outside = outside[~np.all(over >= 0.0, axis=1)]
    if len(outside) == 0:
        return sd, normal
    d, offset, _ = nearest_on_seen_facets(points[outside], side[outside], lambda _, f: triangles[f])
    sd[outside] = d
    far = d > tol.zero_length
    safe = np.where(far, d, 1.0)
    normal[outside] = np.where(far[:, None], offset / safe[:, None], normal[outside])
    return sd, normal


def nearest_on_seen_facets(
    points: FloatArray,
    side: FloatArray,
    triangles_of: Callable[[IntArray, IntArray], FloatArray],
) -> tuple[FloatArray, FloatArray, IntArray]:
    """For points outside a hull: the nearest point lies on a facet the point sees (its plane
    value > 0), so only those (point, facet) pairs are solved.

    points (m, 3), side (m, F) plane values, ``triangles_of(point rows, facets) -> (k, 3, 3)``
    -> distance (m,), offset from the nearest point (m, 3), the facet it lies on (m,)"""
    # and the facets whose plane the point lies on up to rounding: a point on the hull (a vertex
    # of a grown piece) may see, by another product of the same planes, only facets beyond its
    # nearest; the hull's boundary is nowhere nearer than the hull, so more facets never hurt
    slack = 1e-9 * max(1.0, float(np.abs(points).max(initial=0.0)))
    seen = side > -slack
    seen[np.arange(len(side)), np.argmax(side, axis=1)] = True
    pair, facet = np.nonzero(seen)
    query = points[pair]
    offset = query - closest_points_on_triangles(query, triangles_of(pair, facet))
    dist = np.linalg.norm(offset, axis=1)
    best = first_of_runs(np.lexsort((dist, pair)), pair)
    return dist[best], offset[best], facet[best]
