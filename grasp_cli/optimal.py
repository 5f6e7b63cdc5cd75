"""Choosing the task-optimal grasp (the paper's Algorithm 3), exhaustively or with pruning.

The optimum is the grasp with the smallest non-negative quality (−1 means the task cannot be
balanced); ties go to the grasp found first. The pruned search evaluates a candidate in full only
when the σ_min values at the peak samples of the incumbents found so far, each a lower bound on its
quality, are all still below the incumbent's quality.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import SolverError
from grasp_cli.quality import (
    INFEASIBLE,
    Program,
    TaskQuality,
    sigmas_of,
    task_quality,
    unbalanced_reason,
)


@dataclass
class Selection:
    """The outcome for one task: the optimum, full qualities, and bounds of pruned grasps."""

    optimal: int | None = None  # index into the grasp list
    qualities: dict[int, TaskQuality] = field(default_factory=dict)
    lower_bounds: dict[int, float] = field(default_factory=dict)

    @property
    def quality(self) -> float | None:
        return None if self.optimal is None else self.qualities[self.optimal].quality


def best_of(qualities: Sequence[float]) -> int | None:
    """Index of the smallest non-negative quality, the first one on ties; None if there is none."""
    q = np.asarray(qualities, dtype=np.float64)
    valid = np.nonzero(q >= 0)[0]
    return None if len(valid) == 0 else int(valid[np.argmin(q[valid])])


def select_pruned(
    programs: Sequence[Program],
    wrenches: FloatArray,
    advance: Callable[[], None] | None = None,
) -> Selection:
    """The optimum with pruning; equal to the optimum of evaluating every grasp in full."""
    selection = Selection()
    best_q = np.inf
    peaks: list[int] = []  # peak samples of the incumbents, newest last
    known: dict[tuple[int, int], float | SolverError] = {}  # σ at (grasp, peak), batched ahead
    for i, program in enumerate(programs):
        if peaks and (i, peaks[-1]) not in known:  # the newest peak's bounds, batched ahead
            ahead = range(i, min(i + PRUNE_BATCH, len(programs)))
            found = _sigmas_at(programs, ahead, wrenches, peaks[-1])
            known.update({(j, peaks[-1]): f for j, f in zip(ahead, found, strict=True)})
        bound, infeasible_at, failure = 0.0, -1, None
        for k in reversed(peaks):  # the newest peak prunes best
            sigma = known.pop((i, k), None)
            if sigma is None:
                sigma = _sigmas_at(programs, [i], wrenches, k)[0]
            if isinstance(sigma, SolverError):
                failure = f"not computed: {sigma}"
                break
            if sigma == INFEASIBLE:
                infeasible_at = k
                break
            bound = max(bound, float(sigma))
            if bound >= best_q:
                break
        if failure is not None:
            selection.qualities[i] = TaskQuality(
                np.nan, -1, np.full(len(wrenches), np.nan), failure
            )
        elif infeasible_at >= 0:
            sigma_all = np.full(len(wrenches), np.nan)
            sigma_all[infeasible_at] = INFEASIBLE
            why = unbalanced_reason(infeasible_at, program.diagnosis)
            selection.qualities[i] = TaskQuality(INFEASIBLE, infeasible_at, sigma_all, why)
        elif bound >= best_q:
            selection.lower_bounds[i] = bound
        else:
            result = task_quality(program, wrenches)
            selection.qualities[i] = result
            if result.balanced and result.quality < best_q:
                selection.optimal, best_q = i, result.quality
                peaks.append(result.peak)
        if advance is not None:
            advance()
        for k in peaks:
            known.pop((i, k), None)
    return selection


#: grasps whose bound at the newest incumbent's peak is found together
PRUNE_BATCH = 64


def _sigmas_at(
    programs: Sequence[Program], chosen: Sequence[int], wrenches: FloatArray, sample: int
) -> list[float | SolverError]:
    """σ_min at one sample for the chosen programs (the LPs among them solved together)."""
    found = sigmas_of([programs[i] for i in chosen], wrenches[sample : sample + 1])
    return [f if isinstance(f, SolverError) else float(f[0]) for f in found]
