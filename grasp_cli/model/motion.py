"""Tasks from a motion (``kind: motion``): the wrench the contacts must supply, by Newton–Euler.

The object frame O moves along the path: its origin at ``p(t)`` and its axes ``R(t) = Rz(ψ) Ry(θ)
Rx(φ)`` (URDF roll φ, pitch θ, yaw ψ about the fixed axes of the path's frame W). The derivatives
are exact (expr.derivative, symbolic), so

    ω_W = ψ' z + θ' Rz y + φ' Rz Ry x
    α_W = ψ'' z + θ'' Rz y + θ' ψ' (z × Rz y) + φ'' Rz Ry x + φ' ((ψ' z + θ' Rz y) × Rz Ry x)

With the centre of mass at c in O, its acceleration is ``a = p'' + α × Rc + ω × (ω × Rc)``. The
contacts must supply ``F = Rᵀ m (a − g)`` and, about the centre of mass, ``M_c = I α_O + ω_O ×
I ω_O`` (``ω_O = Rᵀ ω_W``, ``α_O = Rᵀ α_W``, all in O, which moves with the object as the contacts
do), so about O's origin ``M = M_c + c × F``. The task's load is the opposite, ``w = −(F, M)``,
as a trajectory task's wrench is. Everything is computed in SI and returned in the scenario's force
and moment units (force unit × length unit).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.model import expr
from grasp_cli.model.task_model import MotionTask

_X, _Y, _Z = np.eye(3)


def _series(
    texts: tuple[str, str, str], times: FloatArray, constants: Mapping[str, float]
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Three expressions in t and their first and second derivatives at ``times``.
    returns : value, first, second, each (K, 3)"""
    out: list[list[FloatArray]] = [[], [], []]
    for text in texts:
        e = expr.parse(text, ("t",), constants)
        d1 = expr.derivative(e)
        d2 = expr.derivative(d1)
        for k, f in enumerate((e, d1, d2)):
            out[k].append(np.broadcast_to(f.evaluate({"t": times}), times.shape))
    value, first, second = (np.stack(columns, axis=1) for columns in out)
    return value, first, second


def rotations(rpy: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``Rz(ψ)``, ``Rz(ψ) Ry(θ)`` and ``R = Rz Ry Rx(φ)`` for each row (φ, θ, ψ). rpy : (K, 3)
    -> three (K, 3, 3)"""
    roll, pitch, yaw = rpy.T
    zeros, ones = np.zeros_like(yaw), np.ones_like(yaw)

    def matrices(rows: list[list[FloatArray]]) -> FloatArray:
        return np.moveaxis(np.array(rows), (0, 1), (1, 2))

    cz, sz, cy, sy, cx, sx = (f(a) for a in (yaw, pitch, roll) for f in (np.cos, np.sin))
    rz = matrices([[cz, -sz, zeros], [sz, cz, zeros], [zeros, zeros, ones]])
    ry = matrices([[cy, zeros, sy], [zeros, ones, zeros], [-sy, zeros, cy]])
    rx = matrices([[ones, zeros, zeros], [zeros, cx, -sx], [zeros, sx, cx]])
    rzy = rz @ ry
    return rz, rzy, rzy @ rx


def body_of(task: MotionTask) -> tuple[float, FloatArray, FloatArray]:
    """The task's own mass (kg), centre of mass (length units) and inertia (kg · length²)."""
    assert task.mass is not None and task.inertia is not None  # checked by the model
    com = np.zeros(3) if task.com is None else np.array(task.com, dtype=np.float64)
    return float(task.mass), com, np.array(task.inertia, dtype=np.float64)


def motion_wrenches(
    task: MotionTask,
    constants: Mapping[str, float],
    metres: float,
    newtons: float,
    body: tuple[float, FloatArray, FloatArray] | None = None,
) -> tuple[FloatArray, FloatArray]:
    """The sample times and the task's wrenches (scenario units) along the path.

    metres, newtons : SI per scenario unit of length and force
    body            : mass (kg), centre of mass (length units), inertia about it (kg · length²);
                      default the task's own
    returns         : times (K,), wrenches (K, 6)
    """
    mass, com_units, inertia_units = body_of(task) if body is None else body
    times: FloatArray = np.arange(task.samples, dtype=np.float64) * (task.period / task.samples)
    _, _, p2 = _series(task.position, times, constants)  # only the origin's acceleration enters
    rpy, rate, accel = _series(task.orientation, times, constants)
    rz, rzy, r = rotations(rpy)
    y_axis, x_axis = rz[:, :, 1], rzy[:, :, 0]  # Rz y and Rz Ry x, (K, 3)
    roll_d, pitch_d, yaw_d = rate.T[..., None]
    roll_dd, pitch_dd, yaw_dd = accel.T[..., None]
    spin_zy = yaw_d * _Z + pitch_d * y_axis
    omega = spin_zy + roll_d * x_axis
    alpha = (
        yaw_dd * _Z
        + pitch_dd * y_axis
        + pitch_d * yaw_d * np.cross(_Z, y_axis)
        + roll_dd * x_axis
        + roll_d * np.cross(spin_zy, x_axis)
    )
    com = com_units * metres  # m, in O
    inertia = inertia_units * metres**2  # kg m²
    arm = np.einsum("kij,j->ki", r, com)  # R c, in W
    acceleration = p2 * metres + np.cross(alpha, arm) + np.cross(omega, np.cross(omega, arm))
    force_w = mass * (acceleration - np.array(task.gravity, dtype=np.float64))
    to_o = np.transpose(r, (0, 2, 1))  # Rᵀ
    force = np.einsum("kij,kj->ki", to_o, force_w)  # N, in O
    omega_o = np.einsum("kij,kj->ki", to_o, omega)
    alpha_o = np.einsum("kij,kj->ki", to_o, alpha)
    moment = alpha_o @ inertia.T + np.cross(omega_o, omega_o @ inertia.T) + np.cross(com, force)
    wrenches = -np.hstack([force / newtons, moment / (newtons * metres)])
    return times, wrenches
