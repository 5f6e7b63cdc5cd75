"""Rotations and rigid transforms, batch-first (a leading axis of n poses)."""

from __future__ import annotations

import numpy as np

from grasp_cli.arrays import FloatArray


def matrix_from_rpy(rpy: FloatArray) -> FloatArray:
    """URDF roll-pitch-yaw (fixed axes x, y, z) to a rotation: ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``.

    rpy : (3,) float -> (3, 3) float
    """
    roll, pitch, yaw = (float(v) for v in rpy)
    rotation: FloatArray = matrix_about_z(np.array([yaw]))[0] @ _about_y(pitch) @ _about_x(roll)
    return rotation


def _about_x(a: float) -> FloatArray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _about_y(a: float) -> FloatArray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def matrix_about_z(angles: FloatArray) -> FloatArray:
    """Rotations about z. angles : (n,) float -> (n, 3, 3) float"""
    c, s = np.cos(angles), np.sin(angles)
    out = np.zeros((len(angles), 3, 3))
    out[:, 0, 0], out[:, 0, 1], out[:, 1, 0], out[:, 1, 1] = c, -s, s, c
    out[:, 2, 2] = 1.0
    return out


def matrices_from_axis_angles(axis: FloatArray, angles: FloatArray) -> FloatArray:
    """Rodrigues' formula for one unit axis and many angles.

    axis : (3,) unit, angles : (n,) -> (n, 3, 3)
    """
    x, y, z = axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    s, c = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
    out: FloatArray = np.eye(3) + s * k + (1.0 - c) * (k @ k)
    return out


def quaternion_from_matrix(rotation: FloatArray) -> FloatArray:
    """Unit quaternion [w, x, y, z] with w ≥ 0 of a rotation matrix (Shepperd's method: the
    largest of the four squared components is taken from the trace or a diagonal entry, so no
    division is by a small number). rotation : (3, 3) -> (4,)"""
    m = np.asarray(rotation, dtype=np.float64)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    squares = np.array([trace, m[0, 0], m[1, 1], m[2, 2]])
    k = int(np.argmax(squares))
    if k == 0:
        r = np.sqrt(1.0 + trace)
        q = np.array([r * r, m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]]) / (2 * r)
    else:
        i, j, n = k - 1, k % 3, (k + 1) % 3
        r = np.sqrt(1.0 + m[i, i] - m[j, j] - m[n, n])
        q = np.zeros(4)
        q[0] = (m[n, j] - m[j, n]) / (2 * r)
        q[1 + i] = r / 2
        q[1 + j] = (m[j, i] + m[i, j]) / (2 * r)
        q[1 + n] = (m[n, i] + m[i, n]) / (2 * r)
    q /= np.linalg.norm(q)
    return np.asarray(-q if q[0] < 0 else q)


def unit(v: FloatArray) -> FloatArray:
    """Normalise along the last axis. v : (..., 3) -> (..., 3)"""
    return np.asarray(v / np.linalg.norm(v, axis=-1, keepdims=True), dtype=np.float64)


def tangent_frames(normals: FloatArray, hints: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Tangents ``o, t`` with ``o × t = n``; ``o`` is ``hint`` projected on the tangent plane.

    Where the hint is (nearly) parallel to the normal, the least aligned coordinate axis is used.
    normals, hints : (n, 3) unit -> o, t : (n, 3)
    """
    proj = hints - np.sum(hints * normals, axis=1, keepdims=True) * normals
    norm = np.linalg.norm(proj, axis=1)
    weak = norm < 1e-6
    if np.any(weak):
        axes = np.eye(3)[np.argmin(np.abs(normals[weak]), axis=1)]
        proj[weak] = axes - np.sum(axes * normals[weak], axis=1, keepdims=True) * normals[weak]
    o = unit(proj)
    return o, np.cross(normals, o)


def tangent_basis(u: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Two unit vectors normal to each unit u and to each other (e1 × e2 = u).
    (n, 3) -> (n, 3), (n, 3)"""
    e1 = np.cross(u, np.eye(3)[np.argmin(np.abs(u), axis=1)])
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return e1, np.cross(u, e1)
