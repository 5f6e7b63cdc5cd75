"""The scenario file: pydantic models of the YAML, loading with located errors.

Numbers anywhere in a scenario may be written as expressions (``pi/8``, ``20*cos(pi/6)``) in the
restricted grammar of :mod:`grasp_cli.model.expr`; they may use the scenario's ``constants``.
Task wrench components are expressions in ``t``. Unknown keys and wrong types are errors.

Each section's models live in their own module: ``fields`` (numbers, expressions, poses),
``object_model``, ``hand_model`` (with ``touch``), ``friction_model``, ``placement_model``,
``task_model`` and ``settings_model`` (search, simulation, robustness); this module holds the
:class:`Scenario` that joins them and loads it from a file.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from pydantic import Field, PrivateAttr, ValidationError, model_validator

from grasp_cli.errors import ScenarioError
from grasp_cli.model import expr
from grasp_cli.model.fields import Number, number_value, require_unique
from grasp_cli.model.friction_model import FrictionModel
from grasp_cli.model.hand_model import HandModel, UrdfHandModel
from grasp_cli.model.object_model import Decomposition, MeshPart, ObjectModel
from grasp_cli.model.placement_model import Placement, SpherePlacement
from grasp_cli.model.scene_model import SceneModel
from grasp_cli.model.settings_model import RobustnessModel, SearchModel, SimulationModel
from grasp_cli.model.task_model import Task
from grasp_cli.model.validation import StrictModel, describe_errors, dotted, location
from grasp_cli.model.yaml_source import Marks, load_yaml_with_marks, read_text


class Scenario(StrictModel):
    """A grasp planning scenario: object, hand, friction, palm placements and tasks."""

    name: str = Field(min_length=1)
    description: str = ""
    units: dict[str, str] = Field(
        default_factory=dict, description="for the reader, e.g. length: mm"
    )
    constants: dict[str, Number] = Field(default_factory=dict)
    object: ObjectModel
    hand: HandModel
    friction: FrictionModel
    placements: list[Placement] = Field(min_length=1)
    tasks: list[Task] = Field(min_length=1)
    scene: SceneModel | None = Field(
        None, description="what stands around the object (a table) and the open hand's way in"
    )
    search: SearchModel = SearchModel()
    simulation: SimulationModel = SimulationModel()
    robustness: RobustnessModel | None = Field(
        None, description="perturbations of the hand's pose for robust_quality"
    )

    @model_validator(mode="after")
    def _references(self) -> Scenario:
        require_unique([t.name for t in self.tasks], "task")
        parts = {p.name: p for p in self.object.parts}
        for i, placement in enumerate(self.placements):
            if placement.part is None:
                continue
            if placement.part not in parts:
                raise ValueError(
                    f"placements[{i}] is on part {placement.part!r}, but the parts are "
                    f"{sorted(parts)}"
                )
            if isinstance(placement, SpherePlacement) and parts[placement.part].kind != "sphere":
                raise ValueError(
                    f"placements[{i}] (sphere_latlong) needs a sphere part; {placement.part!r} is "
                    f"a {parts[placement.part].kind}"
                )
        names = {f.name for f in self.hand.fingers} | {"palm"}
        links = self.hand.touch is not None and self.hand.touch.links
        for key in self.friction.contacts:
            if key not in names and not links:  # a link's name is checked with the hand
                raise ValueError(
                    f"friction.contacts has {key!r}, which is neither a finger nor 'palm' "
                    f"(choose from {sorted(names)}; with hand.touch.links, a link's name)"
                )
        return self

    _base_dir: Path = PrivateAttr(default_factory=Path.cwd)
    _source: str = PrivateAttr(default="")
    _marks: Marks = PrivateAttr(default_factory=dict)

    @property
    def source(self) -> str:
        """The path the scenario was read from, as given (for messages)."""
        return self._source

    def where(self, *path: str | int) -> str:
        """``file:line:col: field.path: `` for a field of the scenario (a message prefix)."""
        return f"{location(self._source, self._marks, path)}{dotted(path)}: "

    @property
    def base_dir(self) -> Path:
        """The folder of the scenario file: mesh files are found relative to it."""
        return self._base_dir

    def fingerprint(self) -> str:
        """SHA-256 of what defines the grasps and their mechanics (object, hand, friction; a
        mesh by its file's content)."""
        core = self.model_dump(
            mode="json",
            include={"object", "hand", "friction"},
            exclude={"object": {"mass", "density"}},  # the simulator's, not the grasps'
        )
        if core["object"].get("fidelity") is None:  # added later: enters only when set
            core["object"].pop("fidelity", None)
        friction = core["friction"]
        for entry in [friction["default"], *friction["contacts"].values()]:
            if not entry.get("compliance"):  # added later: a rigid pad enters as before
                entry.pop("compliance", None)
        for part, dumped in zip(self.object.parts, core["object"]["parts"], strict=True):
            if isinstance(part, MeshPart):
                # bounds added later enter only when set, so older plans keep their stamp
                if dumped["max_vertices"] == MeshPart.model_fields["max_vertices"].default:
                    del dumped["max_vertices"]
                limit = Decomposition.model_fields["max_faces"].default
                if dumped["decomposition"]["max_faces"] == limit:
                    del dumped["decomposition"]["max_faces"]
                dumped["file"] = hashlib.sha256(
                    (self.base_dir / part.file).read_bytes()
                ).hexdigest()
        if isinstance(self.hand, UrdfHandModel):
            urdf = self.base_dir / self.hand.urdf.file
            core["hand"]["urdf"]["file"] = hashlib.sha256(urdf.read_bytes()).hexdigest()
        text = json.dumps(core, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


def load_scenario(path: str | Path) -> Scenario:
    """Read, parse and validate a scenario file; every problem is reported with its location."""
    source = str(path)
    data, marks = load_yaml_with_marks(read_text(path), source)
    return parse_scenario(data, marks, source, Path(path).resolve().parent)


def parse_scenario(data: Any, marks: Marks, source: str, base_dir: Path | None = None) -> Scenario:
    """Validate already-parsed data (``marks`` locates values for messages)."""
    if not isinstance(data, dict):
        raise ScenarioError(source, [f"{source}: expected a mapping at the top level"])
    constants, problems = _constants(data.get("constants", {}), marks, source)
    if problems:
        raise ScenarioError(source, problems)
    try:
        context = {"constants": constants, "base_dir": str(base_dir or Path.cwd())}
        scenario = Scenario.model_validate(data, context=context)
    except ValidationError as exc:
        raise ScenarioError(source, describe_errors(exc, data, marks, source, Scenario)) from None
    scenario._base_dir = base_dir or Path.cwd()
    scenario._source, scenario._marks = source, marks
    return scenario


def _constants(raw: Any, marks: Marks, source: str) -> tuple[dict[str, float], list[str]]:
    """Evaluate ``constants`` in order; each may use the ones before it."""
    if not isinstance(raw, dict):
        return {}, [f"{location(source, marks, ('constants',))}constants: expected a mapping"]
    values: dict[str, float] = {}
    problems = []
    for name, value in raw.items():
        where = location(source, marks, ("constants", name))
        if not isinstance(name, str) or not name.isidentifier():
            problems.append(f"{where}constants: {name!r} is not a valid name")
            continue
        if name in expr.CONSTANTS or name in expr.FUNCTIONS or name == "t":
            problems.append(f"{where}constants.{name}: the name is reserved; choose another")
            continue
        try:
            values[name] = number_value(value, values)
        except ValueError as exc:
            problems.append(f"{where}constants.{name}: {exc}")
    return values, problems
