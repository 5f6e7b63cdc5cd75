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
from dataclasses import dataclass, field

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import InputError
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

    def signed_distance(self, points: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Signed distance and outward normal. points : (n, 3) -> sd (n,), normal (n, 3)"""
        local = (points - self.position) @ self.rotation
        sd, normal = self._local_signed_distance(local)
        return sd - self.extension, normal @ self.rotation.T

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

    def _local_signed_distance(self, points: FloatArray) -> tuple[FloatArray, FloatArray]:
        dist = np.linalg.norm(points, axis=1)
        safe = np.where(dist > tol.zero_length, dist, 1.0)
        normal = np.where(
            (dist > tol.zero_length)[:, None], points / safe[:, None], [0.0, 0.0, 1.0]
        )
        return dist - self.radius, normal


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


@dataclass(frozen=True, kw_only=True)
class Polytope(ConvexPart):
    """Convex hull of ``vertices`` (part frame), computed once with Qhull."""

    vertices: FloatArray
    kind: str = "polytope"
    _triangles: FloatArray = field(init=False, repr=False)
    _planes: FloatArray = field(init=False, repr=False)
    _hull_vertices: FloatArray = field(init=False, repr=False)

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
        from scipy.spatial import ConvexHull, QhullError  # slow to import; only polytopes need it

        try:
            hull = ConvexHull(verts)
        except QhullError as exc:  # pragma: no cover - rank check above catches the usual cases
            raise InputError(f"polytope {self.name!r}: Qhull failed: {exc}") from exc
        object.__setattr__(self, "_triangles", verts[hull.simplices])
        object.__setattr__(self, "_planes", np.asarray(hull.equations))
        object.__setattr__(self, "_hull_vertices", verts[hull.vertices])

    def _local_support(self, z: FloatArray) -> FloatArray:
        return np.asarray(np.max(z @ self._hull_vertices.T, axis=1), dtype=np.float64)

    def _local_signed_distance(self, points: FloatArray) -> tuple[FloatArray, FloatArray]:
        side = points @ self._planes[:, :3].T + self._planes[:, 3]  # (n, facets), > 0 outside
        deepest = np.argmax(side, axis=1)
        rows = np.arange(len(points))
        inside = side[rows, deepest] <= 0.0
        closest = closest_points_on_triangles(points, self._triangles)  # (n, t, 3)
        offset = points[:, None, :] - closest
        dist = np.linalg.norm(offset, axis=2)
        nearest = np.argmin(dist, axis=1)
        d = dist[rows, nearest]
        sd = np.where(inside, side[rows, deepest], d)
        use_facet = inside | (d < tol.zero_length)
        safe = np.where(use_facet, 1.0, d)
        normal = np.where(
            use_facet[:, None], self._planes[deepest, :3], offset[rows, nearest] / safe[:, None]
        )
        return sd, normal
