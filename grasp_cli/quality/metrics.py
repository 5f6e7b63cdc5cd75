"""The classic grasp metrics, beside the task quality: the Ferrari–Canny ε (L1), the volume of the
grasp wrench space, and the smallest singular value of the grasp matrix.

Wrenches are ``(f, (r × f) / L)``: moments divided by a characteristic length L (the torque scale),
so that forces and moments are comparable; by default L is the largest distance from the object
frame's origin to the object. Each contact contributes the wrenches of its friction pyramid with a
unit normal force (``n + μ (cos φ o + sin φ t)`` at the pyramid's edges; a frictionless contact
only ``n``; a soft contact also ``(n, ±γ n / L)``, its torsion), the edges of the scenario (16 for a
contact with ``edges: exact``).

- ``epsilon_l1``: the radius of the largest ball about the origin inside the convex hull of all
  those wrenches (contact normal forces summing to at most 1); 0 when the origin is not inside.
- ``epsilon_linf``: the same for the L∞ wrench space, the Minkowski sum of the contacts' hulls
  with the origin (each normal force at most 1). Its vertices are sums of one point per contact,
  (l + 1)^c of them with half a million facets for four 10-edge contacts, so it is not built:
  :func:`linf_epsilon` grows an inner hull from support points until its nearest facet supports
  the whole sum.
- ``volume``: the 6-volume of the L1 hull (0 when it is flat).
- ``min_singular``: the smallest singular value of the 6 × k grasp matrix whose columns are each
  contact's unit force directions (n, o, t for friction; n alone without; and the unit torsion
  (0, n) of a soft contact), as wrenches with the same torque scale.

Qhull (through scipy) builds the hulls; the tests check every value by a second method.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import InputError
from grasp_cli.geometry.support_distance import fibonacci_directions
from grasp_cli.geometry.transforms import tangent_frames
from grasp_cli.geometry.union import UnionObject
from grasp_cli.quality.contacts import Contacts
from grasp_cli.quality.friction import EXACT, EXACT_EDGES, Friction

METRICS = ("epsilon_l1", "epsilon_linf", "volume", "min_singular")
#: pyramid edges of a contact with an exact cone, for the metrics' wrench spaces
#: Qhull options: exact merging for 6-d hulls (Qx), and Qs: search every point for the first
#: simplex (wrench sets are often nearly flat along some axes, where Qhull's quick choice fails)
QHULL = "Qc Qx Qs"


@dataclass(frozen=True)
class ContactWrenches:
    """A grasp's wrenches for the metrics: per contact its unit-normal-force pyramid wrenches,
    and the grasp matrix."""

    per_contact: list[FloatArray]  # each (m_i, 6)
    grasp_matrix: FloatArray  # (6, k)


def contact_wrenches(
    points: FloatArray,
    normals: FloatArray,
    hints: FloatArray,
    friction: Friction,
    length: float,
) -> ContactWrenches:
    """The wrenches of unit normal forces at each contact. points, normals, hints : (c, 3)"""
    o, t = tangent_frames(normals, hints)
    per_contact, columns = [], []
    for i in range(len(points)):
        mu, gamma = float(friction.mu[i]), float(friction.torsions[i])
        count = EXACT_EDGES if friction.edges[i] == EXACT else friction.edges[i]
        if mu > 0:
            angle = 2 * np.pi * np.arange(1, count + 1) / count
            forces = normals[i] + mu * (
                np.cos(angle)[:, None] * o[i] + np.sin(angle)[:, None] * t[i]
            )
            directions = [normals[i], o[i], t[i]]
        else:
            forces, directions = normals[i][None], [normals[i]]
        wrenches = np.hstack([forces, np.cross(points[i], forces) / length])
        moment = np.cross(points[i], normals[i]) / length
        if gamma > 0:
            twist = gamma * normals[i] / length
            wrenches = np.vstack(
                [wrenches, np.r_[normals[i], moment + twist], np.r_[normals[i], moment - twist]]
            )
        per_contact.append(wrenches)
        columns += [np.r_[d, np.cross(points[i], d) / length] for d in directions]
        if gamma > 0:
            columns.append(np.r_[np.zeros(3), normals[i]])
    return ContactWrenches(per_contact, np.array(columns).T)


def hull_epsilon(points: FloatArray) -> tuple[float, FloatArray | None]:
    """The distance from the origin to the boundary of the hull of ``points`` (n, 6) and the
    outward normal of the nearest facet; (0, None) when the origin is not inside or the hull is
    flat."""
    return _epsilon(_hull(points))


def _epsilon(hull: ConvexHull | None) -> tuple[float, FloatArray | None]:
    if hull is None:
        return 0.0, None
    offsets = -hull.equations[:, -1]  # normal · x ≤ offset inside, normals unit
    nearest = int(np.argmin(offsets))
    if offsets[nearest] <= 0:
        return 0.0, None
    return float(offsets[nearest]), np.asarray(hull.equations[nearest, :-1], dtype=np.float64)


def hull_volume(points: FloatArray) -> float:
    """The 6-volume of the hull of ``points`` (n, 6); 0 when it is flat."""
    hull = _hull(points)
    return 0.0 if hull is None else float(hull.volume)


def _hull(points: FloatArray) -> ConvexHull | None:
    """Qhull's hull of the distinct points, or None when they are flat."""
    unique = np.unique(points, axis=0)
    if len(unique) <= points.shape[1] or np.linalg.matrix_rank(unique - unique[0]) < 6:
        return None
    try:
        return ConvexHull(unique, qhull_options=QHULL)
    except QhullError:
        return None


#: facets whose support points join the inner hull at each round of :func:`linf_epsilon`
NEAREST = 64


def linf_epsilon(sets: list[FloatArray], seed: int = 0) -> float:
    """ε of the Minkowski sum K of the hulls of ``sets`` (each (m_i, 6), the origin among them).

    An inner hull conv(S) ⊆ K (S: support points of K, which are vertices of K) has its nearest
    facet at distance d ≤ ε along some normal u. K's support value H(u) = Σ_i max_j u·s_ij says
    whether that facet also supports K: then K lies in u·x ≤ d and ε = d exactly; else K's
    support point along u (outside the facet) joins S, with those of the next nearest facets,
    and the hull is built again. Finitely many vertices, so it ends."""
    rng = np.random.default_rng(seed)
    directions = np.vstack([np.eye(6), -np.eye(6), rng.normal(size=(100, 6))])
    points = [_support_sum(sets, u)[1] for u in directions]
    points += [np.zeros(6), *np.vstack(sets)]
    found = np.unique(np.array(points), axis=0)
    scale = float(np.abs(found).max()) or 1.0
    while True:
        hull = _hull(found)
        if hull is None:
            return 0.0  # K is flat (every support point lies in a hyperplane through them)
        offsets = -hull.equations[:, -1]
        order = np.argsort(offsets)[:NEAREST]
        fresh = []
        for k, facet in enumerate(order):
            normal = hull.equations[facet, :-1]
            value, point = _support_sum(sets, normal)
            if k == 0 and value <= offsets[facet] + 1e-12 * scale:
                return max(float(offsets[facet]), 0.0)  # the nearest facet supports K
            if k == 0 and value <= 0:
                return 0.0  # K lies on one side of a plane through the origin
            if value > offsets[facet] + 1e-12 * scale:
                fresh.append(point)
        found = np.unique(np.vstack([found, *fresh]), axis=0)


def _support_sum(sets: list[FloatArray], u: FloatArray) -> tuple[float, FloatArray]:
    """K's support value along u and a support point: the best point of each set, summed."""
    value, point = 0.0, np.zeros(6)
    for s in sets:
        j = int(np.argmax(s @ u))
        value += float(s[j] @ u)
        point = point + s[j]
    return value, point


def grasp_metrics(wrenches: ContactWrenches, names: tuple[str, ...]) -> dict[str, float]:
    """The metrics ``names`` (from METRICS) of one grasp."""
    out: dict[str, float] = {}
    l1 = _hull(np.vstack(wrenches.per_contact)) if {"epsilon_l1", "volume"} & set(names) else None
    if "epsilon_l1" in names:
        out["epsilon_l1"] = _epsilon(l1)[0]
    if "epsilon_linf" in names:
        out["epsilon_linf"] = linf_epsilon(
            [np.vstack([np.zeros((1, 6)), w]) for w in wrenches.per_contact]
        )
    if "volume" in names:
        out["volume"] = 0.0 if l1 is None else float(l1.volume)
    if "min_singular" in names:
        values = np.linalg.svd(wrenches.grasp_matrix, compute_uv=False)
        out["min_singular"] = float(values[-1]) if len(values) == 6 else 0.0
    return {name: out[name] for name in METRICS if name in out}


def check_request(names: tuple[str, ...], length: float) -> None:
    """Refuse unknown metric names and a torque length that is not a positive, finite length."""
    unknown = [n for n in names if n not in METRICS]
    if unknown:
        raise InputError(f"unknown metric {unknown[0]!r}: choose from {', '.join(METRICS)}")
    if not (math.isfinite(length) and length > 0):
        raise InputError(f"the torque length must be a positive, finite length (found {length:g})")


def metrics_of_one(request: tuple[tuple[str, ...], float], contacts: Contacts) -> dict[str, float]:
    """The metrics of one grasp; ``request`` is (names, torque length)."""
    names, length = request
    return grasp_metrics(contact_wrenches(*contacts, length), names)


def metrics_of(
    contacts: list[Contacts],
    names: tuple[str, ...],
    length: float,
    workers: int = 1,
    advance: Callable[[], None] | None = None,
) -> list[dict[str, float]]:
    """The metrics ``names`` of each grasp, over ``workers`` processes (in order)."""
    from grasp_cli.parallel import ordered_map

    check_request(names, length)
    out = []
    for found in ordered_map(metrics_of_one, (names, length), contacts, workers):
        out.append(found)
        if advance is not None:
            advance()
    return out


def torque_length(obj: UnionObject, directions: int = 2000, rounds: int = 50) -> float:
    """The largest distance from the origin to the object: max over unit d of the support value
    h(d) (|x| = max_d d·x), by support points in many directions, then each best direction moved
    to its support point's direction (a fixed-point iteration that only increases |x|)."""
    d = fibonacci_directions(directions)
    x = obj.support_point(d)
    best = np.argsort(-np.linalg.norm(x, axis=1))[:8]
    d, x = d[best], x[best]
    for _ in range(rounds):
        norms = np.linalg.norm(x, axis=1)
        d = x / np.maximum(norms, 1e-300)[:, None]
        x = obj.support_point(d)
    return float(np.linalg.norm(x, axis=1).max())
