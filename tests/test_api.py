"""The Python API: its values are plan.json's, and docs/api.md's example runs."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

import grasp_cli

ROOT = Path(__file__).resolve().parent.parent


def test_the_api_loads_on_first_use() -> None:
    """``import grasp_cli`` stays light: the API is loaded when a name of it is first asked
    for, and ``grasp_cli.plan`` is the API's."""
    code = (
        "import sys, grasp_cli; assert 'grasp_cli.api' not in sys.modules; f = grasp_cli.plan; "
        "assert 'grasp_cli.api' in sys.modules; print(f.__module__)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "grasp_cli.api"
    with pytest.raises(AttributeError):
        grasp_cli.nothing_here  # noqa: B018


def test_a_plan_in_code_has_plan_jsons_values(bulb_plan_file: Path, tmp_path: Path) -> None:
    """The bulb planned through the API: every grasp's pose, joints and quality are plan.json's
    (the command's file), and writing it gives the command's bytes."""
    result = grasp_cli.plan(ROOT / "scenarios" / "bulb.yaml")
    written = json.loads(bulb_plan_file.read_text())
    assert len(result.grasps) == len(written["grasps"])
    for g, entry in zip(result.grasps, written["grasps"], strict=True):
        assert g.id == entry["id"]
        np.testing.assert_array_equal(g.hand_pose, np.reshape(entry["hand_pose"]["matrix"], (4, 4)))
        assert g.joint_positions == entry["joint_positions"]
        assert g.quality == entry["quality"]
    paths = result.write(tmp_path)
    assert paths["plan"].read_bytes() == bulb_plan_file.read_bytes()
    assert result.optimal == {t: v["optimal"] for t, v in written["tasks"].items()}
    loaded = grasp_cli.load_plan(bulb_plan_file)
    assert [g.id for g in loaded.grasps] == [g.id for g in result.grasps]


def test_a_mesh_given_in_memory_plans_as_its_file(tmp_path: Path) -> None:
    """A mesh part given as vertices and faces plans as the same mesh saved to a file by
    trimesh and named by ``file``."""
    box = trimesh.creation.box((0.05, 0.05, 0.08))
    text = (ROOT / "scenarios" / "gripper.yaml").read_text()
    import yaml

    data = yaml.safe_load(text)
    data["placements"][0]["near_uniform"]["count"] = 12
    part = {"name": "block", "kind": "mesh", "convex": "hull"}
    box.export(tmp_path / "block.stl")
    results = []
    for given in ({"mesh": (box.vertices, box.faces)}, {"file": str(tmp_path / "block.stl")}):
        data["object"] = {"parts": [part | given]}
        scenario = grasp_cli.load_scenario(data, base_dir=ROOT / "scenarios")
        results.append(grasp_cli.plan(scenario))
    a, b = (r.document["grasps"] for r in results)
    assert len(a) == len(b) > 0
    for x, y in zip(a, b, strict=True):
        assert x["hand_pose"] == y["hand_pose"] and x["quality"] == y["quality"]


@pytest.mark.slow
def test_the_docs_example_runs(tmp_path: Path) -> None:
    text = (ROOT / "docs" / "api.md").read_text()
    (code,) = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    script = tmp_path / "example.py"
    script.write_text(code)
    (tmp_path / "scenarios").symlink_to(ROOT / "scenarios")  # as from the repository's root
    env = os.environ | {"PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                          text=True, env=env, timeout=900)  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    assert "held" in done.stdout and "MoveIt grasps in" in done.stdout
    assert (tmp_path / "grasp-out" / "api-moveit" / "grasps.yaml").is_file()
