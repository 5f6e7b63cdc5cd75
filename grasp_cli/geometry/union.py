"""An object as a union of convex parts: signed distance by the minimum over parts."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.geometry.pair_distance import pair_distance
from grasp_cli.geometry.parts import ConvexPart


def bounding_ball(part: ConvexPart) -> tuple[FloatArray, float]:
    """A ball containing the part: around its axis-aligned bounding box (from the support
    function in ±x, ±y, ±z). returns centre (3,), radius"""
    axes = np.vstack([np.eye(3), -np.eye(3)])
    h = part.support(axes)
    hi, lo = h[:3], -h[3:]
    return 0.5 * (hi + lo), float(0.5 * np.linalg.norm(hi - lo))


@dataclass(frozen=True)
class UnionObject:
    """A union of convex parts (their union, not their hull)."""

    parts: tuple[ConvexPart, ...]
    _balls: list[tuple[FloatArray, float]] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_balls", [bounding_ball(p) for p in self.parts])

    def signed_distance(
        self, points: FloatArray, cutoff: float = np.inf
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Signed distance to the union, outward normal, and the index of the nearest part.

        Outside every part this is the exact distance to the union. Inside, it is minus the depth
        in the part the point is deepest in, which is the quantity the root search needs (its sign
        and its zero set are exact).

        A part is evaluated only at points where the distance to its bounding ball is below both
        the best distance found so far and ``cutoff``; so the result is exact wherever it is below
        ``cutoff``, and elsewhere a lower bound that is at least ``cutoff`` (the normal there is
        the direction from the nearest bounding ball).
        points : (n, 3) -> sd (n,), normal (n, 3), part (n,) int
        """
        n = len(points)
        offsets = [points - c for c, _ in self._balls]
        norms = [np.linalg.norm(o, axis=1) for o in offsets]
        bounds = np.stack([d - r for d, (_, r) in zip(norms, self._balls, strict=True)])
        which = np.argmin(bounds, axis=0)
        cols = np.arange(n)
        sd = bounds[which, cols].copy()  # lower bounds until a part is evaluated
        exact = np.zeros(n, dtype=bool)
        normal = (
            np.stack(offsets)[which, cols]
            / np.maximum(np.stack(norms)[which, cols], 1e-300)[:, None]
        )
        skipped = np.ones(bounds.shape, dtype=bool)
        for index in np.argsort(np.median(bounds, axis=1), kind="stable"):
            best = np.where(exact, sd, np.inf)
            need = np.flatnonzero(bounds[index] < np.minimum(best, cutoff))
            skipped[index, need] = False
            if len(need) == 0:
                continue
            part_sd, part_normal = self.parts[index].signed_distance(points[need])
            better = (
                ~exact[need]
                | (part_sd < sd[need])
                | ((part_sd == sd[need]) & (index < which[need]))
            )
            take = need[better]
            sd[take], normal[take], which[take] = part_sd[better], part_normal[better], index
            exact[take] = True
        # A part skipped for the cutoff may still be nearer than the parts evaluated: the result
        # is then its bound (≥ cutoff), so it stays a lower bound everywhere.
        rest = np.where(skipped, bounds, np.inf)
        nearest_rest = np.argmin(rest, axis=0)
        lower = rest[nearest_rest, cols]
        use = lower < sd
        if np.any(use):
            sd[use], which[use] = lower[use], nearest_rest[use]
            off = np.stack(offsets)[nearest_rest[use], np.flatnonzero(use)]
            normal[use] = off / np.maximum(np.linalg.norm(off, axis=1), 1e-300)[:, None]
        return sd, normal, which

    def tip_distance(
        self,
        tip: ConvexPart,
        rotation: FloatArray,
        position: FloatArray,
        cutoff: float = np.inf,
        depth: bool = True,
        sign_only: bool = False,
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Signed distance from a convex fingertip at n poses to the union: the least over the
        parts, with the contact normal (out of the object), the object's contact point and the
        part's index.

        Parts are culled by bounding balls and the result is exact below ``cutoff`` (a lower
        bound at least ``cutoff`` elsewhere), as in :meth:`signed_distance`. ``depth`` and
        ``sign_only`` as in :func:`pair_distance`.
        rotation : (n, 3, 3), position : (n, 3) -> ρ (n,), normal (n, 3), point (n, 3), part (n,)
        """
        n = len(position)
        tip_centre, tip_radius = bounding_ball(tip)
        centre = position + rotation @ tip_centre
        bounds = np.stack(
            [np.linalg.norm(centre - c, axis=1) - r - tip_radius for c, r in self._balls]
        )
        which = np.argmin(bounds, axis=0)
        rho = bounds[which, np.arange(n)].copy()
        normal = np.tile([0.0, 0.0, 1.0], (n, 1))
        point = centre.copy()
        exact = np.zeros(n, dtype=bool)
        skipped = np.ones(bounds.shape, dtype=bool)
        for index in np.argsort(np.median(bounds, axis=1), kind="stable"):
            limit = np.minimum(np.where(exact, rho, np.inf), cutoff)
            need = np.flatnonzero(bounds[index] < limit)
            skipped[index, need] = False
            if len(need) == 0:
                continue
            part = self.parts[index]
            found = pair_distance(
                part, tip, rotation[need], position[need], depth, limit[need], sign_only
            )
            better = ~exact[need] | (found.rho < rho[need])
            take = need[better]
            rho[take], normal[take] = found.rho[better], found.normal[better]
            point[take], which[take] = found.part_point[better], index
            exact[take] = True
        # a part skipped for the cutoff may be nearer than those evaluated: keep a lower bound
        rest = np.where(skipped, bounds, np.inf)
        nearest_rest = np.argmin(rest, axis=0)
        lower = rest[nearest_rest, np.arange(n)]
        use = lower < rho
        rho[use], which[use] = lower[use], nearest_rest[use]
        return rho, normal, point, which

    def support_point(self, z: FloatArray, parts: list[int] | None = None) -> FloatArray:
        """Where the hull of the union (or of ``parts``) touches its support plane normal to z.

        z : (n, 3) -> (n, 3)
        """
        chosen = list(range(len(self.parts))) if parts is None else parts
        values = np.stack([self.parts[i].support(z) for i in chosen])
        points = np.stack([self.parts[i].support_point(z) for i in chosen])
        best = np.argmax(values, axis=0)
        return np.asarray(points[best, np.arange(len(z))])

    def part_index(self, name: str) -> int:
        """Index of the part called ``name``."""
        for i, part in enumerate(self.parts):
            if part.name == name:
                return i
        raise KeyError(name)
