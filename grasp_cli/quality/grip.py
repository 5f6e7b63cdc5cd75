"""A grasp's own grip: contact forces that press every contact with no load on the object.

The squeeze of the pulls and lift protocols (:mod:`grasp_cli.sim.pulls`), and the squeeze posture
of a plan in a scene (:mod:`grasp_cli.planning.postures`), press the fingers on with these forces.
Among the forces inside each contact's friction pyramid whose wrenches sum to zero, with
every normal force at most ``grip`` times its limit, the one whose least normal force (relative to
its limit) is largest, and among those the one that presses hardest in all (the sum of the normal
forces): two LPs (HiGHS through scipy) over the edge weights λ of the pyramids,

    max t  subject to  Σ λ_ih w_ih = 0,   t ≤ Σ_h λ_ih ≤ grip  for each contact i,   λ ≥ 0,

then max Σ λ under the same constraints with t held at the first LP's t*.

Where t = 0 no internal force presses every contact (the grasp is not force closure); the forces
found still press some of them.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import SolverError
from grasp_cli.quality.contacts import ContactSet, edge_wrenches
from grasp_cli.quality.friction import EXACT, Friction

#: pyramid edges standing for an exact cone in the grip's LP
CONE_EDGES = 16


def grip_forces(grasp: ContactSet, mu: float | None, grip: float) -> tuple[FloatArray, float]:
    """The grip's contact forces on the object (c, 3), in the scenario's force unit, with the
    friction coefficient ``mu`` (None: the contacts' own), point contacts, every normal force at
    most ``grip`` times its limit; and the least normal force relative to its limit."""
    return internal_forces(grasp.points, grasp.normals, grasp.tangents, _friction(grasp, mu), grip)


def _friction(grasp: ContactSet, coefficient: float | None) -> Friction:
    f = grasp.friction
    mu = f.mu if coefficient is None else np.full(len(f.mu), coefficient)
    edges = tuple(CONE_EDGES if e == EXACT else e for e in f.edges)
    return Friction(mu, f.force_limit, edges, f.bodies)


def internal_forces(
    points: FloatArray, normals: FloatArray, hints: FloatArray, friction: Friction, grip: float
) -> tuple[FloatArray, float]:
    """The module's LP: forces (c, 3) on the object and the least normal force relative to its
    limit. points, normals (inward), hints (c, 3)"""
    c = len(points)
    if c == 0:
        return np.zeros((0, 3)), 0.0
    edges = edge_wrenches(points, normals, hints, friction)
    n = edges.matrix.shape[1]
    cost = np.r_[np.zeros(n), -1.0]
    a_eq = np.hstack([edges.matrix, np.zeros((6, 1))])
    share = np.zeros((c, n))
    share[edges.owner, np.arange(n)] = 1.0
    a_ub = np.vstack([np.hstack([-share, np.ones((c, 1))]), np.hstack([share, np.zeros((c, 1))])])
    b_ub = np.r_[np.zeros(c), np.full(c, grip)]
    found = linprog(cost, A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=np.zeros(6), method="highs")
    if found.status != 0:
        raise SolverError(f"HiGHS could not find the grasp's grip forces: {found.message}")
    least = float(found.x[n])
    # then, keeping that least load, every contact as hard as it can (the sum of the loads)
    bounds = [(0, None)] * n + [(least, None)]
    firmer = linprog(np.r_[-np.ones(n), 0.0], A_ub=a_ub, b_ub=b_ub, A_eq=a_eq,
                     b_eq=np.zeros(6), bounds=bounds, method="highs")  # fmt: skip
    if firmer.status == 0:
        found = firmer
    weights = np.maximum(found.x[:n], 0.0)
    forces = np.zeros((c, 3))
    np.add.at(forces, edges.owner, edges.matrix[:3].T * weights[:, None])
    return forces, least
