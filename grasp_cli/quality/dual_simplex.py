"""σ_min for many grasps at once: the dual simplex method over a batch of LPs of one shape.

Every grasp's LP (quality.py) in standard form has m = 6 + c rows (six balance rows, one load row
per contact, each with a slack column) and N = n + 1 + c columns (the n edge weights λ, σ, the c
slacks); the cost is 1 on σ and 0 elsewhere, and the right-hand side is b = (−w, 0). Grasps with
the same contact and edge counts share this shape, so their LPs are stacked into arrays of shape
(G, m, N) and pivoted together: one numpy operation per step of the method for all of them, where
one grasp at a time pays Python's overhead on every small operation.

The method is the textbook dual simplex with the basis inverse updated in product form. It starts
from a dual feasible basis: the last optimal one (only b changes between samples, so it stays dual
feasible), or, for a grasp not solved before, six well-conditioned edge columns and the c slacks
(σ nonbasic, so the duals are zero and every reduced cost is the cost itself, ≥ 0). The leaving
row is the most negative basic value; the entering column wins the dual ratio test, ties going to
the largest pivot. A finished basis is accepted only after its inverse is checked against the
basis matrix and its reduced costs recomputed from scratch. A grasp whose pivots go wrong (no
entering column: the sample may be infeasible; a tiny pivot; too many steps; a failed check) is
reported as failed and left to HiGHS by the caller.

Every operation acts on each grasp's own rows (elementwise products, sums along one grasp's axis,
one matrix product per grasp), so a grasp's result does not depend on which grasps share its
batch: scoring it alone gives the same bits.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray, IntArray
from grasp_cli.tolerances import tol

#: dual simplex pivots toward one sample before HiGHS is asked
MAX_PIVOTS = 50
#: pivots allowed from a cold start (a basis that was optimal for no sample)
MAX_COLD_PIVOTS = 150
#: a candidate's pivot element must be below −ALPHA_MIN to enter
ALPHA_MIN = 1e-12
#: a pivot smaller than this (relative to its column) would wreck the inverse
PIVOT_MIN = 1e-9
#: largest |B⁻¹ B − I| of an accepted basis
INVERSE_ACCURACY = 1e-9
#: ratios within this (relative) of the smallest count as ties in the ratio test
RATIO_TIE = 1e-12
#: LPs whose bases are checked against their pending samples together (grouped by the first)
COVER_GROUP = 16


@dataclass
class Bases:
    """One basis per LP of a batch. basic : (G, m) standard-form columns; inverse : (G, m, m)"""

    basic: IntArray
    inverse: FloatArray


def sigma_positions(basic: IntArray, sigma_column: int) -> IntArray:
    """Where σ is among each LP's basic variables, or −1. basic : (G, m) -> (G,)"""
    hit = basic == sigma_column
    return np.where(hit.any(axis=1), hit.argmax(axis=1), -1)


def basis_matrices(std: FloatArray, basic: IntArray) -> FloatArray:
    """The basis matrices B. std : (G, m, N), basic : (G, m) -> (G, m, m)"""
    return np.take_along_axis(std, basic[:, None, :], axis=2)


def duals(inverse: FloatArray, basic: IntArray, sigma_column: int) -> FloatArray:
    """The duals y of each basis: σ has the only cost, so y is σ's row of B⁻¹, or zero when σ is
    nonbasic. -> (G, m)"""
    position = sigma_positions(basic, sigma_column)
    rows = np.arange(len(basic))
    y: FloatArray = np.where((position >= 0)[:, None], inverse[rows, np.maximum(position, 0)], 0.0)
    return y


def reduced_costs(std: FloatArray, y: FloatArray, sigma_column: int) -> FloatArray:
    """Reduced costs c − yᵀA of each basis, from its duals y (G, m). -> (G, N)"""
    reduced: FloatArray = -(y[:, None, :] @ std)[:, 0]
    reduced[:, sigma_column] += 1.0
    return reduced


def cold_bases(std: FloatArray, edges: int) -> IntArray:
    """A dual feasible basis for each LP: six edge columns chosen by QR with column pivoting
    (Gram–Schmidt on the balance rows, the largest remaining column first) and every slack.
    With σ nonbasic all duals are zero and the reduced costs are the costs, ≥ 0.

    std : (G, m, N), edges : n (the λ columns come first) -> basic columns (G, m); a grasp whose
    edge wrenches do not span six dimensions gets a singular basis, which :func:`factor` marks.
    """
    g, m, _ = std.shape
    residual = std[:, :6, :edges].copy()
    rows = np.arange(g)
    chosen = np.empty((g, 6), dtype=np.intp)
    for k in range(6):
        norms = (residual * residual).sum(axis=1)
        j = norms.argmax(axis=1)
        chosen[:, k] = j
        q = residual[rows, :, j] / np.sqrt(np.maximum(norms[rows, j], 1e-300))[:, None]
        residual -= q[:, :, None] * (q[:, :, None] * residual).sum(axis=1)[:, None, :]
        residual[rows, :, j] = 0.0
    slacks = np.broadcast_to(edges + 1 + np.arange(m - 6), (g, m - 6))
    return np.concatenate([np.sort(chosen, axis=1), slacks], axis=1)


def factor(std: FloatArray, basic: IntArray) -> tuple[FloatArray, BoolArray]:
    """B⁻¹ of each basis, and which are usable (finite and accurate). -> (G, m, m), (G,)"""
    matrices = basis_matrices(std, basic)
    inverse: FloatArray
    try:
        inverse = np.asarray(np.linalg.inv(matrices), dtype=np.float64)
    except np.linalg.LinAlgError:  # some basis is singular: one at a time
        inverse = np.full_like(matrices, np.nan)
        for i, matrix in enumerate(matrices):
            with contextlib.suppress(np.linalg.LinAlgError):
                inverse[i] = np.linalg.inv(matrix)
    return inverse, accurate(matrices, inverse)


def accurate(matrices: FloatArray, inverse: FloatArray) -> BoolArray:
    """|B⁻¹ B − I| ≤ INVERSE_ACCURACY for each basis. -> (G,)"""
    product = inverse @ matrices
    product -= np.eye(matrices.shape[1])
    error = np.abs(product).max(axis=(1, 2))
    good: BoolArray = np.isfinite(error) & (error <= INVERSE_ACCURACY)
    return good


def dual_feasible(std: FloatArray, bases: Bases, sigma_column: int) -> BoolArray:
    """Reduced costs recomputed from scratch are ≥ 0 (within tolerance) for each basis. -> (G,)"""
    y = duals(bases.inverse, bases.basic, sigma_column)
    reduced = reduced_costs(std, y, sigma_column)
    np.put_along_axis(reduced, bases.basic, 0.0, axis=1)
    scale = 1.0 + np.abs(y).max(axis=1)
    feasible: BoolArray = reduced.min(axis=1) >= -tol.basis_feasibility * scale
    return feasible


def optimal_at(bases: Bases, rhs: FloatArray) -> BoolArray:
    """Where each LP's basis is optimal: x_B = B⁻¹ b ≥ 0 within tolerance (it is dual feasible).

    rhs : (K, 6) balance right-hand sides (−w) -> (G, K)
    """
    g, m, _ = bases.inverse.shape
    # one matrix product for the whole batch (a decision only; σ itself comes from sigma_at)
    rows = np.ascontiguousarray(bases.inverse[:, :, :6]).reshape(g * m, 6)
    x = (rows @ rhs.T).reshape(g, m, -1)
    low, high = x.min(axis=1), x.max(axis=1)
    optimal: BoolArray = low >= -tol.basis_feasibility * (1.0 + np.maximum(high, -low))
    return optimal


def sigma_at(
    bases: Bases, sigma_column: int, rhs: FloatArray, lps: IntArray, samples: IntArray
) -> FloatArray:
    """σ = (σ's row of B⁻¹) · b for pairs (LP, sample), each from that LP's numbers alone.

    rhs : (K, 6); lps, samples : (P,) -> (P,), 0 where σ is nonbasic
    """
    position = sigma_positions(bases.basic[lps], sigma_column)
    row = bases.inverse[lps, np.maximum(position, 0), :6]
    value = (row * rhs[samples]).sum(axis=1)
    return np.where(position >= 0, np.maximum(value, 0.0), 0.0)


def pivot(
    std: FloatArray, bases: Bases, sigma_column: int, rhs: FloatArray, limit: IntArray
) -> tuple[Bases, BoolArray, IntArray]:
    """Dual simplex pivots from dual feasible bases to bases optimal for one right-hand side each.

    std : (G, m, N); rhs : (G, 6) balance right-hand sides (−w); limit : (G,) pivots allowed
    -> the bases reached, which of them are optimal and checked (G,), pivots taken (G,)
    """
    g = len(std)
    basic, inverse = bases.basic.copy(), bases.inverse.copy()
    done = np.zeros(g, dtype=bool)
    steps = np.zeros(g, dtype=np.intp)
    # The working set: the LPs still pivoting, compacted whenever some of them stop.
    lps = np.arange(g)
    a, b, inv, cap = std, bases.basic.copy(), bases.inverse.copy(), limit
    nonbasic = np.ones(std.shape[::2], dtype=bool)
    np.put_along_axis(nonbasic, b, False, axis=1)
    x = (inv[:, :, :6] @ rhs[:, :, None])[:, :, 0]
    reduced = reduced_costs(a, duals(inv, b, sigma_column), sigma_column)
    taken = np.zeros(g, dtype=np.intp)
    while len(lps):
        rows = np.arange(len(lps))
        leave = x.argmin(axis=1)
        finished = x[rows, leave] >= -tol.basis_feasibility * (1.0 + np.abs(x).max(axis=1))
        alpha = (inv[rows, leave][:, None, :] @ a)[:, 0]  # (L, N): row `leave` of B⁻¹A
        candidates = nonbasic & (alpha < -ALPHA_MIN)
        ratios = np.full(alpha.shape, np.inf)
        np.divide(np.maximum(reduced, 0.0), -alpha, out=ratios, where=candidates)
        best = ratios.min(axis=1, keepdims=True)
        ties = candidates & (ratios <= best * (1.0 + RATIO_TIE))
        enter = np.where(ties, -alpha, -np.inf).argmax(axis=1)  # the largest pivot among ties
        column = (inv @ a[rows, :, enter][:, :, None])[:, :, 0]  # (L, m): B⁻¹ a_enter
        pivot_value = column[rows, leave]
        usable = candidates.any(axis=1) & (
            np.abs(pivot_value) >= PIVOT_MIN * (1.0 + np.abs(column).max(axis=1))
        )
        go = ~finished & usable & (taken < cap)
        if not go.all():
            out = lps[~go]
            basic[out], inverse[out], steps[out] = b[~go], inv[~go], taken[~go]
            done[out] = finished[~go]
            lps, a, b, inv, cap, taken = lps[go], a[go], b[go], inv[go], cap[go], taken[go]
            nonbasic, x, reduced = nonbasic[go], x[go], reduced[go]
            leave, enter, alpha = leave[go], enter[go], alpha[go]
            column, pivot_value = column[go], pivot_value[go]
            rows = np.arange(len(lps))
        step = x[rows, leave] / pivot_value
        x -= step[:, None] * column
        x[rows, leave] = step
        reduced -= (reduced[rows, enter] / alpha[rows, enter])[:, None] * alpha
        pivot_row = inv[rows, leave] / pivot_value[:, None]
        inv -= column[:, :, None] * pivot_row[:, None, :]
        inv[rows, leave] = pivot_row
        nonbasic[rows, b[rows, leave]] = True
        nonbasic[rows, enter] = False
        b[rows, leave] = enter
        taken += 1
    reached = Bases(basic, inverse)
    checked = np.flatnonzero(done)
    if len(checked):
        sub = Bases(basic[checked], inverse[checked])
        good = accurate(basis_matrices(std[checked], sub.basic), sub.inverse)
        good &= dual_feasible(std[checked], sub, sigma_column)
        done[checked] = good
    return reached, done, steps


#: σ_min of a sample that cannot be balanced (quality.py's INFEASIBLE)
INFEASIBLE = -1.0
#: one LP's basis: its basic columns (m,) and B⁻¹ (m, m)
Basis = tuple[IntArray, FloatArray]


class Fallback(Protocol):
    """What the caller does for a sample the pivots did not settle: solve it another way (HiGHS)
    and return σ (INFEASIBLE when it cannot be balanced, NaN when that failed too: the LP stops)
    with the optimal basis found, if any."""

    def __call__(self, lp: int, sample: int) -> tuple[float, Basis | None]: ...


@dataclass
class Solutions:
    """What :func:`solve_samples` found and did, per LP."""

    sigma: FloatArray  # (G, K): σ_min, INFEASIBLE, or NaN where not evaluated
    bases: Bases  # the last optimal basis of each LP (meaningful where ``solved``)
    solved: BoolArray  # (G,) the LP has an optimal basis
    pivots: IntArray  # (G,) dual simplex pivots taken
    checks: IntArray  # (G,) bases checked against all pending samples


def solve_samples(
    std: FloatArray,
    edges: int,
    rhs: FloatArray,
    start: Bases,
    started: BoolArray,
    fallback: Fallback,
    stop_at_infeasible: bool = True,
) -> Solutions:
    """σ_min of every LP of a batch at every right-hand side, reusing optimal bases.

    Samples are taken in order: each LP's current basis covers every pending sample at which it
    is still optimal, then pivots to the first sample left, and so on; a sample the pivots do not
    settle goes to ``fallback``. After a sample that cannot be balanced an LP stops when
    ``stop_at_infeasible`` (its later samples stay NaN unless a basis covered them).

    std : (G, m, N) standard forms; edges : n, the λ columns (σ is column n); rhs : (K, 6) −w;
    start : a basis per LP, optimal for some earlier right-hand side where ``started`` (G,)
    """
    sweep = _Sweep(std, edges, rhs, Bases(start.basic.copy(), start.inverse.copy()), started)
    sweep.cover(np.flatnonzero(sweep.solved))
    while True:
        active = np.flatnonzero(sweep.pending.any(axis=1) & ~sweep.stopped)
        if len(active) == 0:
            break
        target = sweep.pending[active].argmax(axis=1)
        settled = sweep.pivot_to(active, target)
        for lp, sample in zip(active[~settled].tolist(), target[~settled].tolist(), strict=True):
            sweep.fall_back(lp, sample, fallback, stop_at_infeasible)
    return Solutions(sweep.sigma, sweep.bases, sweep.solved, sweep.pivots, sweep.checks)


class _Sweep:
    """The state of :func:`solve_samples`: σ found so far, the samples still pending, each LP's
    basis and what it cost."""

    def __init__(
        self, std: FloatArray, edges: int, rhs: FloatArray, bases: Bases, started: BoolArray
    ) -> None:
        g, k = len(std), len(rhs)
        self.std, self.edges, self.rhs, self.bases = std, edges, rhs, bases
        self.sigma = np.full((g, k), np.nan)
        self.pending = np.ones((g, k), dtype=bool)
        self.stopped = np.zeros(g, dtype=bool)
        self.solved = started.copy()
        self.pivots = np.zeros(g, dtype=np.intp)
        self.checks = np.zeros(g, dtype=np.intp)

    def cover(self, lps: IntArray) -> None:
        """Settle every pending sample at which the LPs' bases are optimal. Samples before an
        LP's first pending one are settled already, so LPs are taken in groups of similar first
        pending samples, each from the group's earliest."""
        pending, bases, k = self.pending, self.bases, len(self.rhs)
        lps = lps[pending[lps].any(axis=1)]
        first = pending[lps].argmax(axis=1)
        order = np.argsort(first, kind="stable")
        for part in np.array_split(order, max(1, len(order) // COVER_GROUP)):
            group, lo = lps[part], int(first[part].min(initial=k))
            if len(group) == 0:
                continue
            window = Bases(bases.basic[group], bases.inverse[group])
            take = optimal_at(window, self.rhs[lo:]) & pending[group, lo:]
            which, samples = np.nonzero(take)
            samples += lo
            self.sigma[group[which], samples] = sigma_at(
                bases, self.edges, self.rhs, group[which], samples
            )
            pending[group[which], samples] = False
            self.checks[group] += 1

    def pivot_to(self, active: IntArray, target: IntArray) -> BoolArray:
        """Pivot each active LP (a cold basis first, for those without one) to its target
        sample, and cover what the new bases reach; which targets that settled (len(active),)."""
        bases, solved = self.bases, self.solved
        usable = solved[active].copy()
        cold = np.flatnonzero(~usable)
        if len(cold):
            fresh = cold_bases(self.std[active[cold]], self.edges)
            bases.basic[active[cold]] = fresh
            bases.inverse[active[cold]], usable[cold] = factor(self.std[active[cold]], fresh)
        run = active[usable]
        reached, ok, steps = pivot(
            self.std[run],
            Bases(bases.basic[run], bases.inverse[run]),
            self.edges,
            self.rhs[target[usable]],
            np.where(solved[run], MAX_PIVOTS, MAX_COLD_PIVOTS),
        )
        self.pivots[run] += steps
        won = run[ok]
        bases.basic[won], bases.inverse[won] = reached.basic[ok], reached.inverse[ok]
        solved[won] = True
        self.cover(won)
        settled = np.zeros(len(active), dtype=bool)
        settled[np.flatnonzero(usable)[ok]] = True
        settled &= ~self.pending[active, target]
        return settled

    def fall_back(self, lp: int, sample: int, fallback: Fallback, stop_at_infeasible: bool) -> None:
        """Settle one sample with ``fallback``; its basis, if any, covers what it can."""
        value, basis = fallback(lp, sample)
        self.sigma[lp, sample] = value
        self.pending[lp, sample] = False
        if basis is not None:
            self.bases.basic[lp], self.bases.inverse[lp] = basis
            self.solved[lp] = True
            self.cover(np.array([lp]))
        if np.isnan(value) or (value == INFEASIBLE and stop_at_infeasible):
            self.stopped[lp] = True
