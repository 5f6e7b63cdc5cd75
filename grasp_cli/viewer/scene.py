"""What the page of ``grasp view`` shows, as plain data: the object (its own mesh and the planning
pieces), the hand's shapes in their own frames and where each grasp puts them, every grasp's
contacts, its qualities, σ over each task and the forces where σ peaks.

Arrays go into the page as little-endian base64 (float32, uint16 or uint32): a 10,000-grasp plan
of a three-fingered hand is a few MB, where JSON numbers would be tens.
"""

from __future__ import annotations

import base64
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from grasp_cli import __version__, sizes
from grasp_cli.arrays import FloatArray
from grasp_cli.geometry.tessellation import part_mesh
from grasp_cli.hand.collision import body_poses
from grasp_cli.parallel import available_cores, ordered_map, spans
from grasp_cli.quality.contacts import ContactSet, contact_sets
from grasp_cli.quality.scoring import Scored, score

if TYPE_CHECKING:
    from grasp_cli.model.grasps_file import GraspRecord, GraspsDocument
    from grasp_cli.model.scenario import Scenario
    from grasp_cli.planning.problem import Problem
    from grasp_cli.quality.task import TaskSamples

#: the object's own mesh is shown with at most this many faces (decimated above, and said so)
MAX_FACES = 60_000
#: σ over a task is shown at most at this many points: above, each point is the largest σ of
#: its bin of samples (so the peak stays), and the page says so
SIGMA_POINTS = 120
#: support directions of the triangle meshes of convex shapes: the hand's link shapes, its
#: fingertips (finer: they touch) and the object's pieces
SHAPE_DIRECTIONS = 400
TIP_DIRECTIONS = 1500
PIECE_DIRECTIONS = 800
#: a URDF link's own mesh is shown with at most this many faces
VISUAL_FACES = 4000


def encode(array: Any, dtype: str) -> str:
    """``array`` as little-endian ``dtype`` (float32, uint16, uint32), base64."""
    return base64.b64encode(
        np.ascontiguousarray(array, dtype=np.dtype(dtype).newbyteorder("<")).tobytes()
    ).decode("ascii")


def _mesh(name: str, vertices: FloatArray, faces: Any, **extra: Any) -> dict[str, Any]:
    return {
        "name": name,
        "positions": encode(vertices, "float32"),
        "indices": encode(faces, "uint32"),
        "faces": int(len(faces)),
        **extra,
    }


@dataclass(frozen=True)
class Shape:
    """One rigid shape of the hand: a link body's collision shape, a link's visual mesh (from
    the URDF) or a fingertip; it moves with link body ``body`` or with finger ``finger``'s tip."""

    name: str
    kind: str  # "link", "visual", "tip"
    vertices: FloatArray  # (v, 3) in its own frame
    faces: Any  # (t, 3)
    body: int | None = None  # index into the hand's bodies
    finger: int | None = None  # a tip: index into the hand's fingers


def object_meshes(problem: Problem) -> tuple[list[dict[str, Any]], list[dict[str, Any]], list[str]]:
    """The object as the page draws it: its own meshes (mesh parts' triangles, decimated above
    MAX_FACES; a part given as a shape is its own mesh), the planning pieces, and notes."""
    from grasp_cli.geometry.mesh import simplified

    true, notes = [], []
    for name, surface in problem.surfaces.items():
        vertices, faces = surface.vertices, surface.faces
        if len(faces) > MAX_FACES:
            vertices, faces = simplified(vertices, faces, MAX_FACES)
            shown = f"{len(surface.faces):,} faces shown as {len(faces):,}"
            notes.append(f"{name}: {shown} (decimated for display)")
        true.append(_mesh(name, vertices, faces, source=len(surface.faces)))
    pieces = []
    for k, part in enumerate(problem.object.parts):
        points, triangles = part_mesh(part, PIECE_DIRECTIONS)
        owner = problem.owners[k] if problem.owners else (part.name or f"part {k + 1}")
        pieces.append(_mesh(part.name or f"piece {k + 1}", points, triangles, owner=owner))
        if owner not in problem.surfaces:  # a shape: the piece is the object itself
            true.append(_mesh(owner, points, triangles, source=len(triangles)))
    return true, pieces, notes


def hand_shapes(
    problem: Problem, visuals: dict[str, tuple[FloatArray, Any]] | None = None
) -> list[Shape]:
    """The hand's shapes: each link body's collision shapes (the fingertips' own links left to
    the tips) and its visual mesh when ``visuals`` has one (by link), then each finger's tip,
    each in its own frame."""
    hand = problem.hand
    tip_bodies = {f.tip_body for f in hand.fingers if f.tip_body}
    out = []
    for b, body in enumerate(hand.bodies):
        if body.name in (visuals or {}):
            v, t = (visuals or {})[body.name]
            out.append(Shape(f"{body.name} (mesh)", "visual", v, t, body=b))
        if body.name in tip_bodies:
            continue
        for k, part in enumerate(body.shapes):
            v, t = part_mesh(part, SHAPE_DIRECTIONS)
            name = body.name if len(body.shapes) == 1 else f"{body.name}.{k + 1}"
            out.append(Shape(name, "link", v, t, body=b))
    for i, finger in enumerate(hand.fingers):
        v, t = part_mesh(finger.tip_shape, TIP_DIRECTIONS)
        out.append(Shape(f"{finger.name} tip", "tip", v, t, finger=i))
    return out


def urdf_visuals(scn: Scenario, problem: Problem) -> dict[str, tuple[FloatArray, Any]]:
    """The URDF's own link meshes of a URDF hand (none for a chain hand)."""
    from grasp_cli.hand.urdf import link_visuals
    from grasp_cli.model.hand_model import UrdfHandModel

    if not isinstance(scn.hand, UrdfHandModel):
        return {}
    links = [b.name for b in problem.hand.bodies]
    return link_visuals(scn.hand, scn.base_dir, links, VISUAL_FACES)


def shape_poses(
    problem: Problem, shapes: list[Shape], records: Sequence[GraspRecord]
) -> FloatArray | None:
    """Where each grasp puts each shape, from the plan's hand pose (the root link in O) and β;
    None when the grasps have no hand poses (a grasps file of contacts).

    -> (G, S, 12): each shape's rotation (row-major) then position, in O
    """
    if not records or any(r.hand_pose is None or not r.joints for r in records):
        return None
    hand = problem.hand
    T_O_H = np.array(  # the plan gives the root link's pose, T_O_root
        [hand.hand_in_object(np.reshape(r.hand_pose["matrix"], (4, 4))) for r in records]  # type: ignore[index]
    )
    rotation, position = T_O_H[:, :3, :3], T_O_H[:, :3, 3]
    beta = np.array([[r.joints.get(n, 0.0) for n in hand.finger_names] for r in records])
    holds = None
    if hand.touch.links:  # links held some joints: each joint where the grasp puts it
        per = [hand.holds_from(b, r.joint_positions) for b, r in zip(beta, records, strict=True)]
        holds = tuple(np.array([p[k] for p in per]) for k in range(len(hand.fingers)))
    found: dict[tuple[str, int], tuple[FloatArray, FloatArray]] = {}
    poses = []
    for shape in shapes:
        key = ("body", shape.body) if shape.body is not None else ("tip", shape.finger or 0)
        if key not in found:
            if key[0] == "body":
                found[key] = body_poses(hand.bodies[key[1]], beta, rotation, position, holds)
            else:
                column = beta[:, key[1]] if holds is None else holds[key[1]]
                link_rot, link_pos = hand.fingers[key[1]].link_poses(column)
                found[key] = (
                    rotation @ link_rot,
                    position + np.einsum("nij,nj->ni", rotation, link_pos),
                )
        rot, pos = found[key]
        poses.append(np.concatenate([rot.reshape(len(records), 9), pos], axis=1))
    return np.stack(poses, axis=1)


def sigma_curves(sigma: FloatArray, points: int = SIGMA_POINTS) -> FloatArray:
    """σ of G grasps at no more than ``points`` points each, every point standing for its bin
    of samples (the bins of ``np.array_split``): −1 if some sample of the bin cannot be balanced
    (worse than any σ), else the bin's largest σ, NaN where none was evaluated.

    sigma (G, K) -> (G, min(K, points))"""
    if sigma.shape[1] <= points:
        return sigma
    widths = [len(b) for b in np.array_split(np.arange(sigma.shape[1]), points)]
    starts = np.cumsum([0, *widths[:-1]])
    finite = np.isfinite(sigma)
    largest = np.maximum.reduceat(np.where(finite, sigma, -np.inf), starts, axis=1)
    smallest = np.minimum.reduceat(np.where(finite, sigma, np.inf), starts, axis=1)
    evaluated = np.add.reduceat(finite, starts, axis=1) > 0
    return np.asarray(np.where(~evaluated, np.nan, np.where(smallest < 0, -1.0, largest)))


def sigma_curve(sigma: FloatArray, points: int = SIGMA_POINTS) -> FloatArray:
    """:func:`sigma_curves` of one grasp. sigma (K,) -> (min(K, points),)"""
    curve: FloatArray = sigma_curves(sigma[None], points)[0]
    return curve


def _quantised(curves: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Curves (G, P) as uint16 of each row's largest |value| (65534 steps), and those scales;
    NaN is 65535. -> codes (G, P), scales (G,)"""
    finite = np.where(np.isfinite(curves), np.abs(curves), 0.0)
    scale = np.maximum(finite.max(axis=1), 1e-300)
    codes = np.round(
        (np.clip(curves, -scale[:, None], scale[:, None]) / scale[:, None] + 1) * 32767
    )
    codes = np.where(np.isfinite(curves), codes, 65535)
    return codes, scale


def _score_unit(
    work: tuple[list[ContactSet], list[TaskSamples]], bounds: tuple[int, int]
) -> list[Scored]:
    sets, tasks = work
    return score(sets[bounds[0] : bounds[1]], tasks, detail=True)


def scored_in_parallel(
    sets: list[ContactSet], tasks: list[TaskSamples], advance: Callable[[int], None] | None
) -> list[Scored]:
    """score --detail of every grasp (σ per sample, forces at each peak), in units of
    ``sizes.SCORE_UNIT`` grasps over the cores when there is work enough; in order."""
    units = spans(len(sets), sizes.SCORE_UNIT)
    work = len(sets) * sum(len(t.wrenches) for t in tasks)
    workers = available_cores() if work >= sizes.PARALLEL_THRESHOLD else 1
    out: list[Scored] = []
    for found in ordered_map(_score_unit, (sets, tasks), units, workers):
        out += found
        if advance is not None:
            advance(len(found))
    return out


def view_document(
    scn: Scenario,
    problem: Problem,
    doc: GraspsDocument,
    records: list[GraspRecord],
    source: str,
    tasks: list[TaskSamples],
    advance: Callable[[int], None] | None = None,
) -> dict[str, Any]:
    """Everything the page shows, for ``records`` (the grasps kept) of the plan ``doc`` (read
    from ``source``)."""
    sets = contact_sets(records, scn, source)
    scored = scored_in_parallel(sets, tasks, advance)
    true, pieces, notes = object_meshes(problem)
    around = problem.scene.meshes(problem.object)  # the table and the scene's bodies
    shapes = hand_shapes(problem, urdf_visuals(scn, problem))
    poses = shape_poses(problem, shapes, records)
    if poses is None:
        notes.append("the grasps have no hand poses (a grasps file of contacts): contacts only")
    return {
        "format": "grasp-view/1",
        "generator": f"grasp {__version__}",
        "scenario": {"name": scn.name, "fingerprint": scn.fingerprint(), "file": scn.source},
        "plan": {"file": source, "settings": doc.settings, "grasps": len(doc.grasps)},
        "units": {"length": scn.units.get("length", "")},
        "notes": notes,
        "size": float(2.0 * problem.object.bounding_radius),
        "centre": _centre(problem),
        "object": {"true": true, "pieces": pieces},
        "scene": [_mesh(n, v, t) for n, (v, t) in around.items()],
        "shapes": [_mesh(s.name, s.vertices, s.faces, kind=s.kind) for s in shapes],
        "tasks": [_task_entry(doc, t, records) for t in tasks],
        "grasps": _grasp_entries(records, sets, scored, tasks, poses),
    }


def _centre(problem: Problem) -> list[float]:
    """The centre of the object's axis-aligned bounding box."""
    boxes = [p.bounding_box() for p in problem.object.parts]
    lo, hi = np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)
    return [float(v) for v in 0.5 * (lo + hi)]


def _task_entry(
    doc: GraspsDocument, task: TaskSamples, records: list[GraspRecord]
) -> dict[str, Any]:
    planned = doc.tasks.get(task.name, {})
    kept = {str(r.id) for r in records}
    optimal = planned.get("optimal")
    robust = planned.get("robust_optimal")
    return {
        "name": task.name,
        "kind": task.kind,
        "samples": int(len(task.wrenches)),
        "optimal": optimal if optimal is not None and str(optimal) in kept else None,
        "robust_optimal": robust if robust is not None and str(robust) in kept else None,
        "span": None if task.times is None else [float(task.times[0]), float(task.times[-1])],
    }


def _grasp_entries(
    records: list[GraspRecord],
    sets: list[ContactSet],
    scored: list[Scored],
    tasks: list[TaskSamples],
    poses: FloatArray | None,
) -> dict[str, Any]:
    counts = np.array([len(s.points) for s in sets])
    offsets = np.concatenate([[0], np.cumsum(counts)])
    points = np.concatenate([s.points for s in sets]) if sets else np.zeros((0, 3))
    normals = np.concatenate([s.normals for s in sets]) if sets else np.zeros((0, 3))
    limits = np.concatenate([s.friction.force_limit for s in sets]) if sets else np.zeros(0)
    per_task: dict[str, Any] = {}
    for task in tasks:
        name = task.name
        forces = [
            sc.detail[name].forces if name in sc.detail else np.full((len(s.points), 3), np.nan)
            for sc, s in zip(scored, sets, strict=True)
        ]
        curves = (
            sigma_curves(np.array([sc.sigma[name] for sc in scored]))
            if scored
            else np.zeros((0, 0))
        )
        codes, scales = _quantised(curves) if len(curves) else (curves, np.zeros(0))
        per_task[name] = {
            "quality": [_number(sc.quality.get(name)) for sc in scored],
            "robust": [_number(r.robust_quality.get(name)) for r in records],
            "share": [_number(r.robust_share.get(name)) for r in records],
            "peak": [sc.detail[name].sample if name in sc.detail else None for sc in scored],
            "limiting": [
                list(sc.detail[name].limiting) if name in sc.detail else [] for sc in scored
            ],
            "note": [sc.notes.get(name, "") for sc in scored],
            "forces": encode(np.concatenate(forces) if forces else np.zeros((0, 3)), "float32"),
            "sigma": encode(codes, "uint16"),
            "sigma_scale": encode(scales, "float32"),
            "sigma_points": int(curves.shape[1]) if curves.ndim == 2 else 0,
        }
    metric_names = sorted({m for r in records for m in r.metrics})
    return {
        "count": len(records),
        "ids": [r.id for r in records],
        "placement": [_placement(r.placement) for r in records],
        "bodies": [list(s.bodies) for s in sets],
        "offsets": encode(offsets, "uint32"),
        "points": encode(points, "float32"),
        "normals": encode(normals, "float32"),
        "limits": encode(limits, "float32"),
        "poses": None if poses is None else encode(poses, "float32"),
        "patches": _patch_entries(sets),
        "tasks": per_task,
        "metrics": {m: [_number(r.metrics.get(m)) for r in records] for m in metric_names},
    }


def _patch_entries(sets: list[ContactSet]) -> dict[str, str] | None:
    """Every contact's patch polygon (none for a point), or None when no grasp has a patch:
    ``counts`` the vertices of each contact in order (0 for a point), ``vertices`` them all."""
    if not any(s.patches for s in sets):
        return None
    counts, vertices = [], []
    for s in sets:
        for k in range(len(s.points)):
            patch = s.patches[k] if s.patches else None
            counts.append(0 if patch is None else len(patch))
            if patch is not None:
                vertices.append(patch)
    return {
        "counts": encode(counts, "uint32"),
        "vertices": encode(np.concatenate(vertices), "float32"),
    }


def _number(value: float | None) -> float | None:
    return None if value is None or not np.isfinite(value) else float(value)


def _placement(placement: dict[str, float]) -> str:
    return " ".join(f"{k}={v:.4g}" for k, v in placement.items())
