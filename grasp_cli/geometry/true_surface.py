"""The surface a mesh part stands for: the file's own triangles, and how far a planning model of
convex pieces lies from them.

A mesh part is planned on convex pieces (its hull, or a decomposition's hulls, reduced to a vertex
budget), but the object a robot meets is the mesh itself. :class:`TrueSurface` keeps the mesh's
triangles (scaled and posed in the object frame O) for the questions only it can answer: the
nearest point of the true surface (coal's distance query on a hierarchy of its triangles),
whether points are inside it, and, by :func:`surface_error`, how far the model departs from it:

- ``outside``: the largest distance by which the true surface lies outside the model (where the
  pieces cut inward: a link clearing the model may still touch the object there);
- ``inside``: the largest distance from the true surface of a point of the model's own surface
  that lies outside the true solid (where the pieces bridge a hollow or bulge: a contact on the
  model there is off the object by that much).

Both are measured on samples (every vertex of the mesh and an area-weighted, seeded sample of its
faces; an area-weighted sample of the model's outer facets), so they are lower bounds that
converge as the samples grow, exact at the vertices. A mesh whose triangles are not closed has no
inside: it is taken as the solid of its hull for that question, and a warning says so.
Nothing here is random but the seeded samples: the same mesh gives the same numbers.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray, IntArray
from grasp_cli.geometry.parts import qhull

log = logging.getLogger(__name__)

#: the default fidelity of the planning model: a fraction of the object's bounding-ball diameter
FIDELITY = 5e-3
#: points sampled on the true surface (besides its vertices) and on the model's surface
SURFACE_SAMPLES = 10_000
MODEL_SAMPLES = 10_000
#: seed of the surface samples (the same input gives the same numbers)
SAMPLE_SEED = 0


@dataclass(frozen=True)
class SurfaceError:
    """How far a planning model lies from the true surface (see the module's docstring)."""

    outside: float
    inside: float

    def worst(self) -> float:
        return max(self.outside, self.inside)


@dataclass(frozen=True, eq=False)
class TrueSurface:
    """A mesh part's triangles in O. vertices (V, 3), faces (F, 3) int."""

    name: str
    vertices: FloatArray
    faces: IntArray
    _warned: list[bool] = field(default_factory=lambda: [False], repr=False)

    @cached_property
    def closed(self) -> bool:
        """Whether the triangles close a solid: every edge is met once in each direction (two
        faces share it, wound consistently)."""
        return closed_surface(self.faces)

    @cached_property
    def diameter(self) -> float:
        return float(np.linalg.norm(np.ptp(self.vertices, axis=0)))

    @cached_property
    def bvh(self) -> Any:
        """coal's bounding-volume hierarchy of the triangles (OBB and RSS volumes)."""
        import coal

        points = coal.StdVec_Vec3s()
        for v in self.vertices:
            points.append(np.asarray(v, dtype=np.float64))
        triangles = coal.StdVec_Triangle()
        for a, b, c in self.faces:
            triangles.append(coal.Triangle(int(a), int(b), int(c)))
        bvh = coal.BVHModelOBBRSS()
        bvh.beginModel(len(self.faces), len(self.vertices))
        bvh.addSubModel(points, triangles)
        bvh.endModel()
        return bvh

    def nearest(self, points: FloatArray) -> tuple[FloatArray, FloatArray, IntArray]:
        """The nearest point of the surface to each point, its distance and its triangle
        (coal's distance query from a point to the triangles' hierarchy).

        points (n, 3) -> distance (n,), nearest (n, 3), triangle (n,) int"""
        import coal

        n = len(points)
        distance, nearest = np.empty(n), np.empty((n, 3))
        triangle = np.empty(n, dtype=np.intp)
        placed = coal.Transform3s()
        query = coal.CollisionObject(coal.Sphere(0.0), placed)
        mesh = coal.CollisionObject(self.bvh, coal.Transform3s())
        request, result = coal.DistanceRequest(), coal.DistanceResult()
        for i in range(n):
            placed.setTranslation(np.asarray(points[i], dtype=np.float64))
            query.setTransform(placed)
            result.clear()
            coal.distance(query, mesh, request, result)
            nearest[i] = result.getNearestPoint2()
            triangle[i] = max(result.b1, result.b2)  # coal puts the triangle in either
        distance[:] = np.linalg.norm(points - nearest, axis=1)
        return distance, nearest, triangle

    def face_normals(self, triangle: IntArray) -> FloatArray:
        """Unit normals of triangles (by the faces' winding). (n,) -> (n, 3)"""
        t = self.vertices[self.faces[triangle]]
        normal = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        return np.asarray(
            normal / np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
        )

    def contains(self, points: FloatArray) -> BoolArray:
        """Which points are inside the solid. Of a closed mesh: by the side of the nearest
        point's angle-weighted pseudonormal (the face's inside a face, the sum of the two faces'
        on an edge, the angle-weighted sum at a vertex), which is exact for a closed, consistently
        wound mesh (Bærentzen and Aanæs, 2005); of an open one, by its convex hull's planes
        (and a warning)."""
        if len(points) == 0:
            return np.zeros(0, dtype=bool)
        if not self.closed:
            if not self._warned[0]:
                log.warning(
                    "%s: the mesh's triangles do not close a solid; its inside is taken as its "
                    "convex hull's",
                    self.name,
                )
                self._warned[0] = True
            planes = qhull(self.vertices).equations
            return np.asarray(np.all(points @ planes[:, :3].T + planes[:, 3] <= 0.0, axis=1))
        _, nearest, triangle = self.nearest(points)
        normal = self._pseudonormals(nearest, triangle)
        return np.asarray(np.sum((points - nearest) * normal, axis=1) < 0.0)

    @cached_property
    def _normals(self) -> tuple[FloatArray, FloatArray, dict[tuple[int, int], FloatArray]]:
        """Face normals (F, 3), angle-weighted vertex normals (V, 3), and each edge's (the
        sum of its two faces' normals) by its sorted vertex pair."""
        t = self.vertices[self.faces]
        face = self.face_normals(np.arange(len(self.faces)))
        vertex = np.zeros_like(self.vertices)
        for k in range(3):
            a, b = t[:, (k + 1) % 3] - t[:, k], t[:, (k + 2) % 3] - t[:, k]
            cos = np.sum(a * b, axis=1) / np.maximum(
                np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1), 1e-300
            )
            angle = np.arccos(np.clip(cos, -1.0, 1.0))
            np.add.at(vertex, self.faces[:, k], angle[:, None] * face)
        edges: dict[tuple[int, int], FloatArray] = {}
        for f, tri in enumerate(self.faces.tolist()):
            for k in range(3):
                key = (min(tri[k], tri[(k + 1) % 3]), max(tri[k], tri[(k + 1) % 3]))
                edges[key] = edges.get(key, 0.0) + face[f]
        return face, vertex, edges

    def _pseudonormals(self, nearest: FloatArray, triangle: IntArray) -> FloatArray:
        """The pseudonormal at each nearest point (on its triangle). (n, 3)"""
        face, vertex, edges = self._normals
        t = self.vertices[self.faces[triangle]]
        weights = _barycentric(nearest, t)
        small = weights <= 1e-9
        out = face[triangle].copy()
        for i in np.flatnonzero(small.any(axis=1)):
            corners = self.faces[triangle[i]]
            zero = np.flatnonzero(small[i])
            if len(zero) >= 2:  # at a vertex: the one whose weight is not small
                out[i] = vertex[corners[int(np.argmax(weights[i]))]]
            else:  # on the edge opposite the small weight
                a, b = (int(corners[k]) for k in range(3) if k != zero[0])
                out[i] = edges[(min(a, b), max(a, b))]
        return out

    def samples(self, count: int = SURFACE_SAMPLES) -> FloatArray:
        """Every vertex and ``count`` points on the faces, area-weighted, seeded. (V + count, 3)"""
        return np.vstack([self.vertices, _area_samples(self.vertices[self.faces], count)])


def _barycentric(points: FloatArray, triangles: FloatArray) -> FloatArray:
    """Barycentric weights of points on triangles (n, 3, 3). (n, 3)"""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    v0, v1, v2 = b - a, c - a, points - a
    d00, d01, d11 = (np.sum(x * y, axis=1) for x, y in ((v0, v0), (v0, v1), (v1, v1)))
    d20, d21 = np.sum(v2 * v0, axis=1), np.sum(v2 * v1, axis=1)
    denominator = np.maximum(d00 * d11 - d01 * d01, 1e-300)
    v = (d11 * d20 - d01 * d21) / denominator
    w = (d00 * d21 - d01 * d20) / denominator
    return np.stack([1.0 - v - w, v, w], axis=1)


def closed_surface(faces: IntArray) -> bool:
    """Whether triangles (F, 3) close a solid: each directed edge appears once, and so does its
    reverse (no border, no edge of three faces, the winding consistent)."""
    if len(faces) == 0:
        return False
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]).astype(np.int64)
    top = int(edges.max()) + 1
    forward = edges[:, 0] * top + edges[:, 1]
    backward = edges[:, 1] * top + edges[:, 0]
    unique, counts = np.unique(forward, return_counts=True)
    return bool(np.all(counts == 1) and np.all(np.isin(backward, unique)))


def _area_samples(
    triangles: FloatArray, count: int, offsets: FloatArray | None = None
) -> FloatArray:
    """``count`` points on triangles (t, 3, 3), area-weighted, from a fixed seed; moved out along
    each triangle's normal by ``offsets`` (t,) when given. (count, 3)"""
    if count <= 0 or len(triangles) == 0:
        return np.zeros((0, 3))
    rng = np.random.default_rng(SAMPLE_SEED)
    area = 0.5 * np.linalg.norm(
        np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]), axis=1
    )
    if not area.sum() > 0:
        return np.zeros((0, 3))
    which = rng.choice(len(triangles), size=count, p=area / area.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    t = triangles[which]
    out = t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0])
    if offsets is not None:
        normal = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
        out = out + offsets[which][:, None] * normal
    return np.asarray(out)


def model_surface_samples(pieces: list[Any], count: int = MODEL_SAMPLES) -> FloatArray:
    """Points on the pieces' surfaces (their hull facets moved out by their rounding),
    area-weighted over all of them, in O. (count, 3)

    pieces : Polytope parts (hull triangles in their frames, placed by their poses)"""
    triangles = np.concatenate([p.position + p.triangles @ p.rotation.T for p in pieces], axis=0)
    rounding = np.concatenate([np.full(len(p.triangles), float(p.extension)) for p in pieces])
    return _area_samples(triangles, count, rounding)


def surface_error(
    surface: TrueSurface, model: Any, pieces: list[Any], extension: float = 0.0
) -> SurfaceError:
    """How far ``model`` (the union of the part's ``pieces``, with its ``signed_distance``) lies
    from the true surface; ``extension``: the part's own rounding, which the true object is
    taken to have too (the reduction's rounding is the model's)."""
    true_points = surface.samples()
    sd = np.concatenate(
        [model.signed_distance(true_points[rows])[0] for rows in _chunks(len(true_points))]
    )
    outside = float(max(np.max(sd + extension), 0.0))
    on_model = model_surface_samples(pieces)
    sd_model = np.concatenate(
        [model.signed_distance(on_model[rows])[0] for rows in _chunks(len(on_model))]
    )
    outer = on_model[sd_model >= -1e-9 * surface.diameter]  # on no other piece's inside
    outer = outer[~surface.contains(outer)]
    distance, _, _ = surface.nearest(outer)
    inside = float(max(np.max(distance - extension, initial=0.0), 0.0))
    return SurfaceError(outside, inside)


def _chunks(n: int, size: int = 4096) -> list[slice]:
    return [slice(k, min(k + size, n)) for k in range(0, n, size)]
