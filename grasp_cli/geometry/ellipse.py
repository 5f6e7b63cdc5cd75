"""Nearest points on an ellipse (vectorised), for the ellipsoid patch's meridian section.

Eberly's robust method: in the first quadrant the nearest point on the ellipse x²/e0² + y²/e1² = 1
(e0 ≥ e1) from (y0, y1) solves a monotone scalar equation in one parameter s, found by bisection;
it works for points inside and outside the ellipse alike. The root is found by Newton's method
with bisection as its safeguard.
"""

from __future__ import annotations

import numpy as np

from grasp_cli.arrays import FloatArray

#: safeguarded Newton steps at most (bisections included); each halves the bracket at worst
_STEPS = 120


def _root_of_sum(n: FloatArray, r: FloatArray, lo: FloatArray, hi: FloatArray) -> FloatArray:
    """The s in [lo, hi] where F(s) = Σ_i (n_i/(s + r_i))² − 1 vanishes.

    F is convex and decreasing on the bracket, so Newton's method from its left end climbs to the
    root without overshooting; a step that would leave the bracket, or (while F is still far from
    0) a pair of steps that did not halve it, is a bisection instead: quadratic near the root, a
    point near the surface takes a handful of steps where bisection took 80.
    n : (m, k), r : (k,), lo, hi : (m,) with F(lo) ≥ 0 ≥ F(hi) -> (m,)
    """
    lo, hi = lo.copy(), hi.copy()
    s = lo.copy()
    width = hi - lo
    active = np.arange(len(s))
    for step in range(_STEPS):
        if len(active) == 0:
            break
        x, a, b = s[active], lo[active], hi[active]
        q = n[active] / (x[:, None] + r)
        total = np.sum(q * q, axis=1)
        f = total - 1.0
        slope = -2.0 * np.sum(q * q / (x[:, None] + r), axis=1)
        a, b = np.where(f > 0, x, a), np.where(f > 0, b, x)
        # Newton on H = (F + 1)^(-1/2) - 1, which has the same root and is nearly linear far from
        # the ellipse (where F + 1 falls like 1/s²)
        with np.errstate(divide="ignore", invalid="ignore"):
            new = x + 2.0 * total * (1.0 - np.sqrt(total)) / slope
        # far from the root (Newton climbs slowly there) a pair of steps must halve the bracket
        halve = (step % 2 == 1) & (b - a > 0.5 * width[active]) & (np.abs(f) > 1e-2)
        bad = ~((new >= a) & (new <= b)) | halve
        new = np.where(bad, 0.5 * (a + b), new)
        if step % 2 == 1:
            width[active] = b - a
        exact = np.abs(f) <= 1e-15  # a few rounding units of F + 1 = 1
        lo[active], hi[active], s[active] = a, b, np.where(exact, x, new)
        settled = exact | (np.abs(new - x) <= 4.5e-16 * np.abs(x)) | (b <= a)
        active = active[~settled]
    return s


def _root(r0: float, z0: FloatArray, z1: FloatArray, g: FloatArray) -> FloatArray:
    """The s ∈ [z1 − 1, |(r0 z0, z1)| − 1] where (r0 z0/(s + r0))² + (z1/(s + 1))² = 1."""
    n = np.stack([r0 * z0, z1], axis=1)
    lo = z1 - 1.0
    hi = np.where(g < 0, 0.0, np.hypot(n[:, 0], z1) - 1.0)
    return _root_of_sum(n, np.array([r0, 1.0]), lo, hi)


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


def _root3(r: FloatArray, z: FloatArray, g: FloatArray) -> FloatArray:
    """The s where Σ (r_i z_i/(s + r_i))² = 1, bracketed in [z_2 − 1, |r·z| − 1] (r_2 = 1).

    r : (3,), z : (n, 3) -> (n,)
    """
    n = r * z
    lo = z[:, 2] - 1.0
    hi = np.where(g < 0, 0.0, np.linalg.norm(n, axis=1) - 1.0)
    return _root_of_sum(n, r, lo, hi)


def nearest_on_ellipsoid(e: tuple[float, float, float], y: FloatArray) -> FloatArray:
    """Nearest points on the ellipsoid Σ x_i²/e_i² = 1 (e0 ≥ e1 ≥ e2) to points y ≥ 0.

    Eberly's method: a monotone equation in one parameter in general position; a coordinate
    that is 0 reduces the problem to an ellipse, or (in the plane y2 = 0, near the centre) to the
    point above the plane where the normal passes through y. y : (n, 3) ≥ 0 -> (n, 3)
    """
    e0, e1, e2 = e
    out = np.zeros_like(y)
    y0, y1, y2 = y[:, 0], y[:, 1], y[:, 2]
    general = (y0 > 0) & (y1 > 0) & (y2 > 0)
    if np.any(general):
        z = y[general] / np.asarray(e)
        g = np.sum(z * z, axis=1) - 1.0
        r = np.array([(e0 / e2) ** 2, (e1 / e2) ** 2, 1.0])
        s = _root3(r, z, g)
        out[general] = r * y[general] / (s[:, None] + r)
    # y0 = 0 (y1, y2 > 0): the ellipse in the (y, z) plane
    yz = (y0 <= 0) & (y1 > 0) & (y2 > 0)
    if np.any(yz):
        out[yz, 1:] = nearest_on_ellipse(e1, e2, y1[yz], y2[yz])
    # y1 = 0, y2 > 0: the ellipse in the (x, z) plane (the z axis included)
    xz = (y1 <= 0) & (y2 > 0)
    if np.any(xz):
        q = nearest_on_ellipse(e0, e2, y0[xz], y2[xz])
        out[xz, 0], out[xz, 2] = q[:, 0], q[:, 1]
    flat = y2 <= 0
    if np.any(flat):
        d0, d1 = e0 * e0 - e2 * e2, e1 * e1 - e2 * e2
        with np.errstate(divide="ignore", invalid="ignore"):
            a0 = np.where(d0 > 0, e0 * y0[flat] / d0, np.inf)
            a1 = np.where(d1 > 0, e1 * y1[flat] / d1, np.inf)
        discr = 1.0 - a0 * a0 - a1 * a1
        above = (a0 < 1.0) & (a1 < 1.0) & (discr > 0)
        q = nearest_on_ellipse(e0, e1, y0[flat], y1[flat])
        rows = np.flatnonzero(flat)
        out[rows, 0] = np.where(above, e0 * np.where(above, a0, 0.0), q[:, 0])
        out[rows, 1] = np.where(above, e1 * np.where(above, a1, 0.0), q[:, 1])
        out[rows, 2] = np.where(above, e2 * np.sqrt(np.where(above, discr, 0.0)), 0.0)
    return _polish(np.asarray(e), y, out)


def _polish(e: FloatArray, y: FloatArray, x: FloatArray, steps: int = 3) -> FloatArray:
    """Newton steps on the nearest-point conditions x − y + λ D x = 0, Σ x_i²/e_i² = 1
    (D = diag(2/e²)). Near the minor axis the bisection's parameter is ill-conditioned (x_i =
    y_i/(s + 1) with s + 1 small); a few steps from its answer restore full precision.

    e : (3,), y, x : (n, 3) -> (n, 3)
    """
    d = 2.0 / e**2
    grad = d * x
    # the multiplier that best fits the first condition at the start
    lam = np.einsum("ni,ni->n", y - x, grad) / np.maximum(np.einsum("ni,ni->n", grad, grad), 1e-300)
    for _ in range(steps):
        grad = d * x
        jac = np.zeros((len(x), 4, 4))
        jac[:, [0, 1, 2], [0, 1, 2]] = 1.0 + lam[:, None] * d
        jac[:, :3, 3] = grad
        jac[:, 3, :3] = grad
        residual = np.concatenate(
            [x - y + lam[:, None] * grad, (np.sum(x * x / e**2, axis=1) - 1.0)[:, None]], axis=1
        )
        ok = np.abs(np.linalg.det(jac)) > 1e-300
        step = np.zeros_like(residual)
        if np.any(ok):
            step[ok] = np.linalg.solve(jac[ok], residual[ok][..., None])[..., 0]
        x = x - step[:, :3]
        lam = lam - step[:, 3]
    return x
