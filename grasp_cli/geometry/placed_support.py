"""Support functions of a fingertip placed at many poses, and the lower bound they give.

For a unit u, ``−(h_P(u) + h_F(−u))`` is at most the signed distance ρ of a part P and a tip F
(the support planes normal to u separate them by that much, or no translation shorter than that
separates them), with equality at the contact normal.
"""

from __future__ import annotations

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.geometry.parts import ConvexPart


def placed_tip_support(
    tip: ConvexPart, rotation: FloatArray, position: FloatArray, z: FloatArray
) -> FloatArray:
    """Core support points of a tip at n poses. rotation (n,3,3), position (n,3), z (n,3)"""
    local = np.einsum("nji,nj->ni", rotation, z)
    return np.asarray(position + np.einsum("nij,nj->ni", rotation, tip.core_support_point(local)))


def support_gap(
    part: ConvexPart, tip: ConvexPart, rotation: FloatArray, position: FloatArray, u: FloatArray
) -> FloatArray:
    """``−(h_part(u) + h_tip(−u))`` of the rounded sets, the tip placed at n poses: a lower
    bound on ρ for every unit u, equal to it at the optimum.

    rotation (n, 3, 3), position (n, 3), u (..., n, 3) unit -> (..., n)
    """
    shape = u.shape[:-1]
    h_part = part.support(u.reshape(-1, 3)).reshape(shape)
    local = np.einsum("nji,...nj->...ni", rotation, -u).reshape(-1, 3)
    h_tip = tip.support(local).reshape(shape) - np.einsum("...ni,ni->...n", u, position)
    return np.asarray(-(h_part + h_tip))
