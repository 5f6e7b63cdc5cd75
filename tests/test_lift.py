"""``grasp verify --protocol lift``: the shipped gripper lifts the mug off a table.

The mug (its lowest point at z = 0) planned on ``scene: {table: {normal: [0, 0, 1], rests:
true}}``: each of the ten best ``lift`` grasps is replayed in MuJoCo from the plan's pre-grasp,
grasp, squeeze and lift postures and ends with the mug 0.1 m up; the grasp pressed with no grip
at all (its squeeze the grasp itself) drops it; a plan without a scene is refused with the way
out.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from grasp_cli.cli import app

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
runner = CliRunner()


def _table_scenario(tmp_path: Path) -> Path:
    """gripper.yaml on a table, its pads rigid (the protocol's steps, not the pads, are tested
    here; with its pads that give, 9 of the ten best hold: docs/method.md)."""
    text = (SCENARIOS / "gripper.yaml").read_text().replace(", compliance: 9.2e-5}", "}")
    scene = "\nscene:\n  table: {normal: [0, 0, 1], rests: true}\n"
    path = tmp_path / "table.yaml"
    path.write_text(text.replace("\ntasks:", scene + "\ntasks:", 1))
    for name in ("hands", "meshes"):
        (tmp_path / name).symlink_to(SCENARIOS / name)
    return path


@pytest.mark.slow
def test_the_gripper_lifts_the_mug_off_the_table(tmp_path: Path) -> None:
    scenario = _table_scenario(tmp_path)
    done = runner.invoke(app, ["plan", str(scenario), "-o", str(tmp_path / "p"), "-q"])
    assert done.exit_code == 0, done.output
    plan = tmp_path / "p" / "plan.json"
    args = ["verify", str(plan), "-s", str(scenario), "--protocol", "lift", "--task", "lift",
            "--top", "10", "-o", str(tmp_path / "v")]  # fmt: skip
    lifted = runner.invoke(app, args)
    assert lifted.exit_code == 0, lifted.output
    doc = json.loads((tmp_path / "v" / "verify.json").read_text())
    assert doc["protocol"] == "lift" and len(doc["results"]) == 10
    for r in doc["results"]:
        assert r["held"], r
        assert r["raised"] == pytest.approx(0.1, abs=0.01)  # the lift's 0.1 m
        assert r["before_lift"] < 1e-3  # the hand came in and closed without pushing it
    # the same grasps pressed with nothing: the squeeze is the grasp itself
    slack = json.loads(plan.read_text())
    for g in slack["grasps"]:
        g["squeeze"]["joint_positions"] = dict(g["joint_positions"])
    (tmp_path / "slack.json").write_text(json.dumps(slack))
    args[1], args[-1] = str(tmp_path / "slack.json"), str(tmp_path / "s")
    loose = runner.invoke(app, args)
    assert loose.exit_code == 0, loose.output
    dropped = json.loads((tmp_path / "s" / "verify.json").read_text())["results"]
    assert all(not r["held"] and r["failed"] == "dropped" for r in dropped)


def test_a_plan_without_a_scene_is_refused(bulb_plan_file: Path, tmp_path: Path) -> None:
    args = ["verify", str(bulb_plan_file), "-s", str(SCENARIOS / "bulb.yaml"), "--protocol",
            "lift", "--top", "1", "-o", str(tmp_path / "v")]  # fmt: skip
    refused = runner.invoke(app, args)
    assert refused.exit_code == 2, refused.output
    assert "table" in refused.output and "scene" in refused.output
    assert not (tmp_path / "v").exists()
