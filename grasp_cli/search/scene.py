"""The scene around the object: a table and bodies (bin walls, neighbours) the hand must clear at
the grasp, on the open hand's way in, and on the lift.

A table is the half-space ``n · x ≥ h`` (object frame). A convex shape posed (R, p) reaches down
to ``n · p − s(−Rᵀ n)`` along it (s its support function in its own frame), exactly. Scene bodies
are convex parts like the object's, and a hand shape is in one where their signed distance is
below −tolerance (:func:`grasp_cli.hand.collision.object_depth`).

The way in: the open hand (every finger at β_lo) travels along H's z from ``approach`` back to
the grasp pose, then the fingers close. The lift: the closed hand and the object rise by ``lift``
along the table's normal (O's z without a table). A straight travel is checked continuously:

- against the table, exactly from its two ends, since a rigid motion along a line moves every
  point's ``n · x`` linearly;
- against the object and the scene bodies first at once: a polytope's or a ball's travel sweeps
  a convex set (the hull of the polytope at both ends, a capsule), and where that set stays
  within the tolerance of them every position does; the others by conservative advancement: a
  shape whose signed distance at some point of its travel is ρ ≥ −tolerance stays at least
  −tolerance from them for the next ``ρ + tolerance`` of travel (a distance is 1-Lipschitz in a
  translation), so each shape steps on by that much (at least :data:`LEAST_STEP` of the
  tolerance) until the travel is covered. No point of the travel sinks deeper than the
  tolerance at the points evaluated, nor deeper than ``(1 + LEAST_STEP)`` times it between
  them.

The closing at the grasp pose is checked at :data:`CLOSING_SAMPLES` values of each finger's β from
β_lo to the grasp's, against the table and the scene bodies (the object is what the fingers close
onto: each link stops where it first meets it).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray
from grasp_cli.geometry.parts import ConvexPart, Polytope, Segment, Sphere
from grasp_cli.geometry.union import UnionObject
from grasp_cli.hand.chains import Body, Hand, held_beta
from grasp_cli.hand.collision import Holds, body_poses, object_depth

#: the closing from β_lo to the grasp's β is checked at this many values of β (both ends in)
CLOSING_SAMPLES = 17
#: conservative advancement steps on by at least this share of the tolerance
LEAST_STEP = 0.25
#: and gives up (calling the travel blocked) after this many steps of one shape
MAX_STEPS = 2000

#: the checks of :func:`scene_hits`, in the report's order
CHECKS = ("table", "obstacle", "approach", "lift")


@dataclass(frozen=True)
class Table:
    """The plane ``normal · x = height`` (object frame); the hand stays on the normal's side."""

    normal: FloatArray  # (3,) unit
    height: float


#: a drawn table reaches this many of the object's sizes from under its middle
TABLE_REACH = 0.8


@dataclass(frozen=True)
class Scene:
    """What a grasp must clear besides the object: the table (or None), the scene's bodies (or
    None), the open hand's way in along H's z (``approach``: its length; 0 checks none) and the
    lift along ``up`` (its height; 0 checks none), with the fingers at ``pregrasp`` on the way
    in. ``given``: the scenario has a scene."""

    table: Table | None = None
    approach: float = 0.0
    bodies: UnionObject | None = None
    lift: float = 0.0
    given: bool = False
    #: (m,) each finger's β as the open hand comes in (None: every finger at its beta_lo)
    pregrasp: FloatArray | None = None

    def open_beta(self, hand: Hand) -> FloatArray:
        """The fingers' β on the way in (m,): the scene's pre-shape, else each one's beta_lo."""
        if self.pregrasp is not None:
            return np.asarray(self.pregrasp, dtype=np.float64)
        return np.array([f.beta_lo for f in hand.fingers])

    def any(self) -> bool:
        return self.given or self.table is not None or self.bodies is not None

    @property
    def up(self) -> FloatArray:
        """The lift's direction: the table's normal, or O's z."""
        return self.table.normal if self.table is not None else np.array([0.0, 0.0, 1.0])

    def meshes(self, obj: UnionObject) -> dict[str, tuple[FloatArray, FloatArray]]:
        """What stands around ``obj``, as meshes to draw (vertices (v, 3), triangles (t, 3)), by
        name: the table as a square of its plane under the object (reaching ``TABLE_REACH``
        of the object's size from under its middle), each body as its own mesh."""
        from grasp_cli.geometry.tessellation import part_mesh
        from grasp_cli.geometry.transforms import tangent_basis

        out = {}
        points = np.array([c for p in obj.parts for c in p.bounding_box()])
        if self.table is not None and len(points):
            n = np.asarray(self.table.normal, dtype=np.float64)
            middle = 0.5 * (points.min(axis=0) + points.max(axis=0))
            middle = middle - (middle @ n - self.table.height) * n  # onto the plane
            reach = TABLE_REACH * float(np.max(np.ptp(points, axis=0)))
            e1, e2 = (e[0] for e in tangent_basis(n[None, :]))
            square = ((-1, -1), (1, -1), (1, 1), (-1, 1))
            corners = np.array([middle + reach * (a * e1 + b * e2) for a, b in square])
            out["table"] = (corners, np.array([[0, 1, 2], [0, 2, 3]]))
        if self.bodies is not None:
            for part in self.bodies.parts:
                out[f"body {part.name}"] = part_mesh(part)
        return out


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


def posed_shapes(
    hand: Hand,
    beta: FloatArray,
    rotation: FloatArray,
    position: FloatArray,
    holds: Holds | None = None,
) -> list[tuple[ConvexPart, FloatArray, FloatArray]]:
    """Every convex shape of the hand with its pose in O at n hand poses: (shape, rotation
    (n, 3, 3), position (n, 3)). beta (n, m); holds as :func:`body_poses`"""
    out = []
    for shapes, posed in _shapes(hand):
        rot, pos = posed(beta, rotation, position, holds)
        out += [(shape, rot, pos) for shape in shapes]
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
    return _lowest(posed_shapes(hand, beta, rotation, position, holds), normal)


def _lowest(
    shapes: list[tuple[ConvexPart, FloatArray, FloatArray]], normal: FloatArray
) -> FloatArray:
    """The least ``normal · x`` over posed shapes (as :func:`posed_shapes`). -> (n,)"""
    out = np.full(len(shapes[0][2]) if shapes else 0, np.inf)
    for shape, rot, pos in shapes:
        down = -np.einsum("nji,j->ni", rot, normal)  # −Rᵀ n, in the shape's frame
        out = np.minimum(out, pos @ normal - shape.support(down))
    return out


def _inside(
    union: UnionObject, shapes: list[tuple[ConvexPart, FloatArray, FloatArray]], tolerance: float
) -> BoolArray:
    """Which of n poses has some shape deeper than ``tolerance`` in the union. -> (n,)"""
    n = len(shapes[0][2]) if shapes else 0
    out = np.zeros(n, dtype=bool)
    for shape, rot, pos in shapes:
        out |= object_depth(union, shape, rot, pos) < -tolerance
    return out


def overlap(part: ConvexPart, obj: UnionObject) -> tuple[float, str]:
    """How deep a convex part (posed in O) overlaps the object (≤ 0 where apart), and the
    object's part it overlaps most."""
    rho, _, _, which = obj.tip_distance(part, np.eye(3)[None], np.zeros((1, 3)), cutoff=0.0)
    return float(-rho[0]), obj.parts[int(which[0])].name


def swept_hits(
    union: UnionObject,
    shapes: list[tuple[ConvexPart, FloatArray, FloatArray]],
    direction: FloatArray,
    length: float,
    tolerance: float,
) -> BoolArray:
    """Which of n straight travels meets the union: every shape moves from its pose ``length``
    along ``direction`` (n, 3 unit), and a travel is blocked where some shape sinks deeper than
    ``tolerance`` into it (conservative advancement, as the module says). -> (n,)"""
    n = len(shapes[0][2]) if shapes else 0
    hit = np.zeros(n, dtype=bool)
    floor = LEAST_STEP * tolerance if tolerance > 0.0 else 1e-9 * max(length, 1e-300)
    for shape, rot, pos in shapes:
        travelled = np.zeros(n)
        live = np.flatnonzero(~hit)
        swept = _swept(shape, rot[live], direction[live] * length) if len(live) else None
        if swept is not None:  # the whole travel at once: a sufficient test of clearance
            live = live[~(object_depth(union, swept, rot[live], pos[live]) >= -tolerance)]
        for _ in range(MAX_STEPS):
            if not len(live):
                break
            moved = pos[live] + travelled[live, None] * direction[live]
            left = length - travelled[live]
            rho = object_depth(union, shape, rot[live], moved, cutoff=left + tolerance)
            blocked = ~(rho >= -tolerance)
            hit[live[blocked]] = True
            travelled[live] += np.maximum(np.where(blocked, 0.0, rho) + tolerance, floor)
            live = live[~blocked & (travelled[live] < length)]
        hit[live] = True  # still creeping after MAX_STEPS: along the object within the tolerance
    return hit


def _swept(shape: ConvexPart, rot: FloatArray, travel: FloatArray) -> ConvexPart | None:
    """Every point a shape passes through on a straight travel (the Minkowski sum of the shape
    and the travel's segment), where the travel is the same in the shape's frame at every pose
    and the sum is of a kind the distances know: a polytope's is the hull of its vertices at both
    ends, a ball's a capsule. None otherwise. rot (n, 3, 3), travel (n, 3) in O

    A union of the shape's positions sinks into the object at least as deep as any one of them,
    so where the sum stays within the tolerance of the object, so does the whole travel."""
    local = np.einsum("nji,nj->ni", rot, travel)  # Rᵀ v, in the shape's frame of reference
    if not len(local) or np.ptp(local, axis=0).max() > 1e-12 * max(np.abs(local).max(), 1e-300):
        return None
    step = shape.rotation.T @ local[0]  # in the part's own frame
    if not np.any(step):
        return None
    if isinstance(shape, Polytope):
        ends = np.vstack([shape.hull_vertices, shape.hull_vertices + step])
        return Polytope(vertices=ends, position=shape.position, rotation=shape.rotation,
                        extension=shape.extension)  # fmt: skip
    if isinstance(shape, Sphere):
        rounding = shape.radius + shape.extension
        return Segment(ends=np.array([np.zeros(3), step]), position=shape.position,
                       rotation=shape.rotation, extension=rounding)  # fmt: skip
    return None


def scene_hits(
    scene: Scene,
    obj: UnionObject,
    hand: Hand,
    beta: FloatArray,
    rotation: FloatArray,
    position: FloatArray,
    tolerance: float,
    holds: Holds | None = None,
    grown: float = 0.0,
) -> dict[str, BoolArray]:
    """Which of n grasps the scene rules out, by check (:data:`CHECKS`): a hand point below the
    table or in a scene body at the grasp (``table``, ``obstacle``); the way in (``approach``:
    the open hand's travel against the table, the bodies and the object, then the fingers
    closing against the table and the bodies; where links held joints, each joint follows its
    finger's closing until its hold); the lift (``lift``: the closed hand and the object rising
    against the table and the bodies). Each grasp counts under the first check it fails.
    ``grown``: how far the object's pieces may stand out of its mesh (allowed on the way in).
    -> {name: (n,)}"""
    n = len(beta)
    if not scene.any() or n == 0:
        return {}
    table, bodies = scene.table, scene.bodies
    at_grasp = posed_shapes(hand, beta, rotation, position, holds)
    out: dict[str, BoolArray] = {}
    below = np.zeros(n, dtype=bool)
    if table is not None:
        below = _lowest(at_grasp, table.normal) < table.height - tolerance
    out["table"] = below
    inside = np.zeros(n, dtype=bool)
    if bodies is not None:
        inside = _inside(bodies, at_grasp, tolerance) & ~below
    out["obstacle"] = inside
    ruled = below | inside
    out["approach"] = _way_in(scene, obj, hand, beta, rotation, position, tolerance, holds,
                              grown, ruled)  # fmt: skip
    ruled |= out["approach"]
    out["lift"] = _lift(scene, obj, at_grasp, tolerance, ruled)
    return out


def may_clear_table(
    scene: Scene,
    hand: Hand,
    rotation: FloatArray,
    position: FloatArray,
    slide: FloatArray,
    tolerance: float,
) -> BoolArray:
    """Which of P palm placements (hand poses rotation (P, 3, 3), position (P, 3)) can still
    give a grasp that clears the table: the open hand (every finger at its way-in β) is above it
    at the grasp pose and, with an approach, where the way in starts, for some slide of the hand
    along its z within ``slide`` (P,) either way (a palm that seats by its own geometry slides so;
    0 elsewhere). Both are checks :func:`scene_hits` makes of every grasp whatever the fingers do
    once they close (its closing starts from the open hand at the grasp pose), and a slide moves
    every point's height by the same amount, so the placements this rules out give no grasp.
    -> (P,); all True without a table"""
    p = len(position)
    table = scene.table
    if table is None or p == 0:
        return np.ones(p, dtype=bool)
    open_beta = np.broadcast_to(scene.open_beta(hand), (p, len(hand.fingers)))
    z = rotation[:, :, 2]
    rise = np.abs(z @ table.normal) * slide  # the best slide's gain in height
    low = _lowest(posed_shapes(hand, open_beta, rotation, position), table.normal)
    if scene.approach > 0.0:
        start = posed_shapes(hand, open_beta, rotation, position - scene.approach * z)
        low = np.minimum(low, _lowest(start, table.normal))
    out: BoolArray = low + rise >= table.height - tolerance
    return out


def _way_in(
    scene: Scene,
    obj: UnionObject,
    hand: Hand,
    beta: FloatArray,
    rotation: FloatArray,
    position: FloatArray,
    tolerance: float,
    holds: Holds | None,
    grown: float,
    ruled: BoolArray,
) -> BoolArray:
    """Which of n grasps not yet ``ruled`` out the open hand cannot reach (:func:`scene_hits`)."""
    n = len(beta)
    way = np.zeros(n, dtype=bool)
    rows = np.flatnonzero(~ruled)
    if not len(rows) or scene.approach <= 0.0 and scene.table is None and scene.bodies is None:
        return way
    lo = scene.open_beta(hand)
    open_beta = np.broadcast_to(lo, (len(rows), len(lo)))
    rot, pos, z = rotation[rows], position[rows], rotation[rows][:, :, 2]
    hits = np.zeros(len(rows), dtype=bool)
    if scene.approach > 0.0:
        start = posed_shapes(hand, open_beta, rot, pos - scene.approach * z)
        if scene.table is not None:  # linear along the travel: its ends decide (the end is
            # the closing's first sample below)
            hits |= _lowest(start, scene.table.normal) < scene.table.height - tolerance
        for union, allowed in ((obj, tolerance + grown), (scene.bodies, tolerance)):
            if union is not None:
                free = np.flatnonzero(~hits)
                hits[free] |= swept_hits(union, _rows(start, free), z[free], scene.approach,
                                         allowed)  # fmt: skip
    for t in np.linspace(0.0, 1.0, CLOSING_SAMPLES)[:-1]:  # the grasp itself is checked
        free = np.flatnonzero(~hits)
        if not len(free) or (scene.table is None and scene.bodies is None):
            break
        closing = lo + t * (beta[rows][free] - lo)
        held = None if holds is None else tuple(
            held_beta(closing[:, k], h[rows][free]) for k, h in enumerate(holds)
        )  # fmt: skip
        shapes = posed_shapes(hand, closing, rot[free], pos[free], held)
        if scene.table is not None:
            hits[free] |= _lowest(shapes, scene.table.normal) < scene.table.height - tolerance
        if scene.bodies is not None:
            hits[free] |= _inside(scene.bodies, shapes, tolerance)
    way[rows] = hits
    return way


def _lift(
    scene: Scene,
    obj: UnionObject,
    at_grasp: list[tuple[ConvexPart, FloatArray, FloatArray]],
    tolerance: float,
    ruled: BoolArray,
) -> BoolArray:
    """Which of n grasps not yet ``ruled`` out cannot rise by ``scene.lift`` with the object:
    the hand's shapes at the grasp and the object's parts, against the table at the travel's two
    ends and the scene bodies along it."""
    n = len(ruled)
    out = np.zeros(n, dtype=bool)
    rows = np.flatnonzero(~ruled)
    if scene.lift <= 0.0 or not len(rows):
        return out
    up = np.broadcast_to(scene.up, (len(rows), 3))
    eye = np.broadcast_to(np.eye(3), (len(rows), 3, 3))
    carried = _rows(at_grasp, rows) + [(p, eye, np.zeros((len(rows), 3))) for p in obj.parts]
    hits = np.zeros(len(rows), dtype=bool)
    if scene.table is not None:
        for rise in (0.0, scene.lift):
            raised = [(s, r, p + rise * up) for s, r, p in carried]
            hits |= _lowest(raised, scene.table.normal) < scene.table.height - tolerance
    if scene.bodies is not None:
        free = np.flatnonzero(~hits)
        hits[free] |= swept_hits(scene.bodies, _rows(carried, free), up[free], scene.lift,
                                 tolerance)  # fmt: skip
    out[rows] = hits
    return out


def _rows(
    shapes: list[tuple[ConvexPart, FloatArray, FloatArray]], rows: np.ndarray
) -> list[tuple[ConvexPart, FloatArray, FloatArray]]:
    """The posed shapes at poses ``rows`` only."""
    return [(s, r[rows], p[rows]) for s, r, p in shapes]
