"""An object as a union of convex parts: signed distance by the minimum over parts."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray, IntArray
from grasp_cli.geometry.pair_distance import pair_distance
from grasp_cli.geometry.parts import ConvexPart, Polytope
from grasp_cli.geometry.polytope_union import PolytopeStack


def bounding_ball(part: ConvexPart) -> tuple[FloatArray, float]:
    """A ball containing the part: around its axis-aligned bounding box. returns centre (3,),
    radius"""
    lo, hi = part.bounding_box()
    return 0.5 * (hi + lo), float(0.5 * np.linalg.norm(hi - lo))


@dataclass(frozen=True)
class UnionObject:
    """A union of convex parts (their union, not their hull)."""

    parts: tuple[ConvexPart, ...]
    _balls: list[tuple[FloatArray, float]] = field(init=False, repr=False, compare=False)
    #: all parts polytopes (a decomposed mesh): their facets stacked, for queries of all at once
    _stack: PolytopeStack | None = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_balls", [bounding_ball(p) for p in self.parts])
        polytopes = [p for p in self.parts if isinstance(p, Polytope)]
        stack = PolytopeStack.of(polytopes) if len(polytopes) == len(self.parts) else None
        object.__setattr__(self, "_stack", stack)

    def signed_distance(
        self, points: FloatArray, cutoff: float = np.inf
    ) -> tuple[FloatArray, FloatArray, IntArray]:
        """Signed distance to the union, outward normal, and the index of the nearest part.

        Outside every part this is the exact distance to the union. Inside, it is minus the depth
        in the part the point is deepest in, which is the quantity the root search needs (its sign
        and its zero set are exact).

        A part is evaluated only at points where the distance to its bounding ball is below both
        the best distance found so far and ``cutoff``, and may stop at a lower bound at least
        that limit (a polytope: its farthest facet plane); so the result is exact wherever it is
        below ``cutoff``, and elsewhere a lower bound that is at least ``cutoff`` (the normal
        there is the direction from the nearest bounding ball, or that facet's normal).
        points : (n, 3) -> sd (n,), normal (n, 3), part (n,) int
        """
        n = len(points)
        offsets = np.stack([points - c for c, _ in self._balls])  # (parts, n, 3)
        norms = np.linalg.norm(offsets, axis=2)
        bounds = norms - np.array([r for _, r in self._balls])[:, None]
        cols = np.arange(n)

        def direction(which: IntArray, rows: IntArray) -> FloatArray:
            """From the centre of ball ``which`` towards each point of ``rows``."""
            return np.asarray(
                offsets[which, rows] / np.maximum(norms[which, rows], 1e-300)[:, None]
            )

        if self._stack is not None:
            sd, normal, which, bounded = self._stack.nearest(points, bounds, cutoff)
            rows = np.flatnonzero(bounded)
            normal[rows] = direction(which[rows], rows)
            return sd, normal, which

        normal = direction(np.argmin(bounds, axis=0), cols)

        def evaluate(
            index: int, need: IntArray, limit: FloatArray
        ) -> tuple[FloatArray, list[FloatArray]]:
            part_sd, part_normal = self.parts[index].signed_distance(points[need], limit)
            return part_sd, [part_normal]

        sd, which, bounded = _nearest_parts(bounds, cutoff, [normal], evaluate)
        # where the result is a ball's bound, the normal is the direction from that ball
        rows = np.flatnonzero(bounded)
        normal[rows] = direction(which[rows], rows)
        return sd, normal, which

    def tip_distance(
        self,
        tip: ConvexPart,
        rotation: FloatArray,
        position: FloatArray,
        cutoff: float | FloatArray = np.inf,
        depth: bool = True,
        sign_only: bool = False,
        start: tuple[FloatArray, IntArray] | None = None,
    ) -> tuple[FloatArray, FloatArray, FloatArray, IntArray]:
        """Signed distance from a convex fingertip at n poses to the union: the least over the
        parts, with the contact normal (out of the object), the object's contact point and the
        part's index.

        Parts are culled by bounding balls and the result is exact below ``cutoff`` (a lower
        bound at least ``cutoff`` elsewhere), as in :meth:`signed_distance`. ``depth`` and
        ``sign_only`` as in :func:`pair_distance`. ``start``: a guess of each row's normal (NaN
        where there is none) and the part it belongs to (say, from a nearby pose), where the
        distance is found by descent (only the speed depends on it).
        rotation : (n, 3, 3), position : (n, 3) -> ρ (n,), normal (n, 3), point (n, 3), part (n,)
        """
        n = len(position)
        tip_centre, tip_radius = bounding_ball(tip)
        centre = position + rotation @ tip_centre
        bounds = np.stack(
            [np.linalg.norm(centre - c, axis=1) - r - tip_radius for c, r in self._balls]
        )
        normal = np.tile([0.0, 0.0, 1.0], (n, 1))
        point = centre.copy()

        def evaluate(
            index: int, need: IntArray, limit: FloatArray
        ) -> tuple[FloatArray, list[FloatArray]]:
            part = self.parts[index]
            guess = None
            if start is not None:
                guess = np.where((start[1][need] == index)[:, None], start[0][need], np.nan)
            found = pair_distance(
                part, tip, rotation[need], position[need], depth, limit, sign_only, guess
            )
            return found.rho, [found.normal, found.part_point]

        rho, which, _ = _nearest_parts(bounds, cutoff, [normal, point], evaluate)
        return rho, normal, point, which

    def ball_list(self) -> list[tuple[FloatArray, float]]:
        """Each part's bounding ball: centre (3,) and radius."""
        return list(self._balls)

    @property
    def bounding_radius(self) -> float:
        """Half the diagonal of the union's axis-aligned bounding box (a size of the object)."""
        boxes = [p.bounding_box() for p in self.parts]
        lo, hi = np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)
        return float(0.5 * np.linalg.norm(hi - lo))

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


def _nearest_parts(
    bounds: FloatArray,
    cutoff: float | FloatArray,
    fields: list[FloatArray],
    evaluate: Callable[[int, IntArray, FloatArray], tuple[FloatArray, list[FloatArray]]],
) -> tuple[FloatArray, IntArray, BoolArray]:
    """The least value over the parts, evaluating a part only where its bound can still win.

    bounds   : (parts, n) lower bounds of each part's value (from bounding balls)
    fields   : arrays (n, ...) that take the evaluated part's values where it is nearest
    evaluate : ``(part, rows, limit) -> (values (k,), field values)`` for the rows where the
               part's bound is below ``limit`` (the best so far, at most ``cutoff``)
    returns  : value (n,) (exact below ``cutoff``, a lower bound at least ``cutoff`` elsewhere),
               nearest part (n,), and where the value is a bound of a part not evaluated
    """
    n = bounds.shape[1]
    if n == 0:  # nothing asked (np.median of no columns would warn)
        return np.zeros(0), np.zeros(0, dtype=np.intp), np.zeros(0, dtype=bool)
    cols = np.arange(n)
    which = np.argmin(bounds, axis=0)
    value = bounds[which, cols].copy()  # lower bounds until a part is evaluated
    exact = np.zeros(n, dtype=bool)
    skipped = np.ones(bounds.shape, dtype=bool)
    for index in np.argsort(np.median(bounds, axis=1), kind="stable"):
        limit = np.minimum(np.where(exact, value, np.inf), cutoff)
        need = np.flatnonzero(bounds[index] < limit)
        skipped[index, need] = False
        if len(need) == 0:
            continue
        found, found_fields = evaluate(int(index), need, limit[need])
        better = (
            ~exact[need] | (found < value[need]) | ((found == value[need]) & (index < which[need]))
        )
        take = need[better]
        value[take], which[take] = found[better], index
        for target, source in zip(fields, found_fields, strict=True):
            target[take] = source[better]
        exact[take] = True
    # A part skipped for the cutoff may still be nearer than the parts evaluated: the result is
    # then its bound (≥ cutoff), so it stays a lower bound everywhere.
    rest = np.where(skipped, bounds, np.inf)
    nearest_rest = np.argmin(rest, axis=0)
    lower = rest[nearest_rest, cols]
    use = lower < value
    value[use], which[use] = lower[use], nearest_rest[use]
    return value, which, use
