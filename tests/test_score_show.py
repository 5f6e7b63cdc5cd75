"""grasp score, schema, validate and show, through the real command line."""

from __future__ import annotations

import json
import stat
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from grasp_cli.cli import app
from grasp_cli.commands.schema import render, schemas

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"
runner = CliRunner()


def score(args: list[str], out: Path) -> dict:
    result = runner.invoke(app, ["score", *args, "-o", str(out)])
    assert result.exit_code == 0, result.output
    return json.loads((out / "score.json").read_text())


def test_scoring_a_plan_reproduces_its_qualities_exactly(
    bulb_plan_file: Path, tmp_path: Path
) -> None:
    plan = json.loads(bulb_plan_file.read_text())
    doc = score([str(bulb_plan_file), "-s", str(SCENARIOS / "bulb.yaml"), "-q"], tmp_path)
    assert [g["id"] for g in doc["grasps"]] == [g["id"] for g in plan["grasps"]]
    for scored, planned in zip(doc["grasps"], plan["grasps"], strict=True):
        assert scored["quality"] == planned["quality"]  # bit for bit
    for task in ("a", "b"):
        assert doc["tasks"][task]["best"] == plan["tasks"][task]["optimal"]
    csv_lines = (tmp_path / "score.csv").read_text().splitlines()
    assert csv_lines[0] == "id,quality_a,quality_b" and len(csv_lines) == len(plan["grasps"]) + 1
    mode = stat.S_IMODE((tmp_path / "score.json").stat().st_mode)
    assert mode & stat.S_IRGRP and mode & stat.S_IROTH  # an ordinary, readable file


def test_cross_comparison_of_the_optima(bulb_plan_file: Path, tmp_path: Path) -> None:
    result = runner.invoke(
        app,
        [
            "score",
            str(bulb_plan_file),
            "-s",
            str(SCENARIOS / "bulb.yaml"),
            "--optimal",
            "-o",
            str(tmp_path),
        ],
    )
    assert result.exit_code == 0
    doc = json.loads((tmp_path / "score.json").read_text())
    plan = json.loads(bulb_plan_file.read_text())
    assert len(doc["grasps"]) == 2
    for g in doc["grasps"]:
        planned = next(p for p in plan["grasps"] if p["id"] == g["id"])
        assert g["quality"] == planned["quality"]
    assert "task a" in result.output and "task b" in result.output


def test_detail_forces_balance_the_peak_wrench(bulb_plan_file: Path, tmp_path: Path) -> None:
    """Physics check: the reported contact forces cancel the task wrench at the peak sample, lie in
    their friction cones, and the largest load is σ."""
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import task_samples

    doc = score(
        [str(bulb_plan_file), "-s", str(SCENARIOS / "bulb.yaml"), "--optimal", "--detail", "-q"],
        tmp_path,
    )
    plan = json.loads(bulb_plan_file.read_text())
    wrenches = {t.name: t.wrenches for t in task_samples(load_scenario(SCENARIOS / "bulb.yaml"))}
    for g in doc["grasps"]:
        planned = next(p for p in plan["grasps"] if p["id"] == g["id"])
        points = np.array([c["point"] for c in planned["contacts"]])
        normals = np.array([c["normal"] for c in planned["contacts"]])
        for task, d in g["detail"].items():
            forces = np.array([c["force"] for c in d["contacts"]])
            total = np.r_[forces.sum(axis=0), np.cross(points, forces).sum(axis=0)]
            np.testing.assert_allclose(total, -wrenches[task][d["peak_sample"]], atol=1e-8)
            fn = np.sum(forces * normals, axis=1)
            ft = np.linalg.norm(forces - fn[:, None] * normals, axis=1)
            assert np.all(fn >= -1e-9) and np.all(ft <= 0.2 * fn + 1e-9)
            loads = np.array([c["load"] for c in d["contacts"]])
            assert loads.max() == pytest.approx(d["sigma"], abs=1e-9)
            assert d["sigma"] == pytest.approx(g["quality"][task], abs=1e-12)
            assert d["limiting"]


def test_hand_written_grasps_file(tmp_path: Path) -> None:
    """Two opposed contacts and a palm, written by hand, with a friction override."""
    grasps = {
        "grasps": [
            {
                "id": "pinch",
                "contacts": [
                    {"point": [0, 20, 0], "normal": [0, -1, 0], "body": "f1"},
                    {"point": [0, -20, 0], "normal": [0, 1, 0], "body": "f2", "mu": 0.5},
                    {"point": [-20, 0, 0], "normal": [1, 0, 0], "tangent": [0, 0, 1]},
                ],
            },
        ]
    }
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump(grasps))
    doc = score([str(path), "-s", str(SCENARIOS / "bulb.yaml"), "-q"], tmp_path / "out")
    q = doc["grasps"][0]["quality"]
    assert set(q) == {"a", "b"}
    # Independent check with a fresh LP built here from the same contacts.
    from test_quality import fresh_sigma

    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import task_samples
    from grasp_cli.quality.friction import Friction

    tasks = {t.name: t for t in task_samples(load_scenario(SCENARIOS / "bulb.yaml"))}
    c = grasps["grasps"][0]["contacts"]
    points = np.array([x["point"] for x in c], float)
    normals = np.array([x["normal"] for x in c], float)
    hints = np.array([normals[0], normals[1], [0, 0, 1.0]])
    friction = Friction(np.array([0.2, 0.5, 0.2]), np.full(3, 10.0), (10, 10, 10))
    for name, task in tasks.items():
        sigma = fresh_sigma(points, normals, hints, friction, task.wrenches[::10])
        expected = -1.0 if np.any(sigma < 0) else sigma.max()
        if expected >= 0:
            assert q[name] >= expected - 1e-9  # every 10th sample is a lower bound
        else:
            assert q[name] == -1.0


def test_other_scenarios_grasps_are_refused_unless_forced(
    bulb_plan_file: Path, tmp_path: Path
) -> None:
    args = [
        "score",
        str(bulb_plan_file),
        "-s",
        str(SCENARIOS / "bottle.yaml"),
        "-o",
        str(tmp_path),
        "-q",
    ]
    refused = runner.invoke(app, args)
    assert refused.exit_code == 2
    assert "made for another scenario" in refused.output and "--force" in refused.output
    forced = runner.invoke(app, [*args, "--force"])
    assert forced.exit_code == 0
    assert "warning:" in forced.output


def test_bad_grasps_file_is_located(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(
        "grasps:\n  - id: 1\n    contacts:\n      - {point: [0, 0], normal: [1, 0, 0]}\n"
    )
    result = runner.invoke(
        app, ["score", str(path), "-s", str(SCENARIOS / "bulb.yaml"), "-o", str(tmp_path / "o")]
    )
    assert result.exit_code == 2
    assert f"{path}:4:" in result.output and "grasps[0].contacts[0].point" in result.output
    assert not (tmp_path / "o").exists()


def test_committed_schemas_are_current() -> None:
    for name, schema in schemas().items():
        committed = (ROOT / "schemas" / name).read_text()
        assert committed == render(schema), f"schemas/{name} is stale: run `grasp schema`"


@pytest.mark.parametrize("name", ["bulb", "bottle"])
def test_shipped_scenarios_validate_against_the_schema(name: str) -> None:
    schema = json.loads((ROOT / "schemas" / "scenario.schema.json").read_text())
    text = (SCENARIOS / f"{name}.yaml").read_text()
    assert text.startswith("# yaml-language-server: $schema=../schemas/scenario.schema.json")
    jsonschema.validate(yaml.safe_load(text), schema)
    with pytest.raises(jsonschema.ValidationError):
        broken = yaml.safe_load(text)
        broken["object"]["parts"][0]["kind"] = "cube"
        jsonschema.validate(broken, schema)


def test_plan_json_validates_against_the_grasps_schema(bulb_plan_file: Path) -> None:
    schema = json.loads((ROOT / "schemas" / "grasps.schema.json").read_text())
    jsonschema.validate(json.loads(bulb_plan_file.read_text()), schema)


def test_validate_describes_without_planning() -> None:
    result = runner.invoke(app, ["validate", str(SCENARIOS / "bulb.yaml")])
    assert result.exit_code == 0, result.output
    for text in (
        "head",
        "sphere",
        "neck",
        "frustum",
        "f1",
        "phi (5)",
        "psi (8)",
        "theta (8)",
        "320",
        "500",
        "valid",
    ):
        assert text in result.output


def test_show_writes_a_picture_and_a_scene(bulb_plan_file: Path, tmp_path: Path) -> None:
    import trimesh
    from PIL import Image

    png = tmp_path / "g.png"
    result = runner.invoke(
        app,
        [
            "show",
            str(bulb_plan_file),
            "-s",
            str(SCENARIOS / "bulb.yaml"),
            "-t",
            "b",
            "-o",
            str(png),
        ],
    )
    assert result.exit_code == 0, result.output
    with Image.open(png) as image:
        assert image.size[0] > 1000 and image.size[1] > 500
        colours = np.asarray(image.convert("RGB")).reshape(-1, 3)
        assert len(np.unique(colours[::50], axis=0)) > 50  # a picture, not a blank page
    scene = trimesh.load(tmp_path / "g.glb")
    names = " ".join(scene.geometry)
    assert "part head" in names and "tip f1" in names and "force" in names


def test_plan_plot_draws_each_optimum(tmp_path: Path) -> None:
    result = runner.invoke(
        app, ["plan", str(SCENARIOS / "bulb.yaml"), "-o", str(tmp_path), "-q", "--plot"]
    )
    assert result.exit_code == 0
    assert (tmp_path / "optimal-a.png").stat().st_size > 10_000
    assert (tmp_path / "optimal-b.png").stat().st_size > 10_000
