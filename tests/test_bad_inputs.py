"""The corpus of bad inputs: each gives its message, exit code 2, no traceback and no output."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from grasp_cli.cli import app

HERE = Path(__file__).resolve().parent
CORPUS = HERE / "bad_inputs"
EXPECTED = yaml.safe_load((CORPUS / "expected.yaml").read_text())
BULB = HERE.parent / "scenarios" / "bulb.yaml"
ALLEGRO = HERE.parent / "scenarios" / "hands" / "allegro" / "allegro_hand_right.urdf"
MUG = HERE.parent / "scenarios" / "meshes" / "mug.stl"
runner = CliRunner()


def test_the_corpus_is_large_and_complete() -> None:
    files = {p.name for p in CORPUS.iterdir() if p.is_file() and p.name != "expected.yaml"}
    assert files == set(EXPECTED)
    assert len(files) >= 40


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_bad_input_gives_a_clear_error(
    name: str, tmp_path: Path, request: pytest.FixtureRequest
) -> None:
    case = EXPECTED[name]
    out = tmp_path / "out"
    path = CORPUS / name
    command = case.get("command", "plan")
    if command == "plan":
        args = ["plan", str(path), "-o", str(out)]
    elif command == "verify":  # a bad grasps file, verified against the bulb
        args = ["verify", str(path), "-s", str(BULB), "-o", str(out)]
    elif command == "verify-scenario":  # the bulb's plan, verified against a bad scenario
        plan = request.getfixturevalue("bulb_plan_file")
        args = ["verify", str(plan), "-s", str(path), "-o", str(out)]
    elif command == "batch":  # a bad batch file, or a bad template
        args = ["batch", str(path), "-o", str(out)]
    elif command == "hand":  # a bad URDF hand, shown
        args = ["hand", str(path), *case.get("args", [])]
    elif command == "init-hand":  # a bad URDF hand, a scenario written for it on the mug
        args = ["init", str(out / "s.yaml"), "--hand", str(path), "--object", str(MUG)]
    elif command == "init-object":  # a bad mesh, a scenario written for it with the Allegro
        args = ["init", str(out / "s.yaml"), "--hand", str(ALLEGRO), "--object", str(path)]
    else:
        args = ["score", str(path), "-s", str(BULB), "-o", str(out)]
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    assert case["message"] in result.output, result.output
    if name not in ("grasps_other_scenario.yaml", "grid_too_large.yaml"):
        # the message names the file at fault: the scenario, or the URDF it loads
        assert str(CORPUS / case.get("file", name)) in result.output
    assert not out.exists()  # nothing written
