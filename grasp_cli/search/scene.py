"""The scene around the object: a table no part of the hand may pass below, at the grasp and on
the open hand's way in.

A table is the half-space ``n · x ≥ h`` (object frame). A convex shape posed (R, p) reaches down
to ``n · p − s(−Rᵀ n)`` along it (s its support function in its own frame), exactly, so a grasp
is clear of the table when every link body and fingertip of the hand, at the grasp's β, is at
least ``h − tolerance`` along n. The approach: the open hand (every finger at β_lo) travels along
H's z from ``distance`` back to the grasp pose, then the fingers close. A rigid motion along a
line moves every point's ``n · x`` linearly, so the travel is clear exactly when both its ends
are (continuously, not only at samples); the closing at the grasp pose is checked at
:data:`CLOSING_SAMPLES` values of each finger's β from β_lo to the grasp's.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray
from grasp_cli.geometry.parts import ConvexPart
from grasp_cli.hand.chains import Body, Hand, held_beta
from grasp_cli.hand.collision import Holds, body_poses

#: the closing from β_lo to the grasp's β is checked at this many values of β (both ends in)
CLOSING_SAMPLES = 17


@dataclass(frozen=True)
class Table:
    """The plane ``normal · x = height`` (object frame); the hand stays on the normal's side."""

    normal: FloatArray  # (3,) unit
    height: float


@dataclass(frozen=True)
class Scene:
    """What a grasp must clear besides the object: the table (or None) and the open hand's
    way in along H's z (``approach``: its length; 0 checks none)."""

    table: Table | None = None
    approach: float = 0.0

    def any(self) -> bool:
        return self.table is not None


Pose = tuple[FloatArray, FloatArray]
Posed = Callable[[FloatArray, FloatArray, FloatArray, Holds | None], Pose]


def _shapes(hand: Hand) -> list[tuple[tuple[ConvexPart, ...], Posed]]:
    """Every convex shape of the hand, with how to pose its frame in O from (β (n, m), the hand
    frames' rotation (n, 3, 3) and position (n, 3), the holds of links that touched): the link
    bodies, and each fingertip that is not one of them."""

    def body(b: Body) -> Posed:
        return lambda beta, rot, pos, holds: body_poses(b, beta, rot, pos, holds)

    def tip(k: int) -> Posed:
        def posed(
            beta: FloatArray, rot: FloatArray, pos: FloatArray, holds: Holds | None
        ) -> tuple[FloatArray, FloatArray]:
            column = beta[:, k] if holds is None else holds[k]
            link_rot, link_pos = hand.fingers[k].link_poses(column)
            return rot @ link_rot, pos + np.einsum("nij,nj->ni", rot, link_pos)

        return posed

    out = [(b.shapes, body(b)) for b in hand.bodies]
    bodies = {b.name for b in hand.bodies}
    out += [
        ((f.tip_shape,), tip(k)) for k, f in enumerate(hand.fingers) if f.tip_body not in bodies
    ]
    return out


def lowest(
    hand: Hand,
    normal: FloatArray,
    beta: FloatArray,
    rotation: FloatArray,
    position: FloatArray,
    holds: Holds | None = None,
) -> FloatArray:
    """The least ``normal · x`` over every body and fingertip of the hand at n poses.

    beta (n, m), rotation (n, 3, 3), position (n, 3) hand frames in O; holds as
    :func:`grasp_cli.hand.collision.body_poses` -> (n,)"""
    out = np.full(len(beta), np.inf)
    for shapes, posed in _shapes(hand):
        rot, pos = posed(beta, rotation, position, holds)
        down = -np.einsum("nji,j->ni", rot, normal)  # −Rᵀ n, in the shape's frame
        for shape in shapes:
            out = np.minimum(out, pos @ normal - shape.support(down))
    return out


def table_hits(
    scene: Scene,
    hand: Hand,
    beta: FloatArray,
    rotation: FloatArray,
    position: FloatArray,
    tolerance: float,
    holds: Holds | None = None,
) -> dict[str, BoolArray]:
    """Which of n grasps the table rules out: at the grasp (``table``), or on the way in
    (``approach``: the open hand's travel, then the fingers closing; where links held joints,
    each joint follows its finger's closing until its hold). -> {name: (n,)}"""
    n = len(beta)
    if scene.table is None or n == 0:
        return {}
    normal, floor = scene.table.normal, scene.table.height - tolerance
    at_grasp = lowest(hand, normal, beta, rotation, position, holds) < floor
    lo = np.array([f.beta_lo for f in hand.fingers])
    way = np.zeros(n, dtype=bool)
    open_beta = np.broadcast_to(lo, beta.shape)
    back = position - scene.approach * rotation[:, :, 2]
    for where in (position, back):  # the travel: linear, so its ends decide
        way |= lowest(hand, normal, open_beta, rotation, where) < floor
    for t in np.linspace(0.0, 1.0, CLOSING_SAMPLES)[1:-1]:
        closing = lo + t * (beta - lo)
        held = None if holds is None else tuple(
            held_beta(closing[:, k], h) for k, h in enumerate(holds)
        )  # fmt: skip
        way |= lowest(hand, normal, closing, rotation, position, held) < floor
    return {"table": at_grasp, "approach": way & ~at_grasp}
