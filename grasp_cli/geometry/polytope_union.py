"""Signed distance from points to a union of polytopes (a decomposed mesh), all pieces at once.

Evaluating each piece in turn costs a call per piece and query, and a root refinement makes many
small queries: on the mug's 16 pieces that overhead, not the arithmetic, was most of the search.
Here the facet planes of every piece (in the object frame, padded to the largest facet count)
give each (point, piece) pair its farthest plane in one product: a lower bound on the piece's
distance, exact inside the piece and where the point lies over that facet (three edge planes).
Only the pairs that can still be the nearest are then solved exactly, over the facets the point
sees: first each point's most promising piece, then whatever can still beat it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray, IntArray, first_of_runs, row_chunks
from grasp_cli.geometry.parts import Polytope, nearest_on_seen_facets
from grasp_cli.tolerances import tol


@dataclass(frozen=True)
class PolytopeStack:
    """The pieces' facets in the object frame, padded to F facets (padding never counts).

    planes (K, F, 4) outward normal and offset; edges (K, F, 3, 4) the in-plane edge planes;
    triangles (K, F, 3, 3); extension (K,) each piece's rounding
    """

    planes: FloatArray
    edges: FloatArray
    triangles: FloatArray
    extension: FloatArray

    @classmethod
    def of(cls, parts: Sequence[Polytope]) -> PolytopeStack:
        width = max(len(p.facet_planes) for p in parts)
        planes = np.zeros((len(parts), width, 4))
        planes[:, :, 3] = -np.inf  # a padded facet is never the farthest and never seen
        edges = np.zeros((len(parts), width, 3, 4))
        triangles = np.zeros((len(parts), width, 3, 3))
        for k, part in enumerate(parts):
            f = len(part.facet_planes)
            r, p = part.rotation, part.position
            normal = part.facet_planes[:, :3] @ r.T
            planes[k, :f, :3], planes[k, :f, 3] = normal, part.facet_planes[:, 3] - normal @ p
            m = part.facet_edges[..., :3] @ r.T
            edges[k, :f, :, :3], edges[k, :f, :, 3] = m, part.facet_edges[..., 3] - m @ p
            triangles[k, :f] = part.triangles @ r.T + p
        return cls(planes, edges, triangles, np.array([p.extension for p in parts]))

    def nearest(
        self, points: FloatArray, bounds: FloatArray, cutoff: float
    ) -> tuple[FloatArray, FloatArray, IntArray, BoolArray]:
        """The least signed distance over the pieces, as :meth:`UnionObject.signed_distance`.

        bounds : (K, n) lower bounds of each piece's distance (bounding balls); a pair is looked
        at only where its bound is below ``cutoff``
        -> sd (n,), outward normal (n, 3) (zero where the result is a ball's bound), piece (n,),
        and where the result is a ball's bound
        """
        n = len(points)
        piece, row = np.nonzero(bounds < cutoff)  # candidate pairs, grouped by piece
        lower, facet = self._farthest_planes(points, piece, row)
        value = lower - self.extension[piece]
        normal = self.planes[piece, facet, :3]
        edges = self.edges[piece, facet]  # (m, 3, 4)
        over = np.einsum("mkj,mj->mk", edges[..., :3], points[row]) + edges[..., 3]
        exact = (lower <= 0.0) | np.all(over >= 0.0, axis=1)
        # the best exact value per point so far, then the pairs that can still beat it
        for first in (True, False):
            best = _least(value, exact, row, n, cutoff)
            open_ = ~exact & (value < best[row])
            if first:  # each point's most promising open pair alone
                open_ &= _is_least(value, open_, row, n)
            todo = np.flatnonzero(open_)
            for chunk in row_chunks(len(todo), self.planes.shape[1]):
                rows = todo[chunk]
                value[rows], normal[rows] = self._visible_nearest(points[row[rows]], piece[rows])
                exact[rows] = True
        return _pick(value, normal, exact, piece, row, bounds)

    def _farthest_planes(
        self, points: FloatArray, piece: IntArray, row: IntArray
    ) -> tuple[FloatArray, IntArray]:
        """Each pair's farthest facet plane: its value (a lower bound on the core's distance,
        exact inside) and which facet; one product per piece (pairs come grouped by piece).
        points (n, 3), piece, row (m,) -> (m,), (m,)"""
        lower, facet = np.empty(len(row)), np.empty(len(row), dtype=np.intp)
        starts = np.searchsorted(piece, np.arange(len(self.planes) + 1))
        for k in range(len(self.planes)):
            a, b = starts[k], starts[k + 1]
            planes = self.planes[k]
            for rows in row_chunks(b - a, planes.shape[0]):
                chunk = slice(a + rows.start, a + rows.stop)
                side = points[row[chunk]] @ planes[:, :3].T + planes[:, 3]
                facet[chunk] = np.argmax(side, axis=1)
                lower[chunk] = side[np.arange(len(side)), facet[chunk]]
        return lower, facet

    def _visible_nearest(
        self, points: FloatArray, piece: IntArray
    ) -> tuple[FloatArray, FloatArray]:
        """The exact distance of points outside their pieces, from the nearest point on the
        facets each sees (its plane value > 0), and the outward normal there. (m, 3), (m,)"""
        planes = self.planes[piece]
        side = np.einsum("mfj,mj->mf", planes[..., :3], points) + planes[..., 3]
        d, offset, facet = nearest_on_seen_facets(
            points, side, lambda pair, f: self.triangles[piece[pair], f]
        )
        far = d > tol.zero_length
        fallback = planes[np.arange(len(points)), facet, :3]
        direction = np.where(far[:, None], offset / np.where(far, d, 1.0)[:, None], fallback)
        return d - self.extension[piece], direction


def _least(value: FloatArray, exact: BoolArray, row: IntArray, n: int, cutoff: float) -> FloatArray:
    """Per point, the least exact value among its pairs, at most ``cutoff``. -> (n,)"""
    best = np.full(n, cutoff, dtype=np.float64)
    np.minimum.at(best, row[exact], value[exact])
    return best


def _is_least(value: FloatArray, among: BoolArray, row: IntArray, n: int) -> BoolArray:
    """Whether each pair is its point's least-valued pair of those in ``among`` (one per point)."""
    chosen = np.zeros(len(value), dtype=bool)
    idx = np.flatnonzero(among)
    if len(idx):
        chosen[first_of_runs(idx[np.lexsort((value[idx], row[idx]))], row)] = True
    return chosen


def _pick(
    value: FloatArray,
    normal: FloatArray,
    exact: BoolArray,
    piece: IntArray,
    row: IntArray,
    bounds: FloatArray,
) -> tuple[FloatArray, FloatArray, IntArray, BoolArray]:
    """Per point, the least value over its pairs and the pieces no pair looked at (their ball
    bounds); of equal values an exact one (two pieces share a cut plane) and then the lower
    piece index win, as the per-part route decides them."""
    n = bounds.shape[1]
    rest = bounds.copy()
    rest[piece, row] = np.inf  # these pieces have a pair value instead
    which = np.argmin(rest, axis=0)
    sd = rest[which, np.arange(n)]
    out_normal = np.zeros((n, 3))
    bounded = np.ones(n, dtype=bool)
    if len(row):
        # a tie: exact before a bound
        firsts = first_of_runs(np.lexsort((piece, ~exact, value, row)), row)
        r = row[firsts]
        take = (value[firsts] < sd[r]) | ((value[firsts] == sd[r]) & (piece[firsts] < which[r]))
        r, f = r[take], firsts[take]
        sd[r], which[r], out_normal[r], bounded[r] = value[f], piece[f], normal[f], False
    return sd, out_normal, which, bounded
