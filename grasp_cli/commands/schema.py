"""JSON Schemas of the scenario, grasps and batch files, generated from the pydantic models."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from grasp_cli.batch.spec import BatchModel
from grasp_cli.files import json_text, write_atomic
from grasp_cli.model.grasps_file import GraspsDocument
from grasp_cli.model.scenario import Scenario

BASE = "https://grasp.invalid/schemas/"


def schemas() -> dict[str, dict[str, Any]]:
    """File name -> JSON Schema (draft 2020-12)."""
    out = {}
    for name, model, title in (
        ("scenario.schema.json", Scenario, "grasp scenario"),
        ("grasps.schema.json", GraspsDocument, "grasp grasps file"),
        ("batch.schema.json", BatchModel, "grasp batch file"),
    ):
        schema = model.model_json_schema(by_alias=True, mode="validation")
        out[name] = {
            "$schema": "https://json-schema.org/draft/2020-12/schema",
            "$id": BASE + name,
            "title": title,
            **{k: v for k, v in schema.items() if k != "title"},
        }
    return out


def render(schema: dict[str, Any]) -> str:
    return json_text(schema)


def write_schemas(directory: Path) -> list[Path]:
    """Write every schema into ``directory``; return the paths."""
    paths = []
    for name, schema in schemas().items():
        path = directory / name
        write_atomic(path, render(schema))
        paths.append(path)
    return paths


def run(output: Path) -> None:
    """The whole of ``grasp schema``."""
    import typer

    for path in write_schemas(output):
        typer.echo(f"wrote {path}")
