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

from grasp_cli.arrays import BoolArray, FloatArray, IntArray
from grasp_cli.geometry.parts import Polytope
from grasp_cli.geometry.patch import Faces, PatchTolerance, contact_patch, pad_sink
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
    contacts: int | IntArray,
    near: list[bool] | None = None,
    touching: BoolArray | None = None,
) -> list[tuple[Patch, ...]]:
    """Each of n grasps' contact patches, as :attr:`Grasp.patches`: per contact None or its
    vertices, the touching fingers' first and None for the rest (the palm), or () where none
    is a patch.

    rotation (n, 3, 3), position (n, 3) hand poses; beta (n, m); contact, outward (n, m, 3) the
    object's points and outward unit normals; part (n, m) the parts touched; contacts: each
    grasp's number of contacts (n,) or one for all; near: gets, per grasp, whether a decision
    of its patches was borderline; touching (n, m): which fingers touch (default: all; the
    others' entries are not read)"""
    n, m = beta.shape
    on = np.ones((n, m), dtype=bool) if touching is None else touching
    faces: dict[int, Faces | None] = {}
    flagged = np.zeros(n, dtype=bool)
    columns: list[list[Patch]] = []
    for k, finger in enumerate(hand.fingers):
        rows = np.flatnonzero(on[:, k])
        flags: list[bool] = []
        found = finger_patches(
            obj, finger, rules[k], rotation[rows], position[rows], beta[rows, k],
            contact[rows, k], outward[rows, k], part[rows, k], faces, flags,
        )  # fmt: skip
        column: list[Patch] = [None] * n
        for r, patch in zip(rows, found, strict=True):
            column[r] = patch
        flagged[rows[np.array(flags, dtype=bool)]] = True
        columns.append(column)
    if near is not None:
        near += flagged.tolist()
    counts = np.broadcast_to(np.asarray(contacts), (n,))
    out: list[tuple[Patch, ...]] = []
    for i in range(n):
        row = tuple(columns[k][i] for k in range(m) if on[i, k])
        touching_patch = any(p is not None for p in row)
        out.append(row + (None,) * (int(counts[i]) - len(row)) if touching_patch else ())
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
    near: list[bool] | None = None,
) -> list[Patch]:
    """The patch (or None) of each of n contacts of one finger.

    rotation (n, 3, 3), position (n, 3) hand poses; beta (n,); contact, outward (n, 3) the
    object's point and outward unit normal; part (n,) the convex part touched; rule None: the
    finger makes no patches; faces: the parts' placed faces met so far (filled in); near: gets,
    per contact, whether a decision of its patch was borderline"""
    n = len(beta)
    tip = finger.tip_shape
    flags = near if near is not None else []
    if rule is None or not isinstance(tip, Polytope) or n == 0:
        flags += [False] * n
        return [None] * n
    known = {} if faces is None else faces
    placed, normals = _placed_tip(finger, tip, rotation, position, beta)
    out: list[Patch] = []
    for i in range(n):
        k = int(part[i])
        if k not in known:
            known[k] = _part_faces(obj, k)
        surface = known[k]
        if surface is None:
            flags.append(False)
            out.append(None)
            continue
        tip_faces = Faces(placed[i], normals[i])
        out.append(contact_patch(tip_faces, surface, contact[i], outward[i], rule, flags))
    return out


def pressed_sink(
    obj: UnionObject,
    finger: Finger,
    rotation: FloatArray,
    position: FloatArray,
    beta: float,
    point: FloatArray,
    outward: FloatArray,
    depth: float,
    part: int | None = None,
) -> float:
    """How far a compliant pad goes on into the object from its planned contact until its
    springs carry ``depth`` over its compliance of its force limit: the bed of springs of
    :func:`grasp_cli.geometry.patch.pad_sink` on the part it touches, from where its face first
    meets it; ``depth`` itself where that is a pressed flat face, more where the face bulges or
    tilts. Where the pad or the part is not a polytope, the flat face's answer (``depth``). The
    sink has ``depth``'s sign (a caller's convention for the push).

    rotation (3, 3), position (3,): the hand frame H in O; beta: the finger's β; point,
    outward (3,): the contact and the object's outward unit normal there; part: the part it
    touches (None: the one nearest the point)"""
    tip = finger.tip_shape
    if depth == 0.0 or not isinstance(tip, Polytope):
        return depth
    if part is None:
        part = int(obj.signed_distance(np.asarray(point, dtype=np.float64)[None, :])[2][0])
    surface = _part_faces(obj, part)
    if surface is None:
        return depth
    placed, normals = _placed_tip(finger, tip, rotation[None], position[None], np.array([beta]))
    press = normals[0][int(np.argmax(normals[0] @ -np.asarray(outward)))]
    sink = pad_sink(Faces(placed[0], normals[0]), surface, press, abs(depth), from_touch=True)
    return depth if sink is None else float(np.copysign(sink, depth))


def _placed_tip(
    finger: Finger,
    tip: Polytope,
    rotation: FloatArray,
    position: FloatArray,
    beta: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """A polytope tip's hull vertices (n, k, 3) and facet normals (n, t, 3) in O, at n hand
    poses (rotation (n, 3, 3), position (n, 3)) and the finger's β (n,)."""
    link_rot, link_pos = finger.link_poses(beta)
    tip_rot = rotation @ link_rot
    tip_pos = position + np.einsum("nij,nj->ni", rotation, link_pos)
    local = tip.position + tip.hull_vertices @ tip.rotation.T  # (k, 3) in the tip link's frame
    placed = tip_pos[:, None, :] + np.einsum("nij,kj->nki", tip_rot, local)
    return placed, np.einsum("nij,tj->nti", tip_rot, _facet_normals(tip))


def _part_faces(obj: UnionObject, k: int) -> Faces | None:
    """Part k's vertices and facet normals in O, or None where it is not a polytope (curved)."""
    shape = obj.parts[k]
    if not isinstance(shape, Polytope):
        return None
    return Faces(shape.position + shape.hull_vertices @ shape.rotation.T, _facet_normals(shape))


def _facet_normals(shape: Polytope) -> FloatArray:
    """A polytope's distinct facet normals, in its parent frame (t, 3)."""
    return np.asarray(np.unique(np.round(shape.facet_planes[:, :3], 12), axis=0) @ shape.rotation.T)
