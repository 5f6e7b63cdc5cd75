"""The scenario's ``hand`` section: finger chains or a URDF hand, the palm, the coupling, link
collisions, what touches.

Part of the scenario file's models (:mod:`grasp_cli.model.scenario`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal

from pydantic import Discriminator, Field, Tag, ValidationInfo, model_validator

from grasp_cli.model.fields import NonNegative, Number, Pose, Positive, Vec3, require_unique
from grasp_cli.model.object_model import (
    BoxShape,
    CapsuleShape,
    EllipsoidPatchShape,
    FrustumShape,
    PolytopeShape,
    ShapeField,
    SphereShape,
)
from grasp_cli.model.touch import TouchModel
from grasp_cli.model.validation import StrictModel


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
        require_unique(names, "finger")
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
        require_unique(touch.fingers, "touch.fingers entry")
        most = len(names) + int(self.palm.contact)
        if touch.at_least is not None and touch.at_least > most and not touch.links:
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
