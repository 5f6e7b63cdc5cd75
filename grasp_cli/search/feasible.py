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
from grasp_cli.geometry.pair_distance import pair_distance
from grasp_cli.geometry.parts import ConvexPart
from grasp_cli.geometry.patch import PatchTolerance
from grasp_cli.geometry.transforms import tangent_frames
from grasp_cli.geometry.union import UnionObject, bounding_ball
from grasp_cli.hand.chains import Finger, Hand
from grasp_cli.hand.collision import CollisionCounts, collision_hits
from grasp_cli.parallel import ordered_map
from grasp_cli.roots import refine_roots
from grasp_cli.search.borderline import Borderline, BorderlinePlacement
from grasp_cli.search.patches import grasp_patches
from grasp_cli.search.placement import Placements
from grasp_cli.search.scene import Scene, table_hits
from grasp_cli.search.settle import TrueObject, settle_roots
from grasp_cli.search.touch import IDLE, combinations, idle_placements, may_form, stands
from grasp_cli.tolerances import tol, within_rounding

Advance = Callable[[int], None]

#: on the bracketing grid, distances are exact up to this far beyond contact (a length)
GRID_EXACT_MARGIN = 1e-6
#: the coarse-to-fine levels of the bracketing grid (every 16th joint sample, then every 4th,
#: then all), see :func:`grid_values`
GRID_STRIDES = (16, 4, 1)
#: a certified |ρ| must exceed this (a length) to settle a sample's sign without evaluating it
GRID_SETTLED = 1e-9
#: the grid's values are taken as good to this fraction of themselves (a non-ball tip's
#: sign-only values are bounds or estimates to 1e-6 relative, see pair_distance; −inf, an
#: overlap known by its sign only, settles nothing)
GRID_RELATIVE = 1e-5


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
    #: free object (None: it stands at its placement)
    shift: FloatArray | None = None
    #: per finger: "touch", or where it stands touching nothing ("closed", "open"); () where
    #: every finger touches (search/touch.py)
    stands: tuple[str, ...] = ()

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


@dataclass(frozen=True)
class _Roots:
    """Roots of one finger over a chunk of placements."""

    placement: IntArray  # (k,) index within the chunk
    beta: FloatArray  # (k,)
    contact: FloatArray  # (k, 3) contact point
    normal: FloatArray  # (k, 3) outward normal of the object
    part: IntArray  # (k,)


def _tip_distance(
    obj: UnionObject, finger: Finger, rotation: FloatArray, position: FloatArray, beta: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, IntArray]:
    """ρ at given (pose, β) pairs. rotation (n,3,3), position (n,3), beta (n,) -> ρ, c, z, part"""
    centre_h, _ = finger.tip(beta)
    centre = position + np.einsum("nij,nj->ni", rotation, centre_h)
    sd, normal, part = obj.signed_distance(centre)
    radius = finger.ball_radius
    assert radius is not None
    return sd - radius, centre, normal, part


def _set_tip_distance(
    obj: UnionObject,
    finger: Finger,
    rotation: FloatArray,
    position: FloatArray,
    beta: FloatArray,
    cutoff: float = np.inf,
    depth: bool = True,
    sign_only: bool = False,
    start: tuple[FloatArray, IntArray] | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray, IntArray]:
    """ρ of a convex (non-ball) tip at (pose, β) pairs: ρ, normal, object contact point, part.

    rotation (n,3,3), position (n,3), beta (n,); start as in :meth:`UnionObject.tip_distance`
    """
    link_rot, link_pos = finger.link_poses(beta)
    tip_rot = rotation @ link_rot
    tip_pos = position + np.einsum("nij,nj->ni", rotation, link_pos)
    return obj.tip_distance(finger.tip_shape, tip_rot, tip_pos, cutoff, depth, sign_only, start)


def finger_roots(
    obj: UnionObject,
    finger: Finger,
    rotation: FloatArray,
    position: FloatArray,
    samples: int,
    truth: TrueObject | None = None,
) -> tuple[_Roots, int, int]:
    """All facing roots of one finger for a batch of hand poses. Returns the roots, the count of
    roots dropped by the facing test and of those whose finger, closing on past the model, met no
    true surface (``truth``: the mesh parts' own triangles, where the contacts settle).
    rotation : (P, 3, 3), position : (P, 3)"""
    roots, rejected, _ = model_roots(obj, finger, rotation, position, samples)
    if truth is None or not truth.any():
        return roots, len(rejected), 0
    scale = 2.0 * obj.bounding_radius
    roots, flipped, lost = _settled(truth, finger, rotation, position, roots, scale)
    return roots, len(rejected) + len(flipped), len(lost)


def model_roots(
    obj: UnionObject,
    finger: Finger,
    rotation: FloatArray,
    position: FloatArray,
    samples: int,
    near: Borderline | None = None,
) -> tuple[_Roots, IntArray, FloatArray]:
    """The facing roots of one finger on the planning model (before any settling on a mesh's
    own triangles), the placement of each root that does not face the object, and ρ on the
    bracketing grid (P, samples); ``near`` gets the placements of borderline decisions (a grid
    sample's sign, the part a root touches, a root's facing)."""
    on_model = _ball_roots if finger.ball_radius is not None else _set_tip_roots
    placement, beta, grid = on_model(obj, finger, rotation, position, samples)
    found = model_contacts(obj, finger, rotation[placement], position[placement], beta)
    roots, rejected = _facing(finger, rotation, position, placement, beta, found.contact,
                              found.normal, found.part)  # fmt: skip
    if near is not None:
        scale = 2.0 * obj.bounding_radius
        near.add("grid_sign", np.nonzero(within_rounding(grid, 0.0, scale))[0])
        near.add("part", placement[found.borderline])
        near.add("facing", rejected.borderline)
    return roots, rejected.placement, grid


def _subset(roots: _Roots, rows: BoolArray) -> _Roots:
    return _Roots(roots.placement[rows], roots.beta[rows], roots.contact[rows],
                  roots.normal[rows], roots.part[rows])  # fmt: skip


def _ball_roots(
    obj: UnionObject,
    finger: Finger,
    rotation: FloatArray,
    position: FloatArray,
    samples: int,
) -> tuple[IntArray, FloatArray, FloatArray]:
    """The roots on the model of a ball tip: their placements (k,) and β (k,), in order, and
    the grid of ρ (P, G) they were bracketed on."""
    radius = finger.ball_radius
    assert radius is not None
    count = len(position)
    grid = np.linspace(finger.beta_lo, finger.beta_hi, samples)
    centre_h, _ = finger.tip(grid)  # (G, 3)
    # Only the sign matters on the grid away from contact: far points get a cheap lower bound.
    cutoff = radius + GRID_EXACT_MARGIN

    def rho_on_grid(p: IntArray, g: IntArray) -> FloatArray:
        centres = position[p] + np.einsum("nij,nj->ni", rotation[p], centre_h[g])
        return obj.signed_distance(centres, cutoff=cutoff)[0] - radius

    def reach(g: IntArray, h: IntArray) -> FloatArray:
        return np.asarray(np.linalg.norm(centre_h[g] - centre_h[h], axis=-1))

    rho = grid_values(rho_on_grid, reach, count, samples)
    p_idx, g_idx, z_p, z_g = _sign_changes(rho)
    refined = refine_roots(
        lambda beta, rows: _tip_distance(
            obj, finger, rotation[p_idx[rows]], position[p_idx[rows]], beta
        )[0],
        grid[g_idx],
        grid[g_idx + 1],
        rho[p_idx, g_idx],
        rho[p_idx, g_idx + 1],
    )
    placement, beta = _sorted_roots(np.concatenate([p_idx, z_p]), np.r_[refined, grid[z_g]])
    return placement, beta, rho


def _settled(
    truth: TrueObject,
    finger: Finger,
    rotation: FloatArray,
    position: FloatArray,
    roots: _Roots,
    scale: float,
    near: Borderline | None = None,
) -> tuple[_Roots, IntArray, IntArray]:
    """Roots on mesh parts moved to the true surface (:mod:`grasp_cli.search.settle`); those
    that meet no true surface are dropped, and those that no longer face it counted as not
    facing; ``near`` gets the placements of borderline marches and facing tests (lengths
    relative to ``scale``). -> roots, the placements of those not facing and of those dropped"""
    p = np.asarray(roots.placement, dtype=np.intp)
    beta, point, outward, kept, marched_near = settle_roots(
        truth, finger, rotation[p], position[p], roots.beta, roots.part
    )
    moved = np.isfinite(point[:, 0])
    contact, normal = roots.contact.copy(), roots.normal.copy()
    contact[moved], normal[moved] = point[moved], outward[moved]
    k = np.flatnonzero(kept)
    again, flipped = _facing(
        finger, rotation, position, p[k], beta[k], contact[k], normal[k], roots.part[k]
    )
    if near is not None:
        near.add("march", p[marched_near])
        near.add("facing", flipped.borderline)
    return again, flipped.placement, p[~kept]


def grid_values(
    evaluate: Callable[[IntArray, IntArray], FloatArray],
    reach: Callable[[IntArray, IntArray], FloatArray],
    count: int,
    samples: int,
) -> FloatArray:
    """ρ on a (placement, joint sample) grid, evaluated only where its sign is not known already.

    Between two joint samples the tip moves by at most ``reach`` (the same at every placement:
    the hand's pose is rigid), and ρ is 1-Lipschitz in the tip's pose, so a value v at one sample
    settles the sign at every sample nearer than |v| and gives it the certified value
    ±(|v| − reach), |v| taken less GRID_RELATIVE of itself. The grid is filled coarse to fine
    (``GRID_STRIDES``): each new sample takes the better of its two neighbours on the coarser
    level and is evaluated only where neither settles its sign. Samples at the ends of a sign
    change are then evaluated (the root refinement starts from their values). The brackets are
    those of evaluating every sample.

    evaluate(p, g) : ρ at placements p, samples g (k,) each; reach(g, h) : (n,) bound on how far
    the tip moves from sample g to sample h -> (count, samples)
    """
    value = np.full((count, samples), np.nan)
    exact = np.zeros((count, samples), dtype=bool)

    def fill(p: IntArray, g: IntArray) -> None:
        value[p, g] = evaluate(p, g)
        exact[p, g] = True

    done = np.empty(0, dtype=np.intp)
    for stride in GRID_STRIDES:
        cols = np.union1d(np.arange(0, samples, stride), [samples - 1])
        new = np.setdiff1d(cols, done)
        best = np.zeros((count, len(new)))
        if len(done):
            right = np.minimum(np.searchsorted(done, new), len(done) - 1)
            for anchor in (done[np.maximum(right - 1, 0)], done[right]):
                v = value[:, anchor]
                size = np.where(np.isfinite(v), np.abs(v) * (1.0 - GRID_RELATIVE), 0.0)
                bound = size - reach(new, anchor)
                best = np.where(bound > np.abs(best), np.sign(v) * bound, best)
        settled = np.abs(best) > GRID_SETTLED
        value[:, new] = best
        p, k = np.nonzero(~settled)
        fill(p, new[k])
        done = cols
    while True:  # bracket ends known by a bound only: evaluate them
        p_idx, g_idx, _, _ = _sign_changes(value)
        p, g = np.r_[p_idx, p_idx], np.r_[g_idx, g_idx + 1]
        loose = ~exact[p, g]
        if not loose.any():
            return value
        key = np.unique(p[loose] * samples + g[loose])
        fill(key // samples, key % samples)


def _sign_changes(rho: FloatArray) -> tuple[IntArray, IntArray, IntArray, IntArray]:
    """Brackets on the grid: a sign change between neighbours (placement, lower grid index), and
    exact zeros on the grid (counted once). rho : (P, G)"""
    sign = np.sign(rho)
    p_idx, g_idx = np.nonzero(sign[:, :-1] * sign[:, 1:] < 0)
    z_p, z_g = np.nonzero(sign == 0)
    return p_idx, g_idx, z_p, z_g


def _sorted_roots(placement: IntArray, beta: FloatArray) -> tuple[IntArray, FloatArray]:
    order = np.lexsort((beta, placement))
    return placement[order], beta[order]


def _facing(
    finger: Finger,
    rotation: FloatArray,
    position: FloatArray,
    placement: IntArray,
    beta: FloatArray,
    contact: FloatArray,
    normal: FloatArray,
    part: IntArray,
) -> tuple[_Roots, _Rejected]:
    """Keep the roots whose tip faces the object (:func:`facing_mask`); and the placements of
    those that do not, and of every test taken within rounding of its threshold."""
    cosine = facing_cosines(finger, rotation[placement], position[placement], beta, contact,
                            normal)  # fmt: skip
    facing = cosine < -tol.facing
    roots = _Roots(placement[facing], beta[facing], contact[facing], normal[facing], part[facing])
    near = placement[within_rounding(cosine, -tol.facing, 1.0)]
    return roots, _Rejected(placement[~facing], near)


class _Rejected(NamedTuple):
    """The placements of roots that do not face the object, and of borderline facing tests."""

    placement: IntArray
    borderline: IntArray


class ModelContacts(NamedTuple):
    """Where fingers touch the planning model: the object's contact points (n, 3), outward
    normals (n, 3), the parts touched (n,), and where that part was a borderline choice (n,)."""

    contact: FloatArray
    normal: FloatArray
    part: IntArray
    borderline: BoolArray


def model_contacts(
    obj: UnionObject, finger: Finger, rotation: FloatArray, position: FloatArray, beta: FloatArray
) -> ModelContacts:
    """Where a finger at (pose, β) pairs touches the planning model: the object's contact point,
    the outward normal and the part.

    Two parts tie where they meet at a seam or share a face (a decomposed mesh's pieces do,
    often): their distances from the tip differ by rounding, and the nearest is a matter of the
    last bits. So the part is the lowest-numbered of those within ``tol.borderline`` (relative
    to the object's diameter) of the nearest, and the contact and normal are that part's; only a
    part between half and twice that distance away, which could fall on either side of it, makes
    the choice borderline. rotation (n, 3, 3), position (n, 3), beta (n,)"""
    if finger.ball_radius is not None:
        rho, centre, normal, part = _tip_distance(obj, finger, rotation, position, beta)
        contact = centre - finger.ball_radius * normal
    else:
        rho, normal, contact, part = _set_tip_distance(obj, finger, rotation, position, beta)
    return _lowest_tied(obj, finger, rotation, position, beta, (rho, contact, normal, part))


def _lowest_tied(
    obj: UnionObject,
    finger: Finger,
    rotation: FloatArray,
    position: FloatArray,
    beta: FloatArray,
    nearest: tuple[FloatArray, FloatArray, FloatArray, IntArray],
) -> ModelContacts:
    """:func:`model_contacts`' tie between parts resolved: the lowest-numbered part within the
    band of the nearest (``nearest``: the union's ρ, contact, normal and part). Only parts
    whose bounding ball lies within twice the band of the nearest are evaluated."""
    own, contact, normal, part = nearest
    n = len(beta)
    none = np.zeros(n, dtype=bool)
    if n == 0 or len(obj.parts) < 2:
        return ModelContacts(contact, normal, part, none)
    band = tol.borderline * 2.0 * obj.bounding_radius
    value, centre, size = _part_distances(obj, finger, rotation, position, beta)
    others = []  # (part, rows, ρ, normal, point) of every other part that may be tied
    for k, (c, r) in enumerate(obj.ball_list()):
        bound = np.linalg.norm(centre - c, axis=1) - r - size
        rows = np.flatnonzero((part != k) & (bound <= own + 2.0 * band))
        if len(rows):
            others.append((k, rows, *value(k, rows)))
    best = own.copy()
    for _, rows, rho, _, _ in others:
        best[rows] = np.minimum(best[rows], rho)

    def edge(gap: FloatArray) -> BoolArray:  # could fall on either side of the band
        return np.asarray((gap >= 0.5 * band) & (gap <= 2.0 * band))

    unset = np.iinfo(np.intp).max
    chosen = np.where(own - best <= band, part, unset)
    borderline = edge(own - best)
    out_contact, out_normal = contact.copy(), normal.copy()
    for k, rows, rho, u, point in others:  # in increasing part number
        gap = rho - best[rows]
        lower = k < chosen[rows]
        borderline[rows[lower & edge(gap)]] = True
        take = lower & (gap <= band)
        chosen[rows[take]], out_normal[rows[take]], out_contact[rows[take]] = (
            k,
            u[take],
            point[take],
        )
    return ModelContacts(out_contact, out_normal, chosen, borderline)


def _part_distances(
    obj: UnionObject, finger: Finger, rotation: FloatArray, position: FloatArray, beta: FloatArray
) -> tuple[Callable[[int, IntArray], tuple[FloatArray, FloatArray, FloatArray]], FloatArray, float]:
    """The tip's distance from one part at chosen rows, with the outward normal and the
    object's contact point there (``value(k, rows)``); the tip's bounding ball's centres (n, 3)
    and radius."""
    if finger.ball_radius is not None:
        centre_h, _ = finger.tip(beta)
        centre = position + np.einsum("nij,nj->ni", rotation, centre_h)
        radius = finger.ball_radius

        def ball(k: int, rows: IntArray) -> tuple[FloatArray, FloatArray, FloatArray]:
            sd, u = obj.parts[k].signed_distance(centre[rows])
            return sd - radius, u, centre[rows] - radius * u

        return ball, centre, radius
    link_rot, link_pos = finger.link_poses(beta)
    tip_rot = rotation @ link_rot
    tip_pos = position + np.einsum("nij,nj->ni", rotation, link_pos)
    tip_centre, tip_radius = bounding_ball(finger.tip_shape)

    def shape(k: int, rows: IntArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        found = pair_distance(obj.parts[k], finger.tip_shape, tip_rot[rows], tip_pos[rows])
        return found.rho, found.normal, found.part_point

    return shape, tip_pos + np.einsum("nij,j->ni", tip_rot, tip_centre), tip_radius


def facing_mask(
    finger: Finger,
    rotation: FloatArray,
    position: FloatArray,
    beta: FloatArray,
    contact: FloatArray,
    normal: FloatArray,
) -> BoolArray:
    """Whether each tip faces the object at its contact: approach · outward normal < 0, or
    without an approach direction, closing further (β growing) moves the tip's contact point
    into the object. rotation (n, 3, 3), position (n, 3) hand poses; beta (n,); contact,
    normal (n, 3) -> (n,)"""
    cosine = facing_cosines(finger, rotation, position, beta, contact, normal)
    return np.asarray(cosine < -tol.facing)


def facing_cosines(
    finger: Finger,
    rotation: FloatArray,
    position: FloatArray,
    beta: FloatArray,
    contact: FloatArray,
    normal: FloatArray,
) -> FloatArray:
    """The cosine between each tip's approach direction (or closing velocity) and the outward
    normal at its contact (NaN where the tip does not move); arguments as
    :func:`facing_mask`. -> (n,)"""
    _, approach_h = finger.tip(beta)
    if approach_h is None:
        local = np.einsum("nji,nj->ni", rotation, contact - position)
        approach_h = finger.closing_velocity(beta, local)
    approach = np.einsum("nij,nj->ni", rotation, approach_h)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(np.sum(approach * normal, axis=1) / np.linalg.norm(approach, axis=1))


def tip_reach(
    tip: ConvexPart, link_rot: FloatArray, link_pos: FloatArray
) -> Callable[[IntArray, IntArray], FloatArray]:
    """How far any point of ``tip`` moves between two joint samples at most (for
    :func:`grid_values`): |Δp| + ‖ΔR‖_F · max |x| over the tip's points x in its link's frame
    (the Frobenius norm bounds the spectral one). link_rot : (G, 3, 3), link_pos : (G, 3)"""
    centre, radius = bounding_ball(tip)
    size = float(np.linalg.norm(centre)) + radius

    def reach(g: IntArray, h: IntArray) -> FloatArray:
        turn = np.linalg.norm(link_rot[g] - link_rot[h], axis=(1, 2))
        return np.asarray(np.linalg.norm(link_pos[g] - link_pos[h], axis=1) + turn * size)

    return reach


def _set_tip_roots(
    obj: UnionObject,
    finger: Finger,
    rotation: FloatArray,
    position: FloatArray,
    samples: int,
) -> tuple[IntArray, FloatArray, FloatArray]:
    """The roots on the model of a convex tip other than a ball, as :func:`_ball_roots`. The
    grid needs only the sign of ρ (GJK stops at a separating plane or an enclosing simplex); the
    brackets are refined on exact values near contact (deep overlaps, known by sign only, make
    bisection steps); the contacts come from the full set-to-set distance at the roots
    (:func:`model_contacts`)."""
    count = len(position)
    grid = np.linspace(finger.beta_lo, finger.beta_hi, samples)
    # the link's pose depends on β alone: once per grid value, then placed at every pose
    link_rot, link_pos = finger.link_poses(grid)  # (G, 3, 3), (G, 3)
    tip = finger.tip_shape

    def rho_on_grid(p: IntArray, g: IntArray) -> FloatArray:
        tip_rot = np.einsum("nij,njk->nik", rotation[p], link_rot[g])
        tip_pos = position[p] + np.einsum("nij,nj->ni", rotation[p], link_pos[g])
        return obj.tip_distance(tip, tip_rot, tip_pos, GRID_EXACT_MARGIN, sign_only=True)[0]

    rho = grid_values(rho_on_grid, tip_reach(tip, link_rot, link_pos), count, samples)
    p_idx, g_idx, z_p, z_g = _sign_changes(rho)
    lo, hi = grid[g_idx], grid[g_idx + 1]
    f_lo, f_hi = rho[p_idx, g_idx], rho[p_idx, g_idx + 1]
    outside_hi = f_hi > 0

    # each bracket's last contact normal and part: the next estimate starts from them
    normals = np.full((len(p_idx), 3), np.nan)
    parts = np.full(len(p_idx), -1)

    def rho_at(beta: FloatArray, rows: IntArray) -> FloatArray:
        which = p_idx[rows]
        rho, normals[rows], _, parts[rows] = _set_tip_distance(
            obj, finger, rotation[which], position[which], beta, GRID_EXACT_MARGIN,
            depth=False, start=(normals[rows], parts[rows]),
        )  # fmt: skip
        return rho

    refined = refine_roots(rho_at, lo, hi, f_lo, f_hi)
    # A root estimate in a deep overlap (known by sign only) gives way to the bracket's outside
    # end, within tol.root of it.
    inside = ~np.isfinite(rho_at(refined, np.arange(len(p_idx))))
    refined[inside] = np.where(outside_hi, hi, lo)[inside]
    placement, beta = _sorted_roots(np.concatenate([p_idx, z_p]), np.r_[refined, grid[z_g]])
    return placement, beta, rho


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
) -> tuple[list[Grasp], SearchStats]:
    """Every feasible grasp over all placement families, in placement order.

    samples : joint-grid size used to bracket the roots of each finger
    progress : called with the number of placements just finished
    workers : processes sharing the chunks of placements (the result does not depend on it)
    truth : the mesh parts' own triangles, on which the contacts settle
    patch_rules : per finger, how its tip's flat face makes a contact patch
        (:mod:`grasp_cli.search.patches`), or None where it makes none
    recentre : keep the near misses of coupled fingers in ``stats.misses``
    scene : what else a grasp must clear (a table, on the way in too)
    """
    chunks = [
        (family_index, start, min(start + sizes.SEARCH_CHUNK, len(family)))
        for family_index, family in enumerate(families)
        for start in range(0, len(family), sizes.SEARCH_CHUNK)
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
        hits = table_hits(scene, hand, betas, rot[rows], pos[rows], hand.collision_tolerance)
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
    tally.into(stats)
    stats.borderline = near.counts()
    stats.borderline_placements = [
        BorderlinePlacement(
            family_index, start + local, tuple(near.decisions_at(local)), tally.at(local)
        )  # fmt: skip
        for local in near.placements()
    ]
    return found, stats, n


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
    hints = [rotation[:, 2]] * len(taken)  # the hand's axis, projected on each tangent plane
    if hand.palm_contact and family.distances[index] == 0:
        points.append(family.point[index])
        normals.append(family.normal[index])
        parts.append(family.part)
        bodies.append("palm")
        hints.append(family.o[index])
    return _Contacts(
        np.array(points), np.array(normals), tuple(parts), tuple(bodies), np.array(hints)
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
) -> Grasp:
    """A grasp (id still 0) at placement ``index`` of a family, from its contacts; ``stood``:
    each finger's state (:attr:`Grasp.stands`)."""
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
        joint_positions=hand.joint_positions(beta),
        index=index,
        stands=stood,
    )
