"""The search for feasible grasps (the paper's Algorithm 1), vectorised over placements.

For every palm placement and finger, all roots of ``β ↦ ρ(β) = sd(c(β), O) − r`` in the finger's
bounds are bracketed on a grid of β and refined by the Illinois method (regula falsi that halves
a stale end's value), all brackets at once. A root counts when
the fingertip's working side faces the object (approach · outward normal < 0). Every combination of
one root per finger that meets the coupling is a feasible grasp; under a hand's touch rule, a
finger may also stand idle, touching nothing (:mod:`grasp_cli.search.touch`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, NamedTuple

import numpy as np

from grasp_cli import sizes
from grasp_cli.arrays import BoolArray, FloatArray, IntArray
from grasp_cli.geometry.patch import PatchTolerance
from grasp_cli.geometry.transforms import tangent_frames
from grasp_cli.geometry.union import UnionObject
from grasp_cli.hand.chains import Hand
from grasp_cli.hand.collision import CollisionCounts, collision_hits
from grasp_cli.parallel import ordered_map
from grasp_cli.search.borderline import Borderline, BorderlinePlacement
from grasp_cli.search.finger_roots import _Roots, _settled, _subset, model_roots
from grasp_cli.search.patches import grasp_patches
from grasp_cli.search.placement import Placements
from grasp_cli.search.scene import Scene, scene_hits
from grasp_cli.search.settle import TrueObject
from grasp_cli.search.staged import (
    Closed,
    Toucher,
    close_finger,
    palm_touchers,
    seat_palm,
    touchers,
)
from grasp_cli.search.touch import IDLE, combinations, idle_placements, may_form, stands
from grasp_cli.tolerances import within_rounding

Advance = Callable[[int], None]


@dataclass(frozen=True)
class Grasp:
    """A feasible grasp: where the palm is, the fingers' β and the contacts (fingers, then palm)."""

    id: int
    family: int
    placement: dict[str, float]
    beta: FloatArray  # (m,)
    bodies: tuple[str, ...]  # contact -> finger name or "palm"
    parts: tuple[str, ...]  # contact -> name of the object part touched
    points: FloatArray  # (c, 3) contact points in O
    normals: FloatArray  # (c, 3) inward unit normals
    tangents: FloatArray  # (c, 3) each contact's first tangent o (unit, normal to the normal)
    hand_pose: FloatArray = field(default_factory=lambda: np.eye(4))  # (4, 4) T_O_root
    joint_positions: dict[str, float] = field(default_factory=dict)  # every named joint
    index: int = -1  # the placement's index in its family
    #: per contact, None (a point) or its patch's vertices (v, 3) in O; () where none is a patch
    patches: tuple[FloatArray | None, ...] = ()
    #: (3,) in O: how far the hand moved from its placement when coupled fingers re-centred the
    #: free object, or the palm slid along H's z until it touched (None: it stands at its
    #: placement)
    shift: FloatArray | None = None
    #: per finger: "touch", or where it stands touching nothing ("closed", "open"); () where
    #: every finger touches (search/touch.py)
    stands: tuple[str, ...] = ()
    #: per contact, the link it is on (a finger's link, or the palm's); () where not known
    links: tuple[str, ...] = ()
    #: per finger, the β of each moving joint (k,) where links touched and held them
    #: (search/staged.py); () where every joint stands at its finger's β
    holds: tuple[FloatArray, ...] = ()

    def touches(self, finger: int) -> bool:
        """Whether finger ``finger`` (its index in the hand) makes a contact."""
        return not self.stands or self.stands[finger] == "touch"

    @property
    def touching(self) -> tuple[int, ...]:
        """The indices of the fingers that make contacts, in order (they come first among the
        contacts, the palm after them)."""
        return tuple(k for k in range(len(self.beta)) if self.touches(k))


@dataclass
class SearchStats:
    """What the search tried, for the report."""

    placements: int = 0
    placements_all_fingers_touch: int = 0
    combinations: int = 0
    feasible: int = 0
    roots_rejected_facing: int = 0
    #: model roots whose finger, closing on, met no true mesh surface (see settle.py)
    roots_off_the_mesh: int = 0
    #: the largest coupling residual of every combination of roots tried
    spreads: list[float] = field(default_factory=list)
    #: combinations that met the coupling but that a link body ruled out
    collisions: CollisionCounts = field(default_factory=CollisionCounts)
    #: combinations clear of the object that the scene ruled out (search/scene.py), by check
    scene: CollisionCounts = field(default_factory=CollisionCounts)
    #: with ``recentre``: each placement where every finger touched (the palm not) but no
    #: combination met the coupling, as a grasp of its closest combination (id 0), to re-centre
    misses: list[Grasp] = field(default_factory=list)
    #: the grasps that re-centring added (see planning/closing.py)
    recentred: int = 0
    #: decisions taken within rounding of their threshold, by kind (search/borderline.py)
    borderline: dict[str, int] = field(default_factory=dict)
    #: the placements where they were taken, with their share of every count
    borderline_placements: list[BorderlinePlacement] = field(default_factory=list)

    def merge(self, other: SearchStats) -> None:
        """Add another chunk's counts (in order)."""
        self.collisions.merge(other.collisions)
        self.scene.merge(other.scene)
        self.placements += other.placements
        self.placements_all_fingers_touch += other.placements_all_fingers_touch
        self.combinations += other.combinations
        self.feasible += other.feasible
        self.roots_rejected_facing += other.roots_rejected_facing
        self.roots_off_the_mesh += other.roots_off_the_mesh
        self.spreads += other.spreads
        self.misses += other.misses
        self.recentred += other.recentred
        for name, count in other.borderline.items():
            self.borderline[name] = self.borderline.get(name, 0) + count
        self.borderline_placements += other.borderline_placements


def search(
    obj: UnionObject,
    hand: Hand,
    families: list[Placements],
    samples: int,
    progress: Advance | None = None,
    workers: int = 1,
    truth: TrueObject | None = None,
    patch_rules: tuple[PatchTolerance | None, ...] | None = None,
    recentre: bool = False,
    scene: Scene | None = None,
    first: int = 0,
    chunk: int = sizes.SEARCH_CHUNK,
) -> tuple[list[Grasp], SearchStats]:
    """Every feasible grasp over the placement families from ``first`` on, in placement order.

    samples : joint-grid size used to bracket the roots of each finger
    progress : called with the number of placements just finished
    workers : processes sharing the chunks of placements (the result does not depend on it)
    truth : the mesh parts' own triangles, on which the contacts settle
    patch_rules : per finger, how its tip's flat face makes a contact patch
        (:mod:`grasp_cli.search.patches`), or None where it makes none
    recentre : keep the near misses of coupled fingers in ``stats.misses``
    scene : what else a grasp must clear (a table, on the way in too)
    first : the first family searched (the others are only there to keep their indices)
    chunk : placements a chunk at most (a chunk's are searched together, in one process)
    """
    chunks = [
        (family_index, start, min(start + chunk, len(family)))
        for family_index, family in enumerate(families)
        if family_index >= first
        for start in range(0, len(family), chunk)
    ]
    grasps: list[Grasp] = []
    stats = SearchStats()
    rules = patch_rules if patch_rules is not None else (None,) * len(hand.fingers)
    work = (obj, hand, families, samples, truth, rules, recentre, scene or Scene())
    for found, chunk_stats, count in ordered_map(_search_chunk, work, chunks, workers):
        grasps += [replace(g, id=len(grasps) + k + 1) for k, g in enumerate(found)]
        stats.merge(chunk_stats)
        if progress is not None:
            progress(count)
    stats.feasible = len(grasps)
    at: dict[tuple[int, int], list[int]] = {}
    for g in grasps:
        at.setdefault((g.family, g.index), []).append(g.id)
    stats.borderline_placements = [
        replace(b, grasps=tuple(at.get((b.family, b.index), ())))
        for b in stats.borderline_placements
    ]
    return grasps, stats


def _search_chunk(
    work: tuple[
        UnionObject,
        Hand,
        list[Placements],
        int,
        TrueObject | None,
        tuple[PatchTolerance | None, ...],
        bool,
        Scene,
    ],
    chunk: tuple[int, int, int],
) -> tuple[list[Grasp], SearchStats, int]:
    """The grasps (ids still 0) of placements [start, stop) of one family."""
    obj, hand, families, samples, truth, rules, recentre, scene = work
    family_index, start, stop = chunk
    family = families[family_index]
    rotation, position = family.hand_poses(hand.palm_offset)
    rot, pos = rotation[start:stop], position[start:stop]
    n = stop - start
    stats = SearchStats()
    near = Borderline()
    tally = _Tally(n, truth is not None and truth.any(), scene.any())
    part_names = [p.name for p in obj.parts]
    rule = hand.touch
    if rule.links:
        found = _closing_grasps(obj, hand, (family_index, family, start), rot, pos, samples,
                                truth, scene, (stats, tally, near))  # fmt: skip
        _finish(stats, tally, near, family_index, start)
        return found, stats, n
    per_finger, idle = [], []
    for finger in hand.fingers:
        roots, rejected, grid = model_roots(obj, finger, rot, pos, samples, near)
        per_finger.append(roots)
        idle.append(idle_placements(rule, grid))
        np.add.at(tally.not_facing, rejected, 1)
    palm = hand.palm_contact & (family.distances[start:stop] == 0)
    if truth is not None and truth.any():
        # settling on a mesh's triangles is the costly step: only where the touch rule can
        # still be met (each root settles on its own, so the roots kept are the same)
        def alive() -> IntArray:
            has_root = [np.isin(np.arange(n), r.placement) for r in per_finger]
            return np.flatnonzero(may_form(rule, has_root, idle, palm))

        for k, finger in enumerate(hand.fingers):
            here = _subset(per_finger[k], np.isin(per_finger[k].placement, alive()))
            per_finger[k], flipped, lost = _settled(
                truth, finger, rot, pos, here, 2.0 * obj.bounding_radius, near
            )
            np.add.at(tally.not_facing, flipped, 1)
            np.add.at(tally.off_mesh, lost, 1)
    coupling = hand.coupling
    idle_beta = np.array([rule.idle_beta(f) for f in hand.fingers])
    combos: list[tuple[int, tuple[int, ...], FloatArray]] = []
    misses: list[tuple[int, tuple[int, ...], FloatArray]] = []
    for local in range(n):
        options = [np.flatnonzero(r.placement == local) for r in per_finger]
        tally.all_touch[local] = all(len(o) for o in options)
        closest: tuple[float, tuple[int, ...], FloatArray] | None = None
        met = False
        may_idle = [bool(i[local]) for i in idle]
        for combo in combinations(rule, options, may_idle, bool(palm[local])):
            beta = np.array(
                [r.beta[j] if j != IDLE else b
                 for r, j, b in zip(per_finger, combo, idle_beta, strict=True)]
            )  # fmt: skip
            tally.combinations[local] += 1
            residual = np.abs(coupling.matrix @ beta - coupling.rhs)
            spread = float(np.max(residual)) if len(residual) else 0.0
            stats.spreads.append(spread)
            if np.any(within_rounding(residual, coupling.tolerance, coupling.tolerance)):
                near.add("coupling", [local])
            if coupling.satisfied(beta[None, :])[0]:
                combos.append((local, combo, beta))
                met = True
            elif IDLE not in combo and (closest is None or spread < closest[0]):
                closest = (spread, combo, beta)
        if recentre and not met and closest is not None and not palm[local]:
            misses.append((local, closest[1], closest[2]))
    if combos and hand.bodies:
        rows = np.array([c[0] for c in combos])
        betas = np.array([c[2] for c in combos])
        stood = np.array([[j == IDLE for j in c[1]] for c in combos])
        hits, touching = collision_hits(obj, hand, betas, rot[rows], pos[rows], stood)
        near.add("collision", rows[touching])
        tally.collisions(rows, hits)
        free = stats.collisions.take(hits, len(combos))
        combos = [c for c, ok in zip(combos, free, strict=True) if ok]
    if combos and scene.any():
        rows = np.array([c[0] for c in combos])
        betas = np.array([c[2] for c in combos])
        hits = scene_hits(scene, obj, hand, betas, rot[rows], pos[rows], hand.collision_tolerance,
                          grown=model_allowance(obj, truth))  # fmt: skip
        tally.scene(rows, hits)
        free = stats.scene.take(hits, len(combos))
        combos = [c for c, ok in zip(combos, free, strict=True) if ok]
    contacts = [
        _contacts(family, start + local, rot[local], hand, per_finger, combo, part_names)
        for local, combo, _ in combos
    ]
    found = [
        _make_grasp(
            family_index,
            family,
            start + local,
            rot[local],
            pos[local],
            hand,
            beta,
            c,
            t,
            () if rule.every_finger else stands(combo, rule),
        )  # fmt: skip
        for (local, combo, beta), c, t in zip(combos, contacts, _tangents(contacts), strict=True)
    ]
    if any(r is not None for r in rules):
        found, seated = _with_patches(obj, hand, rules, combos, rot, pos, per_finger, found)
        near.add("patch", [c[0] for c, flag in zip(combos, seated, strict=True) if flag])
    np.add.at(tally.feasible, np.array([c[0] for c in combos], dtype=np.intp), 1)
    near_misses = [
        _contacts(family, start + local, rot[local], hand, per_finger, combo, part_names)
        for local, combo, _ in misses
    ]
    stats.misses = [
        _make_grasp(family_index, family, start + local, rot[local], pos[local], hand, beta, c, t)
        for (local, _, beta), c, t in zip(misses, near_misses, _tangents(near_misses), strict=True)
    ]
    _finish(stats, tally, near, family_index, start)
    return found, stats, n


def _finish(
    stats: SearchStats, tally: _Tally, near: Borderline, family_index: int, start: int
) -> None:
    """A chunk's counts and borderline placements into its stats."""
    tally.into(stats)
    stats.borderline = near.counts()
    stats.borderline_placements = [
        BorderlinePlacement(
            family_index, start + local, tuple(near.decisions_at(local)), tally.at(local)
        )  # fmt: skip
        for local in near.placements()
    ]


@dataclass
class HandClosed:
    """How the whole hand closed at n poses where links touch (search/staged.py): the poses
    that form a grasp (``rows``, in order) and, at every pose, why it does not (None where it
    does); each finger's outcome, the palm's (None: it does not seat by its own geometry) and
    the touchers they were closed with; the fingers' drives (n, m) and holds (per finger
    (n, k)), which fingers touch (m, n), where the palm touches (n,), how far the palm's slide
    moved the hand (n, 3) and the hand's positions after it (n, 3)."""

    rows: IntArray
    failure: list[str | None]
    closed: list[Closed]
    seated: Closed | None
    pieces: list[list[Toucher]]
    drive: FloatArray
    holds: list[FloatArray]
    touches: BoolArray
    palm: BoolArray
    shift: FloatArray
    position: FloatArray


def close_hand(
    obj: UnionObject,
    hand: Hand,
    rot: FloatArray,
    pos: FloatArray,
    palm: BoolArray,
    samples: int,
    truth: TrueObject | None,
    scene: Scene,
    record: tuple[SearchStats, _Tally, Borderline],
) -> HandClosed:
    """The hand closed at n poses (rot (n, 3, 3), pos (n, 3)) where links touch: the palm seats
    where ``palm`` (n,) says its face is on the object, then each finger closes once, so a pose
    gives at most one grasp; it is kept where the contacts meet the touch rule, the drives the
    coupling, and the links that did not touch are clear of the object, the other fingers and
    the scene. ``record`` takes the search's counts."""
    stats, tally, near = record
    rule, n, m = hand.touch, len(pos), len(hand.fingers)
    failure: list[str | None] = [None] * n

    def fail(where: IntArray | BoolArray, why: str) -> None:
        for r in np.flatnonzero(where) if np.asarray(where).dtype == bool else where:
            failure[int(r)] = failure[int(r)] or why

    pieces = [touchers(hand, k) for k in range(m)]
    viable = np.ones(n, dtype=bool)
    seated, shift = _seated_palm(obj, hand, palm, rot, pos, samples, truth, (tally, near))
    if seated is not None:  # the hand slid along its z until the palm touched
        blocked = palm & ~seated.formed
        fail(blocked, "the palm is in the object at the back of its slide, or meets it sideways")
        viable &= ~blocked
        palm = seated.touches()
        pos = pos + shift
    # A finger that cannot close (a link in the object when open, or meeting it sideways) rules
    # its placement out, and so does a required finger that touches nothing: the fingers that
    # must touch close first, and each next one only where the placement is still open.
    order = [*rule.required, *(k for k in range(m) if k not in rule.required)]
    found: dict[int, Closed] = {}
    for k in order:
        live = np.flatnonzero(viable)
        c = close_finger(obj, hand.fingers[k], pieces[k], rot[live], pos[live], samples, truth,
                         near.within(live), scene.table).spread(live, n)  # fmt: skip
        np.add.at(tally.not_facing, c.not_facing, 1)
        np.add.at(tally.off_mesh, c.off_mesh, 1)
        found[k] = c
        name = hand.fingers[k].name
        fail(viable & ~c.formed, f"finger {name} cannot close: a link is in the object where "
             "it opens, meets it sideways or misses the mesh")  # fmt: skip
        viable &= c.formed
        if rule.every_finger or k in rule.required:
            fail(viable & ~c.touches(), f"finger {name} touches nothing")
            viable &= c.touches()
    closed = [found[k] for k in range(m)]
    touches = np.array([c.touches() for c in closed]).reshape(m, n)
    contacts = np.array([np.bincount(c.placement, minlength=n) for c in closed]).reshape(m, n)
    tally.all_touch[:] = touches.all(axis=0)
    formed = np.logical_and.reduce([c.formed for c in closed])
    if rule.every_finger:
        ok = touches.all(axis=0)
    else:
        ok = touches.any(axis=0) & (contacts.sum(axis=0) + palm >= (rule.at_least or 0))
        for k in rule.required:
            ok &= touches[k]
    fail(formed & ~ok, "too few contacts for the touch rule")
    ok &= formed
    tally.combinations[formed] += 1
    drive = np.array([c.drive for c in closed]).reshape(m, n).T.copy()
    holds = [c.holds.copy() for c in closed]
    if rule.idle == "open":  # a finger that met nothing is held open
        for k, finger in enumerate(hand.fingers):
            drive[~touches[k], k], holds[k][~touches[k]] = finger.beta_lo, finger.beta_lo
    coupling = hand.coupling
    residual = np.abs(drive @ coupling.matrix.T - coupling.rhs)  # (n, rows)
    tried = np.flatnonzero(ok)
    stats.spreads += [float(np.max(r)) if len(r) else 0.0 for r in residual[tried]]
    near.add("coupling", tried[np.any(within_rounding(residual[tried], coupling.tolerance,
                                                      coupling.tolerance), axis=1)])  # fmt: skip
    met = coupling.satisfied(drive[tried])
    fail(tried[~met], "the fingers' β do not meet the coupling")
    rows = tried[met]
    if hand.bodies and len(rows):
        # an element that touched is a contact. A finger's link closed until its first element
        # met the object, so the link is its contact; the palm slid until one of its elements
        # did, and its others (boxes a palm is built of, far from the contact) are checked
        touched = {b.name: np.zeros((len(rows), len(b.shapes)), dtype=bool) for b in hand.bodies}
        made = [(c, pieces[k], True) for k, c in enumerate(closed)]
        if seated is not None:
            made.append((seated, palm_touchers(hand), False))
        for c, own, whole in made:
            at = np.isin(c.placement, rows)
            for p, t in zip(c.placement[at], c.toucher[at], strict=True):
                piece = own[t]
                if piece.body is not None:
                    row = touched[piece.body][np.searchsorted(rows, p)]
                    row[slice(None) if whole else piece.element] = True
        held = tuple(h[rows] for h in holds)
        idle = ~touches[:, rows].T
        grown = pieces_growth(obj, truth)
        hits, grazing = collision_hits(obj, hand, drive[rows], rot[rows], pos[rows], idle, held,
                                       touched, grown)  # fmt: skip
        near.add("collision", rows[grazing])
        tally.collisions(rows, hits)
        free = stats.collisions.take(hits, len(rows))
        fail(rows[~free], "a link collides")
        rows = rows[free]
    if len(rows) and scene.any():
        held = tuple(h[rows] for h in holds)
        hits = scene_hits(scene, obj, hand, drive[rows], rot[rows], pos[rows],
                          hand.collision_tolerance, held, model_allowance(obj, truth))  # fmt: skip
        tally.scene(rows, hits)
        free = stats.scene.take(hits, len(rows))
        fail(rows[~free], "the hand meets the scene")
        rows = rows[free]
    np.add.at(tally.feasible, rows, 1)
    return HandClosed(rows, failure, closed, seated, pieces, drive, holds, touches, palm, shift,
                      pos)  # fmt: skip


def pieces_growth(obj: UnionObject, truth: TrueObject | None) -> float:
    """How far the object's pieces stand out of its surface: on a mesh they are grown to hold
    its triangles, by at most their extension; 0 elsewhere."""
    if truth is None or not truth.any():
        return 0.0
    return max((p.extension for p in obj.parts), default=0.0)


def model_allowance(obj: UnionObject, truth: TrueObject | None) -> float:
    """How deep a hand may sink into a mesh's pieces without meeting the mesh itself: their
    growth (:func:`pieces_growth`), or how far they stand out of it where it is concave (the
    model's measured surface error), whichever is larger; 0 off meshes."""
    grown = pieces_growth(obj, truth)
    if truth is None or truth.stands_out is None or not len(truth.stands_out):
        return grown
    return max(grown, float(np.max(truth.stands_out)))


def _closing_grasps(
    obj: UnionObject,
    hand: Hand,
    where: tuple[int, Placements, int],
    rot: FloatArray,
    pos: FloatArray,
    samples: int,
    truth: TrueObject | None,
    scene: Scene,
    record: tuple[SearchStats, _Tally, Borderline],
) -> list[Grasp]:
    """The grasps of a chunk's placements where links touch (:func:`close_hand`).
    where : (family index, family, start)"""
    family_index, family, start = where
    palm = hand.palm_contact & (family.distances[start : start + len(pos)] == 0)
    done = close_hand(obj, hand, rot, pos, palm, samples, truth, scene, record)
    return [
        _hand_grasp(obj, hand, done, r, family_index, family, start + r, rot[r]) for r in done.rows
    ]


def _hand_grasp(
    obj: UnionObject,
    hand: Hand,
    done: HandClosed,
    r: int,
    family_index: int,
    family: Placements,
    index: int,
    rotation: FloatArray,
) -> Grasp:
    """The grasp the closed hand makes at its pose ``r`` (placement ``index`` of its family)."""
    rule, m = hand.touch, len(hand.fingers)
    made = _closed_contacts(obj, hand, family, index, rotation, done.closed, done.pieces, r,
                            done.seated)  # fmt: skip
    state = ("touch", rule.idle)
    grasp = _make_grasp(
        family_index,
        family,
        index,
        rotation,
        done.position[r],
        hand,
        done.drive[r],
        made,
        _tangents([made])[0],
        () if rule.every_finger else tuple(state[int(not done.touches[k, r])] for k in range(m)),
        tuple(h[r].copy() for h in done.holds),
    )  # fmt: skip
    if done.palm[r] and done.seated is not None:
        return replace(grasp, shift=done.shift[r].copy())
    return grasp


def _seated_palm(
    obj: UnionObject,
    hand: Hand,
    palm: BoolArray,
    rot: FloatArray,
    pos: FloatArray,
    samples: int,
    truth: TrueObject | None,
    record: tuple[_Tally, Borderline],
) -> tuple[Closed | None, FloatArray]:
    """Where a placement sets the palm's face on the object (``palm`` (n,)) and the palm has
    collision geometry: the palm seated (search/staged.py's :func:`seat_palm`, None where it has
    none) and how far each hand slid along its z to get there (n, 3), in O."""
    tally, near = record
    shift = np.zeros((len(pos), 3))
    if not (hand.palm_seats and palm.any()):
        return None, shift
    pieces = palm_touchers(hand)
    rows = np.flatnonzero(palm)
    seated = seat_palm(obj, pieces, rot[rows], pos[rows], samples, truth,
                       near.within(rows)).spread(rows, len(pos))  # fmt: skip
    np.add.at(tally.not_facing, seated.not_facing, 1)
    np.add.at(tally.off_mesh, seated.off_mesh, 1)
    on = seated.touches()
    shift[on] = rot[on][:, :, 2] * seated.drive[on, None]
    return seated, shift


def hand_contacts(obj: UnionObject, hand: Hand, done: HandClosed, r: int, rotation: FloatArray
                  ) -> tuple[_Contacts, FloatArray]:  # fmt: skip
    """The contacts the closed hand makes at its pose ``r`` (H's rotation ``rotation``), with
    their first tangents (c, 3), where the palm touches by its own geometry or not at all."""
    made = _closed_contacts(obj, hand, None, r, rotation, done.closed, done.pieces, r,
                            done.seated)  # fmt: skip
    return made, _tangents([made])[0]


def _closed_contacts(
    obj: UnionObject,
    hand: Hand,
    family: Placements | None,
    index: int,
    rotation: FloatArray,
    closed: list[Closed],
    pieces: list[list[Toucher]],
    local: int,
    seated: Closed | None = None,
) -> _Contacts:
    """The contacts the closing fingers made at chunk placement ``local`` (placement ``index``
    of its family), finger by finger in the order made, and the palm's (where it was
    ``seated``, its element's; otherwise the placement's point, where it sets the face there)."""
    points, normals, parts, bodies, links = [], [], [], [], []
    made = [(c, hand.fingers[k].name, pieces[k]) for k, c in enumerate(closed)]
    if seated is not None:
        made.append((seated, "palm", palm_touchers(hand)))
    for c, body, own in made:
        at = np.flatnonzero(c.placement == local)
        points += list(c.point[at])
        normals += list(-c.normal[at])
        parts += [obj.parts[int(p)].name for p in c.part[at]]
        bodies += [body] * len(at)
        links += [own[int(t)].link for t in c.toucher[at]]
    hints = [rotation[:, 2]] * len(points)
    contacts = _Contacts(
        np.array(points).reshape(-1, 3), np.array(normals).reshape(-1, 3), tuple(parts),
        tuple(bodies), np.array(hints).reshape(-1, 3), tuple(links),
    )  # fmt: skip
    if seated is not None or family is None:
        return contacts
    return _with_palm(family, index, hand, contacts)


class _Tally:
    """A chunk's counts per placement (so a borderline placement's share of each is known)."""

    def __init__(self, n: int, on_mesh: bool, in_scene: bool = False) -> None:
        self.on_mesh = on_mesh
        self.in_scene = in_scene
        self.by_scene: dict[str, IntArray] = {}
        self.not_facing = np.zeros(n, dtype=np.intp)
        self.off_mesh = np.zeros(n, dtype=np.intp)
        self.all_touch = np.zeros(n, dtype=bool)
        self.combinations = np.zeros(n, dtype=np.intp)
        self.rejected = np.zeros(n, dtype=np.intp)
        self.feasible = np.zeros(n, dtype=np.intp)
        self.by_body: dict[str, IntArray] = {}

    def collisions(self, rows: IntArray, hits: dict[str, BoolArray]) -> None:
        """The collision hits of combinations at placements ``rows`` (k,), by body."""
        bad = np.zeros(len(rows), dtype=bool)
        for name, body_hits in hits.items():
            count = self.by_body.setdefault(name, np.zeros(len(self.feasible), dtype=np.intp))
            np.add.at(count, rows[body_hits], 1)
            bad |= body_hits
        np.add.at(self.rejected, rows[bad], 1)

    def scene(self, rows: IntArray, hits: dict[str, BoolArray]) -> None:
        """The scene's hits of combinations at placements ``rows`` (k,), by check."""
        for name, check_hits in hits.items():
            count = self.by_scene.setdefault(name, np.zeros(len(self.feasible), dtype=np.intp))
            np.add.at(count, rows[check_hits], 1)

    def into(self, stats: SearchStats) -> None:
        stats.placements = len(self.feasible)
        stats.placements_all_fingers_touch = int(np.count_nonzero(self.all_touch))
        stats.combinations = int(self.combinations.sum())
        stats.roots_rejected_facing = int(self.not_facing.sum())
        stats.roots_off_the_mesh = int(self.off_mesh.sum())

    def at(self, local: int) -> dict[str, Any]:
        """Placement ``local``'s share of each count, by plan.json's names."""
        out: dict[str, Any] = {
            "placements": 1,
            "placements_all_fingers_touch": int(self.all_touch[local]),
            "root_combinations": int(self.combinations[local]),
            "feasible_grasps": int(self.feasible[local]),
            "roots_not_facing": int(self.not_facing[local]),
        }
        if self.on_mesh:
            out["roots_off_the_mesh"] = int(self.off_mesh[local])
        by_body = {k: int(v[local]) for k, v in sorted(self.by_body.items()) if v[local]}
        out |= {"rejected_for_collision": int(self.rejected[local]),
                "collisions_by_body": by_body}  # fmt: skip
        if self.in_scene:
            out["rejected_by_scene"] = {k: int(v[local]) for k, v in sorted(self.by_scene.items())}
        return out


def _with_patches(
    obj: UnionObject,
    hand: Hand,
    rules: tuple[PatchTolerance | None, ...],
    combos: list[tuple[int, tuple[int, ...], FloatArray]],
    rot: FloatArray,
    pos: FloatArray,
    per_finger: list[_Roots],
    found: list[Grasp],
) -> tuple[list[Grasp], list[bool]]:
    """The grasps with their fingers' contact patches (the palm's contact stays a point), and
    which took a borderline decision on a patch."""
    if not combos:
        return found, []
    rows = np.array([c[0] for c in combos])
    taken = np.array([c[1] for c in combos])  # (grasps, fingers): each finger's root, or IDLE
    touching = taken != IDLE
    beta = np.array([c[2] for c in combos])

    def column(name: str) -> Any:  # (grasps, fingers, ...): the root taken (idle: any)
        return np.stack([getattr(r, name)[np.where(touching[:, k], taken[:, k], 0)]
                         if len(r.beta) else np.zeros((len(combos), *getattr(r, name).shape[1:]))
                         for k, r in enumerate(per_finger)], axis=1)  # fmt: skip

    near: list[bool] = []
    counts = np.array([len(g.points) for g in found])
    patches = grasp_patches(obj, hand, rules, rot[rows], pos[rows], beta, column("contact"),
                            column("normal"), column("part"), counts, near, touching)  # fmt: skip
    return [replace(g, patches=p) if p else g for g, p in zip(found, patches, strict=True)], near


class _Contacts(NamedTuple):
    """The contacts of one grasp, fingers then palm: (c, 3) arrays and (c,) names."""

    points: FloatArray
    normals: FloatArray  # inward
    parts: tuple[str, ...]
    bodies: tuple[str, ...]
    hints: FloatArray  # each first tangent's direction, before projection on the tangent plane
    links: tuple[str, ...]


def _contacts(
    family: Placements,
    index: int,
    rotation: FloatArray,
    hand: Hand,
    per_finger: list[_Roots],
    combo: tuple[int, ...],
    part_names: list[str],
) -> _Contacts:
    """The contacts of one root per touching finger (``combo``: its root, or IDLE) at placement
    ``index`` of a family, and the palm's."""
    taken = [(r, j) for r, j in zip(per_finger, combo, strict=True) if j != IDLE]
    points = [r.contact[j] for r, j in taken]
    normals = [-r.normal[j] for r, j in taken]
    parts = [part_names[int(r.part[j])] for r, j in taken]
    bodies = [name for name, j in zip(hand.finger_names, combo, strict=True) if j != IDLE]
    links = [f.link for f, j in zip(hand.fingers, combo, strict=True) if j != IDLE]
    hints = [rotation[:, 2]] * len(taken)  # the hand's axis, projected on each tangent plane
    return _with_palm(family, index, hand, _Contacts(
        np.array(points).reshape(-1, 3), np.array(normals).reshape(-1, 3), tuple(parts),
        tuple(bodies), np.array(hints).reshape(-1, 3), tuple(links),
    ))  # fmt: skip


def _with_palm(family: Placements, index: int, hand: Hand, fingers: _Contacts) -> _Contacts:
    """The fingers' contacts, and the palm's where it touches at placement ``index``."""
    if not (hand.palm_contact and family.distances[index] == 0):
        return fingers
    return _Contacts(
        np.vstack([fingers.points, family.point[index]]),
        np.vstack([fingers.normals, family.normal[index]]),
        (*fingers.parts, family.part),
        (*fingers.bodies, "palm"),
        np.vstack([fingers.hints, family.o[index]]),
        (*fingers.links, hand.palm_link),
    )


def _tangents(contacts: list[_Contacts]) -> list[FloatArray]:
    """Each contact's first tangent (its hint projected on the tangent plane), for all the
    grasps' contacts at once (row by row, so each value is its own contact's)."""
    if not contacts:
        return []
    normals = np.concatenate([c.normals for c in contacts])
    tangents = tangent_frames(normals, np.concatenate([c.hints for c in contacts]))[0]
    return np.split(tangents, np.cumsum([len(c.normals) for c in contacts])[:-1])


def _make_grasp(
    family_index: int,
    family: Placements,
    index: int,
    rotation: FloatArray,
    position: FloatArray,
    hand: Hand,
    beta: FloatArray,
    contacts: _Contacts,
    tangents: FloatArray,
    stood: tuple[str, ...] = (),
    holds: tuple[FloatArray, ...] = (),
) -> Grasp:
    """A grasp (id still 0) at placement ``index`` of a family, from its contacts; ``stood``:
    each finger's state (:attr:`Grasp.stands`); ``holds``: where links held its joints."""
    T_O_H = np.eye(4)
    T_O_H[:3, :3], T_O_H[:3, 3] = rotation, position
    return Grasp(
        id=0,
        family=family_index,
        placement={n: float(v) for n, v in zip(family.names, family.values[index], strict=True)},
        beta=beta,
        bodies=contacts.bodies,
        parts=contacts.parts,
        points=contacts.points,
        normals=contacts.normals,
        tangents=tangents,
        hand_pose=hand.root_in_object(T_O_H),
        joint_positions=hand.joint_positions(beta, holds),
        index=index,
        stands=stood,
        links=contacts.links,
        holds=holds,
    )
