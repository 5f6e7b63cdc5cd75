"""The scenario's ``tasks`` section: wrenches in time, boxes of wrenches, motions.

Part of the scenario file's models (:mod:`grasp_cli.model.scenario`).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from grasp_cli.model.fields import Positive, Vec3, Wrench, WrenchExpression
from grasp_cli.model.validation import StrictModel


class TrajectoryTask(StrictModel):
    """A wrench varying in time: six expressions in t, sampled K times over one period."""

    kind: Literal["trajectory"]
    name: str = Field(min_length=1)
    period: Positive
    samples: int = Field(ge=1)
    wrench: tuple[
        WrenchExpression,
        WrenchExpression,
        WrenchExpression,
        WrenchExpression,
        WrenchExpression,
        WrenchExpression,
    ]
    gravity: Vec3 | None = Field(
        None,
        description="m/s² in the object frame: the task's wrenches include the object's weight "
        "under this gravity (grasp verify turns gravity on and applies the rest)",
    )


class BoxTask(StrictModel):
    """A box of wrenches (lower and upper bound per component), represented by its vertices."""

    kind: Literal["box"]
    name: str = Field(min_length=1)
    lower: Wrench
    upper: Wrench
    gravity: Vec3 | None = Field(
        None,
        description="m/s² in the object frame: the task's wrenches include the object's weight "
        "under this gravity (grasp verify turns gravity on and applies the rest)",
    )

    @model_validator(mode="after")
    def _order(self) -> BoxTask:
        for i, (lo, hi) in enumerate(zip(self.lower, self.upper, strict=True)):
            if lo > hi:
                raise ValueError(f"component {i}: lower ({lo}) exceeds upper ({hi})")
        return self


class MotionTask(StrictModel):
    """A task from the object's motion: at each sample of its path the contacts must supply
    Newton–Euler's force m (a − g) and moment I α + ω × I ω (about the centre of mass), in the
    object's own frame, the moment moved to the object frame's origin."""

    kind: Literal["motion"]
    name: str = Field(min_length=1)
    period: Positive = Field(description="s: the path is sampled over [0, period)")
    samples: int = Field(ge=1)
    mass: Positive | None = Field(None, description="kg (or give density)")
    com: Vec3 | None = Field(
        None, description="the centre of mass in the object frame (length units; default origin)"
    )
    inertia: tuple[Vec3, Vec3, Vec3] | None = Field(
        None,
        description="3 × 3 inertia about the centre of mass, in the object frame's axes, "
        "kg · (length unit)²; symmetric positive definite",
    )
    density: Positive | None = Field(
        None,
        description="kg/m³: mass, centre of mass and inertia from the object's geometry instead",
    )
    gravity: Vec3 = Field((0.0, 0.0, -9.81), description="m/s², in the frame the path is given in")
    position: tuple[WrenchExpression, WrenchExpression, WrenchExpression] = Field(
        ("0", "0", "0"),
        description="the object frame's origin, three expressions in t (length units)",
    )
    orientation: tuple[WrenchExpression, WrenchExpression, WrenchExpression] = Field(
        ("0", "0", "0"),
        description="roll, pitch, yaw of the object frame (rad, URDF: about fixed x, y, z), "
        "three expressions in t",
    )

    @model_validator(mode="after")
    def _inertia(self) -> MotionTask:
        given = [k for k in ("mass", "com", "inertia") if getattr(self, k) is not None]
        if self.density is not None:
            if given:
                raise ValueError(
                    "density gives the mass, centre of mass and inertia from the object's "
                    f"geometry: leave out {', '.join(given)}, or leave out density"
                )
            return self
        if self.mass is None or self.inertia is None:
            raise ValueError("a motion task needs mass and inertia (and com), or density")
        m = self.inertia
        scale = max(abs(v) for row in m for v in row) or 1.0
        if any(abs(m[i][j] - m[j][i]) > 1e-9 * scale for i in range(3) for j in range(i)):
            raise ValueError("inertia must be symmetric (row i, column j equal to row j, column i)")
        # Sylvester's criterion: the leading principal minors are positive
        minors = (
            m[0][0],
            m[0][0] * m[1][1] - m[0][1] * m[1][0],
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]),
        )
        for k, minor in enumerate(minors, start=1):
            if not minor > 1e-12 * scale**k:
                raise ValueError(
                    "inertia must be positive definite (a body's inertia about its centre of "
                    f"mass is): its leading {k} × {k} minor is {minor:.6g}"
                )
        return self


Task = Annotated[TrajectoryTask | BoxTask | MotionTask, Field(discriminator="kind")]
