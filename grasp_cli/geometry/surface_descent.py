"""Signed distance between a part and a tip by alternating nearest points, with a certificate.

The part P has a closed-form signed distance (every part kind has one); the tip F is known by its
support points. From a normal guess u the iteration takes the tip's core point deepest along −u,
``x = s_F(−u)``, and the outward normal n of P at the point of P nearest x, and goes on from
u = n. Two bounds on ρ (the signed distance of the rounded sets) hold at every step, whether the
sets are apart or overlap:

- ``ρ ≤ sd(x, P) − e_F``: x is a point of the tip's core; apart, the distance is at most x's; inside
  P, the tip must move at least −sd(x, P) for x to leave;
- ``ρ ≥ −(h_P(n) + h_F(−n))`` for every unit n (the support planes normal to n separate the sets
  by that much, or a translation shorter than that cannot separate them).

At a fixed point (x = s_F(−n) and n the normal of P at x's nearest point) the two meet, so the
value, the normal and both surface points are exact when the bounds agree: the certificate is the
gap between them, apart or overlapping alike. The iteration contracts by about the tip's radius of
curvature over the part's (a small curved fingertip on a larger part: a few steps; a flat face of
the part: one). Rows that do not certify within the step budget (a flat tip face on a curved part,
a tip larger than the part's curvature) are left to GJK.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray, IntArray
from grasp_cli.geometry.parts import ConvexPart, Segment
from grasp_cli.geometry.placed_support import placed_tip_support, support_gap
from grasp_cli.geometry.transforms import tangent_basis
from grasp_cli.roots import refine_roots

#: the value is exact when the bounds are this close (relative to 1 + |ρ|, a length)
DESCENT_GAP = 1e-13
#: for estimates (a root search's), a value good to this fraction of itself is enough away from
#: contact (the sign is exact whenever the bounds exclude 0)
DESCENT_RELATIVE = 1e-6
#: otherwise the normal must have settled too: moved by at most this (rad) in the last step (the
#: value's certificate alone pins the normal only to about the square root of its gap)
NORMAL_SETTLED = 1e-10
#: steps at most; a row not certified by then is left to GJK
DESCENT_STEPS = 12
#: a row whose gap shrinks by less than this factor in a step stops on this side
STALL = 0.25
#: the tilt (rad) of the finite differences that give Newton its Jacobian
NEWTON_STEP = 1e-7


@dataclass(frozen=True)
class Descent:
    """The outcome for n rows; the first four as in ``PairDistance`` where ``certified`` (elsewhere
    ρ is the best upper bound and the rest the start).

    lower     : (n,) the best lower bound on ρ found (valid for every row)
    certified : (n,) ρ exact (bounds within DESCENT_GAP)
    far       : (n,) stopped at a lower bound of at least the cutoff (ρ is then that bound)
    inside    : (n,) stopped at a proof of overlap (a tip point inside the part; ρ < 0)
    """

    rho: FloatArray
    normal: FloatArray
    part_point: FloatArray
    tip_point: FloatArray
    lower: FloatArray
    certified: BoolArray
    far: BoolArray
    inside: BoolArray


def descend(
    part: ConvexPart,
    tip: ConvexPart,
    rotation: FloatArray,
    position: FloatArray,
    start: FloatArray,
    cutoff: FloatArray,
    stop_inside: bool,
    steps: int = DESCENT_STEPS,
    estimate: bool = False,
) -> Descent:
    """Alternating nearest points for n placed tips against one part: first the tip's points
    against the part's signed distance, then, for the rows that did not certify, the part's
    points against the tip's (an edge or corner of the part, or a part more curved than the tip).

    start : (n, 3) unit normal guesses (out of the part, toward the tip)
    cutoff : (n,) a row stops once its lower bound is at least this
    stop_inside : a row stops once a point of one set is proven inside the other (ρ < 0)
    estimate : values for a root search: a row also stops once its bounds are within
               DESCENT_RELATIVE of |ρ|, and its normal need not have settled
    rotation (n, 3, 3), position (n, 3)
    """
    n = len(position)
    out = Descent(
        np.full(n, np.inf),
        start.copy(),
        np.zeros((n, 3)),
        np.zeros((n, 3)),
        np.full(n, -np.inf),
        *(np.zeros(n, dtype=bool) for _ in range(3)),
    )
    todo, u = _steps(
        out, part, tip, rotation, position, np.arange(n), start, cutoff, stop_inside, steps,
        estimate, tip_side=True,
    )  # fmt: skip
    if len(todo):
        todo, _ = _steps(
            out, part, tip, rotation, position, todo, u, cutoff, stop_inside, steps, estimate,
            tip_side=False,
        )  # fmt: skip
    if len(todo) and isinstance(tip, Segment) and steps > 0:
        _along_segment(out, part, tip, rotation, position, todo, cutoff, stop_inside, estimate)
    return out


def _along_segment(
    out: Descent,
    part: ConvexPart,
    tip: Segment,
    rotation: FloatArray,
    position: FloatArray,
    todo: IntArray,
    cutoff: FloatArray,
    stop_inside: bool,
    estimate: bool,
) -> None:
    """A capsule's rows that neither side certified (its straight side along a straight line of
    the part, where neither support point is unique): the point of the core segment nearest the
    part, where the slope of the part's signed distance along the segment (convex in t, so its
    slope grows) changes sign, then the usual two bounds at that point and its normal."""
    ends = tip.position + np.asarray(tip.ends) @ tip.rotation.T  # (2, 3) in the link frame
    rot, pos = rotation[todo], position[todo]
    a = pos + rot @ ends[0]
    d = pos + rot @ ends[1] - a

    def slope(t: FloatArray, rows: IntArray) -> FloatArray:
        normal = part.signed_distance(a[rows] + t[:, None] * d[rows])[1]
        return np.asarray(np.einsum("ni,ni->n", normal, d[rows]))

    k = len(todo)
    t = np.zeros(k)
    s0, s1 = slope(np.zeros(k), np.arange(k)), slope(np.ones(k), np.arange(k))
    t[s1 <= 0.0] = 1.0
    inner = np.flatnonzero((s0 < 0.0) & (s1 > 0.0))
    if len(inner):
        t[inner] = refine_roots(
            lambda x, rows: slope(x, inner[rows]),
            np.zeros(len(inner)), np.ones(len(inner)), s0[inner], s1[inner],
        )  # fmt: skip
        # The bracket stops at a slope of 1e−12, which the support gap (first order in the
        # slope, where the value is second order) would show: two Newton steps polish it.
        for _ in range(2):
            here = slope(t[inner], inner)
            turn = (slope(t[inner] + NEWTON_STEP, inner) - here) / NEWTON_STEP
            step = np.where(turn > 0.0, here / np.where(turn > 0.0, turn, 1.0), 0.0)
            t[inner] = np.clip(t[inner] - step, 0.0, 1.0)
    x = a + t[:, None] * d
    sd, n_new = part.signed_distance(x)
    upper = sd - tip.extension
    lower = support_gap(part, tip, rot, pos, n_new)
    out.lower[todo] = np.maximum(out.lower[todo], lower)
    better = upper < out.rho[todo]
    out.rho[todo[better]] = upper[better]
    rho, lower = out.rho[todo], out.lower[todo]
    gap = rho - lower
    slack = DESCENT_GAP * (1.0 + np.abs(rho))
    exact = better & (gap <= slack + (DESCENT_RELATIVE * np.abs(rho) if estimate else 0.0))
    rows = todo[exact]
    out.normal[rows] = n_new[exact]
    out.part_point[rows] = (x - sd[:, None] * n_new)[exact]
    out.tip_point[rows] = (x - tip.extension * n_new)[exact]
    out.certified[rows] = True
    out.far[todo[(lower >= cutoff[todo]) & ~exact]] = True
    out.inside[todo[(rho < 0.0) & stop_inside & ~exact]] = True


def _steps(
    out: Descent,
    part: ConvexPart,
    tip: ConvexPart,
    rotation: FloatArray,
    position: FloatArray,
    todo: IntArray,
    u: FloatArray,
    cutoff: FloatArray,
    stop_inside: bool,
    steps: int,
    estimate: bool,
    tip_side: bool,
) -> tuple[IntArray, FloatArray]:
    """Up to ``steps`` Newton steps on the rows ``todo`` from normals u (k, 3), updating ``out``
    in place; ``tip_side``: points of the tip against the part's signed distance, else the
    reverse. Returns the rows still open and their last normals."""
    gap_before = np.full(len(todo), np.inf)
    given_up: list[IntArray] = []
    given_up_u: list[FloatArray] = []
    for step in range(steps):
        if len(todo) == 0:
            break
        rot, pos = rotation[todo], position[todo]
        n_new, upper, part_point, tip_point = _map(part, tip, rot, pos, u, tip_side)
        out.lower[todo] = np.maximum(out.lower[todo], support_gap(part, tip, rot, pos, n_new))
        out.rho[todo] = np.minimum(out.rho[todo], upper)
        rho, lower = out.rho[todo], out.lower[todo]
        slack = DESCENT_GAP * (1.0 + np.abs(rho))
        # certified: this step's point within the slack of the best lower bound (then its
        # normal, the one this point gives, proves the value too; at contact the offset between
        # the nearest points has no direction of its own)
        if estimate:
            exact = upper - lower <= slack + DESCENT_RELATIVE * np.abs(rho)
        else:
            settled = np.linalg.norm(n_new - u, axis=1) <= NORMAL_SETTLED
            exact = (upper - lower <= slack) & settled
        beyond = (lower >= cutoff[todo]) & ~exact
        proven_in = (rho < 0.0) & stop_inside & ~exact
        rows = todo[exact]
        out.rho[rows], out.normal[rows] = upper[exact], n_new[exact]
        out.part_point[rows], out.tip_point[rows] = part_point[exact], tip_point[exact]
        out.certified[rows] = True
        out.far[todo[beyond]] = True
        out.inside[todo[proven_in]] = True
        # Newton converges fast where it converges at all: a row whose gap did not shrink
        # fourfold in a step is not going to (an edge on this side) and goes to the other side
        gap = rho - lower
        stalled = tip_side & (step > 1) & (gap > STALL * gap_before) & ~(exact | beyond | proven_in)
        given_up.append(todo[stalled])
        given_up_u.append(u[stalled])
        keep = ~(exact | beyond | proven_in | stalled)
        todo, u, n_new, gap_before = todo[keep], u[keep], n_new[keep], gap[keep]
        if len(todo):
            u = _newton(part, tip, rotation[todo], position[todo], u, n_new, tip_side)
    return np.concatenate([todo, *given_up]), np.concatenate([u, *given_up_u])


def _newton(
    part: ConvexPart,
    tip: ConvexPart,
    rotation: FloatArray,
    position: FloatArray,
    u: FloatArray,
    image: FloatArray,
    tip_side: bool,
) -> FloatArray:
    """A Newton step on the fixed point T(u) = u in the tangent plane at u, with T's Jacobian
    from finite differences (T(u) given as ``image``); T(u) itself where the step is singular.
    u, image : (k, 3) -> (k, 3)"""
    k = len(u)
    e1, e2 = tangent_basis(u)
    tilted = np.concatenate([_unit(u + NEWTON_STEP * e1), _unit(u + NEWTON_STEP * e2)])
    moved = _map(
        part, tip, np.tile(rotation, (2, 1, 1)), np.tile(position, (2, 1)), tilted, tip_side
    )[0]
    r = np.stack([_dot(image, e1), _dot(image, e2)], axis=1)  # T(u) - u, tangent coordinates
    a = np.empty((k, 2, 2))
    for j, m in enumerate((moved[:k], moved[k:])):
        a[:, 0, j] = (_dot(m, e1) - r[:, 0]) / NEWTON_STEP
        a[:, 1, j] = (_dot(m, e2) - r[:, 1]) / NEWTON_STEP
    a[:, 0, 0] -= 1.0
    a[:, 1, 1] -= 1.0
    det = a[:, 0, 0] * a[:, 1, 1] - a[:, 0, 1] * a[:, 1, 0]
    ok = np.abs(det) > 1e-12
    safe = np.where(ok, det, 1.0)
    d1 = -(a[:, 1, 1] * r[:, 0] - a[:, 0, 1] * r[:, 1]) / safe
    d2 = -(-a[:, 1, 0] * r[:, 0] + a[:, 0, 0] * r[:, 1]) / safe
    newton = _unit(u + d1[:, None] * e1 + d2[:, None] * e2)
    return np.asarray(np.where(ok[:, None], newton, image))


def _map(
    part: ConvexPart,
    tip: ConvexPart,
    rotation: FloatArray,
    position: FloatArray,
    u: FloatArray,
    tip_side: bool,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """One step from normals u (n, 3): the next normal, the upper bound on ρ and the two
    surface points it came from."""
    if tip_side:
        x = placed_tip_support(tip, rotation, position, -u)
        sd, n_new = part.signed_distance(x)
        return n_new, sd - tip.extension, x - sd[:, None] * n_new, x - tip.extension * n_new
    y = part.core_support_point(u)
    sd, n_tip = tip.signed_distance(np.einsum("nji,nj->ni", rotation, y - position))
    n_new = -np.einsum("nij,nj->ni", rotation, n_tip)
    return n_new, sd - part.extension, y + part.extension * n_new, y + sd[:, None] * n_new


def _dot(u: FloatArray, v: FloatArray) -> FloatArray:
    return np.asarray(np.einsum("ni,ni->n", u, v))


def _unit(u: FloatArray) -> FloatArray:
    return np.asarray(u / np.linalg.norm(u, axis=1, keepdims=True))
