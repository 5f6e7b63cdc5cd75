"""Convex parts, their support functions and signed distances."""

from grasp_cli.geometry.parts import ConvexPart, EllipsoidPatch, Frustum, Polytope, Sphere
from grasp_cli.geometry.union import UnionObject

__all__ = ["ConvexPart", "EllipsoidPatch", "Frustum", "Polytope", "Sphere", "UnionObject"]
