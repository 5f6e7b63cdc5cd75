"""Contact patches of fingers at given poses: a polytope tip's flat face (or edge) on the object.

For each finger contact (hand pose, β, the object's contact point, outward normal and part),
the tip's vertices and facet normals are placed by its link's pose, and the touched part's are
taken as planned (a polytope, or a mesh's hull or convex piece): their overlap is
:func:`grasp_cli.geometry.patch.contact_patch`. Only polytope tips make patches: a ball, a
capsule or an ellipsoid touches at a point. Parts that are not polytopes (spheres, frustums,
capsules, ellipsoid patches) are curved where a pad meets them, and their contacts stay points.
"""

from __future__ import annotations

import numpy as np

from grasp_cli.arrays import FloatArray, IntArray
from grasp_cli.geometry.parts import Polytope
from grasp_cli.geometry.patch import Faces, PatchTolerance, contact_patch
from grasp_cli.geometry.union import UnionObject
from grasp_cli.hand.chains import Finger, Hand

#: per contact: None (a point contact) or its patch's vertices (v, 3) in O
Patch = FloatArray | None


def grasp_patches(
    obj: UnionObject,
    hand: Hand,
    rules: tuple[PatchTolerance | None, ...],
    rotation: FloatArray,
    position: FloatArray,
    beta: FloatArray,
    contact: FloatArray,
    outward: FloatArray,
    part: IntArray,
    contacts: int,
) -> list[tuple[Patch, ...]]:
    """Each of n grasps' contact patches, as :attr:`Grasp.patches`: per contact None or its
    vertices, the fingers' first and None for the rest (the palm), or () where none is a patch.

    rotation (n, 3, 3), position (n, 3) hand poses; beta (n, m); contact, outward (n, m, 3) the
    object's points and outward unit normals; part (n, m) the parts touched; contacts ≥ m"""
    faces: dict[int, Faces | None] = {}
    columns = [
        finger_patches(
            obj,
            finger,
            rules[k],
            rotation,
            position,
            beta[:, k],
            contact[:, k],
            outward[:, k],
            part[:, k],
            faces,
        )  # fmt: skip
        for k, finger in enumerate(hand.fingers)
    ]
    out: list[tuple[Patch, ...]] = []
    for row in zip(*columns, strict=True):
        touching = any(p is not None for p in row)
        out.append(tuple(row) + (None,) * (contacts - len(row)) if touching else ())
    return out


def finger_patches(
    obj: UnionObject,
    finger: Finger,
    rule: PatchTolerance | None,
    rotation: FloatArray,
    position: FloatArray,
    beta: FloatArray,
    contact: FloatArray,
    outward: FloatArray,
    part: IntArray,
    faces: dict[int, Faces | None] | None = None,
) -> list[Patch]:
    """The patch (or None) of each of n contacts of one finger.

    rotation (n, 3, 3), position (n, 3) hand poses; beta (n,); contact, outward (n, 3) the
    object's point and outward unit normal; part (n,) the convex part touched; rule None: the
    finger makes no patches; faces: the parts' placed faces met so far (filled in)"""
    n = len(beta)
    tip = finger.tip_shape
    if rule is None or not isinstance(tip, Polytope) or n == 0:
        return [None] * n
    known = {} if faces is None else faces
    link_rot, link_pos = finger.link_poses(beta)
    tip_rot = rotation @ link_rot
    tip_pos = position + np.einsum("nij,nj->ni", rotation, link_pos)
    local = tip.position + tip.hull_vertices @ tip.rotation.T  # (k, 3) in the tip link's frame
    placed = tip_pos[:, None, :] + np.einsum("nij,kj->nki", tip_rot, local)  # (n, k, 3)
    normals = np.einsum("nij,tj->nti", tip_rot, _facet_normals(tip))  # (n, t, 3)
    out: list[Patch] = []
    for i in range(n):
        k = int(part[i])
        if k not in known:
            known[k] = _part_faces(obj, k)
        surface = known[k]
        out.append(
            None
            if surface is None
            else contact_patch(Faces(placed[i], normals[i]), surface, contact[i], outward[i], rule)
        )
    return out


def _part_faces(obj: UnionObject, k: int) -> Faces | None:
    """Part k's vertices and facet normals in O, or None where it is not a polytope (curved)."""
    shape = obj.parts[k]
    if not isinstance(shape, Polytope):
        return None
    return Faces(shape.position + shape.hull_vertices @ shape.rotation.T, _facet_normals(shape))


def _facet_normals(shape: Polytope) -> FloatArray:
    """A polytope's distinct facet normals, in its parent frame (t, 3)."""
    return np.asarray(np.unique(np.round(shape.facet_planes[:, :3], 12), axis=0) @ shape.rotation.T)
