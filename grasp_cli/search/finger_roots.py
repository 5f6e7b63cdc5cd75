"""The roots of one finger: where its tip (or any convex element that closes with it) meets the
planning model as β sweeps its range, bracketed on a joint grid and refined, all placements at
once; and the contact, normal and part there (the search's first step, search/feasible.py).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray, IntArray
from grasp_cli.geometry.pair_distance import pair_distance
from grasp_cli.geometry.parts import ConvexPart
from grasp_cli.geometry.union import UnionObject, bounding_ball
from grasp_cli.hand.chains import Finger
from grasp_cli.roots import refine_roots
from grasp_cli.search.borderline import Borderline
from grasp_cli.search.settle import TrueObject, settle_roots
from grasp_cli.tolerances import tol, within_rounding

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
    brackets: Brackets | None = None,
    skip: BoolArray | None = None,
) -> tuple[_Roots, IntArray, FloatArray]:
    """The facing roots of one finger on the planning model (before any settling on a mesh's
    own triangles), the placement of each root that does not face the object, and ρ on the
    bracketing grid (P, samples); ``near`` gets the placements of borderline decisions (a grid
    sample's sign, the part a root touches, a root's facing). ``brackets`` picks the brackets
    to refine from the grid (default: every sign change, :func:`sign_changes`); ``skip`` marks
    grid samples not wanted (:func:`grid_values`)."""
    on_model = _ball_roots if finger.ball_radius is not None else _set_tip_roots
    placement, beta, grid = on_model(obj, finger, rotation, position, samples,
                                     brackets or sign_changes, skip)  # fmt: skip
    found = model_contacts(obj, finger, rotation[placement], position[placement], beta)
    roots, rejected = _facing(finger, rotation, position, placement, beta, found.contact,
                              found.normal, found.part)  # fmt: skip
    if near is not None:
        scale = 2.0 * obj.bounding_radius
        near_zero = within_rounding(grid, 0.0, scale)
        if skip is not None:  # a sample not evaluated decides nothing
            near_zero &= ~skip
        near.add("grid_sign", np.nonzero(near_zero)[0])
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
    brackets: Brackets,
    skip: BoolArray | None = None,
) -> tuple[IntArray, FloatArray, FloatArray]:
    """The roots on the model of a ball tip: their placements (k,) and β (k,), in order, and
    the grid of ρ (P, G) they were bracketed on (the brackets that ``brackets`` picks)."""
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

    rho = grid_values(rho_on_grid, reach, count, samples, skip)
    p_idx, g_idx, z_p, z_g = brackets(rho)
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
    skip: BoolArray | None = None,
) -> FloatArray:
    """ρ on a (placement, joint sample) grid, evaluated only where its sign is not known already
    (and not at the samples ``skip`` (count, samples) marks as not wanted: they read as a
    positive value too small to settle any other, :data:`SKIPPED`).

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
    unwanted = np.zeros((count, samples), dtype=bool) if skip is None else skip
    exact[unwanted] = True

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
        settled = (np.abs(best) > GRID_SETTLED) | unwanted[:, new]
        value[:, new] = np.where(unwanted[:, new], SKIPPED, best)
        p, k = np.nonzero(~settled)
        fill(p, new[k])
        done = cols
    while True:  # bracket ends known by a bound only: evaluate them
        p_idx, g_idx, _, _ = sign_changes(value)
        p, g = np.r_[p_idx, p_idx], np.r_[g_idx, g_idx + 1]
        loose = ~exact[p, g]
        if not loose.any():
            return value
        key = np.unique(p[loose] * samples + g[loose])
        fill(key // samples, key % samples)


#: the grid's value at a sample not wanted (:func:`grid_values`' ``skip``): positive, and too
#: small for a Lipschitz bound from it to settle any neighbour
SKIPPED = float(np.finfo(np.float64).tiny)

#: picks brackets from a grid of ρ (P, G): (placement, lower grid index) of each bracket, and
#: (placement, grid index) of each exact zero to take as a root
Brackets = Callable[[FloatArray], tuple[IntArray, IntArray, IntArray, IntArray]]


def sign_changes(rho: FloatArray) -> tuple[IntArray, IntArray, IntArray, IntArray]:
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
    brackets: Brackets,
    skip: BoolArray | None = None,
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

    rho = grid_values(rho_on_grid, tip_reach(tip, link_rot, link_pos), count, samples, skip)
    p_idx, g_idx, z_p, z_g = brackets(rho)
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
