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

from grasp_cli.arrays import BoolArray, FloatArray, IntArray, row_chunks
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
    """A mesh part's triangles in O. vertices (V, 3), faces (F, 3) int.

    ``rotation`` and ``position`` say where the triangles as first given (the file's frame) are
    placed: a surface placed again (:meth:`placed`) shares its hierarchy of triangles with the
    one it came from, and queries move the hierarchy instead of the points."""

    name: str
    vertices: FloatArray
    faces: IntArray
    rotation: FloatArray = field(default_factory=lambda: np.eye(3))
    position: FloatArray = field(default_factory=lambda: np.zeros(3))
    _shared: dict[str, Any] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self._shared.setdefault("local", self.vertices)  # as first given

    def placed(self, rotation: FloatArray, position: FloatArray) -> TrueSurface:
        """The same triangles moved by a rigid pose (composed with this one's)."""
        local = self._shared["local"]
        R = rotation @ self.rotation
        p = rotation @ self.position + position
        return TrueSurface(self.name, local @ R.T + p, self.faces, R, p, self._shared)

    def placement(self) -> Any:
        """The pose of the triangles' hierarchy (:attr:`bvh`), as coal takes it."""
        import coal

        out = coal.Transform3s()
        out.setRotation(np.ascontiguousarray(self.rotation))
        out.setTranslation(np.ascontiguousarray(self.position))
        return out

    @cached_property
    def closed(self) -> bool:
        """Whether the triangles close a solid: every edge is met once in each direction (two
        faces share it, wound consistently)."""
        return closed_surface(self.faces)

    @cached_property
    def diameter(self) -> float:
        return float(np.linalg.norm(np.ptp(self.vertices, axis=0)))

    @property
    def bvh(self) -> Any:
        """coal's bounding-volume hierarchy (OBB and RSS volumes) of the triangles as first
        given; place it by :meth:`placement`. Built once, shared by every placement."""
        if "bvh" not in self._shared:
            import coal

            local = self._shared["local"]
            bvh = coal.BVHModelOBBRSS()
            bvh.beginModel(len(self.faces), len(local))
            bvh.addVertices(np.ascontiguousarray(local, dtype=np.float64))
            bvh.addTriangles(np.ascontiguousarray(self.faces, dtype=np.int64))
            bvh.endModel()
            self._shared["bvh"] = bvh
        return self._shared["bvh"]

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
        mesh = coal.CollisionObject(self.bvh, self.placement())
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

    def contains(
        self, points: FloatArray, nearest: tuple[FloatArray, IntArray] | None = None
    ) -> BoolArray:
        """Which points are inside the solid. Of a closed mesh: by the side of the nearest
        point's angle-weighted pseudonormal (the face's inside a face, the sum of the two faces'
        on an edge, the angle-weighted sum at a vertex), which is exact for a closed, consistently
        wound mesh (Bærentzen and Aanæs, 2005); of an open one, by its convex hull's planes
        (of which the planning problem warns). ``nearest``: the points' nearest surface points
        and triangles, when known (:meth:`nearest`)."""
        if len(points) == 0:
            return np.zeros(0, dtype=bool)
        if not self.closed:  # the planning problem warns of it (planning/problem.py)
            planes = qhull(self.vertices).equations
            return np.asarray(np.all(points @ planes[:, :3].T + planes[:, 3] <= 0.0, axis=1))
        point, triangle = nearest if nearest is not None else self.nearest(points)[1:]
        normal = self._pseudonormals(point, triangle)
        return np.asarray(np.sum((points - point) * normal, axis=1) < 0.0)

    @cached_property
    def _normals(self) -> tuple[FloatArray, FloatArray, IntArray, FloatArray]:
        """Face normals (F, 3), angle-weighted vertex normals (V, 3), and the edges: their keys
        (``a · V + b`` of the sorted vertex pair, sorted) and normals (the sum of their two
        faces')."""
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
        keys = self._edge_keys(self.faces)  # (F, 3): the edge opposite each corner
        unique, inverse = np.unique(keys.ravel(), return_inverse=True)
        edge = np.zeros((len(unique), 3))
        np.add.at(edge, inverse, np.repeat(face, 3, axis=0))
        return face, vertex, unique, edge

    def _edge_keys(self, faces: IntArray) -> IntArray:
        """The key of the edge opposite each corner of each face. (n, 3) -> (n, 3) int64"""
        count = np.int64(len(self.vertices))
        a = faces[:, [1, 2, 0]].astype(np.int64)
        b = faces[:, [2, 0, 1]].astype(np.int64)
        return np.asarray(np.minimum(a, b) * count + np.maximum(a, b))

    def _pseudonormals(self, nearest: FloatArray, triangle: IntArray) -> FloatArray:
        """The pseudonormal at each nearest point (on its triangle). (n, 3)"""
        face, vertex, unique, edge = self._normals
        corners = self.faces[triangle]
        weights = _barycentric(nearest, self.vertices[corners])
        small = weights <= 1e-9
        out = face[triangle].copy()
        on_edge = small.sum(axis=1) == 1
        if on_edge.any():  # on the edge opposite the small weight
            rows = np.flatnonzero(on_edge)
            keys = self._edge_keys(corners[rows])[np.arange(len(rows)), np.argmax(small[rows], 1)]
            out[rows] = edge[np.searchsorted(unique, keys)]
        at_vertex = small.sum(axis=1) >= 2
        if at_vertex.any():  # at the corner whose weight is not small
            rows = np.flatnonzero(at_vertex)
            out[rows] = vertex[corners[rows, np.argmax(weights[rows], axis=1)]]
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
        [model.signed_distance(true_points[rows])[0] for rows in row_chunks(len(true_points), 1024)]
    )
    outside = float(max(np.max(sd + extension), 0.0))
    on_model = model_surface_samples(pieces)
    sd_model = np.concatenate(
        [model.signed_distance(on_model[rows])[0] for rows in row_chunks(len(on_model), 1024)]
    )
    outer = on_model[sd_model >= -1e-9 * surface.diameter]  # on no other piece's inside
    distance, nearest, triangle = surface.nearest(outer)
    beyond = ~surface.contains(outer, (nearest, triangle))
    inside = float(max(np.max(distance[beyond] - extension, initial=0.0), 0.0))
    return SurfaceError(outside, inside)
