"""The scenario's ``placements`` section: where the palm is put, and how the hand turns there.

Part of the scenario file's models (:mod:`grasp_cli.model.scenario`).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import ConfigDict, Field, model_validator

from grasp_cli.model.fields import Number, Positive, Vec3
from grasp_cli.model.validation import StrictModel


class Axis(StrictModel):
    """A grid axis ``from, from + step, …`` up to ``to`` (included when ``endpoint``)."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True, defer_build=True)

    name: str = Field(min_length=1, description="the parameter's name in reports")
    start: Number = Field(alias="from")
    stop: Number = Field(alias="to")
    step: Positive
    endpoint: bool = True

    @model_validator(mode="after")
    def _order(self) -> Axis:
        if self.stop < self.start:
            raise ValueError(f"'to' ({self.stop}) must not be less than 'from' ({self.start})")
        if self.stop == self.start and not self.endpoint:
            raise ValueError("the axis has no values: 'from' equals 'to' and endpoint is false")
        return self


class _Standoff(StrictModel):
    standoff: Axis | None = Field(
        None,
        description="distances d ≥ 0 of the palm plane from the object along the normal (the "
        "palm is a contact only at d = 0)",
    )

    @model_validator(mode="after")
    def _standoff_sign(self) -> _Standoff:
        if self.standoff is not None and self.standoff.start < 0:
            raise ValueError(f"standoff distances must be ≥ 0, got from={self.standoff.start}")
        return self


class SpherePlacement(_Standoff):
    """Palm on a sphere part by latitude φ, longitude ψ (the part's frame); θ about the normal."""

    kind: Literal["sphere_latlong"]
    part: str
    latitude: Axis
    longitude: Axis
    rotation: Axis


class PlanePlacement(_Standoff):
    """Palm on a plane by polar radius and angle about ``origin``; θ about the normal.

    ``x_axis`` is the in-plane direction of angle 0; angles turn counter-clockwise seen from
    outside.
    """

    kind: Literal["plane_polar"]
    part: str | None = None
    origin: Vec3
    outward_normal: Vec3
    x_axis: Vec3
    radius: Axis
    angle: Axis
    rotation: Axis

    @model_validator(mode="after")
    def _axes(self) -> PlanePlacement:
        u, x = self.outward_normal, self.x_axis
        nu, nx = math.hypot(*u), math.hypot(*x)
        if nu == 0 or nx == 0:
            raise ValueError("outward_normal and x_axis must not be zero vectors")
        cross = math.hypot(
            u[1] * x[2] - u[2] * x[1], u[2] * x[0] - u[0] * x[2], u[0] * x[1] - u[1] * x[0]
        )
        if cross < 1e-9 * nu * nx:
            raise ValueError("x_axis must not be parallel to outward_normal (it lies in the plane)")
        return self


class DirectionCount(StrictModel):
    """``count`` near-uniform directions (a Fibonacci sphere); under a scene's table, spread over
    the directions from which the open hand can clear it (``reachable``)."""

    count: int = Field(ge=1)
    reachable: bool = Field(
        True,
        description="with a table in the scene: the count directions are spread over those "
        "from which the open hand, at the grasp pose and where its way in starts, stays above "
        "the table (false: over the whole sphere, as without a table)",
    )


class NormalPlacement(_Standoff):
    """Palm on any part (or on the whole object, without ``part``): where the outward normal points
    along a direction, the palm plane touches the part's convex hull. Directions come from a
    ``latitude``/``longitude`` grid or are ``near_uniform`` (their latitude and longitude are
    reported, under the names of ``names``)."""

    kind: Literal["outward_normal"]
    part: str | None = None
    latitude: Axis | None = None
    longitude: Axis | None = None
    near_uniform: DirectionCount | None = None
    faces: int = Field(
        0,
        ge=0,
        description="also the palm over the middle of the hull's N largest flat faces, facing "
        "each, θ from the face's long axis (so a jaw lines up with a box)",
    )
    names: tuple[str, str] = ("lat", "lon")
    rotation: Axis

    @model_validator(mode="after")
    def _directions(self) -> NormalPlacement:
        grid = self.latitude is not None and self.longitude is not None
        if grid == (self.near_uniform is not None) or (
            (self.latitude is None) != (self.longitude is None)
        ):
            raise ValueError(
                "give either latitude and longitude (a grid of directions) or near_uniform"
            )
        return self


Placement = Annotated[
    SpherePlacement | PlanePlacement | NormalPlacement, Field(discriminator="kind")
]
