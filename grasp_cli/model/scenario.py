"""The scenario file: pydantic models of the YAML, loading with located errors.

Numbers anywhere in a scenario may be written as expressions (``pi/8``, ``20*cos(pi/6)``) in the
restricted grammar of :mod:`grasp_cli.model.expr`; they may use the scenario's ``constants``.
Task wrench components are expressions in ``t``. Unknown keys and wrong types are errors.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal

from pydantic import (
    ConfigDict,
    Discriminator,
    Field,
    PlainValidator,
    PrivateAttr,
    Tag,
    ValidationError,
    ValidationInfo,
    WithJsonSchema,
    model_validator,
)

from grasp_cli.errors import ExpressionError, ScenarioError
from grasp_cli.model import expr
from grasp_cli.model.touch import TouchModel
from grasp_cli.model.validation import StrictModel, describe_errors, dotted, location
from grasp_cli.model.yaml_source import Marks, load_yaml_with_marks

_NUMBER_SCHEMA = {
    "anyOf": [
        {"type": "number"},
        {"type": "string", "description": "an expression such as 'pi/8' or '20*cos(pi/6)'"},
    ]
}


def _number(value: Any, info: ValidationInfo) -> float:
    """Validator: a finite number, or a constant expression (may use the scenario's constants)."""
    return number_value(value, (info.context or {}).get("constants", {}))


def number_value(value: Any, constants: dict[str, float]) -> float:
    """A finite number, or a constant expression evaluated with ``constants``."""
    if isinstance(value, bool):
        raise ValueError(f"expected a number, found the boolean {value}")
    if isinstance(value, int | float):
        if not math.isfinite(value):
            raise ValueError(f"expected a finite number, found {value}")
        return float(value)
    if isinstance(value, str):
        try:
            return expr.evaluate_constant(value, constants)
        except ExpressionError as exc:
            raise ValueError(str(exc)) from None
    raise ValueError(f"expected a number or an expression, found {type(value).__name__}")


def _wrench_component(value: Any, info: ValidationInfo) -> str:
    """An expression in t (kept as text; parsed here so errors surface at load time)."""
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise ValueError(f"expected a number or an expression in t, found {type(value).__name__}")
    text = repr(float(value)) if not isinstance(value, str) else value
    constants = (info.context or {}).get("constants", {})
    try:
        expr.parse(text, ("t",), constants)
    except ExpressionError as exc:
        raise ValueError(str(exc)) from None
    return text


Number = Annotated[float, PlainValidator(_number), WithJsonSchema(_NUMBER_SCHEMA)]
Positive = Annotated[Number, Field(gt=0)]
NonNegative = Annotated[Number, Field(ge=0)]
Vec3 = tuple[Number, Number, Number]
Wrench = tuple[Number, Number, Number, Number, Number, Number]
WrenchExpression = Annotated[
    str,
    PlainValidator(_wrench_component),
    WithJsonSchema({"anyOf": [{"type": "number"}, {"type": "string"}]}),
]


class Pose(StrictModel):
    """A rigid placement: translation, then URDF roll-pitch-yaw (rad) about fixed x, y, z."""

    position: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)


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


class LatitudeRange(StrictModel):
    lo: Number = Field(-math.pi / 2, ge=-math.pi / 2, le=math.pi / 2)
    hi: Number = Field(math.pi / 2, ge=-math.pi / 2, le=math.pi / 2)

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
        _require_unique([p.name for p in self.parts], "part")
        if self.mass is not None and self.density is not None:
            raise ValueError("give mass or density, not both")
        return self


ShapeField = Annotated[Shape, Field(discriminator="kind")]


class JointModel(StrictModel):
    """A joint; its value is ``gain · β + offset`` (rad, or length units when prismatic)."""

    name: str = Field(min_length=1)
    type: Literal["revolute", "prismatic", "fixed"]
    origin: Pose = Pose()
    axis: Vec3 = (1.0, 0.0, 0.0)
    gain: Number = 1.0
    offset: Number = 0.0
    link: list[ShapeField] = Field(
        default_factory=list,
        description="collision shapes of the link this joint moves, in that link's frame (the "
        "joint's frame after its motion): the finger's body, checked against the object",
    )

    @model_validator(mode="after")
    def _axis(self) -> JointModel:
        if math.hypot(*self.axis) == 0:
            raise ValueError("axis must not be the zero vector")
        return self


class BallTip(StrictModel):
    """A ball fingertip: centre in the last link's frame, and radius."""

    kind: Literal["ball"]
    center: Vec3
    radius: Positive


Tip = Annotated[
    BallTip
    | SphereShape
    | BoxShape
    | CapsuleShape
    | PolytopeShape
    | FrustumShape
    | EllipsoidPatchShape,
    Field(discriminator="kind"),
]


class Bounds(StrictModel):
    lo: Number
    hi: Number

    @model_validator(mode="after")
    def _order(self) -> Bounds:
        if not self.lo < self.hi:
            raise ValueError(f"lo must be less than hi, got lo={self.lo}, hi={self.hi}")
        return self


def _nonzero(vector: tuple[float, float, float] | None, what: str) -> None:
    if vector is not None and math.hypot(*vector) == 0:
        raise ValueError(f"{what} must not be the zero vector")


class FingerModel(StrictModel):
    """A finger: a chain of joints driven by one closing variable β, ending in a fingertip."""

    name: str = Field(min_length=1)
    joints: list[JointModel] = Field(min_length=1)
    tip: Tip = Field(
        description="the fingertip, a convex shape in the last link's frame (ball, sphere, box, "
        "capsule, polytope, frustum or ellipsoid_patch; pose and extension as for object parts)"
    )
    approach: Vec3 | None = Field(
        None,
        description="which way the working side of the tip faces (last link); without it a "
        "contact counts when closing further (β growing) moves the tip into the object",
    )
    beta: Bounds

    @model_validator(mode="after")
    def _approach(self) -> FingerModel:
        _nonzero(self.approach, "approach")
        return self


class PalmModel(StrictModel):
    """The palm: a plane at ``offset`` along the hand's z axis; it touches the object."""

    offset: Number
    contact: bool = True
    shapes: list[ShapeField] = Field(
        default_factory=list,
        description="collision shapes rigid with the palm, in the hand frame (e.g. a disc "
        "ending at z = offset)",
    )


class LinearRow(StrictModel):
    """One equality ``Σ coefficients[f] · β_f = value``."""

    coefficients: dict[str, Number] = Field(min_length=1)
    value: Number = 0.0


class CouplingModel(StrictModel):
    """Linear equalities between fingers' β, met within ``tolerance``.

    ``equal`` lists fingers whose β must agree (``tolerance`` then bounds the largest difference);
    ``linear`` gives general rows (``tolerance`` bounds each row's residual).
    """

    equal: list[str] = Field(default_factory=list)
    linear: list[LinearRow] = Field(default_factory=list)
    tolerance: NonNegative = 0.0


class CollisionModel(StrictModel):
    """How the hand's link bodies are checked: a grasp is feasible only if no body sinks into an
    object part deeper than ``tolerance`` and (with ``fingers``) no two fingers' bodies overlap
    by more than it."""

    tolerance: NonNegative | None = Field(
        None,
        description="largest allowed penetration (a length; default: 0.001 × the diameter of "
        "the object's bounding ball)",
    )
    fingers: bool = Field(True, description="also reject grasps where two fingers intersect")


class _HandBase(StrictModel):
    palm: PalmModel
    coupling: CouplingModel = CouplingModel()
    collision: CollisionModel = CollisionModel()
    touch: TouchModel | None = Field(
        None,
        description="which fingers a grasp needs touching (default: every finger's tip, the "
        "paper's rule)",
    )

    @model_validator(mode="after")
    def _names(self) -> _HandBase:
        names = [f.name for f in self.fingers]  # type: ignore[attr-defined]
        _require_unique(names, "finger")
        if "palm" in names:
            raise ValueError("'palm' is reserved for the palm contact; rename the finger")
        used = list(self.coupling.equal) + [k for r in self.coupling.linear for k in r.coefficients]
        for name in used:
            if name not in names:
                raise ValueError(f"coupling names finger {name!r}, but the fingers are {names}")
        if self.touch is not None:
            self._touch(self.touch, names)
        return self

    def _touch(self, touch: TouchModel, names: list[str]) -> None:
        for name in touch.fingers:
            if name not in names:
                raise ValueError(f"touch.fingers names {name!r}, but the fingers are {names}")
        _require_unique(touch.fingers, "touch.fingers entry")
        most = len(names) + int(self.palm.contact)
        if touch.at_least > most:
            palm = " and the palm" if self.palm.contact else " (the palm is not a contact)"
            raise ValueError(
                f"touch.at_least is {touch.at_least}, but a grasp has at most {most} contacts "
                f"({len(names)} fingers{palm}): lower it"
            )


class ChainHandModel(_HandBase):
    """A hand written as finger chains."""

    tag: ClassVar[str] = "chain hand"
    fingers: list[FingerModel] = Field(min_length=1)


class UrdfSource(StrictModel):
    """A URDF file and the part of it that is the hand."""

    file: str = Field(min_length=1, description="the URDF file, relative to the scenario")
    root: str = Field(min_length=1, description="the hand: this link and every link below it")
    packages: dict[str, str] = Field(
        default_factory=dict,
        description="where package://NAME/ resolves (folders relative to the scenario); default: "
        "searched beside the URDF and in the folders above it",
    )

    @model_validator(mode="after")
    def _exists(self, info: ValidationInfo) -> UrdfSource:
        path = Path((info.context or {}).get("base_dir", ".")) / self.file
        if not path.is_file():
            what = "is a folder, not a file" if path.is_dir() else "does not exist"
            raise ValueError(f"the URDF file {str(path)!r} {what}")
        return self


class JointDriveModel(StrictModel):
    """How β drives one joint: ``q = gain · β + offset``."""

    gain: Number = 1.0
    offset: Number = 0.0


class UrdfFingerModel(StrictModel):
    """A finger of a URDF hand: the chain from the root link to ``tip_link``, the joints β
    drives (others on the chain follow their ``<mimic>``, else stay at 0) and the bounds of β."""

    name: str = Field(min_length=1)
    tip_link: str = Field(min_length=1, description="the link whose geometry touches the object")
    joints: dict[str, JointDriveModel] = Field(min_length=1)
    beta: Bounds
    tip: Tip | None = Field(
        None, description="the fingertip in the tip link's frame (default: its collision geometry)"
    )
    approach: Vec3 | None = Field(
        None, description="as for chain fingers; default: the closing motion decides"
    )

    @model_validator(mode="after")
    def _approach(self) -> UrdfFingerModel:
        _nonzero(self.approach, "approach")
        return self


class UrdfHandModel(_HandBase):
    """A hand loaded from a URDF file."""

    tag: ClassVar[str] = "urdf hand"
    urdf: UrdfSource
    frame: Pose = Field(
        Pose(), description="the hand frame H in the root link: z from the palm into the object"
    )
    fingers: list[UrdfFingerModel] = Field(min_length=1)


def _hand_kind(value: Any) -> str:
    """Which hand a mapping (when validating) or a model (when dumping) is: by its ``urdf``."""
    urdf = "urdf" in value if isinstance(value, dict) else hasattr(value, "urdf")
    return "urdf hand" if urdf else "chain hand"


HandModel = Annotated[
    Annotated[ChainHandModel, Tag("chain hand")] | Annotated[UrdfHandModel, Tag("urdf hand")],
    Discriminator(_hand_kind),
]


ContactKind = Literal["point", "frictionless", "soft"]


#: the message for ``edges: exact`` on a contact without a friction cone
NO_CONE = (
    "edges: exact needs a friction cone, and a frictionless contact has none (it carries a "
    "normal force only): give edges a number, or choose the point or soft model"
)
SOFT_NEEDS_TORSION = "a soft contact needs torsion > 0 (a length: |τ| ≤ torsion · f_n)"


def contact_model_problem(
    model: str | None, edges: int | str | None, torsion: float | None
) -> str | None:
    """What is wrong with a contact's model, edges and torsion together, or None: the rules of
    ``friction`` entries, checked on each entry as read and again on a body's merged values
    (quality/friction.py)."""
    if model == "soft" and not (torsion or 0) > 0:
        return SOFT_NEEDS_TORSION
    if model == "frictionless" and edges == "exact":
        return NO_CONE
    return None


def _edges_kind(value: Any) -> str:
    return "the word exact" if isinstance(value, str) else "a number of edges"


Edges = Annotated[
    Annotated[int, Field(ge=3), Tag("a number of edges")]
    | Annotated[Literal["exact"], Tag("the word exact")],
    Discriminator(_edges_kind),
]


class FrictionParams(StrictModel):
    mu: NonNegative = Field(description="Coulomb friction coefficient")
    force_limit: Positive = Field(description="upper bound f_U on the normal force")
    edges: Edges = Field(
        description="edges l of the inscribed friction pyramid, or exact: the true cone (a "
        "second-order cone program)"
    )
    model: ContactKind = Field(
        "point",
        description="point (Coulomb friction), frictionless (normal force only) or soft (also "
        "a moment about the normal, |τ| ≤ torsion · f_n: a pad)",
    )
    torsion: NonNegative = Field(0.0, description="a soft contact's torsion length")
    patch: bool = Field(
        True,
        description="a polytope tip's flat face (or edge) pressed on the object touches along "
        "the faces' overlap, a contact patch, instead of at a point (with a pyramid; not with "
        "edges: exact)",
    )
    patch_gap: NonNegative | None = Field(
        None,
        description="a length: the object's surface within it of a pad's face touches the pad "
        "(default: the hand's collision tolerance, the depth a body may be pressed in)",
    )
    patch_angle: NonNegative | None = Field(
        None,
        description="rad: a pad's face out of line with the object's face by at most this "
        "touches it flat (default: the tilt at which its far side, the tip's size away, stays "
        "within patch_gap)",
    )

    @model_validator(mode="after")
    def _torsion(self) -> FrictionParams:
        problem = contact_model_problem(self.model, self.edges, self.torsion)
        if problem is not None:
            raise ValueError(problem)
        return self


class FrictionOverride(StrictModel):
    mu: NonNegative | None = None
    force_limit: Positive | None = None
    edges: Edges | None = None
    model: ContactKind | None = None
    torsion: NonNegative | None = None
    patch: bool | None = None
    patch_gap: NonNegative | None = None
    patch_angle: NonNegative | None = None


class FrictionModel(StrictModel):
    """Friction of every contact (``default``), with overrides per finger name or ``palm``."""

    default: FrictionParams
    contacts: dict[str, FrictionOverride] = Field(default_factory=dict)


class Axis(StrictModel):
    """A grid axis ``from, from + step, …`` up to ``to`` (included when ``endpoint``)."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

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
    """``count`` near-uniform directions (a Fibonacci sphere)."""

    count: int = Field(ge=1)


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


class SearchModel(StrictModel):
    joint_samples: int = Field(
        256, ge=8, description="grid points per finger used to bracket the contact roots"
    )
    recentre: bool = Field(
        False,
        description="where coupled fingers all touch but their β miss the coupling (and the "
        "palm does not touch), let them push the free object until it holds: the hand shifts "
        "from its placement (plan.json's shift), as a parallel jaw centres a box",
    )


class PullsModel(StrictModel):
    """``grasp verify --protocol pulls``, the force-closure test of DexGraspBench (SI units):
    the object free and without gravity, the hand fixed at its pose, every moving joint on a
    position servo; the servos' targets go from the plan to a squeeze past it, then the object
    is pulled with ``acceleration`` × its mass along +x, −x, +y, −y, +z, −z (each from the
    planned state again). Held: under every pull the object moves less than ``displacement``
    and turns less than ``rotation``. The defaults are the benchmark's (its object mass, pull,
    thresholds, friction and solver); the squeeze and the servos' stiffness are this tool's, as
    the benchmark takes them from the hand's own model and the grasp's data."""

    object_mass: Positive | None = Field(
        0.1, description="kg; null: the scenario's (object.mass, or its density)"
    )
    acceleration: Positive = Field(10.0, description="m/s²: each pull is this times the mass")
    pull_time: Positive = Field(2.0, description="s each pull lasts")
    grip: float = Field(
        1.0,
        gt=0,
        le=1,
        description="the squeeze presses each contact with at most this share of its force "
        "limit: the grasp's own grip, contact forces in equilibrium with no load",
    )
    squeeze_time: Positive = Field(0.4, description="s from the plan's targets to the squeeze")
    kp_revolute: Positive = Field(5.0, description="N·m/rad, a revolute joint's servo")
    kp_prismatic: Positive = Field(1000.0, description="N/m, a prismatic joint's servo")
    dampratio: Positive = Field(1.0, description="the servos' damping (1: critical)")
    servo_frequency: Positive = Field(
        20.0,
        description="Hz: each joint gets the armature (the motor's inertia seen at the joint) "
        "that keeps its servo's natural frequency at most this, so the time step resolves it",
    )
    mu: NonNegative | None = Field(0.6, description="friction coefficient; null: the scenario's")
    torsion: NonNegative | None = Field(
        0.02, description="m, torsional friction (MuJoCo's); null: the scenario's"
    )
    displacement: Positive = Field(0.05, description="m: held if the object moves less")
    rotation: Positive = Field(math.radians(15.0), description="rad: and turns less")
    timestep: Positive = Field(0.004, description="s")
    impratio: Positive = Field(10.0, description="MuJoCo's ratio of frictional to normal impedance")
    noslip_iterations: int = Field(2, ge=0, description="MuJoCo's no-slip solver iterations")
    solref: tuple[Positive, Positive] = Field(
        (0.005, 1.0), description="the hand's contacts: time constant (s), damping ratio"
    )
    solimp: tuple[Positive, Positive, Positive] = Field(
        (0.5, 0.99, 0.0001), description="the hand's contacts: impedance from, to, and width (m)"
    )


class SimulationModel(StrictModel):
    """How ``grasp verify`` tests a grasp in MuJoCo (SI units; sizes relative to the diameter of
    the object's bounding ball)."""

    timestep: Positive = Field(0.001, description="s, the simulator's fixed time step")
    settle: Positive = Field(0.2, description="s of grip before any load")
    sample_time: Positive = Field(
        0.02, description="s from one sample of a trajectory task to the next"
    )
    ramp: Positive = Field(0.05, description="s to bring a load on (a box vertex, a first sample)")
    hold: Positive = Field(0.1, description="s a box vertex's wrench is held")
    closing: Positive = Field(
        0.005,
        description="a servo's compliance: how far its tip would travel past the contact for "
        "its force to reach the cap, relative to the object's size",
    )
    preload: float = Field(
        1.0,
        gt=0,
        le=1,
        description="the share of its cap each servo (finger or palm) presses with at the "
        "planned contact: 1 grips as hard as the force limits allow",
    )
    displacement: Positive = Field(
        0.02, description="held: the object moves less than this, relative to its size"
    )
    rotation: Positive = Field(0.05, description="held: and turns by less than this (rad)")
    finger_frequency: Positive = Field(
        30.0, description="Hz, natural frequency of a finger on its servo (critically damped)"
    )
    hand_density: Positive = Field(1000.0, description="kg/m³ of the hand's links")
    pulls: PullsModel = Field(
        default_factory=PullsModel, description="grasp verify --protocol pulls"
    )

    @model_validator(mode="after")
    def _steps(self) -> SimulationModel:
        for name in ("settle", "sample_time", "ramp", "hold"):
            if getattr(self, name) < self.timestep:
                raise ValueError(f"{name} is shorter than one time step ({self.timestep} s)")
        if 2.0 * self.finger_frequency * self.timestep > 0.25:
            raise ValueError(
                "finger_frequency is too high for the time step: keep it below "
                f"{0.125 / self.timestep:g} Hz (8 steps per period)"
            )
        return self


class RobustnessModel(StrictModel):
    """How ``robust_quality`` perturbs the hand's pose (``grasp plan --robust``): every sample
    shifts the hand frame by exactly ``translation`` along a random direction and turns it by
    exactly ``rotation`` about a random axis through its origin."""

    translation: NonNegative | None = Field(
        None,
        description="length units; default: 1 % of the diagonal of the object's bounding box",
    )
    rotation: NonNegative = Field(0.02, description="rad")
    samples: int = Field(24, ge=1, le=10_000, description="perturbed poses per grasp")
    seed: int = Field(0, ge=0, description="seed of the generator that draws the perturbations")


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
    search: SearchModel = SearchModel()
    simulation: SimulationModel = SimulationModel()
    robustness: RobustnessModel | None = Field(
        None, description="perturbations of the hand's pose for robust_quality"
    )

    @model_validator(mode="after")
    def _references(self) -> Scenario:
        _require_unique([t.name for t in self.tasks], "task")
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
        for key in self.friction.contacts:
            if key not in names:
                raise ValueError(
                    f"friction.contacts has {key!r}, which is neither a finger nor 'palm' "
                    f"(choose from {sorted(names)})"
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


def _require_unique(names: list[str], what: str) -> None:
    seen: set[str] = set()
    for name in names:
        if name in seen:
            raise ValueError(f"two {what}s are named {name!r}; {what} names must be unique")
        seen.add(name)


# --- loading -----------------------------------------------------------------------------------


def load_scenario(path: str | Path) -> Scenario:
    """Read, parse and validate a scenario file; every problem is reported with its location."""
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError(source, [f"{source}: cannot read the file: {exc.strerror}"]) from None
    data, marks = load_yaml_with_marks(text, source)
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
