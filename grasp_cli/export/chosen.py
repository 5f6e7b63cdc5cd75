"""What both export formats start from: the plan's grasps to export, each with the postures a
plan in a scene carries, and the frames they are given in."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import InputError
from grasp_cli.model.grasps_file import GraspRecord, GraspsDocument, best_records


@dataclass(frozen=True)
class Exported:
    """One grasp as the formats need it: poses ``T_O_root`` (4, 4) in the plan's units, joints
    by name (the plan's order), its Q for the task (None: it does not balance it)."""

    id: str
    pregrasp: FloatArray
    grasp: FloatArray
    lift: FloatArray
    open: dict[str, float]
    closed: dict[str, float]
    squeeze: dict[str, float]
    quality: float | None


def _pose(entry: dict[str, list[float]] | None) -> FloatArray:
    assert entry is not None
    return np.array(entry["matrix"], dtype=np.float64).reshape(4, 4)


def chosen_grasps(
    doc: GraspsDocument, source: str, fmt: str, task: str | None, top: int | None
) -> tuple[list[Exported], str | None]:
    """The grasps to export: with ``top``, the ``top`` best of ``task`` (or of each task when
    none is named; smallest Q first), else every grasp in the plan's order. Refuses a plan
    without postures, with the way to get them. -> the grasps and the task their Q is of"""
    records: list[GraspRecord] = list(doc.grasps)
    tasks = list(doc.tasks) or sorted({t for r in records for t in r.quality})
    if task is not None and task not in tasks:
        raise InputError(f"{source} has no task {task!r}; its tasks are {tasks}")
    if top is not None:
        records = best_records(records, [task] if task else tasks, top, "quality", source)
    missing = [r.id for r in records if r.pregrasp is None or r.squeeze is None or r.lift is None]
    if missing:
        raise InputError(
            f"{source}: grasp {missing[0]} has no pregrasp, squeeze or lift posture, which "
            f"{fmt} needs: plan the scenario with a scene section (at least scene: {{table: "
            "{normal: [0, 0, 1], rests: true}} for an object on a table, or scene: {approach: "
            "0.1} for one held in the air) and export that plan"
        )
    named = task or (tasks[0] if len(tasks) == 1 else None)
    out = []
    for r in records:
        assert r.pregrasp is not None and r.squeeze is not None and r.lift is not None
        q = r.quality.get(named) if named else None
        out.append(
            Exported(str(r.id), _pose(r.pregrasp.hand_pose), _pose(r.hand_pose),
                     _pose(r.lift.hand_pose), dict(r.pregrasp.joint_positions),
                     dict(r.joint_positions), dict(r.squeeze.joint_positions),
                     None if q is None or q < 0 else float(q))
        )  # fmt: skip
    return out, named
