"""Reports: ``plan.json`` and ``grasps.csv``, written atomically and deterministically.

Same input, same bytes: nothing time-dependent goes into these files, keys keep a fixed order, and
floats are written in full (shortest round-trip form), so a saved grasp re-scores to the same value.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from grasp_cli import __version__
from grasp_cli.arrays import FloatArray
from grasp_cli.files import json_text, number, write_files
from grasp_cli.geometry.transforms import quaternion_from_matrix
from grasp_cli.planning.planner import Plan
from grasp_cli.planning.postures import Postures
from grasp_cli.quality.optimal import best_of
from grasp_cli.quality.scoring import PeakDetail, Scored
from grasp_cli.quality.task import TaskSamples
from grasp_cli.search.borderline import DECISIONS
from grasp_cli.search.feasible import Grasp
from grasp_cli.search.scene import CHECKS as SCENE_CHECKS
from grasp_cli.tolerances import tol

if TYPE_CHECKING:
    from grasp_cli.planning.robustness import RobustSelection

FORMAT = "grasp-plan/1"
SCORE_FORMAT = "grasp-score/1"


def _vector(v: Any) -> list[float]:
    """Plain floats, as :func:`number` makes them (adding +0.0 turns −0 into 0, nothing else)."""
    values: list[float] = (np.asarray(v, dtype=np.float64).ravel() + 0.0).tolist()
    return values


def _contact_rows(grasps: list[Grasp]) -> Iterator[tuple[list[list[float]], ...]]:
    """Each grasp's contact points, normals and tangents as plain floats (as :func:`_vector`
    makes them), converted for all grasps at once."""
    if not grasps:
        return
    ends = np.cumsum([len(g.points) for g in grasps])
    columns = [
        (np.concatenate([getattr(g, name) for g in grasps]) + 0.0).tolist()
        for name in ("points", "normals", "tangents")
    ]
    for start, stop in zip(np.r_[0, ends[:-1]].tolist(), ends.tolist(), strict=True):
        yield tuple(rows[start:stop] for rows in columns)


def plan_document(plan: Plan) -> dict[str, Any]:
    """The content of ``plan.json``."""
    problem = plan.problem
    return {
        "format": FORMAT,
        "generator": f"grasp {__version__}",
        "scenario": {"name": problem.name, "fingerprint": problem.fingerprint},
        "settings": _settings(plan),
        "search": _search_entry(plan),
        "tasks": _task_entries(plan),
        "grasps": _grasp_entries(plan),
    } | ({"warnings": plan.warnings} if plan.warnings else {})


def _grasp_entries(plan: Plan) -> list[dict[str, Any]]:
    """Every grasp's entry: contacts, pose, joints, quality per task (or its bound)."""
    problem = plan.problem
    names = problem.hand.finger_names
    grasps = []
    contacts = _contact_rows(plan.grasps)
    for index, grasp in enumerate(plan.grasps):
        entry = _grasp_entry(grasp, names, next(contacts))
        if plan.postures:
            entry |= _posture_entry(plan.postures[index])
        quality: dict[str, float | None] = {}
        bounds: dict[str, float] = {}
        notes: dict[str, str] = {}
        for task, sel in plan.selections.items():
            if index in sel.qualities:
                result = sel.qualities[index]
                quality[task] = None if np.isnan(result.quality) else number(result.quality)
                if result.reason:
                    notes[task] = result.reason
            else:
                quality[task] = None
                bounds[task] = number(sel.lower_bounds[index])
        entry["quality"] = quality
        if bounds:
            entry["lower_bound"] = bounds
        if notes:
            entry["notes"] = notes
        if plan.metrics:
            entry["metrics"] = {k: number(v) for k, v in plan.metrics[index].items()}
        if plan.robust is not None:
            entry |= _robust_entry(plan.robust, index)
        grasps.append(entry)
    return grasps


def _posture_entry(p: Postures) -> dict[str, Any]:
    """A grasp's postures in a scene (planning/postures.py)."""
    return {
        "pregrasp": {
            "hand_pose": pose_entry(p.pregrasp_pose),
            "joint_positions": {k: number(v) for k, v in p.pregrasp_joints.items()},
        },
        "squeeze": {
            "joint_positions": {k: number(v) for k, v in p.squeeze_joints.items()},
            "grip": number(p.grip),
        },
        "lift": {"hand_pose": pose_entry(p.lift_pose)},
    }


def _task_entries(plan: Plan) -> dict[str, Any]:
    """Each task's optimum and counts (and its robust optimum)."""
    problem = plan.problem
    tasks = {}
    for samples in problem.tasks:
        sel = plan.selections[samples.name]
        best = None if sel.optimal is None else plan.grasps[sel.optimal]
        tasks[samples.name] = {
            "kind": samples.kind,
            "samples": len(samples.wrenches),
            "optimal": None if best is None else best.id,
            "quality": None if sel.quality is None else number(sel.quality),
            "peak_sample": None if sel.optimal is None else sel.qualities[sel.optimal].peak,
            "balanced": sum(1 for q in sel.qualities.values() if q.balanced),
            "pruned": len(sel.lower_bounds),
        }
        if plan.robust is not None:
            rob = plan.robust[samples.name]
            tasks[samples.name] |= {
                "robust_optimal": None if rob.optimal is None else plan.grasps[rob.optimal].id,
                "robust_quality": None if rob.quality is None else number(rob.quality),
                "robust_balanced": sum(1 for q in rob.qualities.values() if q.balanced),
                "robust_pruned": len(rob.lower_bounds),
            }
    return tasks


def _settings(plan: Plan) -> dict[str, Any]:
    """The settings the plan was made with."""
    problem = plan.problem
    settings: dict[str, Any] = {
        "coupling_tolerance": number(problem.hand.coupling.tolerance),
        "joint_samples": problem.joint_samples,
        "best_only": plan.best_only,
        "collision_tolerance": number(problem.hand.collision_tolerance),
    }
    if plan.torque_length is not None:
        settings["metrics"] = metrics_settings(plan.torque_length)
    if problem.scene.any():  # the plane as planned (rests: at the object's lowest)
        scene = problem.scene
        entry: dict[str, Any] = {}
        if scene.table is not None:
            entry["table"] = {"normal": _vector(scene.table.normal),
                              "height": number(scene.table.height)}  # fmt: skip
        if scene.bodies is not None:
            entry["bodies"] = [p.name for p in scene.bodies.parts]
        if scene.pregrasp is not None:
            fingers = problem.hand.fingers
            entry["pregrasp"] = {
                f.name: number(b) for f, b in zip(fingers, scene.pregrasp, strict=True)
            }
        thinned = [
            {"family": i, "directions": f.thinned[0], "of": f.thinned[1]}
            for i, f in enumerate(problem.families)
            if f.thinned is not None
        ]
        if thinned:  # near-uniform directions spread over those the table leaves a way in
            entry["reachable_directions"] = thinned
        settings["scene"] = entry | {"approach": number(scene.approach),
                                     "lift": number(scene.lift)}  # fmt: skip
    if problem.robustness is not None:
        settings["robustness"] = {
            k: number(v) if isinstance(v, float) else v
            for k, v in problem.robustness.entry().items()
        }
    if problem.meshes:  # what each mesh part became: its size, pieces, the hull reduction's error
        settings["meshes"] = {
            name: {k: number(v) if isinstance(v, float) else v for k, v in report.entry().items()}
            for name, report in problem.meshes.items()
        }
    return settings


def _search_entry(plan: Plan) -> dict[str, Any]:
    """What the search tried and ruled out."""
    problem = plan.problem
    s = plan.stats
    search: dict[str, Any] = {
        "placements": s.placements,
        "placements_all_fingers_touch": s.placements_all_fingers_touch,
        "root_combinations": s.combinations,
        "feasible_grasps": s.feasible,
        "roots_not_facing": s.roots_rejected_facing,
    }
    if problem.surfaces:  # roots on the model whose finger met no true surface
        search["roots_off_the_mesh"] = s.roots_off_the_mesh
    if problem.recentre:  # near misses of coupled fingers that re-centring made grasps
        search["recentred"] = s.recentred
    search |= {
        "rejected_for_collision": s.collisions.rejected,
        "collisions_by_body": dict(sorted(s.collisions.by_body.items())),
    }
    if problem.scene.any():  # clear of the object, ruled out by the scene (search/scene.py)
        search["rejected_by_scene"] = {
            check: s.scene.by_body.get(check, 0) for check in SCENE_CHECKS
        }
    if problem.refine is not None:  # what each round of search.refine added (in placements)
        r = problem.refine
        search["refined"] = {
            "quality": number(r.quality),
            "tasks": list(r.tasks) or [t.name for t in problem.tasks],
            "directions": r.directions,
            "rounds": [
                {
                    "angle": number(x.angle),
                    "around": x.around,
                    "placements": x.placements,
                    "feasible_grasps": x.grasps,
                    "carrying": x.carrying,
                }
                for x in plan.refined
            ],
        }
    search |= {
        "borderline": {  # decisions within rounding of their thresholds (search/borderline.py)
            "relative_distance": number(tol.borderline),
            "decisions": {
                d: s.borderline.get(d, 0)
                for d in DECISIONS
                if d != "first_link" or problem.hand.touch.links
            },  # fmt: skip
            "placements": [b.entry() for b in s.borderline_placements],
        },
    }
    return search


def _robust_entry(robust: dict[str, RobustSelection], index: int) -> dict[str, Any]:
    """A grasp's robust qualities per task (null where pruned, with the lower bound instead;
    −1 where some perturbation fails, with the reason), and the share of its perturbed poses
    (the planned one included) at which it forms and balances the task."""
    quality: dict[str, float | None] = {}
    share: dict[str, float | None] = {}
    bounds: dict[str, float] = {}
    notes: dict[str, str] = {}
    for task, sel in robust.items():
        result = sel.qualities.get(index)
        if result is None:
            quality[task] = share[task] = None
            bounds[task] = number(sel.lower_bounds[index])
            continue
        quality[task] = None if np.isnan(result.quality) else number(result.quality)
        share[task] = number(result.share)
        if result.reason:
            notes[task] = result.reason
    entry: dict[str, Any] = {"robust_quality": quality, "robust_share": share}
    if bounds:
        entry["robust_lower_bound"] = bounds
    if notes:
        entry["robust_notes"] = notes
    return entry


def metrics_settings(length: float) -> dict[str, Any]:
    """How the classic metrics were computed (their torque scale), for a report."""
    from grasp_cli.quality.friction import EXACT_EDGES

    return {"torque_length": number(length), "edges_for_exact_cones": EXACT_EDGES}


def _metric_names(grasps: list[dict[str, Any]]) -> list[str]:
    return list(grasps[0].get("metrics", {})) if grasps else []


def pose_entry(matrix: FloatArray) -> dict[str, list[float]]:
    """A rigid pose as ``matrix`` (4×4, row-major), ``position`` and ``quaternion`` [w, x, y, z]
    (w ≥ 0)."""
    q = quaternion_from_matrix(matrix[:3, :3])
    return {"matrix": _vector(matrix), "position": _vector(matrix[:3, 3]), "quaternion": _vector(q)}


def _grasp_entry(
    grasp: Grasp, finger_names: list[str], contacts: tuple[list[list[float]], ...]
) -> dict[str, Any]:
    entries: list[dict[str, Any]] = [
        {"body": body, "part": part, "point": p, "normal": n, "tangent": o}
        for body, part, p, n, o in zip(grasp.bodies, grasp.parts, *contacts, strict=True)
    ]
    for contact, link in zip(entries, grasp.links, strict=False):
        contact["link"] = link
    for contact, patch in zip(entries, grasp.patches, strict=False):
        if patch is not None:
            contact["patch"] = (np.asarray(patch, dtype=np.float64) + 0.0).tolist()
    entry: dict[str, Any] = {
        "id": grasp.id,
        "placement": {k: number(v) for k, v in grasp.placement.items()},
    }
    if grasp.shift is not None:
        entry["shift"] = _vector(grasp.shift)
    return entry | {
        "joints": {n: number(b) for n, b in zip(finger_names, grasp.beta, strict=True)},
        "fingers": dict(
            zip(finger_names, grasp.stands or ("touch",) * len(finger_names), strict=True)
        ),  # fmt: skip
        "hand_pose": pose_entry(grasp.hand_pose),
        "joint_positions": {k: number(v) for k, v in grasp.joint_positions.items()},
        "contacts": entries,
    }


def grasps_table(document: dict[str, Any]) -> str:
    """``grasps.csv``: a row per grasp; placement parameters, joints, then a quality per task."""
    grasps = document["grasps"]
    params: list[str] = []
    for g in grasps:
        params += [k for k in g["placement"] if k not in params]
    joints = list(grasps[0]["joints"]) if grasps else []
    named = list(grasps[0]["joint_positions"]) if grasps else []
    tasks = list(document["tasks"])
    pruned = any("lower_bound" in g for g in grasps)
    pose = ["x", "y", "z", "qw", "qx", "qy", "qz"]
    header = [
        "id",
        *params,
        *(f"beta_{j}" for j in joints),
        *(f"hand_{c}" for c in pose),
        *(f"joint_{j}" for j in named),
        *(f"quality_{t}" for t in tasks),
    ]
    if pruned:
        header += [f"lower_bound_{t}" for t in tasks]
    robust = bool(grasps) and "robust_quality" in grasps[0]
    robust_pruned = any("robust_lower_bound" in g for g in grasps)
    if robust:
        header += [f"robust_quality_{t}" for t in tasks]
        header += [f"robust_share_{t}" for t in tasks]
    if robust_pruned:
        header += [f"robust_lower_bound_{t}" for t in tasks]
    metrics = _metric_names(grasps)
    header += [f"metric_{m}" for m in metrics]
    patched = _patched_bodies(grasps)
    header += [f"patch_{b}" for b in patched]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for g in grasps:
        row: list[Any] = [g["id"]]
        row += [_cell(g["placement"].get(p)) for p in params]
        row += [_cell(g["joints"][j]) for j in joints]
        row += [_cell(v) for v in g["hand_pose"]["position"] + g["hand_pose"]["quaternion"]]
        row += [_cell(g["joint_positions"][j]) for j in named]
        row += [_cell(g["quality"][t]) for t in tasks]
        if pruned:
            row += [_cell(g.get("lower_bound", {}).get(t)) for t in tasks]
        if robust:
            row += [_cell(g["robust_quality"][t]) for t in tasks]
            row += [_cell(g["robust_share"][t]) for t in tasks]
        if robust_pruned:
            row += [_cell(g.get("robust_lower_bound", {}).get(t)) for t in tasks]
        row += [_cell(g["metrics"][m]) for m in metrics]
        if patched:
            vertices = {c["body"]: len(c.get("patch", ())) for c in g["contacts"]}
            row += [str(vertices.get(b, 0)) for b in patched]
        writer.writerow(row)
    return buffer.getvalue()


def _patched_bodies(grasps: list[dict[str, Any]]) -> list[str]:
    """The bodies that make a contact patch in some grasp, in the order first met (each gets a
    column: its patch's vertex count, 0 for a point contact)."""
    out: list[str] = []
    for g in grasps:
        out += [c["body"] for c in g["contacts"] if "patch" in c and c["body"] not in out]
    return out


def _cell(value: float | None) -> str:
    return "" if value is None else repr(value)


def write_plan(plan: Plan, directory: Path) -> dict[str, Path]:
    """Write ``plan.json`` and ``grasps.csv`` into ``directory``; return their paths."""
    return write_plan_document(plan_document(plan), directory)


def write_plan_document(document: dict[str, Any], directory: Path) -> dict[str, Path]:
    """plan.json and grasps.csv of a plan's document (:func:`plan_document`) into
    ``directory``."""
    return write_files(
        directory,
        {
            "plan": ("plan.json", json_text(document, flat_below=2)),
            "grasps": ("grasps.csv", grasps_table(document)),
        },
    )


def score_document(
    scored: list[Scored],
    tasks: list[TaskSamples],
    scenario: dict[str, str],
    source: str,
    bodies: dict[int | str, tuple[str, ...]],
    torque_length: float | None = None,
) -> dict[str, Any]:
    """The content of ``score.json``."""
    summary = {}
    for task in tasks:
        best = best_of([s.quality[task.name] for s in scored])
        summary[task.name] = {
            "kind": task.kind,
            "samples": len(task.wrenches),
            "best": None if best is None else scored[best].id,
            "quality": None if best is None else number(scored[best].quality[task.name]),
        }
    grasps = []
    for s in scored:
        entry: dict[str, Any] = {
            "id": s.id,
            "quality": {k: number(v) for k, v in s.quality.items()},
        }
        if s.metrics:
            entry["metrics"] = {k: number(v) for k, v in s.metrics.items()}
        if s.detail:
            entry["detail"] = {
                name: {
                    "peak_sample": d.sample,
                    "time": None if d.time is None else number(d.time),
                    "sigma": number(d.sigma),
                    "limiting": list(d.limiting),
                    "contacts": [
                        _contact_detail(d, k, body) for k, body in enumerate(bodies[s.id])
                    ],
                }
                for name, d in s.detail.items()
            }
        grasps.append(entry)
    document: dict[str, Any] = {
        "format": SCORE_FORMAT,
        "generator": f"grasp {__version__}",
        "scenario": scenario,
        "grasps_file": source,
        "tasks": summary,
    }
    if torque_length is not None:
        document["metrics"] = metrics_settings(torque_length)
    document["grasps"] = grasps
    return document


def _contact_detail(d: PeakDetail, k: int, body: str) -> dict[str, Any]:
    """Contact ``k``'s force at the peak (and each patch vertex's, for a patch)."""
    entry: dict[str, Any] = {
        "body": body,
        "force": _vector(d.forces[k]),
        "normal_force": number(d.normal_forces[k]),
        "load": number(d.loads[k]),
    }
    patch = d.patch_forces[k] if d.patch_forces else None
    if patch is not None:
        entry["patch_forces"] = [_vector(v) for v in patch]
    return entry


def score_table(document: dict[str, Any]) -> str:
    """``score.csv``: a row per grasp, a column per task."""
    tasks = list(document["tasks"])
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    metrics = _metric_names(document["grasps"])
    writer.writerow(["id", *(f"quality_{t}" for t in tasks), *(f"metric_{m}" for m in metrics)])
    for g in document["grasps"]:
        qualities = [_cell(g["quality"][t]) for t in tasks]
        writer.writerow([g["id"], *qualities, *(_cell(g["metrics"][m]) for m in metrics)])
    return buffer.getvalue()


def write_score(document: dict[str, Any], directory: Path) -> dict[str, Path]:
    """Write ``score.json`` and ``score.csv`` into ``directory``."""
    return write_files(
        directory,
        {
            "score": ("score.json", json_text(document, flat_below=2)),
            "table": ("score.csv", score_table(document)),
        },
    )
