"""A task's quality for a grasp: the largest σ_min over the task's wrenches, or −1."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import SolverError
from grasp_cli.quality.dual_simplex import INFEASIBLE
from grasp_cli.quality.programs import Program
from grasp_cli.quality.sigma import SigmaProgram, lp_sigmas


@dataclass(frozen=True)
class TaskSamples:
    """A task as the wrenches that must all be balanced: time samples or polytope vertices."""

    name: str
    kind: str  # "trajectory", "box" or "motion"
    wrenches: FloatArray  # (K, 6) in O: forces, then moments about O's origin
    times: FloatArray | None  # (K,) for trajectories
    gravity: FloatArray | None = None  # (3,) m/s²: the wrenches include the weight under it


@dataclass(frozen=True)
class TaskQuality:
    """Quality of one grasp for one task: Q, the sample where σ peaks, and σ per sample."""

    quality: float  # NaN when it could not be computed (see ``reason``)
    peak: int
    sigma: FloatArray  # (K,), −1 where infeasible, NaN where not evaluated
    reason: str | None = None  # why the quality is −1 or could not be computed

    @property
    def balanced(self) -> bool:
        return self.quality >= 0


def unbalanced_reason(sample: int, diagnosis: str | None) -> str:
    """Why a quality is −1, for the report."""
    why = f"wrench #{sample} of the task (a sample or a vertex) cannot be balanced by the contacts"
    return f"{why} ({diagnosis})" if diagnosis else why


def task_quality(program: Program, wrenches: FloatArray) -> TaskQuality:
    """Q = max over samples of σ_min, or −1 (with the first infeasible sample as the peak and the
    reason), or NaN with the reason when the solver failed."""
    return task_qualities([program], wrenches)[0]


def task_qualities(programs: Sequence[Program], wrenches: FloatArray) -> list[TaskQuality]:
    """:func:`task_quality` of each program; the LPs of one shape are solved together."""
    return [
        _quality_of(sigma, len(wrenches), program.diagnosis)
        for program, sigma in zip(programs, sigmas_of(programs, wrenches), strict=True)
    ]


def sigmas_of(programs: Sequence[Program], wrenches: FloatArray) -> list[FloatArray | SolverError]:
    """Each program's σ_min of every wrench (as its ``sigmas``), or the solver's error; the LPs
    of one shape are solved together (:func:`lp_sigmas`). wrenches : (K, 6)"""
    lps = {i: p for i, p in enumerate(programs) if isinstance(p, SigmaProgram)}
    found = dict(zip(lps, lp_sigmas(list(lps.values()), wrenches), strict=True))
    for i, program in enumerate(programs):
        if i not in found:
            try:
                found[i] = program.sigmas(wrenches)
            except SolverError as exc:
                found[i] = exc
    return [found[i] for i in range(len(programs))]


def _quality_of(
    sigma: FloatArray | SolverError, samples: int, diagnosis: str | None
) -> TaskQuality:
    if isinstance(sigma, SolverError):
        return TaskQuality(np.nan, -1, np.full(samples, np.nan), f"not computed: {sigma}")
    infeasible = np.flatnonzero(sigma == INFEASIBLE)
    if len(infeasible):
        k = int(infeasible[0])
        return TaskQuality(INFEASIBLE, k, sigma, unbalanced_reason(k, diagnosis))
    peak = int(np.argmax(sigma))
    return TaskQuality(float(sigma[peak]), peak, sigma)
