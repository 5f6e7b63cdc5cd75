"""Choosing the task-optimal grasp (the paper's Algorithm 3), exhaustively or with pruning.

The optimum is the grasp with the smallest non-negative quality (−1 means the task cannot be
balanced); ties go to the grasp found first. The pruned search evaluates a candidate in full only
when the σ_min values at the peak samples of the incumbents found so far, each a lower bound on its
quality, are all still below the incumbent's quality.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from grasp_cli import sizes
from grasp_cli.arrays import FloatArray
from grasp_cli.errors import SolverError
from grasp_cli.quality.dual_simplex import INFEASIBLE
from grasp_cli.quality.programs import Program
from grasp_cli.quality.task import TaskQuality, sigmas_of, task_qualities, unbalanced_reason


@dataclass
class Selection:
    """The outcome for one task: the optimum, full qualities, and bounds of pruned grasps."""

    optimal: int | None = None  # index into the grasp list
    qualities: dict[int, TaskQuality] = field(default_factory=dict)
    lower_bounds: dict[int, float] = field(default_factory=dict)

    @property
    def quality(self) -> float | None:
        return None if self.optimal is None else self.qualities[self.optimal].quality

    def choose(self) -> None:
        """Set the optimum among the grasps evaluated in full (:func:`best_of`)."""
        self.optimal = best_of({i: q.quality for i, q in self.qualities.items()})


def best_of(qualities: Mapping[int, float] | Sequence[float]) -> int | None:
    """The optimum: the index (or key) of the smallest non-negative quality, the smallest one on
    ties; None if there is none (every grasp's optimum, exhaustive or pruned, robust or not,
    is chosen here)."""
    found = qualities if isinstance(qualities, Mapping) else dict(enumerate(qualities))
    keys = sorted(found)
    q = np.array([found[k] for k in keys], dtype=np.float64)
    valid = np.nonzero(q >= 0)[0]
    return None if len(valid) == 0 else keys[int(valid[np.argmin(q[valid])])]


def select_pruned(
    programs: Sequence[Program],
    wrenches: FloatArray,
    advance: Callable[[], None] | None = None,
) -> Selection:
    """The optimum with pruning; equal to the optimum of evaluating every grasp in full.

    Grasps are taken in batches (growing to ``sizes.PRUNE_BATCH``): σ_min at the newest
    incumbents' peak samples (lower bounds on each grasp's quality) for all of them at once, then
    every grasp whose bound is still below the incumbent's quality in full, also at once; then in
    order, a grasp whose bound has reached the incumbent's quality (which only falls) is pruned,
    and the others may become the incumbent."""
    selection = Selection()
    best_q = np.inf
    peaks: list[int] = []  # peak samples of the incumbents, newest last
    for chunk in _batches(len(programs)):
        newest = peaks[::-1][:PRUNE_PEAKS]  # the newest peaks prune best
        bounds = _sigmas_at(programs, chunk, wrenches, newest) if newest else [[] for _ in chunk]
        verdict = [_bound(found, newest, best_q) for found in bounds]
        full = [i for i, v in zip(chunk, verdict, strict=True) if v[0] is None and v[1] < best_q]
        results = dict(
            zip(full, task_qualities([programs[i] for i in full], wrenches), strict=True)
        )
        for i, (reason, bound, infeasible_at) in zip(chunk, verdict, strict=True):
            if reason is not None:
                selection.qualities[i] = TaskQuality(
                    np.nan, -1, np.full(len(wrenches), np.nan), reason
                )
            elif infeasible_at >= 0:
                sigma_all = np.full(len(wrenches), np.nan)
                sigma_all[infeasible_at] = INFEASIBLE
                why = unbalanced_reason(infeasible_at, programs[i].diagnosis)
                selection.qualities[i] = TaskQuality(INFEASIBLE, infeasible_at, sigma_all, why)
            elif bound >= best_q:
                selection.lower_bounds[i] = bound
            else:
                result = results[i]
                selection.qualities[i] = result
                if result.balanced and result.quality < best_q:
                    best_q = result.quality
                    peaks.append(result.peak)
            if advance is not None:
                advance()
    selection.choose()
    return selection


def _batches(count: int) -> Iterator[range]:
    """Consecutive ranges of grasps, from ``sizes.PRUNE_FIRST`` doubling up to
    ``sizes.PRUNE_BATCH`` (small at first, while there is no incumbent to prune with)."""
    start, size = 0, sizes.PRUNE_FIRST
    while start < count:
        yield range(start, min(start + size, count))
        start, size = start + size, min(2 * size, sizes.PRUNE_BATCH)


def _bound(
    found: list[float | SolverError], peaks: list[int], best_q: float
) -> tuple[str | None, float, int]:
    """A grasp's verdict from σ_min at the peaks (in that order): a failure's reason, the lower
    bound, and the first peak that cannot be balanced (−1 if none)."""
    bound = 0.0
    for k, sigma in zip(peaks, found, strict=True):
        if isinstance(sigma, SolverError):
            return f"not computed: {sigma}", 0.0, -1
        if sigma == INFEASIBLE:
            return None, 0.0, k
        bound = max(bound, sigma)
        if bound >= best_q:
            break
    return None, bound, -1


#: how many of the newest incumbents' peaks the bounds are found at (the batches: sizes.py)
PRUNE_PEAKS = 2


def _sigmas_at(
    programs: Sequence[Program], chosen: Sequence[int], wrenches: FloatArray, samples: list[int]
) -> list[list[float | SolverError]]:
    """σ_min at the samples, in that order, for the chosen programs (the LPs among them solved
    together); NaN after a sample that cannot be balanced (not evaluated)."""
    found = sigmas_of([programs[i] for i in chosen], wrenches[samples])
    return [
        [f] * len(samples) if isinstance(f, SolverError) else [float(v) for v in f] for f in found
    ]
