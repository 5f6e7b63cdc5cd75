"""Signed distance between two convex sets: a placed fingertip and an object part.

``ρ(F, P) = −min over |z| = 1 of (h_P(z) + h_F(−z)) = sd(0, P − F)``: positive when apart (the
distance), negative when they overlap (minus the penetration depth). The minimising z is the
contact normal: out of the part, into the fingertip.

Spherical extensions come off first (``ρ(F + r₁B, P + r₂B) = ρ(F, P) − r₁ − r₂``), so the
iterations below work on the unrounded cores, where polytopes stay polytopes. Then:

- a ball on either side reduces to the closed-form distance from a point (its centre) to the
  other set;
- two polytopes, or a polytope or cylinder and a cylinder or polytope, go to coal's C++ GJK/EPA
  (:mod:`grasp_cli.geometry.coal_distance`), exact and far quicker per pair;
- otherwise first alternating nearest points with a certificate
  (:mod:`grasp_cli.geometry.surface_descent`: the tip's points against the part's closed-form
  distance, or the reverse, by Newton steps), which settles nearly every pair of a search near
  contact in a few steps where GJK converges slowly on curved sets; the rows it leaves open go to
- GJK on the Minkowski difference ``D = P − F``, from support points alone and
  vectorised over many poses: it gives the exact distance and the nearest points when the cores
  are apart, and proves overlap when its simplex encloses the origin;
- the depth of an overlap comes from EPA: the hull of support points of D, grown at the facet
  nearest the origin until the support plane there meets the facet (Qhull keeps the hull);
- near contact (where GJK converges slowly on curved sets and the gap's direction is rounding
  noise) distance, normal and points are taken again with the tip moved apart along the normal,
  and the points from a single support point where either set has one.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray, IntArray
from grasp_cli.geometry.coal_distance import has_shape
from grasp_cli.geometry.parts import ConvexPart, Polytope, Sphere
from grasp_cli.geometry.placed_support import placed_tip_support, support_gap
from grasp_cli.geometry.support_distance import fibonacci_directions
from grasp_cli.geometry.surface_descent import descend
from grasp_cli.geometry.transforms import tangent_basis

#: GJK stops when the gap between the distance and its lower bound is below this (a length)
GJK_GAP = 1e-14
#: GJK iterations at most (polytopes converge in a few; curved sets linearly)
GJK_ITERATIONS = 200
#: EPA stops when the support plane at the nearest facet is this close to it (a length)
EPA_GAP = 1e-10
EPA_ITERATIONS = 400
#: near contact, the contact geometry is taken with the tip moved this far apart (relative to
#: the tip's size), where the direction of the gap is well defined
CONTACT_SHIFT = 0.1
#: passes of moving apart at most: each shrinks the error of the normal by about the shift over
#: the radius of curvature; a pass that turns the normal by less than APART_SETTLED is the last
APART_PASSES = 5
APART_SETTLED = 1e-9
#: the tilt (rad) that tells a single support point from a face or an edge
UNIQUE_TILT = 1e-6

#: support points of the part in z and of the tip in −z, for the pairs ``rows``:
#: (z (k, 3), rows (k,)) -> (part points (k, 3), tip points (k, 3))
SupportPairs = Callable[[FloatArray, IntArray], tuple[FloatArray, FloatArray]]

#: the faces of a tetrahedron that contain its vertex 0 (the newest support point: the
#: nearest point of the grown simplex lies on one of them), by size: edges, triangles, itself
_FACES = [np.array([(0, *s) for s in itertools.combinations(range(1, 4), k)]) for k in range(1, 4)]


@dataclass(frozen=True)
class PairDistance:
    """Signed distances of n (tip pose, part) pairs, and where they come closest.

    rho        : (n,) signed distance of the rounded sets
    normal     : (n, 3) unit contact normal, out of the part and into the tip
    part_point : (n, 3) point of the part's surface where the normal leaves it
    tip_point  : (n, 3) point of the tip's surface where the normal enters it
    """

    rho: FloatArray
    normal: FloatArray
    part_point: FloatArray
    tip_point: FloatArray

    def put(self, rows: IntArray, other: PairDistance) -> None:
        """Take ``other``'s values (one per row of ``rows``) into those rows, in place."""
        self.rho[rows] = other.rho
        self.normal[rows] = other.normal
        self.part_point[rows] = other.part_point
        self.tip_point[rows] = other.tip_point


def pair_distance(
    part: ConvexPart,
    tip: ConvexPart,
    rotation: FloatArray,
    position: FloatArray,
    depth: bool = True,
    cutoff: float | FloatArray = np.inf,
    sign_only: bool = False,
    start: FloatArray | None = None,
) -> PairDistance:
    """Signed distance between ``part`` and ``tip`` placed at n poses.

    The tip's points are ``position + rotation @ x`` for x in ``tip`` (itself placed in its link's
    frame). With ``depth=False`` a deep overlap of the cores is reported as ρ = −inf (only its
    sign is known), shallow ones exactly, and the points near contact are GJK's (the normal and
    ρ are exact). With ``sign_only`` nothing near contact is refined and the sign is exact; an
    overlap's value is an upper bound on ρ (a tip point's depth, or −inf where only GJK's
    enclosing simplex proves it), a separated pair's a lower bound or an estimate within 1e−6
    of itself. Where ρ is at least ``cutoff`` the result
    may stop at a lower bound that is itself at least ``cutoff`` (the normal is then approximate).
    ``start``: guesses of the normals (n, 3), NaN rows where there is none (only speed depends
    on them).
    rotation : (n, 3, 3), position : (n, 3), cutoff : scalar or (n,)
    """
    if isinstance(tip, Sphere):
        return _ball_tip(part, tip, rotation, position)
    if isinstance(part, Sphere):
        return _ball_part(part, tip, rotation, position)
    limit = np.broadcast_to(np.asarray(cutoff, dtype=np.float64), (len(position),))
    if not np.any(np.isfinite(limit)):
        return _exact(part, tip, rotation, position, depth, limit, sign_only, start)
    # a cheap proof of separation beyond the cutoff spares most far pairs the iterations
    bound, direction = separation_bound(part, tip, rotation, position)
    far = (bound >= limit) & (bound > 0.0)
    if np.all(far):
        return _bounded(part, bound, direction)
    out = _bounded(part, bound, direction)
    near = np.flatnonzero(~far)
    guess = None if start is None else start[near]
    out.put(
        near,
        _exact(part, tip, rotation[near], position[near], depth, limit[near], sign_only, guess),
    )
    return out


def _exact(
    part: ConvexPart,
    tip: ConvexPart,
    rotation: FloatArray,
    position: FloatArray,
    depth: bool,
    cutoff: FloatArray,
    sign_only: bool,
    start: FloatArray | None,
) -> PairDistance:
    """Sets coal has (polytopes, cylinders) by coal; otherwise alternating nearest points with
    a certificate (:mod:`surface_descent`), from the guesses in ``start`` or the part's normal at
    the tip's centre, and GJK/EPA for the rows it leaves open. coal's answers the support
    functions do not confirm are taken again: two polytopes' by GJK/EPA in full, a cylinder's the
    curved sets' way."""
    if not (has_shape(part) and has_shape(tip)):
        return _curved(part, tip, rotation, position, depth, cutoff, sign_only, start)
    out, confirmed = _coal(part, tip, rotation, position)
    redo = np.flatnonzero(~confirmed)
    if not len(redo):
        return out
    if isinstance(part, Polytope) and isinstance(tip, Polytope):
        found = _general(part, tip, rotation[redo], position[redo], True, np.inf, False)
    else:  # a cylinder: the curved sets' way, as the caller asks
        guess = None if start is None else start[redo]
        found = _curved(part, tip, rotation[redo], position[redo], depth, cutoff[redo],
                        sign_only, guess)  # fmt: skip
    out.put(redo, found)
    return out


def _curved(
    part: ConvexPart,
    tip: ConvexPart,
    rotation: FloatArray,
    position: FloatArray,
    depth: bool,
    cutoff: FloatArray,
    sign_only: bool,
    start: FloatArray | None,
) -> PairDistance:
    """Sets coal does not have: descent from the guesses, GJK/EPA for the rows it leaves open."""
    guess = np.full((len(position), 3), np.nan) if start is None else start.copy()
    fresh = np.flatnonzero(np.isnan(guess[:, 0]))
    if len(fresh):
        centre = position[fresh] + rotation[fresh] @ _centre(tip)
        guess[fresh] = part.signed_distance(centre)[1]
    # without depth (or with the sign only) the values are a root search's estimates
    estimate = sign_only or not depth
    found = descend(part, tip, rotation, position, guess, cutoff, sign_only, estimate=estimate)
    out = PairDistance(found.rho, found.normal, found.part_point, found.tip_point)
    out.rho[found.far] = found.lower[found.far]
    rest = np.flatnonzero(~(found.certified | found.far | found.inside))
    if len(rest):
        out.put(
            rest,
            _general(part, tip, rotation[rest], position[rest], depth, cutoff[rest], sign_only),
        )
    return out


def separation_bound(
    part: ConvexPart, tip: ConvexPart, rotation: FloatArray, position: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """A lower bound on ρ from a few directions u: ``−(h_part(u) + h_tip(−u))`` is at most ρ
    for every unit u (equal at the optimum). The directions: from the part's centre to the
    tip's, and each of the part's frame axes and the tip's, turned toward the tip.

    rotation (n, 3, 3), position (n, 3) -> bound (n,), the direction that gave it (n, 3)
    """
    offset = -_centre_offset(part, tip, rotation, position)  # part centre -> tip centre
    length = np.linalg.norm(offset, axis=1, keepdims=True)
    candidates = [np.where(length > 0, offset / np.where(length > 0, length, 1.0), [0, 0, 1.0])]
    tip_axes = rotation @ tip.rotation
    for k in range(3):
        for axis in (np.broadcast_to(part.rotation[:, k], offset.shape), tip_axes[:, :, k]):
            side = np.where(np.einsum("ni,ni->n", offset, axis) < 0, -1.0, 1.0)[:, None]
            candidates.append(side * axis)
    u = np.stack(candidates)  # (k, n, 3), all directions in one support call per set
    bounds = support_gap(part, tip, rotation, position, u)
    best = np.argmax(bounds, axis=0)
    rows = np.arange(len(position))
    return bounds[best, rows], u[best, rows]


def _bounded(part: ConvexPart, bound: FloatArray, direction: FloatArray) -> PairDistance:
    """Pairs known only to be at least ``bound`` apart along ``direction`` (points approximate)."""
    on_part = part.support_point(direction)
    return PairDistance(
        bound.copy(), direction.copy(), on_part, on_part + bound[:, None] * direction
    )


def _coal(
    part: ConvexPart, tip: ConvexPart, rotation: FloatArray, position: FloatArray
) -> tuple[PairDistance, BoolArray]:
    """Two sets coal has (polytopes, cylinders): coal's answers, and which of them the support
    functions confirm (the rest are taken again by the project's own methods)."""
    from grasp_cli.geometry.coal_distance import polytope_distance

    rho, normal, a, b, confirmed = polytope_distance(part, tip, rotation, position)
    return _rounded(part, tip, rho, normal, a, b), confirmed


def _ball_tip(
    part: ConvexPart, tip: Sphere, rotation: FloatArray, position: FloatArray
) -> PairDistance:
    centre = position + rotation @ tip.position
    sd, normal = part.signed_distance(centre)
    radius = tip.radius + tip.extension
    on_part = centre - sd[:, None] * normal
    return PairDistance(sd - radius, normal, on_part, centre - radius * normal)


def _ball_part(
    part: Sphere, tip: ConvexPart, rotation: FloatArray, position: FloatArray
) -> PairDistance:
    centre = np.broadcast_to(part.position, position.shape)
    local = np.einsum("nji,nj->ni", rotation, centre - position)  # the ball's centre, tip frame
    sd, tip_normal = tip.signed_distance(local)
    normal = -np.einsum("nij,nj->ni", rotation, tip_normal)  # out of the ball, into the tip
    radius = part.radius + part.extension
    return PairDistance(
        sd - radius, normal, centre + radius * normal, centre + sd[:, None] * normal
    )


def _general(
    part: ConvexPart,
    tip: ConvexPart,
    rotation: FloatArray,
    position: FloatArray,
    depth: bool,
    cutoff: float | FloatArray,
    sign_only: bool,
) -> PairDistance:
    ext_part, ext_tip = part.extension, tip.extension
    core_cutoff = np.broadcast_to(np.asarray(cutoff, dtype=np.float64), (len(position),))
    support = _pair_support(part, tip, rotation, position)
    start = _centre_offset(part, tip, rotation, position)
    core_cutoff = core_cutoff + ext_part + ext_tip
    rho, normal, a, b, overlap, far, converged = gjk(support, start, core_cutoff)
    if sign_only:
        rho[overlap] = -np.inf
    else:
        for r in np.flatnonzero(overlap) if depth else []:
            rho[r], normal[r], a[r], b[r] = epa(support, int(r))
        unknown = overlap & (not depth)
        _near_contact(
            part, tip, rotation, position, rho, normal, a, b, overlap, unknown, far, converged
        )
        rho[overlap & np.isnan(rho)] = -np.inf
    return _rounded(part, tip, rho, normal, a, b)


def _rounded(
    part: ConvexPart,
    tip: ConvexPart,
    rho: FloatArray,
    normal: FloatArray,
    a: FloatArray,
    b: FloatArray,
) -> PairDistance:
    """The rounded sets' distance and surface points from their cores'."""
    ext_part, ext_tip = part.extension, tip.extension
    return PairDistance(
        rho - ext_part - ext_tip, normal, a + ext_part * normal, b - ext_tip * normal
    )


def _near_contact(
    part: ConvexPart,
    tip: ConvexPart,
    rotation: FloatArray,
    position: FloatArray,
    rho: FloatArray,
    normal: FloatArray,
    a: FloatArray,
    b: FloatArray,
    overlap: BoolArray,
    unknown: BoolArray,
    far: BoolArray,
    converged: BoolArray,
) -> None:
    """Near contact GJK converges slowly (curved sets) and the direction of the tiny gap vector
    is rounding noise: distance and geometry are taken again with the tip moved apart along the
    normal (a few times, each along the previous result's normal), which keeps touching points
    touching and makes overlaps exact too (EPA converges slowly on curved sets). ``unknown``
    overlaps (depth not computed) are tried as shallow ones along the line between the centres;
    those that moving apart does not separate are deep, and get ρ = NaN.

    Where the passes do not settle (an edge or a corner near contact turns the normal a little
    at every pass), a moved result is off by about t·|Δn|²: such a row keeps GJK's own result
    when GJK converged, or EPA's depth when the sets overlap. Updates ρ, normal, a, b in place
    (n rows)."""
    shift = CONTACT_SHIFT * _size(tip)
    start = _centre_offset(part, tip, rotation, position)
    guess = _first_guess(normal, start, unknown)
    near = np.flatnonzero(((np.abs(rho) < shift) & ~far) | overlap)
    if len(near) == 0:
        return
    moved = _apart(
        part,
        tip,
        rotation[near],
        position[near],
        guess[near],
        shift - np.where(unknown[near], 0.0, rho[near]),
        not np.any(unknown),
    )
    apart, settled = moved[4], moved[5]
    # a row still turning after the passes is within t·|Δn|² of exact: good enough only where
    # nothing exact is at hand (GJK stopped short of converging on a curved set)
    fallback = ~overlap[near] & ~converged[near] & (np.abs(rho[near]) < shift)
    ok = apart & (settled | fallback)
    rows = near[ok]
    rho[rows], normal[rows], a[rows], b[rows] = (x[ok] for x in moved[:4])
    depth_needed = near[apart & ~settled & unknown[near]]
    support = _pair_support(part, tip, rotation, position)
    for r in depth_needed:
        rho[r], normal[r], a[r], b[r] = epa(support, int(r))
    rho[near[~apart & unknown[near]]] = np.nan


def _centre(part: ConvexPart) -> FloatArray:
    """The centre of the part's bounding box (its own frame of reference). (3,)"""
    lo, hi = part.bounding_box()
    return np.asarray(0.5 * (lo + hi))


def _centre_offset(
    part: ConvexPart, tip: ConvexPart, rotation: FloatArray, position: FloatArray
) -> FloatArray:
    """From the placed tip's centre to the part's (bounding-box centres: a mesh piece's own
    origin may lie far outside it). -> (n, 3)"""
    return np.asarray(_centre(part) - (position + rotation @ _centre(tip)))


def _first_guess(normal: FloatArray, start: FloatArray, overlap: BoolArray) -> FloatArray:
    """A direction to move overlapping pairs apart along: from the part's centre towards the
    tip's. normal, start (n, 3) -> (n, 3)"""
    norm = np.linalg.norm(start, axis=1, keepdims=True)
    guess = np.where(norm > 0, -start / np.where(norm > 0, norm, 1.0), [0.0, 0.0, 1.0])
    return np.where(overlap[:, None], guess, normal)


def _size(part: ConvexPart) -> float:
    """Half the diagonal of the part's bounding box (a length scale of the part itself)."""
    lo, hi = part.bounding_box()
    return max(0.5 * float(np.linalg.norm(hi - lo)), 1e-300)


def _apart(
    part: ConvexPart,
    tip: ConvexPart,
    rotation: FloatArray,
    position: FloatArray,
    normal: FloatArray,
    move: FloatArray,
    geometry: bool,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, BoolArray, BoolArray]:
    """Core distance, normal and nearest points of pairs near contact, from the tip moved by
    ``move`` along ``normal`` (so that the cores are clearly apart, where GJK converges fast).
    A move t along u changes the distance by t·(u·n) up to t·|u − n|², with n the moved pair's
    normal; passes repeat until the normal settles. ``geometry`` also refines the points.

    rotation (n,3,3), position (n,3), normal (n,3), move (n,) -> ρ, normal, a, b, whether the
    moved cores were apart (else the row is not valid), and whether its normal settled
    """
    start = _centre_offset(part, tip, rotation, position)
    apart = np.ones(len(move), dtype=bool)
    settled = np.zeros(len(move), dtype=bool)
    rho = np.zeros(len(move))
    a, b = np.zeros((len(move), 3)), np.zeros((len(move), 3))
    todo = np.arange(len(move))
    for _ in range(APART_PASSES):
        u, t = normal[todo], move[todo]
        dist, moved_normal, a[todo], b_moved, still = _moved_distance(
            part, tip, rotation[todo], position[todo] + t[:, None] * u, start[todo] - t[:, None] * u
        )
        apart[todo[still]] = False
        moved_normal[still] = u[still]
        rho[todo] = dist - t * np.einsum("ni,ni->n", u, moved_normal)
        b[todo] = b_moved - t[:, None] * u
        normal[todo] = moved_normal
        calm = np.linalg.norm(moved_normal - u, axis=1) <= APART_SETTLED
        settled[todo[calm]] = True
        todo = todo[~calm & ~still]
        if len(todo) == 0:
            break
    if geometry:
        a, b = _witnesses(part, tip, rotation, position, normal, rho, a, b)
    return rho, normal, a, b, apart, settled


def _moved_distance(
    part: ConvexPart, tip: ConvexPart, rotation: FloatArray, position: FloatArray, start: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, BoolArray]:
    """The cores' distance, normal and nearest points of pairs moved apart (:func:`_apart`), and
    which still overlap: by coal where it has both sets and confirms its answer (apart, both
    bounds), by the own GJK from ``start`` (the centres' offset) for the rest."""
    n = len(position)
    rho, normal = np.zeros(n), np.zeros((n, 3))
    a, b = np.zeros((n, 3)), np.zeros((n, 3))
    still = np.zeros(n, dtype=bool)
    rest = np.arange(n)
    if has_shape(part) and has_shape(tip):
        from grasp_cli.geometry.coal_distance import polytope_distance

        c_rho, c_normal, c_a, c_b, confirmed = polytope_distance(part, tip, rotation, position)
        ok = confirmed & (c_rho > 0)
        rho[ok], normal[ok], a[ok], b[ok] = c_rho[ok], c_normal[ok], c_a[ok], c_b[ok]
        rest = np.flatnonzero(~ok)
    if len(rest):
        found = gjk(
            _pair_support(part, tip, rotation[rest], position[rest]),
            start[rest],
            np.full(len(rest), np.inf),
        )
        rho[rest], normal[rest], a[rest], b[rest], still[rest] = found[:5]
    return rho, normal, a, b, still


def _unique_support(
    support_point: Callable[[FloatArray], FloatArray], z: FloatArray, size: float
) -> tuple[FloatArray, FloatArray]:
    """Support points in z (n, 3) unit, and whether each is the only one (a tilt of the direction
    by 1e-6 rad moves it by no more than a curved surface would, not across a face or edge)."""
    e1, e2 = tangent_basis(z)
    base = support_point(z)
    moved = [support_point(z + UNIQUE_TILT * e) for e in (e1, -e1, e2, -e2)]
    spread = np.max([np.linalg.norm(m - base, axis=1) for m in moved], axis=0)
    return base, spread <= 10.0 * UNIQUE_TILT * size


def _witnesses(
    part: ConvexPart,
    tip: ConvexPart,
    rotation: FloatArray,
    position: FloatArray,
    normal: FloatArray,
    dist: FloatArray,
    a: FloatArray,
    b: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """The nearest points of the cores from the normal: where either core has a single support
    point there (curved, or a corner), that point and its partner along the normal; else (a face
    or an edge on a face) the GJK points, one point of the contact patch.

    rotation (n,3,3), position (n,3), normal (n,3), dist (n,), a, b (n,3) -> a, b
    """
    tip_point, tip_unique = _unique_support(
        lambda z: placed_tip_support(tip, rotation, position, z), -normal, _size(tip)
    )
    part_point, part_unique = _unique_support(part.core_support_point, normal, _size(part))
    gap = dist[:, None] * normal
    by_tip, by_part = tip_unique[:, None], part_unique[:, None]
    a = np.where(by_tip, tip_point - gap, np.where(by_part, part_point, a))
    b = np.where(by_tip, tip_point, np.where(by_part, part_point + gap, b))
    return a, b


def _pair_support(
    part: ConvexPart, tip: ConvexPart, rotation: FloatArray, position: FloatArray
) -> SupportPairs:
    """Support points of the part's core in z and the placed tip's core in −z."""

    def support(z: FloatArray, rows: IntArray) -> tuple[FloatArray, FloatArray]:
        a = part.core_support_point(z)
        b = placed_tip_support(tip, rotation[rows], position[rows], -z)
        return a, b

    return support


def _cross(u: FloatArray, v: FloatArray) -> FloatArray:
    """Row-wise cross product of (n, 3) arrays (np.cross is slow on small rows)."""
    return np.stack(
        [
            u[:, 1] * v[:, 2] - u[:, 2] * v[:, 1],
            u[:, 2] * v[:, 0] - u[:, 0] * v[:, 2],
            u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0],
        ],
        axis=1,
    )


def _affine_weights(ws: FloatArray) -> tuple[FloatArray, BoolArray]:
    """Barycentric weights of the origin's projection on the affine hull of k = 2, 3 or 4 points,
    and whether the points are affinely independent. Each size has its own well-conditioned
    form (a Gram matrix would square the conditioning of thin simplices).

    ws : (n, k, 3) -> weights (n, k), regular (n,) bool
    """
    k = ws.shape[1]
    w0 = ws[:, 0]
    edges = ws[:, 1:] - ws[:, :1]
    lengths = np.linalg.norm(edges, axis=2)  # (n, k-1)
    if k == 2:
        e = edges[:, 0]
        ee = np.einsum("ni,ni->n", e, e)
        regular = ee > 0
        t = -np.einsum("ni,ni->n", w0, e) / np.where(regular, ee, 1.0)
        return np.stack([1.0 - t, t], axis=1), regular
    if k == 3:
        normal = _cross(edges[:, 0], edges[:, 1])
        nn = np.einsum("ni,ni->n", normal, normal)
        regular = np.sqrt(nn) > 1e-15 * lengths[:, 0] * lengths[:, 1]
        safe = np.where(regular, nn, 1.0)
        foot = (np.einsum("ni,ni->n", normal, w0) / safe)[:, None] * normal  # origin on the plane
        rel = ws - foot[:, None, :]
        lam = (
            np.stack(
                [
                    np.einsum("ni,ni->n", normal, _cross(rel[:, 1], rel[:, 2])),
                    np.einsum("ni,ni->n", normal, _cross(rel[:, 2], rel[:, 0])),
                    np.einsum("ni,ni->n", normal, _cross(rel[:, 0], rel[:, 1])),
                ],
                axis=1,
            )
            / safe[:, None]
        )
        return lam, regular
    # Σ_j μ_j e_j = −w0 by Cramer's rule (triple products): unlike an LU solve it cannot fail
    # on a tetrahedron whose rounding left a volume just above the test (exactly collinear
    # edges, e.g. two opposite ones, can leave one at 1e−22 of their lengths' product)
    e1, e2, e3 = edges[:, 0], edges[:, 1], edges[:, 2]
    det = np.einsum("ni,ni->n", e1, _cross(e2, e3))
    regular = np.abs(det) > 1e-15 * np.prod(lengths, axis=1)
    safe = np.where(regular, det, 1.0)
    mu = (
        np.stack(
            [
                np.einsum("ni,ni->n", -w0, _cross(e2, e3)),
                np.einsum("ni,ni->n", e1, _cross(-w0, e3)),
                np.einsum("ni,ni->n", e1, _cross(e2, -w0)),
            ],
            axis=1,
        )
        / safe[:, None]
    )
    return np.concatenate([1.0 - mu.sum(axis=1, keepdims=True), mu], axis=1), regular


def _project(w: FloatArray, count: IntArray) -> tuple[FloatArray, FloatArray]:
    """The point of conv(w[:count]) nearest the origin, as barycentric weights over the 4 slots,
    when slot 0 holds the newest support point and the rest is the previous simplex.

    Every face through slot 0 is tried (the faces of one size together); the nearest valid
    affine projection (inside its face) is the answer.
    w : (n, 4, 3), count : (n,) int in 1..4 -> point (n, 3), weights (n, 4)
    """
    n = len(w)
    best = np.einsum("ni,ni->n", w[:, 0], w[:, 0])  # the newest point alone
    weights = np.zeros((n, 4))
    weights[:, 0] = 1.0
    point = w[:, 0].copy()
    for faces in _FACES:  # (m, k) slot indices, k = 2, 3, 4
        m, k = faces.shape
        usable = count[:, None] > faces[:, -1]  # (n, m)
        if not np.any(usable):
            continue
        ws = w[:, faces]  # (n, m, k, 3)
        lam, regular = _affine_weights(ws.reshape(n * m, k, 3))
        lam, regular = lam.reshape(n, m, k), regular.reshape(n, m)
        # rounding may put an inner point a hair outside its face: allow it and clip
        ok = usable & regular & np.all(lam >= -1e-12, axis=2)
        lam = np.clip(lam, 0.0, None)
        lam /= np.maximum(lam.sum(axis=2, keepdims=True), 1e-300)
        x = np.einsum("nmk,nmki->nmi", lam, ws)
        d = np.where(ok, np.einsum("nmi,nmi->nm", x, x), np.inf)
        face = np.argmin(d, axis=1)
        rows = np.arange(n)
        take = d[rows, face] < best
        if not np.any(take):
            continue
        r, f = rows[take], face[take]
        best[r] = d[r, f]
        point[r] = x[r, f]
        weights[r] = 0.0
        weights[r[:, None], faces[f]] = lam[r, f]
    return point, weights


def gjk(
    support: SupportPairs, start: FloatArray, cutoff: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, BoolArray, BoolArray, BoolArray]:
    """Distance between the cores by GJK, for n pairs at once.

    support : ``(z (k,3), rows (k,)) -> (part points, tip points)``, the support points of the
              part in z and of the tip in −z for the pairs ``rows``
    start   : (n, 3) the first search direction is −start (start: from the tip towards the part)
    cutoff  : (n,) a pair stops as soon as its distance is proven to be at least this (and
              positive); its distance is then that lower bound
    returns : distance (n,), normal (n, 3), part point (n, 3), tip point (n, 3), overlap (n,)
              (the origin enclosed; distance 0), far (n,) (proven beyond the cutoff), converged
              (n,) (the distance within GJK_GAP of its lower bound)
    """
    n = len(start)
    first = np.where(np.linalg.norm(start, axis=1)[:, None] > 0, -start, [1.0, 0.0, 0.0])
    a_pt, b_pt = support(first, np.arange(n))
    pa, pb = np.zeros((n, 4, 3)), np.zeros((n, 4, 3))
    pa[:, 0], pb[:, 0] = a_pt, b_pt
    count = np.ones(n, dtype=np.int64)
    v = a_pt - b_pt  # the nearest point of the simplex to the origin
    best = np.linalg.norm(v, axis=1)  # and its distance: only ever decreases
    active = np.ones(n, dtype=bool)
    overlap = np.zeros(n, dtype=bool)
    bound = np.full(n, -np.inf)  # a proven lower bound on the distance
    for _ in range(GJK_ITERATIONS):
        idx = np.flatnonzero(active)
        if len(idx) == 0:
            break
        vi = v[idx]
        norm = np.linalg.norm(vi, axis=1)
        touching = norm <= 1e-14 * (1.0 + np.linalg.norm(pa[idx, 0], axis=1))
        overlap[idx[touching]] = True
        active[idx[touching]] = False
        idx, vi, norm = idx[~touching], vi[~touching], norm[~touching]
        if len(idx) == 0:
            break
        a, b = support(-vi, idx)
        lower = np.einsum("ni,ni->n", vi, a - b) / norm
        bound[idx] = np.maximum(bound[idx], lower)
        far = (bound[idx] >= cutoff[idx]) & (bound[idx] > 0.0)
        converged = best[idx] - bound[idx] <= GJK_GAP * (1.0 + best[idx])
        active[idx[converged | far]] = False
        grow = ~(converged | far)
        idx, a, b, norm = idx[grow], a[grow], b[grow], norm[grow]
        if len(idx) == 0:
            break
        pa[idx, 1:], pb[idx, 1:] = pa[idx, :3], pb[idx, :3]  # the newest point goes first
        pa[idx, 0], pb[idx, 0] = a, b
        count[idx] += 1
        point, weights = _project(pa[idx] - pb[idx], count[idx])
        dist = np.linalg.norm(point, axis=1)
        stalled = dist >= norm * (1.0 - 1e-15)
        better = dist < best[idx]
        rows = idx[better]
        best[rows] = dist[better]
        a_pt[rows] = np.einsum("nk,nki->ni", weights[better], pa[rows])
        b_pt[rows] = np.einsum("nk,nki->ni", weights[better], pb[rows])
        # keep the support set of the nearest point, packed to the front
        order = np.argsort(weights <= 0, axis=1, kind="stable")
        kept = np.take_along_axis(weights, order, axis=1)
        pa[idx] = np.take_along_axis(pa[idx], order[..., None], axis=1)
        pb[idx] = np.take_along_axis(pb[idx], order[..., None], axis=1)
        count[idx] = np.maximum((kept > 0).sum(axis=1), 1)
        v[idx] = point
        full = count[idx] == 4  # the origin inside a tetrahedron
        overlap[idx[full]] = True
        active[idx[full]] = False
        active[idx[stalled]] = False
    safe = np.where(best > 0, best, 1.0)
    normal = np.where((best > 0)[:, None], (b_pt - a_pt) / safe[:, None], [0.0, 0.0, 1.0])
    far = (bound >= cutoff) & (bound > 0.0)
    dist = np.where(overlap, 0.0, np.where(far, bound, best))
    converged = ~overlap & (best - bound <= GJK_GAP * (1.0 + best))
    return dist, normal, a_pt, b_pt, overlap, far, converged


def epa(support: SupportPairs, row: int) -> tuple[float, FloatArray, FloatArray, FloatArray]:
    """Penetration of one overlapping pair: ρ (≤ 0), normal, part point, tip point."""
    from scipy.spatial import ConvexHull

    supp = support
    rows = np.full(64, row)
    z = fibonacci_directions(64)
    a, b = supp(z, rows)
    points = a - b
    hull = ConvexHull(points, incremental=True)
    depth, normal = 0.0, z[0]
    for _ in range(EPA_ITERATIONS):
        eq = hull.equations  # n·x + c ≤ 0 inside; the origin's distance to facet k is −c_k
        k = int(np.argmin(-eq[:, 3]))
        normal, depth = eq[k, :3], float(-eq[k, 3])
        a1, b1 = supp(normal[None, :], rows[:1])
        w = (a1 - b1)[0]
        if float(normal @ w) - depth <= EPA_GAP * (1.0 + depth):
            break
        hull.add_points(w[None, :])
    hull.close()
    a1, b1 = supp(normal[None, :], rows[:1])
    return -depth, normal, a1[0], b1[0]
