"""The batch file: a template scenario and the mesh files it is applied to.

```yaml
template: gripper.yaml          # a scenario; its object is replaced by each mesh in turn
objects:
  files: "meshes/**/*.obj"      # globs relative to this file (a list is allowed)
  scale: {fit: 0.08}            # or a number; fit: each mesh's largest extent becomes 0.08
  origin: file                  # or center: the mesh's bounding-box centre moves to the origin
  convex: decompose             # or hull; decomposition and max_vertices as in a mesh part
```

Loading resolves every object (its file, its name in the output folder, its fingerprint) and
checks the template once, with the first object in place, so a wrong template is reported with its
location before any work starts.
"""

from __future__ import annotations

import glob
import hashlib
import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Discriminator, Field, Tag

from grasp_cli import __version__
from grasp_cli.errors import BatchFileError, InputError, ScenarioError
from grasp_cli.model.fields import Positive
from grasp_cli.model.hand_model import UrdfHandModel
from grasp_cli.model.object_model import Decomposition, HullVertices
from grasp_cli.model.scenario import Scenario, parse_scenario
from grasp_cli.model.validation import StrictModel, location, validated
from grasp_cli.model.yaml_source import Marks, load_yaml_with_marks, read_text

#: an object's output folder name is at most this long (a hash of the full name keeps it unique)
MAX_NAME = 120


class Fit(StrictModel):
    """Scale each mesh so that its largest extent (bounding box) has this length."""

    fit: Positive = Field(description="the largest extent of every object, in scenario units")


def _scale_kind(value: Any) -> str:
    """The union's tag: a mapping (or, when serialising, a Fit) is {fit: L}, else a factor."""
    return "fit to a size" if isinstance(value, dict | Fit) else "a factor"


Scale = Annotated[
    Annotated[Positive, Tag("a factor")] | Annotated[Fit, Tag("fit to a size")],
    Discriminator(_scale_kind),
]


class ObjectsModel(StrictModel):
    """Which mesh files become objects, and how each is turned into a mesh part."""

    files: str | list[str] = Field(
        description="glob patterns relative to the batch file ('**' matches folders)"
    )
    exclude: list[str] = Field(
        default_factory=list, description="glob patterns of files to leave out"
    )
    scale: Scale = Field(1.0, description="a factor, or {fit: L}")
    origin: Literal["file", "center"] = Field(
        "file",
        description="file: the mesh's own origin is the object frame's; center: the centre of "
        "its bounding box is",
    )
    convex: Literal["hull", "decompose"] = "hull"
    decomposition: Decomposition = Decomposition()
    max_vertices: HullVertices | None = Field(
        None, description="as in a mesh part (default: the fewest within the fidelity)"
    )


class BatchModel(StrictModel):
    """One hand, one task set, many objects."""

    template: str = Field(min_length=1, description="the scenario file, relative to this file")
    objects: ObjectsModel


@dataclass(frozen=True)
class BatchObject:
    """One mesh file of the batch."""

    name: str  # its output folder's name, unique in the batch
    path: Path  # absolute
    source: str  # as found, relative to the batch file's folder (for reports)


@dataclass(frozen=True)
class Batch:
    """A loaded batch file: the template (as data, to be filled in per object) and the objects."""

    path: Path
    template_path: Path
    template: dict[str, Any]  # the template's YAML data, paths made absolute
    template_marks: Marks
    objects_model: ObjectsModel
    objects: list[BatchObject]
    task_names: list[str]
    digest: str  # of everything but the mesh: template, hand files, object settings, version

    def fingerprint(self, obj: BatchObject, best_only: bool) -> str:
        """What an object's outputs depend on: the batch digest, the mesh file's content and the
        planner's options."""
        content = hashlib.sha256(obj.path.read_bytes()).hexdigest()
        text = f"{self.digest}:{content}:best_only={best_only}"
        return hashlib.sha256(text.encode()).hexdigest()


def load_batch(path: str | Path) -> Batch:
    """Read and check a batch file and its template; find the objects."""
    source = str(path)
    data, marks = load_yaml_with_marks(read_text(path, BatchFileError), source, BatchFileError)
    if not isinstance(data, dict):
        raise BatchFileError(source, [f"{source}: expected a mapping at the top level"])
    model = validated(BatchModel, data, marks, source, BatchFileError)
    base = Path(path).resolve().parent
    objects = find_objects(model.objects, base, source)
    template_path = base / model.template
    template, template_marks = _template(template_path, source, marks)
    first = object_part(model.objects, objects[0], 1.0, None)
    scenario = object_scenario(template, template_marks, str(template_path), first, objects[0].name)
    digest = _digest(template, scenario, model.objects)
    return Batch(
        path=Path(path),
        template_path=template_path,
        template=template,
        template_marks=template_marks,
        objects_model=model.objects,
        objects=objects,
        task_names=[t.name for t in scenario.tasks],
        digest=digest,
    )


def find_objects(model: ObjectsModel, base: Path, source: str) -> list[BatchObject]:
    """The files the globs match (minus the excluded ones), in sorted order, each with a unique
    folder name: its path below the glob's fixed leading folders, without the suffix."""
    patterns = [model.files] if isinstance(model.files, str) else model.files
    excluded = {
        Path(base, hit).resolve()
        for pattern in model.exclude
        for hit in glob.glob(pattern, root_dir=base, recursive=True)
    }
    found: dict[Path, tuple[str, str]] = {}
    for pattern in patterns:
        root = _fixed_prefix(pattern)
        for hit in sorted(glob.glob(pattern, root_dir=base, recursive=True)):
            full = Path(base, hit).resolve()
            if full.is_file() and full not in excluded and full not in found:
                relative = Path(hit).relative_to(root) if root != Path() else Path(hit)
                found[full] = (_safe_name(relative), hit)
    if not found:
        raise InputError(
            f"{source}: objects.files {patterns} matches no file (relative to {base}); check the "
            "pattern ('**/*.obj' searches every folder below)"
        )
    return _unique(sorted(found.items(), key=lambda item: item[1][1]))


def _fixed_prefix(pattern: str) -> Path:
    """The leading folders of a pattern without wildcards ('meshes' of 'meshes/**/*.obj')."""
    parts = Path(pattern).parts[:-1]
    fixed: list[str] = []
    for part in parts:
        if glob.has_magic(part):
            break
        fixed.append(part)
    return Path(*fixed) if fixed else Path()


def _safe_name(relative: Path) -> str:
    """A folder name from a relative path: folders joined by '__', the suffix dropped, anything
    but letters, digits, '.', '-' and '_' replaced by '_' (and no leading dot)."""
    pieces = [*relative.parent.parts, relative.stem]
    name = "__".join(re.sub(r"[^A-Za-z0-9._-]+", "_", p) for p in pieces if p not in ("", "."))
    name = name.lstrip(".") or "object"
    if len(name) > MAX_NAME:
        tail = hashlib.sha256(name.encode()).hexdigest()[:10]
        name = f"{name[: MAX_NAME - 11]}-{tail}"
    return name


def _unique(items: list[tuple[Path, tuple[str, str]]]) -> list[BatchObject]:
    """Names made unique (case-insensitively, for every file system): the second 'a' is 'a-2'."""
    taken: set[str] = set()
    objects = []
    for path, (name, hit) in items:
        chosen, count = name, 1
        while chosen.lower() in taken:
            count += 1
            chosen = f"{name}-{count}"
        taken.add(chosen.lower())
        objects.append(BatchObject(name=chosen, path=path, source=hit))
    return objects


def _template(path: Path, batch_source: str, marks: Marks) -> tuple[dict[str, Any], Marks]:
    """The template's data with its files (URDF, packages) made absolute."""
    where = location(batch_source, marks, ("template",))
    if not path.is_file():
        raise InputError(f"{where}template: the scenario {str(path)!r} does not exist")
    source = str(path)
    data, template_marks = load_yaml_with_marks(read_text(path), source)
    if not isinstance(data, dict):
        raise ScenarioError(source, [f"{source}: expected a mapping at the top level"])
    problems = []
    for i, placement in enumerate(data.get("placements") or []):
        if isinstance(placement, dict) and "part" in placement:
            at = location(source, template_marks, ("placements", i, "part"))
            problems.append(
                f"{at}placements[{i}].part: in a batch every object is one mesh part, so a "
                "placement cannot name a part; remove 'part' (or use a placement of the whole "
                "object, such as outward_normal)"
            )
    if problems:
        raise ScenarioError(source, problems, "template")
    hand = data.get("hand")
    urdf = hand.get("urdf") if isinstance(hand, dict) else None
    if isinstance(urdf, dict):
        folder = path.resolve().parent
        if isinstance(urdf.get("file"), str):
            urdf["file"] = str(folder / urdf["file"])
        if isinstance(urdf.get("packages"), dict):
            urdf["packages"] = {k: str(folder / str(v)) for k, v in urdf["packages"].items()}
    return data, template_marks


def object_part(
    model: ObjectsModel, obj: BatchObject, scale: float, shift: tuple[float, float, float] | None
) -> dict[str, Any]:
    """The mesh part standing for ``obj`` (``shift``: where the mesh's origin goes)."""
    part: dict[str, Any] = {
        "name": obj.name,
        "kind": "mesh",
        "file": str(obj.path),
        "scale": scale,
        "convex": model.convex,
        "decomposition": model.decomposition.model_dump(),
    }
    if model.max_vertices is not None:
        part["max_vertices"] = model.max_vertices
    if shift is not None:
        part["pose"] = {"position": list(shift)}
    return part


def object_scenario_data(
    template: dict[str, Any], part: dict[str, Any], name: str
) -> dict[str, Any]:
    """The template with its object replaced by one mesh part (its density, if any, kept)."""
    data = dict(template)
    data["name"] = name
    kept = template.get("object")
    density = kept.get("density") if isinstance(kept, dict) else None
    data["object"] = {"parts": [part]} | ({"density": density} if density is not None else {})
    return data


def object_scenario(
    template: dict[str, Any], marks: Marks, source: str, part: dict[str, Any], name: str
) -> Scenario:
    """The validated scenario of one object (errors located in the template)."""
    data = object_scenario_data(template, part, name)
    return parse_scenario(data, marks, source, Path(source).resolve().parent)


def _digest(template: dict[str, Any], scenario: Scenario, objects: ObjectsModel) -> str:
    """The batch's share of every object's fingerprint."""
    kept = {k: v for k, v in template.items() if k not in ("name", "description", "object")}
    obj = template.get("object")
    if isinstance(obj, dict) and obj.get("density") is not None:
        kept["density"] = obj["density"]
    if isinstance(scenario.hand, UrdfHandModel):
        urdf = Path(scenario.hand.urdf.file).read_bytes()
        kept["urdf_content"] = hashlib.sha256(urdf).hexdigest()
    kept["objects"] = objects.model_dump(mode="json", exclude={"files", "exclude"})
    kept["generator"] = __version__
    text = json.dumps(kept, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()
