"""The scenario's ``scene`` section: what stands around the object (a table), and how the open
hand comes in.

Part of the scenario file's models (:mod:`grasp_cli.model.scenario`)::

    scene:
      table: {normal: [0, 0, 1], height: 0}   # the plane normal · x = height, in the object frame
      approach: 0.1                            # the open hand comes in this far along H's z
"""

from __future__ import annotations

import math

from pydantic import Field, model_validator

from grasp_cli.model.fields import NonNegative, Number, Vec3
from grasp_cli.model.validation import StrictModel


class TableModel(StrictModel):
    """A support plane: every point x of the hand keeps ``normal · x ≥ height`` (object frame,
    scenario units); ``rests: true`` puts it under the object's lowest point along ``normal``
    instead of at a height."""

    normal: Vec3 = Field((0.0, 0.0, 1.0), description="out of the table, toward the object")
    height: Number | None = Field(None, description="the plane's offset along the normal")
    rests: bool = Field(False, description="the object rests on it: the height is its lowest point")

    @model_validator(mode="after")
    def _placed(self) -> TableModel:
        if math.hypot(*self.normal) == 0.0:
            raise ValueError("normal must not be the zero vector")
        if (self.height is None) == (not self.rests):
            raise ValueError("give the table a height, or rests: true (not both)")
        return self


class SceneModel(StrictModel):
    """What stands around the object, and the open hand's way in."""

    table: TableModel | None = None
    approach: NonNegative | None = Field(
        None,
        description="how far the open hand (every finger at beta.lo) comes in along the hand "
        "frame's z to the grasp pose (default: 0.1 m in the scenario's length unit; 0: not "
        "checked)",
    )
