"""Fingers closing on a free object at given hand poses: re-closing and re-centring.

A finger closes (or opens) from a known β until its tip touches the object again, as the search
found it (:func:`reclose_finger`); coupled fingers whose roots miss the coupling push the free
object, which is the hand shifting the other way, until all touch with the coupling met
(:meth:`Closing.recentring`, Gauss–Newton steps). Robust quality re-forms perturbed grasps with
these, and the planner re-centres the search's near misses (``search.recentre``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from grasp_cli import sizes
from grasp_cli.arrays import BoolArray, FloatArray, IntArray
from grasp_cli.geometry.transforms import tangent_frames
from grasp_cli.geometry.union import UnionObject, bounding_ball
from grasp_cli.hand.chains import Finger, Hand
from grasp_cli.hand.collision import CollisionCounts, collision_free
from grasp_cli.parallel import ordered_map, spans
from grasp_cli.planning.problem import Problem
from grasp_cli.search.feasible import Grasp, model_allowance
from grasp_cli.search.finger_roots import facing_mask, model_contacts
from grasp_cli.search.patches import grasp_patches
from grasp_cli.search.scene import scene_hits
from grasp_cli.search.settle import ModelQuery, TrueObject, march, settle_roots
from grasp_cli.search.touch import idle_clear

#: a finger may travel this many times the largest distance its tip was moved before it misses
REACH = 4.0


def tip_moves(
    finger: Finger,
    beta: FloatArray,
    rot0: FloatArray,
    pos0: FloatArray,
    rot: FloatArray,
    pos: FloatArray,
) -> FloatArray:
    """How far any point of the tip moves from the planned pose to the perturbed one, at most.
    (n,)"""
    link_rot, link_pos = finger.link_poses(beta)
    centre, radius = bounding_ball(finger.tip_shape)
    size = float(np.linalg.norm(centre)) + radius
    a_rot, b_rot = rot0 @ link_rot, rot @ link_rot
    a_pos = pos0 + np.einsum("nij,nj->ni", rot0, link_pos)
    b_pos = pos + np.einsum("nij,nj->ni", rot, link_pos)
    return np.asarray(
        np.linalg.norm(b_pos - a_pos, axis=1) + np.linalg.norm(b_rot - a_rot, axis=(1, 2)) * size
    )


def reclose_finger(
    obj: UnionObject,
    truth: TrueObject | None,
    finger: Finger,
    beta0: FloatArray,
    part0: IntArray,
    planned: tuple[FloatArray, FloatArray],
    rotation: FloatArray,
    position: FloatArray,
) -> tuple[BoolArray, FloatArray, FloatArray, FloatArray, IntArray]:
    """One finger closed again at n perturbed poses from its planned β0 (which touched part
    ``part0``) at the planned poses ``planned`` (rotation, position).

    -> touches (n,), β (n,), contact point (n, 3), outward normal (n, 3), part (n,)"""
    n = len(beta0)
    moved = tip_moves(finger, beta0, *planned, rotation, position)
    on_mesh = truth.surface[part0] >= 0 if truth is not None and truth.any() else np.zeros(n, bool)
    model = ModelQuery(obj, finger.tip_shape)
    direct = on_mesh & (moved <= model.rounding)
    beta = beta0.copy()
    touches = np.ones(n, dtype=bool)
    contact, normal = np.full((n, 3), np.nan), np.full((n, 3), np.nan)
    part = part0.copy()
    # on the model: to its surface, then settled on a mesh's triangles where it touches one
    rows = np.flatnonzero(~direct)
    if len(rows):
        b, _, _, ok, _ = march(model, finger, rotation[rows], position[rows], beta0[rows],
                               REACH * moved[rows])  # fmt: skip
        beta[rows], touches[rows] = b, ok
        c, u, p, _ = model_contacts(obj, finger, rotation[rows], position[rows], b)
        contact[rows], normal[rows], part[rows] = c, u, p
        if truth is not None and truth.any():
            direct |= np.isin(np.arange(n), rows) & (truth.surface[part] >= 0) & touches
    # on a mesh's own triangles, from where the finger is
    rows = np.flatnonzero(direct)
    if len(rows):
        assert truth is not None
        b, point, outward, kept, _ = settle_roots(
            truth, finger, rotation[rows], position[rows], beta[rows], part[rows],
            extra=REACH * moved[rows],
        )  # fmt: skip
        beta[rows], touches[rows] = b, kept
        contact[rows], normal[rows] = point, outward
    faces = facing_mask(finger, rotation, position, beta, contact, normal)
    return touches & faces, beta, contact, normal, part


#: Gauss–Newton steps by which coupled fingers re-centre the object (see :class:`Closing`)
RECENTRE_STEPS = 6


@dataclass
class Closing:
    """The fingers of n perturbed grasps as they close: β, the parts touched, contacts, and
    which grasps still form (and why not)."""

    beta: FloatArray  # (n, m)
    part: IntArray  # (n, m)
    formed: BoolArray  # (n,)
    failure: list[str | None]
    points: FloatArray = field(default_factory=lambda: np.empty((0, 0, 3)))  # (n, m, 3)
    outward: FloatArray = field(default_factory=lambda: np.empty((0, 0, 3)))  # (n, m, 3)
    #: the fingers that touch (the others stand idle, search/touch.py): the same in every row
    touching: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        n, m = self.beta.shape
        self.points = np.full((n, m, 3), np.nan)
        self.outward = np.full((n, m, 3), np.nan)

    def fail(self, rows: IntArray, why: str) -> None:
        for r in rows:
            self.failure[r] = why
        self.formed[rows] = False

    def close(
        self,
        problem: Problem,
        rows: IntArray,
        planned: tuple[FloatArray, FloatArray],
        rotation: FloatArray,
        position: FloatArray,
    ) -> None:
        """Close every finger of grasps ``rows`` (still formed) from its β at the poses before,
        ``planned``, now at (rotation, position), each (len(rows), ...); an idle finger keeps its
        β and must still touch nothing."""
        hand = problem.hand
        for f, finger in enumerate(hand.fingers):
            keep = self.formed[rows]
            live, sub = rows[keep], np.flatnonzero(keep)
            if self.touching is not None and f not in self.touching:
                clear = idle_clear(problem.object, hand.touch, finger, rotation[sub],
                                   position[sub], problem.joint_samples)  # fmt: skip
                self.fail(live[~clear], f"finger {finger.name}, idle, meets the object")
                continue
            ok, b, c, u, p = reclose_finger(
                problem.object, problem.truth, finger, self.beta[live, f], self.part[live, f],
                (planned[0][sub], planned[1][sub]), rotation[sub], position[sub],
            )  # fmt: skip
            self.beta[live, f], self.points[live, f], self.outward[live, f] = b, c, u
            self.part[live, f] = p
            self.fail(live[~ok], f"finger {finger.name} does not touch the object")

    def recentring(
        self,
        hand: Hand,
        rotation: FloatArray,
        position: FloatArray,
        palm: BoolArray,
        rows: IntArray,
    ) -> FloatArray:
        """The hand's shift (k, 3) that meets the coupling ``A β = b`` to first order, for the
        grasps ``rows`` at their poses: a finger's root moves by dβ = −(n · d) / (n · v) when
        the hand shifts by d (n the outward normal, v the velocity of its contact as β grows),
        so d is the least-norm solution of A·diag(−1/(n · v))·N d = b − A β; in the palm's
        plane where the palm touches (it stays on the object)."""
        k, m = len(rows), len(hand.fingers)
        normals, points = self.outward[rows], self.points[rows]
        rate = np.empty((k, m))
        for f, finger in enumerate(hand.fingers):
            local = np.einsum("nji,nj->ni", rotation, points[:, f] - position)
            velocity = np.einsum(
                "nij,nj->ni", rotation, finger.closing_velocity(self.beta[rows, f], local)
            )
            rate[:, f] = np.sum(normals[:, f] * velocity, axis=1)
        a = hand.coupling.matrix
        with np.errstate(divide="ignore", invalid="ignore"):
            jacobian = np.einsum("ij,nj,njk->nik", a, -1.0 / rate, normals)  # (k, rows, 3)
        residual = hand.coupling.rhs - self.beta[rows] @ a.T  # (k, rows)
        shift = np.zeros((k, 3))
        for i in range(k):
            basis = rotation[i][:, :2] if palm[i] else np.eye(3)
            j = jacobian[i] @ basis
            if not np.all(np.isfinite(j)):
                continue
            y = np.linalg.lstsq(j, residual[i], rcond=None)[0]
            shift[i] = basis @ y
        return shift


@dataclass(frozen=True)
class Reclosed:
    """Grasps formed again at perturbed poses (n rows): which formed, why not, the fingers' β
    and the contacts (fingers, then the palm where it touched)."""

    formed: BoolArray  # (n,)
    failure: list[str | None]  # (n,) why a grasp did not form
    beta: FloatArray  # (n, m)
    points: FloatArray  # (n, c, 3)
    normals: FloatArray  # (n, c, 3) inward
    tangents: FloatArray  # (n, c, 3)
    #: (n,) each row's contact patches, as :attr:`Grasp.patches` (() where none is a patch)
    patches: list[tuple[FloatArray | None, ...]] = field(default_factory=list)
    #: (n, 3) where the hand frame ended up (re-centring shifts it); (0, 3) when not kept
    positions: FloatArray = field(default_factory=lambda: np.zeros((0, 3)))
    #: (n, m) the convex part each finger touches; (0, m) when not kept
    parts: IntArray = field(default_factory=lambda: np.zeros((0, 0), dtype=np.intp))


def perturbed_poses(
    rotation: FloatArray, position: FloatArray, shift: FloatArray, turn: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Every hand pose (G) at every perturbation (S), grasp-major: R' = δR · R (turned about
    H's origin), p' = p + δt. rotation (G, 3, 3), position (G, 3), shift (S, 3),
    turn (S, 3, 3) -> (G·S, 3, 3), (G·S, 3)"""
    rot = np.einsum("sij,gjk->gsik", turn, rotation).reshape(-1, 3, 3)
    pos = (position[:, None, :] + shift[None, :, :]).reshape(-1, 3)
    return rot, pos


def _palm_parts(problem: Problem, part: str) -> list[int]:
    """The convex parts a palm placement rests on (all parts when it names none)."""
    chosen = [
        k
        for k, p in enumerate(problem.object.parts)
        if p.name == part or (k < len(problem.owners) and problem.owners[k] == part)
    ]
    return chosen or list(range(len(problem.object.parts)))


def _press_palm(
    problem: Problem,
    grasp: Grasp,
    planned: tuple[FloatArray, FloatArray],
    rotation: FloatArray,
    position: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """A touching palm pressed back onto its part at perturbed poses of one grasp, along its
    normal (H's z axis): the palm plane moves to the part's support point in its direction, by
    the change of the gap from the planned pose ``planned`` (R (3, 3), p (3,); so an unperturbed
    pose stays as it is). rotation (S, 3, 3), position (S, 3) -> position (S, 3), palm contact
    points (S, 3)"""
    family = problem.families[grasp.family]
    z0, point0 = planned[0][:, 2], family.point[grasp.index]
    z = rotation[:, :, 2]
    same = np.all(z == z0, axis=1)
    point = np.tile(point0, (len(z), 1))
    if not same.all():
        parts = _palm_parts(problem, family.part)
        point[~same] = problem.object.support_point(-z[~same], parts)
    gap0 = float(z0 @ (point0 - planned[1]))
    change = np.sum(z * (point - position), axis=1) - gap0
    return position + change[:, None] * z, point


def reclose(
    problem: Problem,
    grasps: Sequence[Grasp],
    shift: FloatArray,
    turn: FloatArray,
    counts: CollisionCounts,
) -> Reclosed:
    """Every grasp formed again at every perturbation (grasp-major rows), as the module's
    docstring says; at a perturbation that moves nothing (no shift, no turn) the grasp stays
    as planned. shift (S, 3), turn (S, 3, 3)"""
    still = np.all(shift == 0.0, axis=1) & np.all(turn == np.eye(3), axis=(1, 2))
    moving = np.flatnonzero(~still)
    again = _reclose_moved(problem, grasps, shift[moving], turn[moving], counts)
    s, g = len(shift), len(grasps)
    rows = (np.arange(g)[:, None] * s + moving[None, :]).ravel()
    contacts = len(grasps[0].points) if grasps else 0
    formed = np.ones(g * s, dtype=bool)
    failure: list[str | None] = [None] * (g * s)
    beta = np.repeat(np.array([q.beta for q in grasps]).reshape(g, -1), s, axis=0)
    fields = {
        name: np.repeat(np.array([getattr(q, name) for q in grasps]).reshape(g, contacts, 3), s,
                        axis=0)
        for name in ("points", "normals", "tangents")
    }  # fmt: skip
    formed[rows] = again.formed
    for r, why in zip(rows, again.failure, strict=True):
        failure[r] = why
    beta[rows] = again.beta
    fields["points"][rows] = again.points
    fields["normals"][rows] = again.normals
    fields["tangents"][rows] = again.tangents
    patches = [q.patches for q in grasps for _ in range(s)]
    for r, patch in zip(rows, again.patches, strict=True):
        patches[r] = patch
    return Reclosed(formed, failure, beta, **fields, patches=patches)


def _reclose_moved(
    problem: Problem,
    grasps: Sequence[Grasp],
    shift: FloatArray,
    turn: FloatArray,
    counts: CollisionCounts,
) -> Reclosed:
    """:func:`reclose` at perturbations that move the hand."""
    hand, obj = problem.hand, problem.object
    s, g = len(shift), len(grasps)
    rot0, pos0 = planned_poses(problem, grasps)
    rot, pos = perturbed_poses(rot0, pos0, shift, turn)
    palm_points = np.full((g * s, 3), np.nan)
    palm = np.repeat(["palm" in q.bodies for q in grasps], s)
    touching = _touching(grasps)
    m = len(hand.fingers)
    parts = [dict(zip(q.touching, q.parts, strict=False)) for q in grasps]
    for k, q in enumerate(grasps):
        if "palm" in q.bodies:
            rows = slice(k * s, (k + 1) * s)
            planned = (rot0[k], pos0[k])
            pos[rows], palm_points[rows] = _press_palm(problem, q, planned, rot[rows], pos[rows])
    state = Closing(
        beta=np.repeat(np.array([q.beta for q in grasps]).reshape(g, -1), s, axis=0),
        part=np.repeat([[obj.part_index(p[f]) if f in p else 0 for f in range(m)]
                        for p in parts], s, axis=0),
        formed=np.ones(g * s, dtype=bool),
        failure=[None] * (g * s),
        touching=touching,
    )  # fmt: skip
    planned = (np.repeat(rot0, s, axis=0), np.repeat(pos0, s, axis=0))
    state.close(problem, np.arange(g * s), planned, rot, pos)
    for _ in range(RECENTRE_STEPS):  # coupled fingers push the free object until all touch
        live = np.flatnonzero(state.formed)
        off = live[~hand.coupling.satisfied(state.beta[live])]
        if not len(off):
            break
        before = pos[off].copy()
        pos[off] += state.recentring(hand, rot[off], pos[off], palm[off], off)
        state.close(problem, off, (rot[off], before), rot[off], pos[off])
    live = np.flatnonzero(state.formed)
    met = hand.coupling.satisfied(state.beta[live])
    state.fail(live[~met], "the fingers' β do not meet the coupling")
    live = np.flatnonzero(state.formed)
    if len(live) and hand.bodies:
        idle = np.broadcast_to([f not in touching for f in range(m)], (len(live), m))
        free = collision_free(obj, hand, state.beta[live], rot[live], pos[live], counts, idle)
        state.fail(live[~free], "a link collides")
    live = np.flatnonzero(state.formed)
    if len(live) and problem.scene.any():
        hits = scene_hits(
            problem.scene,
            obj,
            hand,
            state.beta[live],
            rot[live],
            pos[live],
            hand.collision_tolerance,
            grown=model_allowance(obj, problem.truth),
        )
        state.fail(live[np.logical_or.reduce([*hits.values()])], "the hand meets the scene")
    palm_hints = np.stack([problem.families[q.family].o[q.index] for q in grasps])
    again = _contacts(grasps, state, rot, palm_points, palm_hints, turn)
    patches = _patches(problem, state, rot, pos, again)
    return replace(again, patches=patches, positions=pos, parts=state.part[:, list(touching)])


def _touching(grasps: Sequence[Grasp]) -> tuple[int, ...]:
    """The fingers that touch in every one of ``grasps`` (re-closed together, they must agree)."""
    found = {q.touching for q in grasps}
    if len(found) > 1:
        raise ValueError(f"grasps re-closed together differ in which fingers touch: {found}")
    return found.pop() if found else ()


def planned_poses(problem: Problem, grasps: Sequence[Grasp]) -> tuple[FloatArray, FloatArray]:
    """The hand frames of planned grasps in O: their placements' poses, shifted where coupled
    fingers re-centred the object. -> rotation (g, 3, 3), position (g, 3)"""
    hand = problem.hand
    poses = {
        f: problem.families[f].hand_poses(hand.palm_offset) for f in {q.family for q in grasps}
    }
    rot0 = np.stack([poses[q.family][0][q.index] for q in grasps])
    pos0 = np.stack([poses[q.family][1][q.index] for q in grasps])
    for k, q in enumerate(grasps):
        if q.shift is not None:
            pos0[k] = pos0[k] + q.shift
    return rot0, pos0


def recentre(
    problem: Problem, misses: Sequence[Grasp], counts: CollisionCounts, workers: int = 1
) -> list[Grasp]:
    """The search's near misses, where every finger touches but their β miss the coupling,
    re-centred: the fingers push the free object (the hand shifts the other way, it does not
    turn) until the coupling holds and each touches, as :func:`reclose` re-forms a perturbed
    grasp; kept where they face the object and no link collides. Ids are still 0. In units of
    sizes.ROBUST_UNIT over ``workers`` processes (the result does not depend on them)."""
    out: list[Grasp] = []
    units = spans(len(misses), sizes.ROBUST_UNIT)
    for found, unit_counts in ordered_map(_recentre_unit, (problem, misses), units, workers):
        out += found
        counts.merge(unit_counts)
    return out


def _recentre_unit(
    work: tuple[Problem, Sequence[Grasp]], bounds: tuple[int, int]
) -> tuple[list[Grasp], CollisionCounts]:
    """:func:`recentre` of misses [start, stop) (in a worker or in-process)."""
    problem, every = work
    counts = CollisionCounts()
    return _recentred(problem, every[bounds[0] : bounds[1]], counts), counts


def _recentred(problem: Problem, misses: Sequence[Grasp], counts: CollisionCounts) -> list[Grasp]:
    if not misses:
        return []
    hand = problem.hand
    again = _reclose_moved(problem, misses, np.zeros((1, 3)), np.eye(3)[None], counts)
    rot0, pos0 = planned_poses(problem, misses)
    names = [p.name for p in problem.object.parts]
    out = []
    for k in np.flatnonzero(again.formed).tolist():
        miss = misses[k]
        T_O_H = np.eye(4)
        T_O_H[:3, :3], T_O_H[:3, 3] = rot0[k], again.positions[k]
        beta = again.beta[k]
        out.append(
            replace(
                miss,
                beta=beta,
                parts=tuple(names[int(j)] for j in again.parts[k]),
                points=again.points[k],
                normals=again.normals[k],
                tangents=again.tangents[k],
                patches=again.patches[k],
                hand_pose=hand.root_in_object(T_O_H),
                joint_positions=hand.joint_positions(beta),
                shift=again.positions[k] - pos0[k] + (miss.shift if miss.shift is not None else 0),
            )
        )
    return out


def _patches(
    problem: Problem, state: Closing, rot: FloatArray, pos: FloatArray, again: Reclosed
) -> list[tuple[FloatArray | None, ...]]:
    """The contact patches of the perturbed grasps that formed, as the search makes them."""
    n, contacts = again.points.shape[:2]
    out: list[tuple[FloatArray | None, ...]] = [()] * n
    rules = problem.patch_rules or ()
    rows = np.flatnonzero(state.formed)
    if not any(r is not None for r in rules) or not len(rows):
        return out
    m = len(problem.hand.fingers)
    on = np.broadcast_to([state.touching is None or f in state.touching for f in range(m)],
                         (len(rows), m))  # fmt: skip
    found = grasp_patches(problem.object, problem.hand, rules, rot[rows], pos[rows],
                          state.beta[rows], state.points[rows], state.outward[rows],
                          state.part[rows], contacts, None, on)  # fmt: skip
    for r, patches in zip(rows.tolist(), found, strict=True):
        out[r] = patches
    return out


def _contacts(
    grasps: Sequence[Grasp],
    state: Closing,
    rot: FloatArray,
    palm_points: FloatArray,
    palm_hints: FloatArray,
    turn: FloatArray,
) -> Reclosed:
    """The perturbed grasps' contacts, fingers then the palm (as each grasp's own), with their
    tangents: a finger's first tangent from H's z axis, the palm's turned with the hand."""
    contacts = len(grasps[0].points) if grasps else 0
    n = len(state.formed)
    all_points = np.full((n, contacts, 3), np.nan)
    normals = np.full((n, contacts, 3), np.nan)
    hints = np.full((n, contacts, 3), np.nan)
    touching = list(range(state.points.shape[1]) if state.touching is None else state.touching)
    fingers = len(touching)
    all_points[:, :fingers] = state.points[:, touching]
    normals[:, :fingers] = -state.outward[:, touching]
    hints[:, :fingers] = rot[:, None, :, 2]
    if contacts > fingers:  # the palm: inward normal H's z axis, its tangent turned with H
        all_points[:, fingers] = palm_points
        normals[:, fingers] = rot[:, :, 2]
        hints[:, fingers] = np.einsum("sij,gj->gsi", turn, palm_hints).reshape(-1, 3)
    tangents = np.full((n, contacts, 3), np.nan)
    rows = np.flatnonzero(state.formed)
    flat_n = normals[rows].reshape(-1, 3)
    tangents[rows] = tangent_frames(flat_n, hints[rows].reshape(-1, 3))[0].reshape(-1, contacts, 3)
    return Reclosed(state.formed, state.failure, state.beta, all_points, normals, tangents)
