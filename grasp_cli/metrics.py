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
- ``volume``: the 6-volume of the L1 hull (0 when it is flat).
- ``min_singular``: the smallest singular value of the 6 × k grasp matrix whose columns are each
  contact's unit force directions (n, o, t for friction; n alone without; and the unit torsion
  (0, n) of a soft contact), as wrenches with the same torque scale.

Qhull (through scipy) builds the hulls; the tests check every value by a second method.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from grasp_cli.arrays import FloatArray
from grasp_cli.contact import EXACT, Friction
from grasp_cli.errors import InputError
from grasp_cli.geometry.support_distance import fibonacci_directions
from grasp_cli.geometry.transforms import tangent_frames
from grasp_cli.geometry.union import UnionObject

METRICS = ("epsilon_l1", "volume", "min_singular")
#: pyramid edges of a contact with an exact cone, for the metrics' wrench spaces
EXACT_EDGES = 16
#: Qhull options: exact merging for 6-d hulls (Qx), and Qs: search every point for the first
#: simplex (wrench sets are often nearly flat along some axes, where Qhull's quick choice fails)
QHULL = "Qc Qx Qs"
#: hull points closer than this (relative to the set's size) are merged before Qhull
MERGE = 1e-12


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
    hull = _hull(points)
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
    scale = max(float(np.abs(points).max()), 1e-300)
    unique = np.unique(np.round(points / (scale * MERGE)) * (scale * MERGE), axis=0)
    if len(unique) <= points.shape[1] or np.linalg.matrix_rank(unique - unique[0]) < 6:
        return None
    try:
        return ConvexHull(unique, qhull_options=QHULL)
    except QhullError:
        return None


def grasp_metrics(wrenches: ContactWrenches, names: tuple[str, ...]) -> dict[str, float]:
    """The metrics ``names`` (from METRICS) of one grasp."""
    out: dict[str, float] = {}
    stacked = np.vstack(wrenches.per_contact)
    if "epsilon_l1" in names:
        out["epsilon_l1"] = hull_epsilon(stacked)[0]
    if "volume" in names:
        out["volume"] = hull_volume(stacked)
    if "min_singular" in names:
        values = np.linalg.svd(wrenches.grasp_matrix, compute_uv=False)
        out["min_singular"] = float(values[-1]) if len(values) == 6 else 0.0
    return {name: out[name] for name in METRICS if name in out}


def metrics_of(
    contacts: list[tuple[FloatArray, FloatArray, FloatArray, Friction]],
    names: tuple[str, ...],
    length: float,
) -> list[dict[str, float]]:
    """The metrics ``names`` of each grasp given as (points, normals, hints, friction)."""
    unknown = [n for n in names if n not in METRICS]
    if unknown:
        raise InputError(f"unknown metric {unknown[0]!r}: choose from {', '.join(METRICS)}")
    if not length > 0:
        raise InputError(f"the torque length must be positive (found {length:g})")
    return [grasp_metrics(contact_wrenches(*c, length), names) for c in contacts]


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
