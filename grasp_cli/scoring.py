"""Scoring saved grasps for tasks: qualities, and where each grasp is loaded hardest."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.contact import Friction
from grasp_cli.grasps_file import GraspRecord
from grasp_cli.problem import TaskSamples, contact_params, edge_count
from grasp_cli.quality import Program, programs_for, task_qualities
from grasp_cli.scenario import Scenario

#: a contact limits the grasp when its load is within this fraction of σ
LIMITING = 1e-6


@dataclass(frozen=True)
class ContactSet:
    """A grasp as its contacts: everything the quality needs."""

    id: int | str
    bodies: tuple[str, ...]  # finger name, "palm", or "contact N" when the file names none
    points: FloatArray  # (c, 3)
    normals: FloatArray  # (c, 3) inward
    tangents: FloatArray  # (c, 3) hints for the pyramids' turn
    friction: Friction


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


@dataclass
class Scored:
    """One grasp's qualities (and σ per sample) for each task."""

    id: int | str
    quality: dict[str, float] = field(default_factory=dict)
    sigma: dict[str, FloatArray] = field(default_factory=dict)
    detail: dict[str, PeakDetail] = field(default_factory=dict)
    notes: dict[str, str] = field(default_factory=dict)  # why a quality is −1 or missing
    metrics: dict[str, float] = field(default_factory=dict)  # classic metrics, when asked for


def contact_sets(records: list[GraspRecord], scn: Scenario) -> list[ContactSet]:
    """Contacts and their friction: the record's values, else its body's entry, else the default."""
    out = []
    for record in records:
        mu, limit, edges, torsion, bodies = [], [], [], [], []
        for k, c in enumerate(record.contacts):
            base = contact_params(scn, c.body or "")
            mu.append(base[0] if c.mu is None else c.mu)
            limit.append(base[1] if c.force_limit is None else c.force_limit)
            edges.append(base[2] if c.edges is None else edge_count(c.edges))
            torsion.append(base[3])
            bodies.append(c.body or f"contact {k + 1}")
        normals = np.array([c.normal for c in record.contacts], dtype=np.float64)
        length = np.linalg.norm(normals, axis=1, keepdims=True)
        # Unit to rounding (as in a plan.json) stays bit for bit, so re-scoring is exact.
        normals = np.where(np.abs(length - 1.0) > 1e-14, normals / length, normals)
        tangents = np.array(
            [c.tangent if c.tangent is not None else c.normal for c in record.contacts],
            dtype=np.float64,
        )  # a hint along the normal falls back to the least aligned axis
        out.append(
            ContactSet(
                id=record.id,
                bodies=tuple(bodies),
                points=np.array([c.point for c in record.contacts], dtype=np.float64),
                normals=normals,
                tangents=tangents,
                friction=Friction(
                    np.array(mu), np.array(limit), tuple(edges), tuple(bodies), np.array(torsion)
                ),
            )
        )
    return out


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
    return PeakDetail(peak, time, sigma, forces, normal_forces, loads, limiting)


def score(grasps: list[ContactSet], tasks: list[TaskSamples], detail: bool) -> list[Scored]:
    """Every grasp's quality for every task; with ``detail``, the forces at each peak."""
    programs = programs_for([(g.points, g.normals, g.tangents, g.friction) for g in grasps])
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


@dataclass
class ReportRun:
    """What ``grasp score`` (or ``grasp verify``) did: the document written and where, and any
    warning."""

    document: dict[str, Any]
    paths: dict[str, str]
    warnings: list[str]


def score_file(
    grasps_path: str,
    scenario_path: str,
    tasks: list[str],
    grasp_ids: list[str],
    optimal_only: bool,
    detail: bool,
    force: bool,
    output: str | None,
    metrics: tuple[str, ...] = (),
    torque_length: float | None = None,
) -> ReportRun:
    """Load, check, score and write: the whole of ``grasp score``."""
    from pathlib import Path

    from grasp_cli.grasps_file import check_origin, load_grasps, select_grasps
    from grasp_cli.problem import select_tasks, task_samples
    from grasp_cli.report import score_document, write_score
    from grasp_cli.scenario import load_scenario

    scn = load_scenario(scenario_path)
    doc = load_grasps(grasps_path)
    warnings = check_origin(doc, scn, grasps_path, scenario_path, force)
    chosen_tasks = select_tasks(task_samples(scn), tasks, scenario_path)
    records = select_grasps(doc, grasps_path, optimal_only, grasp_ids)
    sets = contact_sets(records, scn)
    scored = score(sets, chosen_tasks, detail)
    if metrics:
        from grasp_cli import metrics as classic
        from grasp_cli.problem import build_object

        if torque_length is None:
            torque_length = classic.torque_length(build_object(scn)[0])
        values = classic.metrics_of(
            [(s.points, s.normals, s.tangents, s.friction) for s in sets], metrics, torque_length
        )
        for result, found in zip(scored, values, strict=True):
            result.metrics = found
    document = score_document(
        scored,
        chosen_tasks,
        {"name": scn.name, "fingerprint": scn.fingerprint()},
        Path(grasps_path).name,
        {s.id: s.bodies for s in sets},
        torque_length if metrics else None,
    )
    folder = Path(output) if output else Path("grasp-out") / scn.name
    paths = write_score(document, folder)
    return ReportRun(document, {k: str(v) for k, v in paths.items()}, warnings)
