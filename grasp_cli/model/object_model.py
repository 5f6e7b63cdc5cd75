"""The scenario's ``object`` section: convex shapes, mesh parts and their decomposition.

Part of the scenario file's models (:mod:`grasp_cli.model.scenario`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, ValidationInfo, model_validator

from grasp_cli.model.fields import NonNegative, Number, Pose, Positive, Vec3, require_unique
from grasp_cli.model.validation import StrictModel


class _Placed(StrictModel):
    pose: Pose = Pose()


class _ShapeBase(_Placed):
    extension: NonNegative = Field(0.0, description="radius of the spherical extension (rounding)")


class _Named(StrictModel):
    name: str = Field(min_length=1)


class SphereShape(_ShapeBase):
    """A ball of ``radius`` centred at the part's origin (``pose.position``)."""

    kind: Literal["sphere"]
    radius: Positive


class Circle(StrictModel):
    z: Number = Field(description="height of the circle on the part's z axis")
    radius: NonNegative


class FrustumShape(_ShapeBase):
    """Convex hull of two coaxial circles on the part's z axis (a cone when one radius is 0)."""

    kind: Literal["frustum"]
    circles: tuple[Circle, Circle]

    @model_validator(mode="after")
    def _check(self) -> FrustumShape:
        a, b = self.circles
        if a.z == b.z:
            raise ValueError("the two circles must be at different heights (z)")
        if a.radius == 0 and b.radius == 0:
            raise ValueError("at least one circle must have a radius greater than 0")
        return self


class PolytopeShape(_ShapeBase):
    """Convex hull of ``vertices`` (in the part's frame)."""

    kind: Literal["polytope"]
    vertices: list[Vec3] = Field(min_length=4)

    @model_validator(mode="after")
    def _volume(self) -> PolytopeShape:
        import numpy as np

        v = np.array(self.vertices)
        centred = v - v.mean(axis=0)
        scale = max(float(np.abs(centred).max()), 1e-300)
        if np.linalg.matrix_rank(centred, tol=1e-9 * scale) < 3:
            raise ValueError(
                "the vertices lie in a plane or on a line, so they span no volume; give at least "
                "4 affinely independent vertices"
            )
        return self


class BoxShape(_ShapeBase):
    """A box centred at the part's origin with edges along its axes (with an extension: a box
    with rounded edges and corners)."""

    kind: Literal["box"]
    size: tuple[Positive, Positive, Positive] = Field(description="edge lengths along x, y, z")


class CapsuleShape(_Placed):
    """All points within ``radius`` of the segment between ``ends`` (the part's frame)."""

    kind: Literal["capsule"]
    ends: tuple[Vec3, Vec3]
    radius: Positive

    @model_validator(mode="after")
    def _distinct(self) -> CapsuleShape:
        if self.ends[0] == self.ends[1]:
            raise ValueError("the two ends must differ (for a ball, use kind: sphere)")
        return self


#: a latitude, from the south pole to the north (a bound on the value an expression gives)
Latitude = Annotated[Number, Field(ge=-math.pi / 2, le=math.pi / 2)]


class LatitudeRange(StrictModel):
    lo: Latitude = -math.pi / 2
    hi: Latitude = math.pi / 2

    @model_validator(mode="after")
    def _order(self) -> LatitudeRange:
        if not self.lo < self.hi:
            raise ValueError(f"lo must be less than hi, got lo={self.lo}, hi={self.hi}")
        return self


class EllipsoidPatchShape(_ShapeBase):
    """The ellipsoid x²/a² + y²/a_y² + z²/b² ≤ 1 cut by the planes at parametric latitudes lo and
    hi (z = b sin γ): a barrel with flat ends. Without ``latitude``, the whole ellipsoid; without
    ``a_y``, one of revolution (a_y = a, the paper's case)."""

    kind: Literal["ellipsoid_patch"]
    a: Positive = Field(description="semi-axis along the part's x (and y, without a_y)")
    b: Positive = Field(description="semi-axis along the part's z")
    a_y: Positive | None = Field(None, description="semi-axis along the part's y, if not a")
    latitude: LatitudeRange = LatitudeRange()


class Decomposition(StrictModel):
    """Settings of CoACD's approximate convex decomposition."""

    threshold: float = Field(0.05, gt=0, le=1, description="concavity allowed in each piece")
    max_hulls: int = Field(-1, ge=-1, description="at most this many pieces (-1: no limit)")
    resolution: int = Field(50, ge=20, le=200, description="voxel resolution of preprocessing")
    max_vertices: int = Field(
        32, ge=0, description="simplify each piece to at most this many vertices (0: no limit)"
    )
    iterations: int = Field(60, ge=10, description="tree-search iterations per cut")
    seed: int = Field(0, ge=0)
    max_faces: int = Field(
        10000,
        ge=0,
        le=2_000_000,
        description="simplify a mesh with more faces to this many (quadric decimation) before "
        "decomposing (0: never); CoACD's time grows faster than the face count",
    )


HullVertices = Annotated[
    int,
    Field(
        ge=8,
        le=4096,
        description="a convex hull (or piece) with more vertices is replaced by a circumscribed "
        "one with at most this many (it contains the exact one; the distance is reported)",
    ),
]


class MeshPart(_ShapeBase, _Named):
    """A triangle mesh file (STL, OBJ, PLY, GLB...), used as its convex hull or split into convex
    pieces by an approximate convex decomposition (cached). ``file`` is relative to the scenario."""

    kind: Literal["mesh"]
    file: str = Field(min_length=1)
    scale: Positive = 1.0
    convex: Literal["hull", "decompose"] = "hull"
    decomposition: Decomposition = Decomposition()
    max_vertices: HullVertices | None = Field(
        None,
        description="a hull (or piece) with more vertices is replaced by a circumscribed one with "
        "at most this many; default: the fewest (64 doubled up to 4096) whose rounding is within "
        "the object's fidelity",
    )

    @model_validator(mode="after")
    def _exists(self, info: ValidationInfo) -> MeshPart:
        base = Path((info.context or {}).get("base_dir", "."))
        path = base / self.file
        if path.is_dir():
            raise ValueError(f"{str(path)!r} is a folder, not a mesh file")
        if not path.is_file():
            raise ValueError(f"mesh file {str(path)!r} does not exist")
        return self


class SpherePart(SphereShape, _Named):
    __doc__ = SphereShape.__doc__


class FrustumPart(FrustumShape, _Named):
    __doc__ = FrustumShape.__doc__


class PolytopePart(PolytopeShape, _Named):
    __doc__ = PolytopeShape.__doc__


class EllipsoidPatchPart(EllipsoidPatchShape, _Named):
    __doc__ = EllipsoidPatchShape.__doc__


class BoxPart(BoxShape, _Named):
    __doc__ = BoxShape.__doc__


class CapsulePart(CapsuleShape, _Named):
    __doc__ = CapsuleShape.__doc__


Shape = SphereShape | FrustumShape | PolytopeShape | EllipsoidPatchShape | BoxShape | CapsuleShape

Part = Annotated[
    SpherePart | FrustumPart | PolytopePart | EllipsoidPatchPart | BoxPart | CapsulePart | MeshPart,
    Field(discriminator="kind"),
]


class ObjectModel(StrictModel):
    """The object: a union of convex parts (and, for ``grasp verify``, its mass)."""

    parts: list[Part] = Field(min_length=1)
    mass: Positive | None = Field(
        None, description="kg, for the simulator (grasp verify); spread by volume over the parts"
    )
    density: Positive | None = Field(
        None,
        description="kg/m³, for the simulator when mass is not given (default 1000, water)",
    )
    fidelity: Positive | None = Field(
        None,
        description="length: how close to a mesh part's own triangles its planning model and the "
        "contacts on it must be (default 0.005 × the diameter of the object's bounding ball)",
    )

    @model_validator(mode="after")
    def _unique(self) -> ObjectModel:
        require_unique([p.name for p in self.parts], "part")
        if self.mass is not None and self.density is not None:
            raise ValueError("give mass or density, not both")
        return self


ShapeField = Annotated[Shape, Field(discriminator="kind")]
