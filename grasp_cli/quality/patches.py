"""Contact patches: a flat pad pressed on a flat face touches along a polygon, not at a point.

A patch contact is the polygon's vertices, each a point contact with the patch's normal, its
friction (μ, the pyramid of ``edges`` edges turned by the contact's tangent) and its own lever
arm; the pad's **total** normal force is what its force limit bounds. In the LP that is one load
row for all the vertices' edges: ``Σ_v Σ_h λ_vh − σ ≤ 0`` (each edge scaled so that a unit
weight is a normal force at the limit), so σ is the pad's total normal force over its limit. A
patch of one vertex is the point contact exactly. The patch resists the tipping moments and the
twist that a point cannot, through the vertices' lever arms, so a patch contact has no torsion
term of its own.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import InputError
from grasp_cli.quality.contacts import EdgeWrenches, edge_wrenches
from grasp_cli.quality.friction import EXACT, Friction

#: per contact: None (a point contact) or its patch's vertices (k, 3)
Patches = Sequence[FloatArray | None]


def patch_edge_wrenches(
    points: FloatArray,
    normals: FloatArray,
    hints: FloatArray,
    friction: Friction,
    patches: Patches,
) -> EdgeWrenches:
    """The edge wrenches of a grasp whose contacts may be patches: every patch vertex gets the
    contact's pyramid (and normal, tangent hint), every column is owned by its contact.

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
        vertex_friction = Friction(
            vertex_friction.mu,
            vertex_friction.force_limit,
            vertex_friction.edges,
            vertex_friction.bodies,
            torsion,
        )
    expanded = edge_wrenches(
        np.concatenate(where), normals[owner_of_vertex], hints[owner_of_vertex], vertex_friction
    )
    return EdgeWrenches(
        expanded.matrix,
        owner_of_vertex[expanded.owner],
        len(points),
        expanded.diagnosis,
        vertex=expanded.owner,
    )


def vertex_forces(edges: EdgeWrenches, weights: FloatArray) -> FloatArray:
    """Each patch vertex's force on the object (in O) from the LP's edge weights.

    weights (n,) -> (V, 3) for the V vertices of :func:`patch_edge_wrenches`"""
    vertex = edges.vertex if edges.vertex is not None else edges.owner
    out = np.zeros((int(vertex.max(initial=-1)) + 1, 3))
    np.add.at(out, vertex, edges.matrix[:3].T * weights[:, None])
    return out
