"""What the tool's input files share: the strict model base (unknown keys are errors, values
frozen) and one located line per problem (``file:line:col: field: what was expected``), for
scenarios, grasps files and batch files alike."""

from __future__ import annotations

import difflib
import typing
from typing import Any, TypeVar

from pydantic import BaseModel, ConfigDict, ValidationError

from grasp_cli.model.yaml_source import Marks


class StrictModel(BaseModel):
    """The base of every model of an input file: unknown keys are errors, values are frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True, defer_build=True)


M = TypeVar("M", bound=BaseModel)


def validated(model: type[M], data: Any, marks: Marks, source: str, error: type[Exception]) -> M:
    """``data`` validated as ``model``; else ``error(source, problems)`` with one located line
    per problem.

    Raises:
        error: if ``data`` does not validate.
    """
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise error(source, describe_errors(exc, data, marks, source, model)) from None


def location(source: str, marks: Marks, path: tuple[Any, ...]) -> str:
    """``file:line:col: `` for the deepest known prefix of ``path``."""
    for cut in range(len(path), -1, -1):
        if path[:cut] in marks:
            line, col = marks[path[:cut]]
            return f"{source}:{line}:{col}: "
    return f"{source}: "


def describe_errors(
    exc: ValidationError, data: Any, marks: Marks, source: str, root: type[BaseModel]
) -> list[str]:
    """One located line per validation problem (``root`` is the model validated, for hints)."""
    lines = []
    for error in exc.errors():
        path, node = _data_path(error["loc"], data)
        field = dotted(path) or "(top level)"
        message = error["msg"].removeprefix("Value error, ")
        if error["type"] == "extra_forbidden":
            siblings = _known_keys(error["loc"][:-1], root)
            close = difflib.get_close_matches(str(error["loc"][-1]), siblings, n=1)
            message = "unknown key" + (f"; did you mean {close[0]!r}?" if close else "")
        elif error["type"] == "missing":
            message = "required field is missing"
        elif "input" in error and error["type"] not in ("value_error", "assertion_error"):
            message += f" (found {_short(error['input'])})"
        lines.append(f"{location(source, marks, path)}{field}: {message}")
    return lines


def _data_path(loc: tuple[Any, ...], data: Any) -> tuple[tuple[Any, ...], Any]:
    """The part of a pydantic location that exists in the data (union tags, phrases such as
    "chain hand", are dropped); a missing field's name is kept at the end."""
    path: list[Any] = []
    node = data
    for i, item in enumerate(loc):
        in_dict = isinstance(node, dict) and item in node
        in_list = isinstance(node, list) and isinstance(item, int) and 0 <= item < len(node)
        if in_dict or in_list:
            node = node[item]
            path.append(item)
        elif (
            i == len(loc) - 1
            and " " not in str(item)
            and not (isinstance(node, dict) and node.get("kind") == item)
        ):
            path.append(item)
    return tuple(path), node


def dotted(path: tuple[Any, ...]) -> str:
    out = ""
    for item in path:
        out += f"[{item}]" if isinstance(item, int) else (f".{item}" if out else str(item))
    return out


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _known_keys(loc: tuple[Any, ...], root: type[BaseModel]) -> list[str]:
    """Field names of the model at ``loc`` (for "did you mean")."""
    model: Any = root
    annotation: Any = None
    for item in loc:
        if isinstance(item, int) or model is None:
            continue
        fields = getattr(model, "model_fields", None)
        if fields is not None and item in fields:
            annotation = fields[item].annotation
            model = _inner_model(annotation)
        else:  # a union's tag: the member whose kind it is
            model = _member_by_tag(annotation, str(item)) or model
    fields = getattr(model, "model_fields", {}) if model is not None else {}
    return [f.alias or name for name, f in fields.items()]


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    """Every model type inside list[...], dict[..., ...], Optional or a union."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in typing.get_args(annotation) for m in _models_in(arg)]


def _inner_model(annotation: Any) -> Any:
    """The first model type inside an annotation, or None."""
    models = _models_in(annotation)
    return models[0] if models else None


def _member_by_tag(annotation: Any, tag: str) -> Any:
    """The model of a tagged union whose ``kind`` is ``tag``, or None."""
    for model in _models_in(annotation):
        kind = model.model_fields.get("kind")
        if kind is not None and tag in typing.get_args(kind.annotation):
            return model
        if getattr(model, "tag", None) == tag:
            return model
    return None
