"""Grasp files: the grasps of a ``plan.json``, or grasps written by hand or by another tool.

A grasps file (YAML or JSON) lists grasps by their contacts::

    scenario: {fingerprint: 3f2a...}       # optional: refuse scoring against another scenario
    grasps:
      - id: pinch-1
        contacts:
          - {body: f1, point: [6.8, 0, 18.8], normal: [-0.34, 0, -0.94]}
          - {point: [-20, 0, 0], normal: [1, 0, 0], mu: 0.5, force_limit: 20}

``normal`` is the inward unit normal (into the object). Friction comes from the scenario: the
contact's ``body`` (a finger name or ``palm``) picks its entry, otherwise the default; ``mu``,
``force_limit`` and ``edges`` on the contact override it. ``tangent`` fixes the turn of the
friction pyramid (the direction of its first edge's tangential part); without it the scenario's
rule cannot apply (there is no hand pose), so the least aligned coordinate axis is projected.
A flat pad pressed on a flat face touches along a polygon: ``patch`` lists its vertices (in the
contact's plane) and the contact becomes a patch (:mod:`grasp_cli.quality.patches`), each vertex
a point contact, their total normal force within ``force_limit``::

          - {body: left, point: [0, 0, 20], normal: [0, 0, -1],
             patch: [[8, 8, 20], [-8, 8, 20], [-8, -8, 20], [8, -8, 20]]}

A ``plan.json`` is a grasps file: its other keys are read and ignored.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from grasp_cli.errors import GraspsFileError, InputError
from grasp_cli.model.friction_model import Edges
from grasp_cli.model.scenario import Scenario
from grasp_cli.model.validation import StrictModel, validated
from grasp_cli.model.yaml_source import load_yaml_with_marks, read_text

Vec3 = tuple[float, float, float]


#: a patch vertex may stand this far (relative to its distance from the point, at least 1)
#: off the contact's plane
PATCH_PLANE = 1e-6


class ContactRecord(StrictModel):
    """One contact of a saved grasp, in the object frame."""

    point: Vec3
    normal: Vec3 = Field(description="inward unit normal (into the object)")
    tangent: Vec3 | None = Field(None, description="first tangent of the friction pyramid")
    body: str | None = Field(None, description="finger name or 'palm' (picks the friction)")
    link: str | None = Field(
        None, description="the link touching (its friction entry, if any, before the body's)"
    )
    part: str | None = None
    mu: float | None = Field(None, ge=0)
    force_limit: float | None = Field(None, gt=0)
    edges: Edges | None = Field(None, description="pyramid edges, or exact (the true cone)")
    patch: list[Vec3] | None = Field(
        None,
        min_length=1,
        description="a flat contact's polygon (its vertices, in the plane through point normal "
        "to normal): each vertex a point contact, their total normal force within force_limit",
    )

    @model_validator(mode="after")
    def _finite_unit(self) -> ContactRecord:
        values = [*self.point, *self.normal, *(self.tangent or ())]
        values += [v for vertex in self.patch or () for v in vertex]
        if not all(math.isfinite(v) for v in values):
            raise ValueError("point, normal, tangent and patch must be finite numbers")
        length = math.hypot(*self.normal)
        if abs(length - 1.0) > 1e-6:
            raise ValueError(f"normal must be a unit vector, its length is {length:.6g}")
        for k, vertex in enumerate(self.patch or ()):
            off = sum((v - p) * n for v, p, n in zip(vertex, self.point, self.normal, strict=True))
            span = max(math.dist(vertex, self.point), 1.0)
            if abs(off) > PATCH_PLANE * span:
                raise ValueError(
                    f"patch vertex {k + 1} is {abs(off):.3g} off the contact's plane (the plane "
                    "through point, normal to normal): a patch is flat"
                )
        return self


class PoseRecord(StrictModel):
    """A posture of a plan in a scene: the root link's pose in O, and the joints where it sets
    them."""

    hand_pose: dict[str, list[float]]
    joint_positions: dict[str, float] = Field(default_factory=dict)


class SqueezeRecord(StrictModel):
    """The squeeze: every joint past the grasp, and the grip's least relative normal force."""

    joint_positions: dict[str, float]
    grip: float


class GraspRecord(StrictModel):
    """A saved grasp: its id and contacts (a plan's placement, joints and quality come along)."""

    id: int | str
    contacts: list[ContactRecord] = Field(min_length=1)
    placement: dict[str, float] = Field(default_factory=dict)
    shift: Vec3 | None = Field(
        None,
        description="how far the hand stands from its placement (in O): coupled fingers "
        "re-centred the free object (search.recentre), or the palm slid along the hand's z "
        "until it touched (touch.links)",
    )
    joints: dict[str, float] = Field(default_factory=dict)
    fingers: dict[str, Literal["touch", "closed", "open"]] = Field(
        default_factory=dict,
        description="per finger: whether it touches, or where it stands touching nothing",
    )
    hand_pose: dict[str, list[float]] | None = Field(
        None, description="the hand's root link in the object frame (matrix, position, quaternion)"
    )
    joint_positions: dict[str, float] = Field(
        default_factory=dict, description="every named joint of the hand"
    )
    pregrasp: PoseRecord | None = Field(
        None, description="where the approach starts: the root link's pose and the open joints"
    )
    squeeze: SqueezeRecord | None = Field(
        None, description="joint positions past the grasp that press the contacts (a scene's)"
    )
    lift: PoseRecord | None = Field(None, description="the root link's pose at the lift's end")
    quality: dict[str, float | None] = Field(default_factory=dict)
    lower_bound: dict[str, float] = Field(default_factory=dict)
    metrics: dict[str, float] = Field(
        default_factory=dict, description="classic metrics of a plan (grasp plan --metric)"
    )
    notes: dict[str, str] = Field(
        default_factory=dict, description="why a quality is -1 or missing"
    )
    robust_quality: dict[str, float | None] = Field(
        default_factory=dict, description="the worst quality over perturbed hand poses"
    )
    robust_share: dict[str, float | None] = Field(
        default_factory=dict,
        description="the share of the perturbed poses at which the grasp forms and balances",
    )
    robust_lower_bound: dict[str, float] = Field(default_factory=dict)
    robust_notes: dict[str, str] = Field(
        default_factory=dict, description="why a robust quality is -1"
    )


class ScenarioStamp(StrictModel):
    model_config = ConfigDict(extra="ignore", frozen=True)

    name: str | None = None
    fingerprint: str | None = None


class GraspsDocument(BaseModel):
    """A grasps file or a plan: ``grasps`` and, optionally, the scenario it came from."""

    model_config = ConfigDict(extra="ignore", frozen=True)

    format: str | None = None
    scenario: ScenarioStamp | None = None
    grasps: list[GraspRecord] = Field(min_length=1)
    tasks: dict[str, dict[str, object]] = Field(
        default_factory=dict, description="a plan's tasks (their optimal grasp ids)"
    )
    settings: dict[str, object] = Field(
        default_factory=dict, description="the settings a plan was made with"
    )

    @model_validator(mode="after")
    def _unique(self) -> GraspsDocument:
        seen: set[str] = set()
        for g in self.grasps:
            key = str(g.id)
            if key in seen:
                raise ValueError(f"two grasps have the id {g.id!r}; ids must be unique")
            seen.add(key)
        return self


def load_grasps(path: str | Path) -> GraspsDocument:
    """Read a grasps file (YAML or JSON) or a plan.json; errors name the file and the field."""
    source = str(path)
    text = read_text(path, GraspsFileError)
    if source.endswith(".json"):
        try:
            data, marks = json.loads(text), dict[tuple[str | int, ...], tuple[int, int]]()
        except json.JSONDecodeError as exc:
            problem = f"{source}:{exc.lineno}:{exc.colno}: JSON syntax error: {exc.msg}"
            raise GraspsFileError(source, [problem]) from None
        except RecursionError:
            problem = f"{source}: values are nested deeper than Python's JSON reader can follow"
            raise GraspsFileError(source, [problem]) from None
    else:
        data, marks = load_yaml_with_marks(text, source, GraspsFileError)
    return validated(GraspsDocument, data, marks, source, GraspsFileError)


def check_origin(
    doc: GraspsDocument, scn: Scenario, grasps_path: str, scenario_path: str, force: bool
) -> list[str]:
    """Refuse grasps made for a scenario whose object, hand or friction differ (its fingerprint
    says so), unless ``force``: then the warning to show."""
    stamp = doc.scenario.fingerprint if doc.scenario else None
    if stamp is None or stamp == scn.fingerprint():
        return []
    message = (
        f"{grasps_path} was made for another scenario (its object, hand or friction differ "
        f"from {scenario_path}'s)"
    )
    if not force:
        raise InputError(message + "; pass --force to use it anyway")
    return [message + "; going on (--force)"]


def select_grasps(
    doc: GraspsDocument, grasps_path: str, optimal_only: bool, grasp_ids: list[str]
) -> list[GraspRecord]:
    """The grasps a command works on: every one, a plan's optima, and/or the ids asked for."""
    records = list(doc.grasps)
    if optimal_only:
        wanted = {str(v.get("optimal")) for v in doc.tasks.values() if v.get("optimal") is not None}
        if not wanted:
            raise InputError(f"{grasps_path} names no optimal grasps (is it a plan.json?)")
        records = [r for r in records if str(r.id) in wanted]
    if grasp_ids:
        known = {str(r.id) for r in records}
        missing = [g for g in grasp_ids if g not in known]
        if missing:
            raise InputError(f"no grasp with id {', '.join(missing)} in {grasps_path}")
        records = [r for r in records if str(r.id) in set(grasp_ids)]
    return records


def best_records(
    records: list[GraspRecord], tasks: list[str], top: int, rank: str, source: str
) -> list[GraspRecord]:
    """Each task's ``top`` best grasps that balance it, smallest first, by the plan's Q
    (``rank`` "quality") or robust quality ("robust": those robust to every perturbation first,
    then the others by the share of perturbations they survive, most first, then by Q); the
    union, task by task, best first."""
    if rank == "robust" and not any(r.robust_quality for r in records):
        raise InputError(
            f"{source} has no robust qualities to rank by: plan with grasp plan --robust"
        )
    chosen: dict[str, GraspRecord] = {}
    for task in tasks:
        scored = []
        for k, r in enumerate(records):
            q = r.quality.get(task)
            if q is None or q < 0:
                continue
            if rank == "robust":
                robust = r.robust_quality.get(task)
                share = r.robust_share.get(task)
                if robust is None or robust < 0:  # pruned, or fails some perturbation
                    scored.append(((1, -(share or 0.0), q), k, r))
                else:
                    scored.append(((0, robust, q), k, r))
            else:
                scored.append(((0, q, q), k, r))
        for _, _, r in sorted(scored, key=lambda item: (item[0], item[1]))[:top]:
            chosen.setdefault(str(r.id), r)
    return list(chosen.values())
