"""One object of a batch, planned on a worker: the function every backend runs.

The job carries plain data only (the template's YAML data, the object's file, the settings), so it
crosses to a worker process or another machine as it is. The worker renders the object's files and
sends them back; it writes nothing itself, so a worker that dies leaves nothing half-written, and
the outputs need no shared file system (the mesh and the hand's files must be readable on the
worker at the same paths).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from grasp_cli.batch.spec import (
    BatchObject,
    Fit,
    ObjectsModel,
    object_part,
    object_scenario,
    object_scenario_data,
)
from grasp_cli.errors import GraspError
from grasp_cli.model.yaml_source import Marks

#: the statuses of an object in a batch
PLANNED, NO_GRASP, ERROR = "planned", "no_grasp", "error"


@dataclass(frozen=True)
class Job:
    """Everything a worker needs to plan one object."""

    name: str
    path: str  # the mesh file, absolute
    source: str  # as the batch found it (for messages)
    fingerprint: str
    template: dict[str, Any]
    template_marks: Marks
    template_path: str
    objects: dict[str, Any]  # the batch file's objects section (ObjectsModel, dumped)
    best_only: bool
    go_on: bool  # plan even when the estimate says it is large


@dataclass
class Outcome:
    """What a worker sends back: the object's status, its figures and its rendered files."""

    name: str
    status: str
    files: dict[str, str] = field(default_factory=dict)  # file name -> text
    feasible: int | None = None
    optima: dict[str, dict[str, Any]] = field(default_factory=dict)  # task -> optimal, quality
    pieces: int | None = None
    seconds: dict[str, float] = field(default_factory=dict)
    peak_mib: float | None = None
    message: str = ""
    warnings: list[str] = field(default_factory=list)


def plan_object(job: Job) -> Outcome:
    """Plan one object with the template. Never raises for the object's own failures: a broken
    mesh, a decomposition that fails or a bug comes back as an ``error`` outcome with its message.
    """
    from threadpoolctl import threadpool_limits

    outcome = Outcome(name=job.name, status=ERROR)
    with threadpool_limits(limits=1, user_api="blas"), _captured(outcome.warnings):
        try:
            _plan(job, outcome)
        except GraspError as exc:
            outcome.message = str(exc)
        except MemoryError:
            outcome.message = "out of memory: coarsen the template's grid or the mesh settings"
        except Exception as exc:  # a bug: reported per object, the batch goes on
            outcome.message = (
                f"internal error ({type(exc).__name__}: {exc}); this is a bug in grasp: plan "
                "the object's scenario with grasp plan --debug for the traceback and report it"
            )
    if outcome.status == ERROR:
        outcome.files = {}
    outcome.peak_mib = peak_memory_mib()
    return outcome


def _plan(job: Job, outcome: Outcome) -> None:
    from grasp_cli.files import json_text
    from grasp_cli.planning import budget
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.report import grasps_table, plan_document

    started = time.perf_counter()
    model = ObjectsModel.model_validate(job.objects)
    obj = BatchObject(name=job.name, path=Path(job.path), source=job.source)
    scale, shift = placement_of(model, obj.path)
    part = object_part(model, obj, scale, shift)
    scenario = object_scenario(job.template, job.template_marks, job.template_path, part, job.name)
    problem = build_problem(scenario)
    outcome.seconds["decomposition"] = time.perf_counter() - started
    outcome.pieces = len(problem.object.parts)
    budget.check(problem, job.go_on)
    result = plan(problem, best_only=job.best_only, workers=1)
    outcome.seconds["search"] = result.timings["search"]
    outcome.seconds["quality"] = result.timings["quality"]
    document = plan_document(result)
    outcome.files = {
        "scenario.yaml": scenario_text(job, part),
        "plan.json": json_text(document, flat_below=2),
        "grasps.csv": grasps_table(document),
    }
    outcome.feasible = len(result.grasps)
    outcome.optima = {
        name: {"optimal": task["optimal"], "quality": task["quality"]}
        for name, task in document["tasks"].items()
    }
    outcome.status = PLANNED if result.has_optimum else NO_GRASP


def placement_of(
    model: ObjectsModel, path: Path
) -> tuple[float, tuple[float, float, float] | None]:
    """The mesh's scale and, for ``origin: center``, where its origin goes (both need the mesh's
    bounding box, so the mesh is read; a plain scale with the file's origin reads nothing)."""
    from grasp_cli.geometry.mesh import load_vertices_faces

    given = model.scale
    if not isinstance(given, Fit) and model.origin == "file":
        return float(given), None
    vertices, _ = load_vertices_faces(path, 1.0)
    low, high = vertices.min(axis=0), vertices.max(axis=0)
    scale = given.fit / float((high - low).max()) if isinstance(given, Fit) else float(given)
    if model.origin == "file":
        return scale, None
    centre = (low + high) / 2 * scale
    return scale, (0.0 - float(centre[0]), 0.0 - float(centre[1]), 0.0 - float(centre[2]))


def scenario_text(job: Job, part: dict[str, Any]) -> str:
    """The object's scenario as a file: plan it again with ``grasp plan`` (same plan.json), or
    hand it to ``grasp score``, ``verify`` and ``show`` with the plan."""
    data = object_scenario_data(job.template, part, job.name)
    head = (
        f"# The scenario grasp batch planned for {job.source}: the template\n"
        f"# {job.template_path} with its object replaced by this mesh (paths are absolute).\n"
    )
    return head + yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=100)


def peak_memory_mib() -> float | None:
    """This process's peak resident memory so far (Linux), in MiB."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024
    except OSError:  # pragma: no cover - not Linux
        pass
    return None


class _Collect(logging.Handler):
    def __init__(self, into: list[str]) -> None:
        super().__init__(logging.WARNING)
        self.into = into

    def emit(self, record: logging.LogRecord) -> None:
        self.into.append(record.getMessage())


@contextmanager
def _captured(into: list[str]) -> Iterator[None]:
    """The planner's warnings during a job go to the outcome (the client shows them with the
    object's name), not to the worker's stderr."""
    logger = logging.getLogger("grasp_cli")
    handler = _Collect(into)
    logger.addHandler(handler)
    propagate, logger.propagate = logger.propagate, False
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate
