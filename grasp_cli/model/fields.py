"""Numbers, expressions and poses as a scenario writes them: the field types every section uses.

Part of the scenario file's models (:mod:`grasp_cli.model.scenario`).
"""

from __future__ import annotations

import math
from typing import Annotated, Any

from pydantic import Field, PlainValidator, ValidationInfo, WithJsonSchema

from grasp_cli.errors import ExpressionError
from grasp_cli.model import expr
from grasp_cli.model.validation import StrictModel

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


def require_unique(names: list[str], what: str) -> None:
    seen: set[str] = set()
    for name in names:
        if name in seen:
            raise ValueError(f"two {what}s are named {name!r}; {what} names must be unique")
        seen.add(name)


# --- loading -----------------------------------------------------------------------------------
