"""A grasp's own grip: contact forces that press every contact with no load on the object.

The squeeze of the pulls and lift protocols (:mod:`grasp_cli.sim.pulls`), and the squeeze posture
of a plan in a scene (:mod:`grasp_cli.planning.postures`), press the fingers on with these forces.
Among the forces inside each contact's friction pyramid whose wrenches sum to zero, with
every normal force at most ``grip`` times its limit, the one whose least normal force (relative to
its limit) is largest, and among those the one that presses hardest in all (the sum of the normal
forces): two LPs (HiGHS through scipy) over the edge weights λ of the pyramids,

    max t  subject to  Σ λ_ih w_ih = 0,   t ≤ Σ_h λ_ih ≤ grip  for each contact i,   λ ≥ 0,

then max Σ λ under the same constraints with t held at the first LP's t*.

A patch contact is the quality's (:func:`grasp_cli.quality.patches.patch_edge_wrenches`): its
vertices' pyramids (or a pad that gives its even pressure's shear, bounded by its normal force),
one load row for the pad's total normal force. A pad pressed on beside its partner's line of
action grips through its patch where its centre point could not: two pads whose centres' line
leaves a friction cone still squeeze between vertices whose line does not. Each contact's force
is the sum over its patch (applied at the contact point by the squeeze).

Where t = 0 no internal force presses every contact (the grasp is not force closure); the forces
found still press some of them.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.optimize import linprog

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import SolverError
from grasp_cli.quality.contacts import ContactSet, EdgeWrenches, edge_wrenches
from grasp_cli.quality.friction import EXACT, Friction
from grasp_cli.quality.patches import patch_edge_wrenches

#: pyramid edges standing for an exact cone in the grip's LP
CONE_EDGES = 16


def grip_forces(grasp: ContactSet, mu: float | None, grip: float) -> tuple[FloatArray, float]:
    """The grip's contact forces on the object (c, 3), in the scenario's force unit, with the
    friction coefficient ``mu`` (None: the contacts' own), every normal force at most ``grip``
    times its limit, point contacts or the grasp's patches; and the least normal force relative
    to its limit."""
    if not grasp.patches or all(p is None for p in grasp.patches):  # points, no torsion
        return internal_forces(grasp.points, grasp.normals, grasp.tangents,
                               _friction(grasp, mu, points=True), grip)  # fmt: skip
    edges = patch_edge_wrenches(grasp.points, grasp.normals, grasp.tangents,
                                _friction(grasp, mu, points=False), grasp.patches)  # fmt: skip
    return _grip(edges, grip)


def _friction(grasp: ContactSet, coefficient: float | None, points: bool) -> Friction:
    """The grasp's friction with ``coefficient`` for every contact (None: their own) and the
    exact cone's stand-in pyramid; with ``points``, without torsion or pads that give."""
    f = grasp.friction
    mu = f.mu if coefficient is None else np.full(len(f.mu), coefficient)
    edges = tuple(CONE_EDGES if e == EXACT else e for e in f.edges)
    if points:
        return Friction(mu, f.force_limit, edges, f.bodies)
    return replace(f, mu=mu, edges=edges)


def internal_forces(
    points: FloatArray, normals: FloatArray, hints: FloatArray, friction: Friction, grip: float
) -> tuple[FloatArray, float]:
    """The module's LP on point contacts: forces (c, 3) on the object and the least normal force
    relative to its limit. points, normals (inward), hints (c, 3)"""
    if len(points) == 0:
        return np.zeros((0, 3)), 0.0
    return _grip(edge_wrenches(points, normals, hints, friction), grip)


def _grip(edges: EdgeWrenches, grip: float) -> tuple[FloatArray, float]:
    """The module's two LPs over ``edges``' columns: each contact's force (c, 3), the sum of its
    columns', and the least normal force relative to its limit."""
    c, n = edges.contacts, edges.matrix.shape[1]
    cost = np.r_[np.zeros(n), -1.0]
    a_eq = np.hstack([edges.matrix, np.zeros((6, 1))])
    share = np.zeros((c, n))
    share[edges.owner, np.arange(n)] = 1.0 if edges.load is None else edges.load
    rows = [np.hstack([-share, np.ones((c, 1))]), np.hstack([share, np.zeros((c, 1))])]
    bounds_ub = [np.zeros(c), np.full(c, grip)]
    if edges.coupling is not None:  # a pad's shear within what its normal force allows
        rows.append(np.hstack([edges.coupling, np.zeros((len(edges.coupling), 1))]))
        bounds_ub.append(np.zeros(len(edges.coupling)))
    a_ub, b_ub = np.vstack(rows), np.concatenate(bounds_ub)
    found = linprog(cost, A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=np.zeros(6), method="highs")
    if found.status != 0:
        raise SolverError(f"HiGHS could not find the grasp's grip forces: {found.message}")
    least = float(found.x[n])
    # then, keeping that least load, every contact as hard as it can (the sum of the loads)
    bounds = [(0, None)] * n + [(least, None)]
    pressing = -(share.sum(axis=0))
    firmer = linprog(np.r_[pressing, 0.0], A_ub=a_ub, b_ub=b_ub, A_eq=a_eq,
                     b_eq=np.zeros(6), bounds=bounds, method="highs")  # fmt: skip
    if firmer.status == 0:
        found = firmer
    weights = np.maximum(found.x[:n], 0.0)
    forces = np.zeros((c, 3))
    np.add.at(forces, edges.owner, edges.matrix[:3].T * weights[:, None])
    return forces, least
