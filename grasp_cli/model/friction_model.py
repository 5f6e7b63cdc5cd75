"""The scenario's ``friction`` section: each contact's model, friction and force limit.

Part of the scenario file's models (:mod:`grasp_cli.model.scenario`).
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Discriminator, Field, Tag, model_validator

from grasp_cli.model.fields import NonNegative, Positive
from grasp_cli.model.validation import StrictModel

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


#: the most edges a pyramid may have: at 256 it reaches 0.008 % short of the cone (cos π/256),
#: and its LPs grow with the edges (beyond, ``exact`` is the true cone)
MAX_EDGES = 256

Edges = Annotated[
    Annotated[int, Field(ge=3, le=MAX_EDGES), Tag("a number of edges")]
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
    compliance: NonNegative = Field(
        0.0,
        description="a length: how far the pad gives under its force limit (0: rigid). A "
        "compliant pad touches wherever it would overlap the object once pressed in by this "
        "much (its patch, replacing patch_gap and patch_angle), and grasp verify simulates the "
        "pad as a spring that sinks this far under the force limit",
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
    compliance: NonNegative | None = None


class FrictionModel(StrictModel):
    """Friction of every contact (``default``), with overrides per finger name or ``palm``."""

    default: FrictionParams
    contacts: dict[str, FrictionOverride] = Field(default_factory=dict)
