"""The frames exports are given in: the world a tabletop benchmark sets up (the table's plane at
z = 0, its normal up) and SI units."""

from __future__ import annotations

from typing import Any

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.geometry.transforms import quaternion_from_matrix


def world_from_object(settings: dict[str, Any], metres: float) -> FloatArray:
    """``T_W_O`` (4, 4, metres): the plan's table (``settings.scene.table``) turned to the
    world's z = 0, its normal to +z by the least rotation; the identity without a table."""
    T = np.eye(4)
    table = (settings.get("scene") or {}).get("table")
    if table is None:
        return T
    n = np.asarray(table["normal"], dtype=np.float64)
    n = n / np.linalg.norm(n)
    z = np.array([0.0, 0.0, 1.0])
    axis, c = np.cross(n, z), float(n @ z)
    if np.linalg.norm(axis) < 1e-12:
        T[:3, :3] = np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    else:
        k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        T[:3, :3] = np.eye(3) + k + k @ k / (1.0 + c)  # Rodrigues: n onto z
    T[2, 3] = -float(table["height"]) * metres
    return T


def in_metres(T: FloatArray, metres: float) -> FloatArray:
    """A pose (4, 4) in the plan's units with its translation in metres."""
    out = np.array(T, dtype=np.float64)
    out[:3, 3] *= metres
    return out


def xyz_wxyz(T: FloatArray) -> FloatArray:
    """A pose (4, 4) as position and quaternion w, x, y, z (w ≥ 0). -> (7,)"""
    return np.concatenate([T[:3, 3], quaternion_from_matrix(T[:3, :3])])
