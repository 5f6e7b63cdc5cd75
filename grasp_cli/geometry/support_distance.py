"""A generic signed-distance solver that needs nothing but a support function.

``sd(x, K) = max over |z| = 1 of (z·x - h_K(z))``. Outside K this is a concave maximisation; inside
it has one local maximum per face that the point sees (a box has six), so the solver samples the
whole sphere of directions densely and then refines the best few candidates locally. It is slow
(a Python loop per point) and serves as the independent check of the closed forms, and as the
fallback for part kinds without one.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.geometry.transforms import unit

SupportFunction = Callable[[FloatArray], FloatArray]


def fibonacci_directions(count: int) -> FloatArray:
    """Near-uniform unit vectors on the sphere. returns : (count, 3) float"""
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    r = np.sqrt(1.0 - z * z)
    phi = np.pi * (1.0 + 5.0**0.5) * i
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def _tangent_basis(z: FloatArray) -> tuple[FloatArray, FloatArray]:
    a = np.eye(3)[int(np.argmin(np.abs(z)))]
    e1 = unit(a - (a @ z) * z)
    return e1, np.cross(z, e1)


def signed_distance_by_support(
    support: SupportFunction,
    points: FloatArray,
    samples: int = 12000,
    starts: int = 10,
) -> tuple[FloatArray, FloatArray]:
    """Signed distance and outward normal from ``support`` alone.

    support : maps (n, 3) directions to (n,) support values
    points  : (p, 3) float
    returns : sd (p,), normal (p, 3)
    """
    from scipy.optimize import minimize  # slow to import; only checks and fallbacks need it

    directions = fibonacci_directions(samples)
    h = support(directions)
    sds, normals = np.empty(len(points)), np.empty((len(points), 3))
    for k, x in enumerate(points):
        values = directions @ x - h
        best_value, best_z = -np.inf, directions[0]
        for j in np.argsort(values)[::-1][:starts]:
            z0 = directions[j]
            e1, e2 = _tangent_basis(z0)

            def objective(
                uv: FloatArray,
                z0: FloatArray = z0,
                e1: FloatArray = e1,
                e2: FloatArray = e2,
                x: FloatArray = x,
            ) -> float:
                z = unit(z0 + uv[0] * e1 + uv[1] * e2)
                return float(-(z @ x - support(z[None, :])[0]))

            res = minimize(
                objective,
                np.zeros(2),
                method="Nelder-Mead",
                options={"xatol": 1e-11, "fatol": 1e-13, "maxiter": 4000},
            )
            if -res.fun > best_value:
                best_value = -res.fun
                best_z = unit(z0 + res.x[0] * e1 + res.x[1] * e2)
        sds[k], normals[k] = best_value, best_z
    return sds, normals
