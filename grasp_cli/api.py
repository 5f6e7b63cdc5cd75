"""The Python API: scenarios, plans, scores, simulator checks and exports as objects.

    import grasp_cli
    plan = grasp_cli.plan("scenarios/gripper.yaml")
    best = plan.best("lift")
    best.hand_pose          # (4, 4) numpy array: the hand's root link in the object frame
    best.joint_positions    # {"finger_joint1": 0.0067, ...}
    best.quality["lift"]

Each function does what its command does, through the same code (the commands add progress bars,
tables and files): :func:`plan` is ``grasp plan`` without writing (``PlanResult.write`` writes
plan.json and grasps.csv, the same bytes), :func:`score` ``grasp score``, :func:`verify`
``grasp verify``, :func:`export` ``grasp export``. A scenario comes from a file, from a mapping
built in code (its files relative to ``base_dir``), or is a :class:`Scenario` already loaded; a
plan from a :class:`PlanResult` or a plan.json. Errors are :class:`grasp_cli.errors.GraspError`
with the fix in the message, as the commands print them.
"""

from __future__ import annotations

import json
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.files import write_atomic

if TYPE_CHECKING:
    from grasp_cli.commands.session import SavedGrasps
    from grasp_cli.model.scenario import Scenario
    from grasp_cli.planning.planner import Plan


@dataclass(frozen=True)
class Posture:
    """A posture of a plan in a scene: the root link's pose (4, 4) and the joints it sets."""

    hand_pose: FloatArray | None
    joint_positions: dict[str, float]


@dataclass(frozen=True)
class PlannedGrasp:
    """One grasp as plan.json holds it (the same values): ``hand_pose`` the root link in the
    object frame (4, 4), every joint by name, Q per task (None where it was pruned or does not
    balance it), the contacts as plan.json lists them, and in a scene the postures."""

    id: int | str
    hand_pose: FloatArray
    joint_positions: dict[str, float]
    quality: dict[str, float | None]
    contacts: list[dict[str, Any]]
    fingers: dict[str, str]
    pregrasp: Posture | None = None
    squeeze: Posture | None = None
    lift: Posture | None = None
    entry: dict[str, Any] = field(default_factory=dict, repr=False)


@dataclass(frozen=True)
class PlanResult:
    """A plan: its grasps in plan.json's order, each task's optimum (a grasp id, or None), and
    plan.json's whole content (``document``)."""

    grasps: list[PlannedGrasp]
    optimal: dict[str, int | str | None]
    document: dict[str, Any]
    plan: Plan | None = field(default=None, repr=False)

    def best(self, task: str) -> PlannedGrasp:
        """The task's optimum. Raises KeyError for an unknown task, LookupError when no grasp
        balances it."""
        chosen = self.optimal[task]
        if chosen is None:
            raise LookupError(f"no grasp of this plan balances task {task!r}")
        return next(g for g in self.grasps if g.id == chosen)

    def write(self, folder: str | Path) -> dict[str, Path]:
        """plan.json and grasps.csv into ``folder``, as ``grasp plan`` writes them."""
        from grasp_cli.report import write_plan_document

        return write_plan_document(self.document, Path(folder))


def load_scenario(
    source: str | Path | Mapping[str, Any] | Scenario, base_dir: str | Path | None = None
) -> Scenario:
    """A scenario from a YAML file, or from a mapping with the file's layout (``base_dir``: where
    its mesh and URDF files are found; default the working folder). Raises ScenarioError with
    every problem, located."""
    from grasp_cli.model.scenario import Scenario, load_scenario, parse_scenario

    if isinstance(source, Scenario):
        return source
    if isinstance(source, Mapping):
        data = json.loads(json.dumps(_meshes_on_disk(source)))  # plain types, as YAML gives
        base = Path(base_dir).resolve() if base_dir is not None else None
        return parse_scenario(data, {}, "<scenario in code>", base)
    return load_scenario(source)


def _meshes_on_disk(source: Mapping[str, Any]) -> dict[str, Any]:
    """The mapping with every mesh part given in memory (``mesh``: a trimesh mesh, or a pair
    of vertices (n, 3) and faces (m, 3)) written to a file named by its content, in the
    temporary folder, and named by ``file`` instead: the planner reads meshes from files (and
    caches their decompositions by content)."""
    import hashlib
    import tempfile

    data = dict(source)
    obj = dict(data.get("object") or {})
    parts = []
    for part in obj.get("parts") or []:
        part = dict(part)
        mesh = part.pop("mesh", None)
        if mesh is not None:
            import trimesh

            if not isinstance(mesh, trimesh.Trimesh):
                vertices, faces = mesh
                mesh = trimesh.Trimesh(np.asarray(vertices), np.asarray(faces), process=False)
            blob = mesh.export(file_type="stl")
            assert isinstance(blob, bytes)  # binary STL, as a mesh saved from trimesh is
            folder = Path(tempfile.gettempdir()) / "grasp-meshes"
            folder.mkdir(exist_ok=True)
            path = folder / f"{hashlib.sha256(blob).hexdigest()[:24]}.stl"
            if not path.exists():
                write_atomic(path, blob)
            part["file"] = str(path)
        parts.append(part)
    if parts:
        data["object"] = obj | {"parts": parts}
    return data


def plan(
    scenario: str | Path | Mapping[str, Any] | Scenario,
    *,
    best_only: bool = False,
    robust: bool = False,
    metrics: tuple[str, ...] = (),
    coupling_tolerance: float | None = None,
) -> PlanResult:
    """Every feasible grasp of the scenario, scored for each task (``grasp plan``)."""
    from grasp_cli.planning.planner import plan as run_plan
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.report import plan_document

    scn = load_scenario(scenario)
    problem = build_problem(scn, coupling_tolerance, robust=robust)
    found = run_plan(problem, best_only=best_only, metrics=metrics)
    return _result(plan_document(found), found)


def load_plan(path: str | Path) -> PlanResult:
    """A plan.json written by ``grasp plan`` (or :meth:`PlanResult.write`)."""
    return _result(json.loads(Path(path).read_text()), None)


def score(
    grasps: str | Path | PlanResult,
    scenario: str | Path | Mapping[str, Any] | Scenario,
    *,
    tasks: tuple[str, ...] = (),
    force: bool = False,
) -> dict[str, Any]:
    """Saved grasps scored for the scenario's tasks (``grasp score``): score.json's content."""
    from grasp_cli.commands.score import score_file

    with tempfile.TemporaryDirectory() as out:
        return score_file(_saved(grasps, scenario, force), list(tasks), [], False, False,
                          out).document  # fmt: skip


def verify(
    grasps: str | Path | PlanResult,
    scenario: str | Path | Mapping[str, Any] | Scenario,
    *,
    protocol: str = "pulls",
    tasks: tuple[str, ...] = (),
    top: int | None = None,
    force: bool = False,
) -> dict[str, Any]:
    """Grasps tested in MuJoCo (``grasp verify``, ``protocol`` "tasks", "pulls" or "lift"):
    verify.json's content."""
    from grasp_cli.commands.verify import verify_grasps
    from grasp_cli.planning.problem import build_problem

    saved = _saved(grasps, scenario, force)
    problem = build_problem(saved.scenario)
    with tempfile.TemporaryDirectory() as out:
        return verify_grasps(saved.scenario, problem, saved.document, saved.source, list(tasks),
                             [], False, out, protocol=protocol, top=top).document  # fmt: skip


def export(
    grasps: str | Path | PlanResult,
    scenario: str | Path | Mapping[str, Any] | Scenario,
    fmt: str,
    output: str | Path,
    *,
    task: str | None = None,
    top: int | None = None,
    force: bool = False,
) -> dict[str, Path]:
    """A plan's grasps in a peer's format (``grasp export``): ``dexgraspbench`` (a ``.npy``
    per grasp and ``joints.json``) or ``moveit`` (``grasps.yaml``), written into ``output``;
    -> the files by name."""
    from grasp_cli.export.files import export_files
    from grasp_cli.files import write_files

    saved = _saved(grasps, scenario, force)
    files = export_files(saved.scenario, saved.document, saved.source, fmt, task, top)
    return write_files(Path(output), {name: (name, data) for name, data in files.items()})


def _result(document: dict[str, Any], found: Plan | None) -> PlanResult:
    def pose(entry: dict[str, Any] | None) -> FloatArray | None:
        if entry is None:
            return None
        return np.array(entry["matrix"], dtype=np.float64).reshape(4, 4)

    def posture(entry: dict[str, Any] | None) -> Posture | None:
        if entry is None:
            return None
        return Posture(pose(entry.get("hand_pose")), dict(entry.get("joint_positions", {})))

    grasps = []
    for g in document["grasps"]:
        hand_pose = pose(g.get("hand_pose"))
        grasps.append(
            PlannedGrasp(g["id"], hand_pose if hand_pose is not None else np.eye(4),
                         dict(g.get("joint_positions", {})), dict(g.get("quality", {})),
                         list(g["contacts"]), dict(g.get("fingers", {})),
                         posture(g.get("pregrasp")), posture(g.get("squeeze")),
                         posture(g.get("lift")), g)
        )  # fmt: skip
    optimal = {name: t.get("optimal") for name, t in document.get("tasks", {}).items()}
    return PlanResult(grasps, optimal, document, found)


def _saved(grasps: str | Path | PlanResult, scenario: Any, force: bool) -> SavedGrasps:
    """The grasps (a plan in memory, or a plan.json or grasps file) with the scenario they are
    used with, checked to have been made for it (unless ``force``)."""
    from grasp_cli.commands.session import SavedGrasps
    from grasp_cli.model.grasps_file import GraspsDocument, check_origin, load_grasps

    scn = load_scenario(scenario)
    if isinstance(grasps, PlanResult):
        doc, source = GraspsDocument.model_validate(grasps.document), "<plan in memory>"
    else:
        doc, source = load_grasps(grasps), str(grasps)
    return SavedGrasps(scn, doc, source, check_origin(doc, scn, source, scn.source, force))
