"""``grasp verify``: planned grasps tested in MuJoCo under their tasks, written to verify.json and
verify.csv."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from grasp_cli import __version__
from grasp_cli.arrays import FloatArray
from grasp_cli.errors import InputError
from grasp_cli.files import json_text, number, write_files
from grasp_cli.model.grasps_file import GraspRecord
from grasp_cli.planning.problem import Problem
from grasp_cli.quality.contacts import ContactSet
from grasp_cli.quality.task import TaskSamples
from grasp_cli.sim.compliance import pads_setting
from grasp_cli.sim.pulls import NAMES, PullTrial, run_pulls
from grasp_cli.sim.scene import Scene, build_scene, hand_frame
from grasp_cli.sim.settings import SimSettings
from grasp_cli.sim.trial import Trial, run_trial

VERIFY_FORMAT = "grasp-verify/1"


@dataclass(frozen=True)
class Case:
    """One grasp to test: its contacts, hand frame H in O (4, 4) and the fingers' β (m,)."""

    record: GraspRecord
    contacts: ContactSet
    pose: FloatArray
    beta: FloatArray


def grasp_cases(
    problem: Problem, records: list[GraspRecord], contacts: list[ContactSet], source: str
) -> list[Case]:
    """Check every grasp carries what the simulator needs (a finite rigid hand pose, every
    finger's β) before anything runs."""
    out = []
    for record, cs in zip(records, contacts, strict=True):
        where = f"{source}: grasp {record.id}"
        if record.hand_pose is None or "matrix" not in record.hand_pose:
            raise InputError(
                f"{where} has no hand_pose: the simulator puts the hand where the plan did "
                "(grasps from grasp plan carry it)"
            )
        values = record.hand_pose["matrix"]
        if len(values) != 16 or not all(math.isfinite(v) for v in values):
            raise InputError(f"{where}: hand_pose.matrix must be 16 finite numbers (a 4×4 pose)")
        pose = np.array(values, dtype=np.float64).reshape(4, 4)
        rotation = pose[:3, :3]
        rigid = np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-6) and np.allclose(
            pose[3], [0.0, 0.0, 0.0, 1.0]
        )
        if not rigid or np.linalg.det(rotation) < 0:
            raise InputError(f"{where}: hand_pose.matrix is not a rigid transform (a rotation)")
        names = problem.hand.finger_names
        missing = [n for n in names if n not in record.joints]
        if missing:
            raise InputError(f"{where} gives no β for finger {', '.join(missing)} (joints)")
        beta = np.array([record.joints[n] for n in names], dtype=np.float64)
        if not np.all(np.isfinite(beta)):
            raise InputError(f"{where}: its joints must be finite numbers")
        out.append(Case(record, cs, hand_frame(problem.hand, pose), beta))
    return out


@dataclass(frozen=True)
class Result:
    """One grasp under one task: the planned quality and what the simulator showed."""

    grasp: int | str
    task: str
    quality: float
    trial: Trial


def _verify_grasp(
    payload: tuple[Problem, list[Case], SimSettings, dict[tuple[int, str], float]],
    item: tuple[int, list[TaskSamples]],
) -> tuple[list[Result], dict[str, float]]:
    """One grasp under each of its tasks (its model is built once)."""
    problem, cases, settings, qualities = payload
    index, tasks = item
    case = cases[index]
    scene = build_scene(problem, case.contacts, case.pose, case.beta, settings)
    results = [
        Result(
            case.record.id,
            task.name,
            qualities[(index, task.name)],
            run_trial(scene, task, settings, task.gravity),
        )
        for task in tasks
    ]
    return results, {"mass": scene.mass, "size": scene.size}


def verify(
    problem: Problem,
    cases: list[Case],
    pairs: list[tuple[int, TaskSamples]],
    settings: SimSettings,
    qualities: dict[tuple[int, str], float],
    advance: Callable[[int], None] = lambda n: None,
    workers: int | None = None,
) -> tuple[list[Result], dict[str, float]]:
    """Run each (case index, task) pair, in order, grasps spread over ``workers`` processes
    (default: the cores, when there is more than one grasp).
    returns the results and the object's simulated mass and size"""
    from grasp_cli.parallel import available_cores, ordered_map

    groups: dict[int, list[TaskSamples]] = {}
    for index, task in pairs:
        groups.setdefault(index, []).append(task)
    items = list(groups.items())
    if workers is None:
        workers = available_cores() if len(items) > 1 else 1
    results: list[Result] = []
    facts: dict[str, float] = {}
    payload = (problem, cases, settings, qualities)
    for found, measured in ordered_map(_verify_grasp, payload, items, workers):
        results += found
        facts = measured  # the same object in every grasp's model
        advance(len(found))
    return results, facts


def _pull_grasp(
    payload: tuple[Problem, list[Case], SimSettings], index: int
) -> tuple[PullTrial, Scene]:
    """One grasp under the pulls protocol."""
    problem, cases, settings = payload
    case = cases[index]
    assert settings.pulls is not None
    scene = build_scene(problem, case.contacts, case.pose, case.beta, settings, settings.pulls,
                        case.record.joint_positions or None)  # fmt: skip
    return run_pulls(scene, settings.pulls), scene


def verify_pulls(
    problem: Problem,
    cases: list[Case],
    settings: SimSettings,
    advance: Callable[[int], None] = lambda n: None,
    workers: int | None = None,
) -> list[tuple[PullTrial, float | None, float]]:
    """Every case under the pulls protocol, in order, over ``workers`` processes.
    returns per case the trial, its grip (the least contact's share of its limit) and the
    object's simulated mass (kg)"""
    from grasp_cli.parallel import available_cores, ordered_map

    if workers is None:
        workers = available_cores() if len(cases) > 1 else 1
    out = []
    payload = (problem, cases, settings)
    for trial, scene in ordered_map(_pull_grasp, payload, list(range(len(cases))), workers):
        out.append((trial, scene.grip, scene.mass))
        advance(1)
    return out


def pulls_document(
    cases: list[Case],
    found: list[tuple[PullTrial, float | None, float]],
    settings: SimSettings,
    scenario: dict[str, str],
    source: str,
) -> dict[str, Any]:
    """The content of verify.json under the pulls protocol (SI units, as the protocol's)."""
    import mujoco

    assert settings.pulls is not None
    pulls = settings.pulls
    mass = found[0][2] if found else None
    entries = []
    for case, (trial, grip, _) in zip(cases, found, strict=True):
        record = case.record
        entry: dict[str, Any] = {
            "grasp": record.id,
            "quality": {k: None if v is None else number(v) for k, v in record.quality.items()},
        }
        for name in ("robust_quality", "robust_share"):
            values = getattr(record, name)
            if values:
                entry[name] = {k: None if v is None else number(v) for k, v in values.items()}
        entry |= {
            "held": trial.held,
            "failed": trial.failed,
            "grip": None if grip is None else number(grip),
            "pulls": [
                {
                    "direction": p.direction,
                    "held": p.held,
                    "displacement": number(p.displacement),
                    "rotation": number(p.rotation),
                    "steps": p.steps,
                }
                for p in trial.pulls
            ],
        }
        entries.append(entry)
    held = sum(1 for trial, _, _ in found if trial.held)
    return {
        "format": VERIFY_FORMAT,
        "generator": f"grasp {__version__}",
        "protocol": "pulls",
        "scenario": scenario,
        "grasps_file": source,
        "simulator": {"engine": "MuJoCo", "version": mujoco.__version__},
        "settings": {k: number(v) if isinstance(v, float) else v for k, v in asdict(pulls).items()}
        | {
            "units": {"length": "m", "force": "N", "mass": "kg", "time": "s", "angle": "rad"},
            "simulated_mass": None if mass is None else number(mass),
            "pull_force": None if mass is None else number(pulls.acceleration * mass),
            "directions": list(NAMES),
            "gravity": False,
        }
        | pads_setting(settings.pads),
        "summary": {"grasps": len(found), "held": held},
        "results": entries,
    }


def pulls_table(document: dict[str, Any]) -> str:
    """verify.csv under the pulls protocol: one row per grasp."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    rows = document["results"]
    tasks = list(rows[0]["quality"]) if rows else []
    robust = [t for t in tasks if rows and "robust_quality" in rows[0]]
    writer.writerow(
        [
            "grasp",
            "held",
            "failed",
            "grip",
            *(f"quality_{t}" for t in tasks),
            *(f"robust_quality_{t}" for t in robust),
            *(f"displacement_{d}" for d in NAMES),
            *(f"rotation_{d}" for d in NAMES),
        ]
    )
    for r in rows:
        writer.writerow(
            [
                r["grasp"],
                "true" if r["held"] else "false",
                r["failed"] or "",
                _cell(r["grip"]),
                *(_cell(r["quality"].get(t)) for t in tasks),
                *(_cell(r["robust_quality"].get(t)) for t in robust),
                *(repr(p["displacement"]) for p in r["pulls"]),
                *(repr(p["rotation"]) for p in r["pulls"]),
            ]
        )
    return buffer.getvalue()


def _cell(value: float | None) -> str:
    return "" if value is None else repr(value)


def verify_document(
    results: list[Result],
    settings: SimSettings,
    units: dict[str, str],
    facts: dict[str, float],
    scenario: dict[str, str],
    source: str,
) -> dict[str, Any]:
    """The content of verify.json: lengths in the scenario's unit, and relative to the size."""
    import mujoco

    size = facts.get("size", 0.0)
    scale = settings.length_scale
    entries = []
    for r in results:
        t = r.trial
        entries.append(
            {
                "grasp": r.grasp,
                "task": r.task,
                "quality": number(r.quality),
                "held": t.held,
                "displacement": number(t.displacement / scale),
                "relative_displacement": number(t.displacement / size) if size else None,
                "rotation": number(t.rotation),
                "slip_sample": t.slip_sample,
                "settled": t.settled,
                "settled_displacement": number(t.settled_displacement / scale),
                "steps": t.steps,
            }
        )
    held = sum(1 for r in results if r.trial.held)
    return {
        "format": VERIFY_FORMAT,
        "generator": f"grasp {__version__}",
        "scenario": scenario,
        "grasps_file": source,
        "simulator": {"engine": "MuJoCo", "version": mujoco.__version__},
        "settings": {k: v for k, v in asdict(settings).items() if k != "pulls"}
        | {
            "units": units,
            "object_size": number(size / scale) if size else None,
            "object_mass": number(facts["mass"]) if "mass" in facts else None,
            "held_if": {
                "displacement": number(settings.displacement * size / scale) if size else None,
                "rotation": number(settings.rotation),
            },
        },
        "summary": {"trials": len(results), "held": held},
        "results": entries,
    }


def verify_table(document: dict[str, Any]) -> str:
    """verify.csv: one row per grasp and task."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    columns = [
        "grasp",
        "task",
        "quality",
        "held",
        "displacement",
        "rotation",
        "slip_sample",
        "settled",
    ]
    writer.writerow(columns)
    for r in document["results"]:
        writer.writerow(
            [
                r["grasp"],
                r["task"],
                repr(r["quality"]),
                "true" if r["held"] else "false",
                repr(r["displacement"]),
                repr(r["rotation"]),
                "" if r["slip_sample"] is None else r["slip_sample"],
                "true" if r["settled"] else "false",
            ]
        )
    return buffer.getvalue()


def write_verify(
    document: dict[str, Any], directory: Path, table: str | None = None
) -> dict[str, Path]:
    """Write verify.json and verify.csv (``table``, or the tasks' or pulls' table of the
    document) into ``directory``."""
    if table is None:
        pulls = document.get("protocol") == "pulls"
        table = pulls_table(document) if pulls else verify_table(document)
    return write_files(
        directory,
        {
            "verify": ("verify.json", json_text(document, flat_below=2)),
            "table": ("verify.csv", table),
        },
    )


def safe_name(name: str) -> str:
    """A file-name-safe form of a grasp id or task name."""
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
