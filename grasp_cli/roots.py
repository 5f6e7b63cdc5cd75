"""Roots of many bracketed scalar functions at once (the search's joint roots, a capsule core's
nearest point)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from grasp_cli.arrays import FloatArray, IntArray
from grasp_cli.tolerances import tol


def refine_roots(
    f: Callable[[FloatArray, IntArray], FloatArray],
    lo: FloatArray,
    hi: FloatArray,
    f_lo: FloatArray,
    f_hi: FloatArray,
) -> FloatArray:
    """Roots of many bracketed scalar functions at once, by the Illinois method.

    ``f(x, rows)`` evaluates the function of bracket ``rows[i]`` at ``x[i]``; each bracket has a
    sign change.
    A bracket stops when it is narrower than ``tol.root`` or ``f`` vanishes (to rounding) at the
    estimate; a bracket that fails to halve in three steps is bisected once, so progress is never
    slower than bisection. ``lo`` and ``hi`` are left holding the final brackets.
    lo, hi, f_lo, f_hi : (k,) -> roots (k,)
    """
    x = 0.5 * (lo + hi)
    active = np.ones(len(lo), dtype=bool)
    last_side = np.zeros(len(lo), dtype=np.int8)  # -1: lo moved last, +1: hi moved last
    width_before = hi - lo
    for step in range(200):
        if not np.any(active):
            break
        idx = np.flatnonzero(active)
        a, b, fa, fb = lo[idx], hi[idx], f_lo[idx], f_hi[idx]
        with np.errstate(divide="ignore", invalid="ignore"):
            guess = (a * fb - b * fa) / (fb - fa)
        slow = (step % 3 == 2) & ((b - a) > 0.5 * width_before[idx])
        bad = ~np.isfinite(guess) | (guess <= a) | (guess >= b) | slow
        guess = np.where(bad, 0.5 * (a + b), guess)
        if step % 3 == 2:
            width_before[idx] = b - a
        fg = f(guess, idx)
        x[idx] = guess
        left = np.sign(fg) == np.sign(fa)  # the root is in [guess, b]
        # Illinois: when the same end stays twice, halve its value so it is not kept forever.
        stale_hi = left & (last_side[idx] == -1)
        stale_lo = ~left & (last_side[idx] == 1)
        f_hi[idx] = np.where(stale_hi, 0.5 * fb, fb)
        f_lo[idx] = np.where(stale_lo, 0.5 * fa, fa)
        lo[idx] = np.where(left, guess, a)
        f_lo[idx] = np.where(left, fg, f_lo[idx])
        hi[idx] = np.where(left, b, guess)
        f_hi[idx] = np.where(left, f_hi[idx], fg)
        last_side[idx] = np.where(left, -1, 1)
        done = (hi[idx] - lo[idx] <= tol.root) | (np.abs(fg) <= tol.root_residual)
        active[idx[done]] = False
    return x
