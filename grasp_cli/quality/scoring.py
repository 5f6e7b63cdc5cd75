"""Scoring saved grasps for tasks: qualities, and where each grasp is loaded hardest."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.quality.contacts import ContactSet
from grasp_cli.quality.patches import vertex_forces
from grasp_cli.quality.programs import Program, programs_for
from grasp_cli.quality.sigma import SigmaProgram
from grasp_cli.quality.task import TaskSamples, task_qualities

#: a contact limits the grasp when its load is within this fraction of σ
LIMITING = 1e-6


@dataclass(frozen=True)
class PeakDetail:
    """The contact forces at the sample where σ peaks (one optimal solution of the LP)."""

    sample: int
    time: float | None
    sigma: float
    forces: FloatArray  # (c, 3) contact forces on the object, in O
    normal_forces: FloatArray  # (c,)
    loads: FloatArray  # (c,) normal force / limit
    limiting: tuple[str, ...]  # bodies whose load equals σ
    #: per contact, None for a point or the force at each patch vertex (k, 3); () without patches
    patch_forces: tuple[FloatArray | None, ...] = ()


@dataclass
class Scored:
    """One grasp's qualities (and σ per sample) for each task."""

    id: int | str
    quality: dict[str, float] = field(default_factory=dict)
    sigma: dict[str, FloatArray] = field(default_factory=dict)
    detail: dict[str, PeakDetail] = field(default_factory=dict)
    notes: dict[str, str] = field(default_factory=dict)  # why a quality is −1 or missing
    metrics: dict[str, float] = field(default_factory=dict)  # classic metrics, when asked for


def _peak_detail(program: Program, grasp: ContactSet, task: TaskSamples, peak: int) -> PeakDetail:
    sigma, forces = program.contact_forces(-task.wrenches[peak])
    normal_forces = np.einsum("ij,ij->i", forces, grasp.normals)
    loads = normal_forces / grasp.friction.force_limit
    limiting = tuple(
        b
        for b, load in zip(grasp.bodies, loads, strict=True)
        if sigma > 0 and load >= sigma * (1 - LIMITING)
    )
    time = None if task.times is None else float(task.times[peak])
    patch_forces: tuple[FloatArray | None, ...] = ()
    if grasp.patches and isinstance(program, SigmaProgram):
        _, weights = program.solve_with_weights(-task.wrenches[peak])
        at = vertex_forces(program.edges, weights)
        counts = [1 if p is None else len(p) for p in grasp.patches]
        starts = np.r_[0, np.cumsum(counts)]
        patch_forces = tuple(
            None if p is None else at[starts[i] : starts[i + 1]]
            for i, p in enumerate(grasp.patches)
        )
    return PeakDetail(peak, time, sigma, forces, normal_forces, loads, limiting, patch_forces)


def score(grasps: list[ContactSet], tasks: list[TaskSamples], detail: bool) -> list[Scored]:
    """Every grasp's quality for every task; with ``detail``, the forces at each peak."""
    programs = programs_for(
        [(g.points, g.normals, g.tangents, g.friction) for g in grasps], [g.patches for g in grasps]
    )
    out = [Scored(g.id) for g in grasps]
    for task in tasks:
        found = task_qualities(programs, task.wrenches)
        for grasp, program, result, q in zip(grasps, programs, out, found, strict=True):
            result.quality[task.name] = q.quality
            result.sigma[task.name] = q.sigma
            if q.reason:
                result.notes[task.name] = q.reason
            if detail and q.balanced:
                result.detail[task.name] = _peak_detail(program, grasp, task, q.peak)
    return out
