"""Nearest points on an ellipse (vectorised), for the ellipsoid patch's meridian section.

Eberly's robust method: in the first quadrant the nearest point on the ellipse x²/e0² + y²/e1² = 1
(e0 ≥ e1) from (y0, y1) solves a monotone scalar equation in one parameter s, found by bisection;
it works for points inside and outside the ellipse alike.
"""

from __future__ import annotations

import numpy as np

from grasp_cli.arrays import FloatArray

_BISECTIONS = 80  # halving a bracket of length ≤ 1e8 this often reaches double precision


def _root(r0: float, z0: FloatArray, z1: FloatArray, g: FloatArray) -> FloatArray:
    """The s ∈ [z1 − 1, |(r0 z0, z1)| − 1] where (r0 z0/(s + r0))² + (z1/(s + 1))² = 1."""
    n0 = r0 * z0
    lo = z1 - 1.0
    hi = np.where(g < 0, 0.0, np.hypot(n0, z1) - 1.0)
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        value = (n0 / (mid + r0)) ** 2 + (z1 / (mid + 1.0)) ** 2 - 1.0
        lo = np.where(value > 0, mid, lo)
        hi = np.where(value > 0, hi, mid)
    return 0.5 * (lo + hi)


def nearest_on_ellipse(e0: float, e1: float, y0: FloatArray, y1: FloatArray) -> FloatArray:
    """Nearest points on the ellipse with semi-axes e0 (x) and e1 (y) to points (y0, y1) ≥ 0.

    y0, y1 : (n,) non-negative -> (n, 2) nearest points (first quadrant)
    """
    if e0 < e1:  # the method wants the longer axis first
        return nearest_on_ellipse(e1, e0, y1, y0)[:, ::-1]
    out = np.empty((len(y0), 2))
    z0, z1 = y0 / e0, y1 / e1
    g = z0 * z0 + z1 * z1 - 1.0
    r0 = (e0 / e1) ** 2
    general = (y0 > 0) & (y1 > 0)
    if np.any(general):
        s = _root(r0, z0[general], z1[general], g[general])
        out[general, 0] = r0 * y0[general] / (s + r0)
        out[general, 1] = y1[general] / (s + 1.0)
    on_y = (y0 <= 0) & (y1 > 0)
    out[on_y] = [0.0, e1]
    on_x = y1 <= 0
    if np.any(on_x):
        numer, denom = e0 * y0[on_x], e0 * e0 - e1 * e1
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(denom > 0, numer / denom, np.inf)
        inner = ratio < 1.0
        x0 = np.where(inner, e0 * np.minimum(ratio, 1.0), e0)
        x1 = np.where(inner, e1 * np.sqrt(np.clip(1.0 - np.minimum(ratio, 1.0) ** 2, 0, 1)), 0.0)
        out[on_x, 0], out[on_x, 1] = x0, x1
    return out
