"""``grasp score``: saved grasps (a plan.json or a grasps file) scored for a scenario's tasks."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from grasp_cli.model.grasps_file import check_origin, load_grasps, select_grasps
from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.problem import select_tasks, task_samples
from grasp_cli.quality.contacts import contact_sets
from grasp_cli.quality.scoring import score
from grasp_cli.report import score_document, write_score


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
    scn = load_scenario(scenario_path)
    doc = load_grasps(grasps_path)
    warnings = check_origin(doc, scn, grasps_path, scenario_path, force)
    chosen_tasks = select_tasks(task_samples(scn), tasks, scenario_path)
    records = select_grasps(doc, grasps_path, optimal_only, grasp_ids)
    sets = contact_sets(records, scn)
    scored = score(sets, chosen_tasks, detail)
    if metrics:
        from grasp_cli.planning.problem import build_object
        from grasp_cli.quality import metrics as classic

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
