"""Contacts with Coulomb friction: local frames, inscribed friction pyramids, wrench matrices.

A contact i at point r_i with inward normal n_i and tangents o_i, t_i carries the force
``f_in n_i + f_io o_i + f_it t_i`` with ``sqrt(f_io² + f_it²) ≤ μ_i f_in``. The cone is replaced by
the pyramid of l_i edges ``s_ih = f_iU (n_i + μ_i cos(2πh/l_i) o_i + μ_i sin(2πh/l_i) t_i)``,
h = 1..l_i, scaled so that a unit weight on an edge is a normal force at the contact's limit. The
edge's wrench on the object, about the origin of O, is ``w_ih = (s_ih, r_i × s_ih)``.

A soft contact (a pad) also resists a moment about its normal, ``|τ_i| ≤ γ_i f_in`` with γ_i its
torsion length: two more edges ``(f_iU n_i, r_i × f_iU n_i ± γ_i f_iU n_i)``. They share the
contact's weight budget with the pyramid, so tangential force and torsion draw on one normal force
(an inner approximation of the decoupled limits, as the pyramid is of the cone). A frictionless
contact is a point contact with μ = 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from grasp_cli.arrays import FloatArray, IntArray
from grasp_cli.errors import InputError
from grasp_cli.geometry.transforms import tangent_frames
from grasp_cli.quality.friction import EXACT, Friction, record_friction

if TYPE_CHECKING:
    from grasp_cli.model.grasps_file import GraspRecord
    from grasp_cli.model.scenario import Scenario


@dataclass(frozen=True)
class EdgeWrenches:
    """The edge wrenches of all contacts of a grasp, side by side."""

    matrix: FloatArray  # (6, Σ l_i)
    owner: IntArray  # (Σ l_i [+ 2 per soft contact],): which contact each column belongs to
    contacts: int
    diagnosis: str | None = None  # why these contacts cannot balance every wrench, if known
    #: with patch contacts (quality/patches.py): the patch vertex of each column, counted over
    #: all the grasp's vertices in contact order (−1: a pad's shear, at no one vertex)
    vertex: IntArray | None = None
    #: (n,) each column's weight in its contact's load row (None: 1 for every column)
    load: FloatArray | None = None
    #: (p, n) further rows ``coupling @ λ ≤ 0`` (a pad's shear bounded by its normal force)
    coupling: FloatArray | None = None


def edge_wrenches(
    points: FloatArray, normals: FloatArray, hints: FloatArray, friction: Friction
) -> EdgeWrenches:
    """Edge wrenches of a grasp's friction pyramids.

    points, normals, hints : (c, 3); hints give the direction of each contact's first tangent o_i
    (projected on the tangent plane) so the pyramid's turn about the normal is reproducible.
    """
    return edge_wrenches_of(points[None], normals[None], hints[None], friction)[0]


def edge_wrenches_of(
    points: FloatArray, normals: FloatArray, hints: FloatArray, friction: Friction
) -> list[EdgeWrenches]:
    """:func:`edge_wrenches` of G grasps with the same friction, computed together; every entry
    is computed from its own grasp's numbers alone, so it equals the grasp's on its own.

    points, normals, hints : (G, c, 3) -> G entries
    """
    g, c, _ = points.shape
    o, t = (
        v.reshape(g, c, 3) for v in tangent_frames(normals.reshape(-1, 3), hints.reshape(-1, 3))
    )
    edges = np.asarray(friction.edges)
    starts = np.r_[0, np.cumsum(edges)]
    matrix = np.empty((g, 6, int(starts[-1])))
    for count in np.unique(edges):  # contacts with the same pyramid, together
        group = np.flatnonzero(edges == count)
        angle = 2.0 * np.pi * np.arange(1, count + 1) / count
        mu = friction.mu[group][:, None, None]
        limit = friction.force_limit[group][:, None, None]
        force = limit * (
            normals[:, group, None, :]
            + mu * np.cos(angle)[None, :, None] * o[:, group, None, :]
            + mu * np.sin(angle)[None, :, None] * t[:, group, None, :]
        )  # (G, g, l, 3)
        p = points[:, group, None, :]
        moment = np.stack(
            [
                p[..., 1] * force[..., 2] - p[..., 2] * force[..., 1],
                p[..., 2] * force[..., 0] - p[..., 0] * force[..., 2],
                p[..., 0] * force[..., 1] - p[..., 1] * force[..., 0],
            ],
            axis=-1,
        )
        columns = (starts[group][:, None] + np.arange(count)).ravel()
        matrix[:, :3, columns] = force.reshape(g, -1, 3).transpose(0, 2, 1)
        matrix[:, 3:, columns] = moment.reshape(g, -1, 3).transpose(0, 2, 1)
    owner: IntArray = np.repeat(np.arange(c), edges)
    soft: IntArray = np.flatnonzero(friction.torsions > 0)
    out = []
    for k, diagnosis in enumerate(diagnoses(points, friction)):
        m, own = matrix[k], owner
        if len(soft):
            m, own = _torsion_edges(m, owner, points[k], normals[k], friction, soft)
        out.append(EdgeWrenches(m, own, c, diagnosis))
    return out


def _torsion_edges(
    matrix: FloatArray,
    owner: IntArray,
    points: FloatArray,
    normals: FloatArray,
    friction: Friction,
    soft: IntArray,
) -> tuple[FloatArray, IntArray]:
    """Append the two torsion edges of each soft contact. matrix (6, k) -> (6, k + 2·soft)"""
    force = friction.force_limit[soft, None] * normals[soft]  # (s, 3)
    moment = np.cross(points[soft], force)
    twist = friction.torsions[soft, None] * force
    columns = np.concatenate(
        [np.vstack([force, force]).T, np.vstack([moment + twist, moment - twist]).T], axis=0
    )
    return np.hstack([matrix, columns]), np.r_[owner, soft, soft]


def diagnose(points: FloatArray, friction: Friction) -> str | None:
    """A reason these contacts cannot balance every wrench, when it shows in their layout."""
    return diagnoses(points[None], friction)[0]


def diagnoses(points: FloatArray, friction: Friction) -> list[str | None]:
    """:func:`diagnose` of G grasps with the same friction at once. points : (G, c, 3)"""
    spread = points - points.mean(axis=1, keepdims=True)
    scale = np.maximum(np.abs(spread).max(axis=(1, 2)), 1e-300)
    on_a_line = np.linalg.matrix_rank(spread, tol=1e-9 * scale) <= 1
    if np.any(friction.torsions > 0):
        on_a_line[:] = False
    line = "all contacts lie on one line: no moment about that line can be resisted"
    few = "without friction, fewer than 7 contacts cannot resist every wrench"
    otherwise = few if np.all(friction.mu == 0) and points.shape[1] < 7 else None
    return [line if aligned else otherwise for aligned in on_a_line.tolist()]


#: a grasp's contacts as the σ_min program needs them: points, normals, tangent hints (c, 3) each
#: and their friction
Contacts = tuple[FloatArray, FloatArray, FloatArray, Friction]


@dataclass(frozen=True)
class ContactSet:
    """A grasp as its contacts: everything the quality needs."""

    id: int | str
    bodies: tuple[str, ...]  # finger name, "palm", or "contact N" when the file names none
    points: FloatArray  # (c, 3)
    normals: FloatArray  # (c, 3) inward
    tangents: FloatArray  # (c, 3) hints for the pyramids' turn
    friction: Friction
    #: per contact, None for a point contact or its patch's vertices (k, 3); () when all are points
    patches: tuple[FloatArray | None, ...] = ()
    #: per contact, the link it is on ("" where the file names none); () when none is named
    links: tuple[str, ...] = ()


def contact_sets(
    records: list[GraspRecord], scn: Scenario, source: str = "the grasps file"
) -> list[ContactSet]:
    """Contacts and their friction: the record's values, else its body's entry, else the default.

    Raises:
        InputError: for a patch contact whose friction is the exact cone (naming ``source``).
    """
    out = []
    for record in records:
        friction = record_friction(record.contacts, scn)
        for k, c in enumerate(record.contacts):
            if c.patch is not None and friction.edges[k] == EXACT:
                raise InputError(
                    f"{source}: grasp {record.id}: contact {k + 1} is a patch with edges: exact "
                    "(its own or the scenario's); a patch takes a pyramid: give edges a number"
                )
        normals = np.array([c.normal for c in record.contacts], dtype=np.float64)
        length = np.linalg.norm(normals, axis=1, keepdims=True)
        # Unit to rounding (as in a plan.json) stays bit for bit, so re-scoring is exact.
        normals = np.where(np.abs(length - 1.0) > 1e-14, normals / length, normals)
        tangents = np.array(
            [c.tangent if c.tangent is not None else c.normal for c in record.contacts],
            dtype=np.float64,
        )  # a hint along the normal falls back to the least aligned axis
        out.append(
            ContactSet(
                id=record.id,
                bodies=friction.bodies,
                points=np.array([c.point for c in record.contacts], dtype=np.float64),
                normals=normals,
                tangents=tangents,
                friction=friction,
                patches=_patches(record),
                links=tuple(c.link or "" for c in record.contacts)
                if any(c.link for c in record.contacts)
                else (),
            )
        )
    return out


def _patches(record: GraspRecord) -> tuple[FloatArray | None, ...]:
    """The record's patches, or () when every contact is a point."""
    if all(c.patch is None for c in record.contacts):
        return ()
    return tuple(
        None if c.patch is None else np.array(c.patch, dtype=np.float64) for c in record.contacts
    )
