"""Collision bodies of a grasp: no link through the object, no finger through another.

A grasp is kept only if every body of the hand (each link's convex shapes) penetrates every
object part by at most the hand's collision tolerance, and (unless switched off) no body of one
finger penetrates a body of another by more than it. Penetration is the depth of the set-to-set
signed distance of :mod:`grasp_cli.geometry.pair_distance`: GJK proves most pairs apart at once;
shallow overlaps come out exact; the depth of deeper ones is taken by EPA, so the tolerance is
applied to the true depth on both sides of it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray
from grasp_cli.geometry.pair_distance import pair_distance
from grasp_cli.geometry.parts import ConvexPart
from grasp_cli.geometry.union import UnionObject
from grasp_cli.hand.chains import Body, Hand, moving_count
from grasp_cli.tolerances import within_rounding

#: per finger, each moving joint's β (n, k) in n grasps whose links held them
Holds = tuple[FloatArray, ...]


@dataclass
class CollisionCounts:
    """How many grasps each body (or pair of fingers) ruled out; a grasp may count for several."""

    rejected: int = 0
    by_body: dict[str, int] = field(default_factory=dict)

    def add(self, name: str, hits: BoolArray) -> None:
        count = int(np.count_nonzero(hits))
        if count:
            self.by_body[name] = self.by_body.get(name, 0) + count

    def take(self, hits: dict[str, BoolArray], n: int) -> BoolArray:
        """Add the hits of n grasps by body (:func:`collision_hits`); -> which are free (n,)"""
        bad = np.zeros(n, dtype=bool)
        for name, body_hits in hits.items():
            self.add(name, body_hits)
            bad |= body_hits
        self.rejected += int(np.count_nonzero(bad))
        return ~bad

    def merge(self, other: CollisionCounts) -> None:
        self.rejected += other.rejected
        for name, count in other.by_body.items():
            self.by_body[name] = self.by_body.get(name, 0) + count


def body_poses(
    body: Body,
    beta: FloatArray,
    rotation: FloatArray,
    position: FloatArray,
    holds: Holds | None = None,
) -> tuple[FloatArray, FloatArray]:
    """A body's link frame in O for n grasps.

    beta : (n, m) the fingers' β; rotation (n, 3, 3), position (n, 3) the hand poses (H in O);
    holds : per finger, each moving joint's β (n, k) where links stopped them (None: every
    joint at its finger's β) -> rotation (n, 3, 3), position (n, 3)
    """
    n = len(beta)
    column = beta[:, body.finger] if body.finger is not None else np.zeros(n)
    if holds is not None and body.finger is not None and body.tip_chain:
        column = holds[body.finger][:, : moving_count(body.joints)]
    link_rot, link_pos = body.poses(column)
    return rotation @ link_rot, position + np.einsum("nij,nj->ni", rotation, link_pos)


def penetration(
    part: ConvexPart, shape: ConvexPart, rotation: FloatArray, position: FloatArray
) -> FloatArray:
    """Signed distance of ``shape`` at n poses (relative to ``part``'s frame of reference) from
    ``part``: exact near contact and for overlaps, a positive lower bound when apart.

    rotation (n, 3, 3), position (n, 3) -> ρ (n,)
    """
    rho = pair_distance(part, shape, rotation, position, depth=False, cutoff=0.0).rho
    deep = np.flatnonzero(~np.isfinite(rho))
    if len(deep):  # known by sign only: the true depth from EPA
        rho[deep] = pair_distance(part, shape, rotation[deep], position[deep]).rho
    return rho


def object_depth(
    obj: UnionObject,
    shape: ConvexPart,
    rotation: FloatArray,
    position: FloatArray,
    cutoff: float | FloatArray = 0.0,
) -> FloatArray:
    """The signed distance of ``shape`` (posed in O) from the object: exact near contact, in
    overlap and below ``cutoff`` (scalar or (n,)), a lower bound at least ``cutoff`` elsewhere.
    -> (n,)

    The union's signed distance is the least over its parts (culled by bounding balls), so it
    is below −limit exactly where some part is penetrated deeper than that."""
    rho = obj.tip_distance(shape, rotation, position, cutoff=cutoff, depth=False)[0]
    deep = np.flatnonzero(~np.isfinite(rho))
    if len(deep):  # known by sign only: the true depth from EPA
        rho[deep] = obj.tip_distance(shape, rotation[deep], position[deep])[0]
    return rho


def collision_free(
    obj: UnionObject,
    hand: Hand,
    beta: FloatArray,
    rotation: FloatArray,
    position: FloatArray,
    counts: CollisionCounts,
    idle: BoolArray | None = None,
) -> BoolArray:
    """Which of n grasps no body rules out; adds the rejections to ``counts``; ``idle`` as
    :func:`collision_hits`.

    beta : (n, m), rotation (n, 3, 3), position (n, 3) -> (n,) bool
    """
    hits, _ = collision_hits(obj, hand, beta, rotation, position, idle)
    return counts.take(hits, len(beta))


def collision_hits(
    obj: UnionObject,
    hand: Hand,
    beta: FloatArray,
    rotation: FloatArray,
    position: FloatArray,
    idle: BoolArray | None = None,
    holds: Holds | None = None,
    touched: dict[str, BoolArray] | None = None,
    sibling: float = 0.0,
) -> tuple[dict[str, BoolArray], BoolArray]:
    """Which of n grasps each body (or pair of fingers' bodies) rules out, and which grasps
    have a depth within rounding of the tolerance (borderline, see search/borderline.py; the
    object's diameter is the length scale). A finger's tip link is checked against the object
    only where that finger touches nothing (``idle`` (n, m); default: every finger touches).
    Where links touch (search/staged.py), ``holds`` poses the fingers and ``touched`` says,
    by body name, which of its elements touch in which grasps ((n, elements) bool): those are
    contacts, not collisions (every other element, of that link and the others, the tips among
    them, is checked; the other elements of a link that touched may sink ``sibling`` deeper:
    on a mesh the contact settles on the true triangles inside the pieces grown to hold them,
    and the elements beside it with it).

    beta : (n, m), rotation (n, 3, 3), position (n, 3) -> {name: (n,) bool}, (n,) bool
    """
    n = len(beta)
    limit = hand.collision_tolerance
    scale = 2.0 * obj.bounding_radius
    hits: dict[str, BoolArray] = {}
    borderline = np.zeros(n, dtype=bool)
    poses = [body_poses(b, beta, rotation, position, holds) for b in hand.bodies]
    # a tip link whose geometry is the tip touches the object at its contact by construction
    # (on a mesh, the true surface, where the model's grown pieces overlap it)
    tips = {f.tip_body: k for k, f in enumerate(hand.fingers) if f.tip_body is not None}
    for body, (rot, pos) in zip(hand.bodies, poses, strict=True):
        rows = np.arange(n)
        if touched is None and body.name in tips:
            rows = np.flatnonzero(idle[:, tips[body.name]]) if idle is not None else rows[:0]
            if not len(rows):
                continue
        body_hits = np.zeros(n, dtype=bool)
        allowed = np.full(n, limit)
        if touched is not None and body.name in touched:
            allowed[touched[body.name].any(axis=1)] += sibling
        for e, shape in enumerate(body.shapes):
            if touched is not None and body.name in touched:
                rows = np.flatnonzero(~touched[body.name][:, e])
            rho = object_depth(obj, shape, rot[rows], pos[rows])
            body_hits[rows[rho < -allowed[rows]]] = True
            borderline[rows[within_rounding(rho, -allowed[rows], scale)]] = True
        hits[body.name] = body_hits
    if hand.check_fingers:
        for name, pair_hits, pair_near in _finger_hits(hand, poses, limit, scale):
            hits[name] = pair_hits
            borderline |= pair_near
    return hits, borderline


def _finger_hits(
    hand: Hand, poses: list[tuple[FloatArray, FloatArray]], limit: float, scale: float
) -> list[tuple[str, BoolArray, BoolArray]]:
    """Where a body of one finger sinks into a body of another deeper than ``limit``, per pair
    of bodies: its name, the hits (n,) and the depths within rounding of the limit (n,)."""
    out = []
    moving = [(b, p) for b, p in zip(hand.bodies, poses, strict=True) if b.finger is not None]
    for i, (a, (rot_a, pos_a)) in enumerate(moving):
        for b, (rot_b, pos_b) in moving[i + 1 :]:
            if a.finger == b.finger:
                continue
            # b in a's link frame
            rel_rot = np.einsum("nji,njk->nik", rot_a, rot_b)
            rel_pos = np.einsum("nji,nj->ni", rot_a, pos_b - pos_a)
            hits = np.zeros(len(rel_pos), dtype=bool)
            borderline = np.zeros(len(rel_pos), dtype=bool)
            for sa in a.shapes:
                for sb in b.shapes:
                    rows = np.flatnonzero(~hits)
                    if len(rows):
                        rho = penetration(sa, sb, rel_rot[rows], rel_pos[rows])
                        hits[rows[rho < -limit]] = True
                        borderline[rows[within_rounding(rho, -limit, scale)]] = True
            out.append((f"{a.name} × {b.name}", hits, borderline))
    return out
