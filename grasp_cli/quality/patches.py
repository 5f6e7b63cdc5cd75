"""Contact patches: a flat pad pressed on a flat face touches along a polygon, not at a point.

A patch contact is the polygon's vertices, each a point contact with the patch's normal, its
friction (μ, the pyramid of ``edges`` edges turned by the contact's tangent) and its own lever
arm; the pad's **total** normal force is what its force limit bounds. In the LP that is one load
row for all the vertices' edges: ``Σ_v Σ_h λ_vh − σ ≤ 0`` (each edge scaled so that a unit
weight is a normal force at the limit), so σ is the pad's total normal force over its limit. A
patch of one vertex is the point contact exactly. The patch resists the tipping moments and the
twist that a point cannot, through the vertices' lever arms, so a patch contact has no torsion
term of its own.

A pad that **gives** (its contact's compliance > 0) presses with its springs, not where the LP
would like: its pressure is even over the patch, so it cannot put its whole normal force on the
vertices farthest from the centre to twist by μ f r_max. Its normal force still goes to the
vertices (the springs of a tilted pad press harder on one side: the tipping moments stay), one
column each; its shear comes from the limit surface of an even pressure over the patch: the
friction force and twist about the patch's centroid that the pressure opposes a sliding motion
with, for its pyramid's directions at the twist elevations :data:`SHEAR_LEVELS` and the two pure
turns (:func:`_pressed_columns`, integrated by :func:`pressure_points`): columns outside the load
row, bounded by one coupling row each pad, ``Σ shear λ − Σ normal λ ≤ 0`` (the shear takes no
more than its normal force allows). A pure twist then needs σ = τ / (μ f_U r̄), r̄ the patch's
mean distance from its centroid; the rigid patch's vertices allowed τ / (μ f_U r_max).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import InputError
from grasp_cli.geometry.transforms import tangent_frames
from grasp_cli.quality.contacts import EdgeWrenches, diagnose, edge_wrenches
from grasp_cli.quality.friction import EXACT, Friction

#: per contact: None (a point contact) or its patch's vertices (k, 3)
Patches = Sequence[FloatArray | None]


#: the twist elevations (rad) at which a pad that gives takes its pyramid's shear directions
SHEAR_LEVELS = (0.0, np.pi / 4, -np.pi / 4)
#: an even pressure over a patch: each fan triangle cut into this many squared (pressure_points)
PRESSURE_CELLS = 8


def patch_edge_wrenches(
    points: FloatArray,
    normals: FloatArray,
    hints: FloatArray,
    friction: Friction,
    patches: Patches,
) -> EdgeWrenches:
    """The edge wrenches of a grasp whose contacts may be patches: every rigid patch vertex gets
    the contact's pyramid (and normal, tangent hint), a pad that gives its vertices' normal
    columns and its shear (:func:`_pressed_columns`); every column is owned by its contact.

    points, normals, hints : (c, 3); patches : c entries of None or (k, 3)

    Raises:
        InputError: for a patch on a contact with the exact cone (``edges: exact``).
    """
    rows, where = [], []
    for i, patch in enumerate(patches):
        if patch is not None and friction.edges[i] == EXACT:
            raise InputError(
                f"contact {i + 1} ({friction.bodies[i] if friction.bodies else 'unnamed'}) is a "
                "patch with edges: exact; a patch takes a pyramid: give edges a number"
            )
        vertices = points[i : i + 1] if patch is None else np.asarray(patch, dtype=np.float64)
        rows += [i] * len(vertices)
        where.append(vertices)
    owner_of_vertex = np.array(rows, dtype=np.intp)
    vertex_friction = friction.rows(owner_of_vertex)
    if friction.torsion is not None:  # a patch twists through its lever arms, not a torsion
        torsion = vertex_friction.torsions.copy()
        torsion[[k for k, i in enumerate(rows) if patches[i] is not None]] = 0.0
        vertex_friction = replace(vertex_friction, torsion=torsion)
    everywhere = np.concatenate(where)
    pressed = np.array([p is not None and len(p) >= 2 for p in patches], dtype=bool) & (
        friction.compliances > 0.0
    )
    rigid = np.flatnonzero(~pressed[owner_of_vertex])
    matrix, owner, vertex, load = [np.zeros((6, 0))], [rigid[:0]], [rigid[:0]], [np.zeros(0)]
    if len(rigid):
        expanded = edge_wrenches(
            everywhere[rigid],
            normals[owner_of_vertex[rigid]],
            hints[owner_of_vertex[rigid]],
            vertex_friction.rows(rigid),
        )
        matrix, vertex = [expanded.matrix], [rigid[expanded.owner]]
        owner, load = [owner_of_vertex[vertex[0]]], [np.ones(expanded.matrix.shape[1])]
    pads: list[tuple[int, int, int]] = []  # each pad's columns: normal from, shear from, end
    width = matrix[0].shape[1]
    for i in np.flatnonzero(pressed).tolist():
        first = int(np.searchsorted(owner_of_vertex, i))
        block = _pressed_columns(
            where[i], normals[i], hints[i], float(friction.mu[i]),
            float(friction.force_limit[i]), int(friction.edges[i]),
        )  # fmt: skip
        k = len(where[i])
        matrix.append(block)
        owner.append(np.full(block.shape[1], i, dtype=np.intp))
        vertex.append(np.r_[first + np.arange(k), np.full(block.shape[1] - k, -1)])
        load.append(np.r_[np.ones(k), np.zeros(block.shape[1] - k)])
        pads.append((width, width + k, width + block.shape[1]))
        width += block.shape[1]
    coupling = np.zeros((len(pads), width))
    for row, (lo, shear, hi) in enumerate(pads):
        coupling[row, lo:shear] = -1.0
        coupling[row, shear:hi] = 1.0
    return EdgeWrenches(
        np.hstack(matrix),
        np.concatenate(owner).astype(np.intp),
        len(points),
        diagnose(everywhere, vertex_friction),
        vertex=np.concatenate(vertex).astype(np.intp),
        load=np.concatenate(load) if pads else None,
        coupling=coupling if pads else None,
    )


def _shear_count(edges: int) -> int:
    """The shear columns of a pad that gives with a pyramid of ``edges`` edges."""
    return edges * len(SHEAR_LEVELS) + 2


def _pressed_columns(
    patch: FloatArray, normal: FloatArray, hint: FloatArray, mu: float, limit: float, edges: int
) -> FloatArray:
    """A pad that gives: one normal column per patch vertex, then its shear columns (each the
    friction of an even pressure sliding one way: its pyramid's directions at each of
    :data:`SHEAR_LEVELS`, then the two turns about the centroid), each scaled to the pad's
    limit. An even pressure is the patch's :func:`pressure_points`; the shear of each sliding
    motion is a point on the limit surface of that pressure, so the columns' hull lies within
    the patch's.

    patch (k, 3); normal (3,) inward; hint (3,) the pyramid's first tangent -> the columns
    (6, k + :func:`_shear_count`)"""
    o, t = (v[0] for v in tangent_frames(normal[None, :], hint[None, :]))
    points, weights = pressure_points(patch)
    centre = weights @ points
    flat = np.stack([(points - centre) @ o, (points - centre) @ t], axis=1)  # (q, 2)
    arm = float(weights @ np.linalg.norm(flat, axis=1))
    angle = 2.0 * np.pi * np.arange(1, edges + 1) / edges
    slide = np.stack([np.cos(angle), np.sin(angle)], axis=1)  # (l, 2)
    motions = [
        np.c_[np.cos(level) * slide, np.full(edges, np.sin(level))] for level in SHEAR_LEVELS
    ]
    motions.append(np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]))
    motion = np.vstack(motions)  # (s, 3): a velocity in (o, t) and a turn about the normal
    turn = np.stack([-flat[:, 1], flat[:, 0]], axis=1)  # n × x in (o, t)
    velocity = motion[:, None, :2] + (motion[:, 2] / max(arm, 1e-300))[:, None, None] * turn
    speed = np.linalg.norm(velocity, axis=2, keepdims=True)
    direction = np.divide(velocity, speed, out=np.zeros_like(velocity), where=speed > 0.0)
    shear = limit * mu * np.einsum("q,sqk->sk", weights, direction)  # (s, 2)
    twist = (
        limit * mu * ((flat[:, 0] * direction[..., 1] - flat[:, 1] * direction[..., 0]) @ weights)
    )
    force = shear[:, :1] * o + shear[:, 1:] * t
    moment = np.cross(centre, force) + twist[:, None] * normal
    push = limit * normal
    normal_columns = np.vstack([np.tile(push, (len(patch), 1)).T, np.cross(patch, push).T])
    return np.hstack([normal_columns, np.vstack([force.T, moment.T])])


def pressure_points(
    patch: FloatArray, cells: int = PRESSURE_CELLS
) -> tuple[FloatArray, FloatArray]:
    """An even pressure over a patch as points and weights (summing to 1): the polygon fanned
    from its centroid, each triangle cut into ``cells``² equal ones, each at its centroid (a
    segment: ``cells`` equal pieces at their middles). The rule is exact for a linear function,
    so the points' mean is the patch's centroid; for a convex one (|v + ω n × x|, whose mean is
    the even pressure's friction against a sliding motion) it never gives more than the patch
    (Jensen's inequality on each piece), so the limit surface it makes lies within the patch's.

    patch (k, 3), a convex polygon in order or a segment's two ends -> (q, 3), (q,)"""
    vertices = np.asarray(patch, dtype=np.float64)
    m = cells
    if len(vertices) == 2:
        along = (np.arange(m) + 0.5) / m
        return vertices[0] + along[:, None] * (vertices[1] - vertices[0]), np.full(m, 1.0 / m)
    nxt = np.roll(vertices, -1, axis=0)
    twice = np.linalg.norm(np.cross(vertices - vertices[0], nxt - vertices[0]), axis=1)
    centroid = (twice[:, None] * (vertices[0] + vertices + nxt)).sum(axis=0) / (3 * twice.sum())
    i, j = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
    up = i + j <= m - 1
    down = i + j <= m - 2
    bary = (
        np.r_[np.c_[i[up] + 1 / 3, j[up] + 1 / 3], np.c_[i[down] + 2 / 3, j[down] + 2 / 3]] / m
    )  # (m², 2): along the fan triangle's two sides from its apex
    b, c = vertices - centroid, nxt - centroid  # (k, 3)
    points = centroid + bary[None, :, :1] * b[:, None, :] + bary[None, :, 1:] * c[:, None, :]
    area = 0.5 * np.linalg.norm(np.cross(b, c), axis=1)  # (k,)
    weights = np.repeat(area / (area.sum() * m * m), m * m)
    return points.reshape(-1, 3), weights


def vertex_forces(edges: EdgeWrenches, weights: FloatArray) -> FloatArray:
    """Each patch vertex's force on the object (in O) from the LP's edge weights; a pad that
    gives shares its shear among its vertices as their normal forces do (evenly where it
    presses with none).

    weights (n,) -> (V, 3) for the V vertices of :func:`patch_edge_wrenches`"""
    vertex = edges.vertex if edges.vertex is not None else edges.owner
    force = edges.matrix[:3].T * weights[:, None]
    out = np.zeros((int(vertex.max(initial=-1)) + 1, 3))
    at = vertex >= 0
    np.add.at(out, vertex[at], force[at])
    for contact in np.unique(edges.owner[~at]):
        mine = np.unique(vertex[at & (edges.owner == contact)])
        share = np.linalg.norm(out[mine], axis=1)
        share = share / share.sum() if share.sum() > 0.0 else np.full(len(mine), 1.0 / len(mine))
        shear = force[~at & (edges.owner == contact)].sum(axis=0)
        out[mine] += share[:, None] * shear
    return out
