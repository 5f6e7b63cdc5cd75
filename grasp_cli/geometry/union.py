"""An object as a union of convex parts: signed distance by the minimum over parts."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.geometry.parts import ConvexPart


@dataclass(frozen=True)
class UnionObject:
    """A union of convex parts (their union, not their hull)."""

    parts: tuple[ConvexPart, ...]

    def signed_distance(self, points: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Signed distance to the union, outward normal, and the index of the nearest part.

        Outside every part this is the exact distance to the union. Inside, it is minus the depth
        in the part the point is deepest in, which is the quantity the root search needs (its sign
        and its zero set are exact).
        points : (n, 3) -> sd (n,), normal (n, 3), part (n,) int
        """
        results = [part.signed_distance(points) for part in self.parts]
        sd = np.stack([r[0] for r in results])  # (parts, n)
        which = np.argmin(sd, axis=0)
        cols = np.arange(len(points))
        normals = np.stack([r[1] for r in results])[which, cols]
        return sd[which, cols], normals, which

    def part_index(self, name: str) -> int:
        """Index of the part called ``name``."""
        for i, part in enumerate(self.parts):
            if part.name == name:
                return i
        raise KeyError(name)
