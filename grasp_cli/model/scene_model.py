"""The scenario's ``scene`` section: what stands around the object (a table), and how the open
hand comes in.

Part of the scenario file's models (:mod:`grasp_cli.model.scenario`)::

    scene:
      table: {normal: [0, 0, 1], height: 0}   # the plane normal · x = height, in the object frame
                                               # (or {rests: true}, or {stable_pose: 0})
      bodies:                                  # what else stands there: parts like the object's
        - {name: wall, kind: box, size: [0.01, 0.3, 0.2], pose: {position: [0.12, 0, 0.1]}}
      approach: 0.1                            # the open hand comes in this far along H's z
      pregrasp: {thumb: 0.4}                   # with these fingers' β (the others at beta.lo)
      lift: 0.1                                # then the closed hand and the object rise this far
"""

from __future__ import annotations

import math

from pydantic import Field, model_validator

from grasp_cli.model.fields import NonNegative, Number, Vec3, require_unique
from grasp_cli.model.object_model import Part
from grasp_cli.model.validation import StrictModel


class TableModel(StrictModel):
    """A support plane: every point x of the hand keeps ``normal · x ≥ height`` (object frame,
    scenario units); ``rests: true`` puts it under the object's lowest point along ``normal``
    instead of at a height; ``stable_pose: k`` puts the object on it in its k-th most probable
    stable pose (the normal is the pose's, and the object rests)."""

    normal: Vec3 = Field((0.0, 0.0, 1.0), description="out of the table, toward the object")
    height: Number | None = Field(None, description="the plane's offset along the normal")
    rests: bool = Field(False, description="the object rests on it: the height is its lowest point")
    stable_pose: int | None = Field(
        None,
        ge=0,
        description="the object rests on it in this stable pose (0: the most probable), "
        "trimesh's quasi-static poses of the object's hull about its centre of mass",
    )

    @model_validator(mode="after")
    def _placed(self) -> TableModel:
        if math.hypot(*self.normal) == 0.0:
            raise ValueError("normal must not be the zero vector")
        if self.stable_pose is not None:
            given = sorted({"normal", "height", "rests"} & self.model_fields_set)
            if given:
                raise ValueError(
                    f"stable_pose sets the table's normal and height: drop {', '.join(given)}"
                )
        elif self.height is not None and self.rests:
            raise ValueError("give the table a height, or rests: true (not both)")
        elif self.height is None and not self.rests:
            raise ValueError("give the table a height, rests: true or a stable_pose")
        return self


class SceneModel(StrictModel):
    """What stands around the object, and the open hand's way in."""

    table: TableModel | None = None
    bodies: list[Part] = Field(
        default_factory=list,
        description="what else stands around the object (bin walls, neighbours): parts as the "
        "object's, in the object frame; the hand must clear them as it clears the table",
    )
    approach: NonNegative | None = Field(
        None,
        description="how far the open hand (every finger at beta.lo, or its pregrasp) comes in "
        "along the hand frame's z to the grasp pose (default: 0.1 m in the scenario's length "
        "unit; 0: not checked)",
    )
    pregrasp: dict[str, Number] = Field(
        default_factory=dict,
        description="per finger, its beta as the open hand comes in (a pre-shape: the fingers "
        "not named stand at beta.lo); the approach is checked with it and plan.json's pregrasp "
        "posture carries it",
    )
    lift: NonNegative | None = Field(
        None,
        description="how far the closed hand and the object then rise along the table's normal "
        "(the object frame's z without a table), clear of the bodies (default: 0.1 m in the "
        "scenario's length unit; 0: not checked)",
    )

    @model_validator(mode="after")
    def _unique(self) -> SceneModel:
        require_unique([b.name for b in self.bodies], "scene body")
        return self
