"""Links that touch: each finger closes the way GraspIt! closes a hand.

Under ``touch.links`` a finger is not asked where its tip alone meets the object. It closes
from β_lo, every joint following its closing variable t, until the first of its links meets
the object. That link is a contact; it stops, and so do the joints that move it (the joints
before it on the chain, held at the t where it touched). The joints after it close on, from
there, until one of their links touches in turn, and so on, until the last link touches or t
reaches β_hi. A joint's *hold* is the t at which it stopped; on the closing path every joint
stands at ``min(t, hold)`` (:func:`grasp_cli.hand.chains.held_beta`), so one finger may make
several contacts (a power grasp wraps its proximal and middle links around the object) and a
finger that meets nothing closes to its bound. The finger's closing variable where it stopped
(its *drive*, the last joints' β) is what the coupling and the report's ``joints`` see; a
mimic joint follows its driver only until a link before it stops (the way a wrapped tendon
lets a finger curl on, GraspIt!'s break-away). The closing is deterministic, so each placement
gives each finger one outcome.

A link touches with one of its own collision elements: every element of every link that a
finger moves (and a fingertip the scenario gives as a shape) is a *toucher*. At each stage the
touchers that still move are bracketed on the joint grid and refined
(:func:`grasp_cli.search.finger_roots.model_roots`, each as a finger of its own: the chain after the
held joints, placed at the held frame), and the first entry into the object after the stage's
start is the event; it must face the object (the element moves into it there), else the finger
is blocked and forms no grasp. A toucher already in the object where the finger opens blocks
it too. On a mesh, each event settles on the true triangles before the next stage starts
(:mod:`grasp_cli.search.settle`).

Under a scene's table, a toucher that reaches down to the table before it meets the object
stops there the same way, without a contact (:func:`_table_entries`): a finger closes onto the
table beside a low object as a hand's would, instead of through it.

The palm's own geometry touches the same way, where ``palm.contact`` allows and a placement
sets the palm's face on the object (standoff 0): before the fingers close, the hand slides along
its z, from the palm's thickness behind the placement to as far in front, until the first of
the palm's elements meets the object (:func:`seat_palm`); that is the palm's contact, and the
fingers close from there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray, IntArray
from grasp_cli.geometry.parts import ConvexPart
from grasp_cli.geometry.union import UnionObject
from grasp_cli.hand.chains import Finger, Hand, Joint, chain_poses
from grasp_cli.search.borderline import Borderline
from grasp_cli.search.finger_roots import facing_cosines, model_contacts, model_roots
from grasp_cli.search.scene import Table
from grasp_cli.search.settle import TrueObject, settle_roots
from grasp_cli.tolerances import tol, within_rounding


@dataclass(frozen=True)
class Toucher:
    """One convex element of a finger's link that may touch as the finger closes."""

    link: str  # the link's name, as contacts report it
    body: str | None  # the collision body it belongs to (None: a tip given as a shape)
    joints: tuple[Joint, ...]  # its chain from H
    moving: tuple[int, ...]  # the indices in ``joints`` of the moving ones
    shape: ConvexPart  # in the link's frame
    approach: FloatArray | None  # a fingertip's working side; None: the closing motion
    element: int = -1  # its index among its body's shapes (−1: a tip given as a shape)

    def stage(self, finger: Finger, depth: int) -> Finger:
        """The toucher as a finger of its own once ``depth`` joints are held: the chain after
        them (whose frame the held joints place)."""
        first = self.moving[depth - 1] + 1 if depth else 0
        return Finger(
            name=self.link,
            joints=self.joints[first:],
            tip_shape=self.shape,
            approach=self.approach,
            beta_lo=finger.beta_lo,
            beta_hi=finger.beta_hi,
        )

    def held_frame(
        self, depth: int, new_depth: int, t: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """The frame after the toucher's first ``new_depth`` moving joints, relative to the one
        after its first ``depth``, with the joints between at ``t``.
        t : (n,) -> (n, 3, 3), (n, 3)"""
        first = self.moving[depth - 1] + 1 if depth else 0
        return chain_poses(self.joints[first : self.moving[new_depth - 1] + 1], t)


def touchers(hand: Hand, index: int) -> list[Toucher]:
    """The touchers of finger ``index``, the nearest the palm first: every element of each link
    it moves whose chain starts as the finger's does (a link on a side branch does not touch;
    its body is still checked), and its tip where the scenario gives one."""
    finger = hand.fingers[index]
    out = []
    for body in hand.bodies:
        if body.finger != index or not body.tip_chain:
            continue
        moving = tuple(k for k, j in enumerate(body.joints) if j.kind != "fixed")
        if not moving:
            continue
        out += [Toucher(body.name, body.name, body.joints, moving, shape, None, e)
                for e, shape in enumerate(body.shapes)]  # fmt: skip
    if finger.tip_body is None:
        moving = tuple(k for k, j in enumerate(finger.joints) if j.kind != "fixed")
        out.append(Toucher(finger.link or f"{finger.name}.tip", None, finger.joints, moving,
                           finger.tip_shape, finger.approach))  # fmt: skip
    return sorted(out, key=lambda t: len(t.moving))


#: the palm's approach where a placement sets its face on the object (:func:`seat_palm`): a
#: slide along H's z
SLIDE = Joint("palm.seat", "prismatic", np.zeros(3), np.eye(3), np.array([0.0, 0.0, 1.0]))


def palm_touchers(hand: Hand) -> list[Toucher]:
    """Every element of the palm's bodies (the links rigid with the palm), each on the slide
    along H's z (:data:`SLIDE`)."""
    return [
        Toucher(body.name, body.name, (SLIDE, *body.joints), (0,), shape, None, e)
        for body in hand.bodies
        if body.finger is None
        for e, shape in enumerate(body.shapes)
    ]


def palm_thickness(pieces: list[Toucher]) -> float:
    """How far the palm's elements reach along H's z, front to back (a length)."""
    z = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    front, back = -np.inf, -np.inf
    for piece in pieces:
        rot, pos = chain_poses(piece.joints[1:], np.zeros(1))
        h = z @ pos[0] + piece.shape.support(z @ rot[0])
        front, back = max(front, float(h[0])), max(back, float(h[1]))
    return front + back


def seat_palm(
    obj: UnionObject,
    pieces: list[Toucher],
    rotation: FloatArray,
    position: FloatArray,
    samples: int,
    truth: TrueObject | None = None,
    near: Borderline | None = None,
) -> Closed:
    """The palm seated on the object at P placements that set its face on it: the hand slides
    along its z, from the palm's thickness behind the placement to as far in front, until one
    of the palm's elements (``pieces``, :func:`palm_touchers`) touches, closing the way a finger
    closes (:func:`close_finger`: blocked where the palm is in the object already at the back
    of the slide, or meets it without facing it; on a mesh the contact settles on the true
    triangles). The drive is the slide where it touched: the hand moves by it along its z."""
    travel = palm_thickness(pieces)
    slide = Finger(name="palm", joints=(SLIDE,), tip_shape=pieces[0].shape, approach=None,
                   beta_lo=-travel, beta_hi=travel)  # fmt: skip
    return close_finger(obj, slide, pieces, rotation, position, samples, truth, near)


#: the share of a finger's range over which its first motion is judged (:func:`opening_fingers`)
FIRST_MOTION = 0.01


def opening_fingers(hand: Hand) -> list[str]:
    """The fingers whose β opens them: as β leaves β_lo the tip's centre moves away from H's z
    axis (the hand's axis) without rising along it toward the object. Links touch as a finger
    closes from β_lo, so such a finger meets little that way. (A thumb that sweeps across the
    palm moves toward the axis first.)"""
    out = []
    for finger in hand.fingers:
        step = FIRST_MOTION * (finger.beta_hi - finger.beta_lo)
        centre, _ = finger.tip(np.array([finger.beta_lo, finger.beta_lo + step]))
        radial = np.hypot(centre[:, 0], centre[:, 1])
        scale = 1e-9 * (1.0 + float(np.max(np.abs(centre))))
        if radial[1] > radial[0] + scale and centre[1, 2] <= centre[0, 2] + scale:
            out.append(finger.name)
    return out


@dataclass(frozen=True)
class Closed:
    """How one finger closed at P placements: whether it could (``formed``: no link in the
    object where it opens, each contact facing it and, on a mesh, on its triangles), each moving
    joint's hold (P, k), the drive (P,), and its contacts in the order they were made, by
    placement: placement (c,), toucher (c,), β (c,), point (c, 3) on the object, outward normal
    (c, 3), part (c,)."""

    formed: BoolArray
    holds: FloatArray
    drive: FloatArray
    placement: IntArray
    toucher: IntArray
    beta: FloatArray
    point: FloatArray
    normal: FloatArray
    part: IntArray
    not_facing: IntArray  # the placements blocked by a contact that does not face the object
    off_mesh: IntArray  # the placements whose contact met no true surface

    def touches(self) -> BoolArray:
        """Where the finger made a contact. (P,)"""
        out = np.zeros(len(self.formed), dtype=bool)
        out[self.placement] = True
        return out

    def spread(self, rows: IntArray, count: int) -> Closed:
        """The outcome at ``count`` placements of which these were ``rows`` (the others not
        closed: not formed, open)."""
        formed = np.zeros(count, dtype=bool)
        formed[rows] = self.formed
        holds = np.full((count, self.holds.shape[1]), np.nan)
        holds[rows] = self.holds
        drive = np.full(count, np.nan)
        drive[rows] = self.drive
        return Closed(formed, holds, drive, rows[self.placement], self.toucher, self.beta,
                      self.point, self.normal, self.part, rows[self.not_facing],
                      rows[self.off_mesh])  # fmt: skip


def close_finger(
    obj: UnionObject,
    finger: Finger,
    pieces: list[Toucher],
    rotation: FloatArray,
    position: FloatArray,
    samples: int,
    truth: TrueObject | None = None,
    near: Borderline | None = None,
    table: Table | None = None,
) -> Closed:
    """GraspIt!'s closing of one finger at P hand poses (rotation (P, 3, 3), position (P, 3));
    ``pieces``: its touchers (:func:`touchers`); on a mesh (``truth``) each stage's contacts
    settle on its true triangles; ``near`` gets the placements of borderline decisions. Where a
    ``table`` stands under the object, a toucher that reaches down to it first stops there as
    one that touches would, without a contact (:func:`_table_entries`)."""
    count, k = len(position), finger.moving
    holds = np.full((count, k), finger.beta_hi)
    drive = np.full(count, finger.beta_hi)
    formed = np.ones(count, dtype=bool)
    depth = np.zeros(count, dtype=np.intp)
    start = np.full(count, finger.beta_lo)
    frame_rot, frame_pos = rotation.copy(), position.copy()
    active = formed.copy()
    found: list[tuple[IntArray, IntArray, FloatArray, FloatArray, FloatArray, IntArray]] = []
    not_facing: list[IntArray] = []
    off_mesh: list[IntArray] = []
    grid_beta = np.linspace(finger.beta_lo, finger.beta_hi, samples)
    while active.any():
        d = int(depth[active].min())
        rows = np.flatnonzero(active & (depth == d))
        event = _first_event(obj, finger, pieces, d, frame_rot[rows], frame_pos[rows],
                             start[rows], grid_beta, samples,
                             None if near is None else near.within(rows), table)  # fmt: skip
        beta, which, blocked, floored = event
        formed[rows[blocked]] = False
        not_facing.append(rows[blocked])
        hit = np.flatnonzero(~blocked & (which >= 0) & ~floored)
        free = np.flatnonzero(~blocked & (which < 0))
        holds[rows[free], d:] = finger.beta_hi
        drive[rows[free]] = finger.beta_hi
        active[rows[blocked]] = False
        active[rows[free]] = False
        stopped_at_table = np.flatnonzero(~blocked & floored)
        for t in np.unique(which[stopped_at_table]):
            at = stopped_at_table[which[stopped_at_table] == t]
            _stop(pieces[int(t)], finger, d, rows[at], beta[at], (holds, drive, active, depth,
                  start, frame_rot, frame_pos))  # fmt: skip
        for t in np.unique(which[hit]):
            at = hit[which[hit] == t]
            piece = pieces[int(t)]
            stage = piece.stage(finger, d)
            r = rows[at]
            contact = _contact(obj, stage, frame_rot[r], frame_pos[r], beta[at], truth,
                               None if near is None else near.within(r))  # fmt: skip
            b, point, normal, part, kept, facing = contact
            lost, flipped = r[~kept], r[kept & ~facing]
            for stopped in (lost, flipped):
                formed[stopped], active[stopped] = False, False
            off_mesh.append(lost)
            not_facing.append(flipped)
            ok = kept & facing
            r, b = r[ok], np.maximum(b[ok], start[r[ok]])
            found.append((r, np.full(len(r), t), b, point[ok], normal[ok], part[ok]))
            _stop(piece, finger, d, r, b, (holds, drive, active, depth, start, frame_rot,
                                           frame_pos))  # fmt: skip
    return _gathered(formed, holds, drive, found, not_facing, off_mesh)


def _stop(
    piece: Toucher,
    finger: Finger,
    depth: int,
    rows: IntArray,
    beta: FloatArray,
    state: tuple[FloatArray, FloatArray, BoolArray, IntArray, FloatArray, FloatArray, FloatArray],
) -> None:
    """The toucher ``piece`` stopped at ``beta`` (k,) at closing ``rows`` (k,) holding ``depth``
    joints: the joints that move it hold there, and the finger's drive is that β; the joints
    after it close on from there, from its held frame (the closing's state, in place: holds,
    drive, active, depth, start, frame rotation and position)."""
    holds, drive, active, depths, start, frame_rot, frame_pos = state
    new = len(piece.moving)
    holds[rows, depth:new] = beta[:, None]
    drive[rows] = beta
    if new >= finger.moving:
        active[rows] = False
        return
    rel_rot, rel_pos = piece.held_frame(depth, new, beta)
    frame_pos[rows] = frame_pos[rows] + np.einsum("nij,nj->ni", frame_rot[rows], rel_pos)
    frame_rot[rows] = frame_rot[rows] @ rel_rot
    depths[rows], start[rows] = new, beta


def _gathered(
    formed: BoolArray,
    holds: FloatArray,
    drive: FloatArray,
    found: list[tuple[IntArray, IntArray, FloatArray, FloatArray, FloatArray, IntArray]],
    not_facing: list[IntArray],
    off_mesh: list[IntArray],
) -> Closed:
    """The contacts of every stage, in placement then closing order (a finger's contacts at
    one placement come in increasing β)."""
    if found:
        columns = zip(*found, strict=True)
        placement, toucher, beta, point, normal, part = (np.concatenate(c) for c in columns)
    else:
        placement, toucher, part = (np.empty(0, dtype=np.intp) for _ in range(3))
        beta, point, normal = np.empty(0), np.empty((0, 3)), np.empty((0, 3))
    keep = formed[placement]
    order = np.lexsort((beta[keep], placement[keep]))
    pick = np.flatnonzero(keep)[order]
    return Closed(
        formed, holds, drive, placement[pick].astype(np.intp), toucher[pick].astype(np.intp),
        beta[pick], point[pick], normal[pick], part[pick].astype(np.intp),
        np.unique(np.concatenate(not_facing)) if not_facing else np.empty(0, dtype=np.intp),
        np.unique(np.concatenate(off_mesh)) if off_mesh else np.empty(0, dtype=np.intp),
    )  # fmt: skip


def _first_event(
    obj: UnionObject,
    finger: Finger,
    pieces: list[Toucher],
    depth: int,
    rotation: FloatArray,
    position: FloatArray,
    start: FloatArray,
    grid_beta: FloatArray,
    samples: int,
    near: Borderline | None,
    table: Table | None = None,
) -> tuple[FloatArray, IntArray, BoolArray, BoolArray]:
    """The first toucher to meet the object (or to reach down to the ``table``) at n placements
    that hold ``depth`` joints (their held frames: rotation (n, 3, 3), position (n, 3)), closing
    on from ``start`` (n,): its β (n,), its index (n,; −1: none meets either before β_hi), where
    the finger is blocked (n,: a toucher in the object at the start, or meeting it first
    without facing it) and where the event is the table's (n,; the object's on a tie)."""
    n = len(position)
    floors = [np.full(n, np.inf) for _ in pieces]  # per toucher: where it reaches the table
    if table is not None:
        for index, piece in enumerate(pieces):
            if len(piece.moving) > depth:
                floors[index] = _table_entries(piece.stage(finger, depth), table, rotation,
                                               position, start, grid_beta)  # fmt: skip
    firsts = [np.full(n, np.inf) for _ in pieces]  # per toucher: its first facing entry
    blocked_at = np.full(n, np.inf)
    # an entry after the table stops the finger is not wanted either
    soonest = np.min(floors, axis=0, initial=np.inf) if pieces else np.full(n, np.inf)
    for index in toucher_order(pieces):
        piece = pieces[index]
        if len(piece.moving) <= depth:
            continue
        # a bracket that starts after an entry already found cannot hold the first one
        select = _FirstEntry(grid_beta, start, depth == 0, soonest)
        # nor is ρ wanted at a sample whose bracket from below starts there or later
        late = np.zeros((n, samples), dtype=bool)
        late[:, 1:] = grid_beta[None, :-1] >= soonest[:, None]
        roots, sideways, _ = model_roots(obj, piece.stage(finger, depth), rotation, position,
                                         samples, near, select, late)  # fmt: skip
        first = firsts[index]
        first[roots.placement] = np.maximum(roots.beta, start[roots.placement])
        soonest = np.minimum(soonest, first)
        # in the object where the stage starts, or meeting it first without facing it
        blocked_at[select.inside] = start[select.inside]
        blocked_at[sideways] = np.minimum(blocked_at[sideways], grid_beta[select.entry[sideways]])
    if not firsts:
        nothing = np.zeros(n, dtype=bool)
        return np.full(n, np.inf), np.full(n, -1, dtype=np.intp), nothing, nothing
    entries = np.array(firsts)
    floored = np.array(floors) < entries
    events = np.where(floored, np.array(floors), entries)
    which = np.where(np.isfinite(events).any(axis=0), np.argmin(events, axis=0), -1)
    best = events.min(axis=0, initial=np.inf)
    if near is not None and len(pieces) > 1:
        second = np.partition(events, 1, axis=0)[1]
        both = np.flatnonzero(np.isfinite(second))
        tie = within_rounding(second[both] - best[both], 0.0, 2.0 * obj.bounding_radius)
        near.add("first_link", both[tie])
    at_table = (which >= 0) & floored[np.maximum(which, 0), np.arange(n)]
    return (best, which.astype(np.intp), np.isfinite(blocked_at) & (blocked_at <= best),
            at_table)  # fmt: skip


#: bisection steps that refine where a toucher reaches the table (to rounding of any β range)
TABLE_BISECTIONS = 60


def _table_entries(
    stage: Finger,
    table: Table,
    rotation: FloatArray,
    position: FloatArray,
    start: FloatArray,
    grid_beta: FloatArray,
) -> FloatArray:
    """Where a toucher (``stage``: its chain after the held joints, its element as the tip)
    first reaches down to the table's plane as it closes on from ``start`` (n,) at its held
    frames (rotation (n, 3, 3), position (n, 3) in O): its lowest point along the table's
    normal is tracked on the joint grid and the first bracket from above to at or below the
    plane is bisected, the β returned the last above it. inf where it stays above up to β_hi
    (or is at or below the plane already at the start: the scene's checks rule that out). ->
    (n,)"""
    n, g = len(position), len(grid_beta)

    def height(beta: FloatArray, rot: FloatArray, pos: FloatArray) -> FloatArray:
        link_rot, link_pos = stage.link_poses(beta)
        world = rot @ link_rot
        down = -np.einsum("nji,j->ni", world, table.normal)
        lowest = (pos + np.einsum("nij,nj->ni", rot, link_pos)) @ table.normal
        return np.asarray(lowest - stage.tip_shape.support(down) - table.height)

    on_grid = height(np.tile(grid_beta, n), np.repeat(rotation, g, axis=0),
                     np.repeat(position, g, axis=0)).reshape(n, g)  # fmt: skip
    at_start = height(start, rotation, position)
    first = np.searchsorted(grid_beta, start, side="right")  # the first sample past the start
    columns = np.arange(g)[None, :]
    inner = columns - 1 >= first[:, None]  # the bracket ends at a sample whose left one is on
    left = np.where(inner, np.roll(on_grid, 1, axis=1), at_start[:, None])
    left_beta = np.where(inner, np.roll(grid_beta, 1)[None, :], start[:, None])
    crosses = (columns >= first[:, None]) & (left > 0.0) & (on_grid <= 0.0)
    rows = np.flatnonzero(crosses.any(axis=1))
    out = np.full(n, np.inf)
    if not len(rows):
        return out
    column = np.argmax(crosses[rows], axis=1)
    lo, hi = left_beta[rows, column], grid_beta[column]
    rot, pos = rotation[rows], position[rows]
    for _ in range(TABLE_BISECTIONS):
        mid = 0.5 * (lo + hi)
        above = height(mid, rot, pos) > 0.0
        lo, hi = np.where(above, mid, lo), np.where(above, hi, mid)
    out[rows] = lo
    return out


def toucher_order(pieces: list[Toucher]) -> list[int]:
    """The order in which a stage brackets its touchers: the farthest from the palm first (the
    most joints move them), since they sweep the most and usually meet the object soonest, so
    the grids of the others are cut short the most (any order finds the same first entry)."""
    return sorted(range(len(pieces)), key=lambda i: -len(pieces[i].moving))


class _FirstEntry:
    """Picks, from a toucher's grid of ρ (n, G), only the bracket of its first entry into the
    object after each stage's ``start`` (n,) (the one root the closing needs), where it starts
    below ``before`` (n,: the soonest entry of the touchers already bracketed); records that
    entry's lower sample (``entry``, −1 where none) and where the toucher is in the object
    already at the start (``inside``: at the open bound, the first sample; later, the samples
    on both sides of the start)."""

    def __init__(
        self, grid_beta: FloatArray, start: FloatArray, opening: bool, before: FloatArray
    ) -> None:
        self.grid_beta, self.start, self.opening = grid_beta, start, opening
        self.before = before  # (n,) only brackets that start below it
        self.entry = np.empty(0, dtype=np.intp)
        self.inside = np.empty(0, dtype=bool)

    def __call__(self, rho: FloatArray) -> tuple[IntArray, IntArray, IntArray, IntArray]:
        n, g = rho.shape
        s = np.clip(np.searchsorted(self.grid_beta, self.start, side="right") - 1, 0, g - 2)
        rows = np.arange(n)
        before, after = (rho[:, 0], rho[:, 0]) if self.opening else (rho[rows, s], rho[rows, s + 1])
        self.inside = np.asarray((before <= 0.0) & (after <= 0.0))
        enters = (rho[:, :-1] > 0.0) & (rho[:, 1:] <= 0.0)
        enters &= np.arange(g - 1)[None, :] >= s[:, None]
        enters &= self.grid_beta[None, :-1] < self.before[:, None]
        entry = np.where(enters.any(axis=1) & ~self.inside, np.argmax(enters, axis=1), -1)
        self.entry = entry.astype(np.intp)
        p = np.flatnonzero(entry >= 0)
        lower = self.entry[p]
        zero = rho[p, lower + 1] == 0.0  # an exact zero on the grid is the root itself
        return p[~zero], lower[~zero], p[zero], lower[zero] + 1


def _contact(
    obj: UnionObject,
    stage: Finger,
    rotation: FloatArray,
    position: FloatArray,
    beta: FloatArray,
    truth: TrueObject | None,
    near: Borderline | None,
) -> tuple[FloatArray, FloatArray, FloatArray, IntArray, BoolArray, BoolArray]:
    """Where a stage's touchers meet the object at their events: β, the object's point, its
    outward normal, the part, which are kept (on a mesh: those that meet its triangles) and
    which still face it there."""
    found = model_contacts(obj, stage, rotation, position, beta)
    point, normal, part = found.contact.copy(), found.normal.copy(), found.part
    kept = np.ones(len(beta), dtype=bool)
    if near is not None:
        near.add("part", np.flatnonzero(found.borderline))
    if truth is not None and truth.any():
        m = settle_roots(truth, stage, rotation, position, beta, part)
        moved = np.isfinite(m.point[:, 0])
        point[moved], normal[moved] = m.point[moved], m.normal[moved]
        beta, kept = m.beta, m.touches
        if near is not None:
            near.add("march", np.flatnonzero(m.borderline))
    cosine = facing_cosines(stage, rotation, position, beta, point, normal)
    return beta, point, normal, part, kept, np.asarray(cosine < -tol.facing)
