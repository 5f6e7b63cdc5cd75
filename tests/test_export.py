"""``grasp export``: plans in a scene handed over in DexGraspBench's and MoveIt's formats, read
back by those formats' own rules.

The shipped gripper and the shipped Ability hand, each on the mug on a table. DexGraspBench's
files are loaded as that benchmark loads them (``np.load(path, allow_pickle=True).item()``), the
plan is rebuilt from them alone (the wrist's pose back through ``obj_pose``, the joints by name)
and lifted again by ``grasp verify --protocol lift``: the same verdicts. MoveIt's YAML is checked
field by field, type by type, against the ROS 2 message definitions (tests/data).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from grasp_cli.cli import app

HERE = Path(__file__).resolve().parent
SCENARIOS = HERE.parent / "scenarios"
MESSAGES = yaml.safe_load((HERE / "data" / "ros2_grasp_messages.yaml").read_text())
runner = CliRunner()
CASES = {"gripper": ("gripper", "lift"), "ability": ("ability_mug", "hold")}


@pytest.fixture(scope="module")
def planned(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Path, Path, str]]:
    """Each case planned on a table: (scenario, plan.json, task)."""
    root = tmp_path_factory.mktemp("export")
    for name in ("hands", "meshes"):
        (root / name).symlink_to(SCENARIOS / name)
    out = {}
    for case, (name, task) in CASES.items():
        text = (SCENARIOS / f"{name}.yaml").read_text()
        scene = "\nscene:\n  table: {normal: [0, 0, 1], rests: true}\n"
        scenario = root / f"{case}.yaml"
        scenario.write_text(text.replace("\ntasks:", scene + "\ntasks:", 1))
        done = runner.invoke(app, ["plan", str(scenario), "-o", str(root / case), "-q"])
        assert done.exit_code == 0, done.output
        out[case] = (scenario, root / case / "plan.json", task)
    return out


def _check(value: Any, kind: str, where: str) -> None:
    """``value`` is a message (or primitive, or list) of type ``kind``, every field in order."""
    if kind.endswith("[]"):
        assert isinstance(value, list), where
        for k, item in enumerate(value):
            _check(item, kind[:-2], f"{where}[{k}]")
        return
    if kind in MESSAGES:
        fields = MESSAGES[kind]
        assert isinstance(value, dict) and list(value) == list(fields), (where, list(value))
        for name, sub in fields.items():
            _check(value[name], sub, f"{where}.{name}")
        return
    if kind == "string":
        assert isinstance(value, str), where
    elif kind in ("float64", "float32"):
        assert isinstance(value, float) and np.isfinite(value), where
    elif kind in ("int32", "uint32"):
        assert isinstance(value, int) and not isinstance(value, bool), where
        assert (0 if kind == "uint32" else -(2**31)) <= value < 2**31, where
    else:
        raise AssertionError(f"{where}: no type {kind}")


def _matrix(x: np.ndarray) -> np.ndarray:
    """x, y, z, qw, qx, qy, qz -> (4, 4), written out (not the planner's)."""
    w, a, b, c = x[3:7] / np.linalg.norm(x[3:7])
    T = np.eye(4)
    T[:3, :3] = [
        [1 - 2 * (b * b + c * c), 2 * (a * b - w * c), 2 * (a * c + w * b)],
        [2 * (a * b + w * c), 1 - 2 * (a * a + c * c), 2 * (b * c - w * a)],
        [2 * (a * c - w * b), 2 * (b * c + w * a), 1 - 2 * (a * a + b * b)],
    ]
    T[:3, 3] = x[:3]
    return T


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(CASES))
def test_moveit_grasps_are_the_messages_field_by_field(
    planned: dict[str, tuple[Path, Path, str]], case: str, tmp_path: Path
) -> None:
    scenario, plan, task = planned[case]
    done = runner.invoke(app, ["export", str(plan), "-s", str(scenario), "-f", "moveit",
                               "--task", task, "--top", "5", "-o", str(tmp_path)])  # fmt: skip
    assert done.exit_code == 0, done.output
    messages = yaml.safe_load((tmp_path / "grasps.yaml").read_text())
    doc = {str(g["id"]): g for g in json.loads(plan.read_text())["grasps"]}
    assert 0 < len(messages) <= 5
    for k, m in enumerate(messages):
        _check(m, "moveit_msgs/Grasp", f"grasp {k}")
        g = doc[m["id"]]
        p = m["grasp_pose"]["pose"]
        position = [p["position"][a] for a in "xyz"]
        np.testing.assert_allclose(position, g["hand_pose"]["position"], atol=1e-12)  # metres
        o = p["orientation"]
        q = np.array([o["w"], o["x"], o["y"], o["z"]])
        assert abs(abs(q @ g["hand_pose"]["quaternion"]) - 1.0) < 1e-12
        assert m["grasp_quality"] == pytest.approx(1.0 / (1.0 + g["quality"][task]), rel=1e-12)
        names = m["grasp_posture"]["joint_names"]
        assert names == list(g["joint_positions"])
        posture = m["grasp_posture"]["points"]
        assert posture[0]["positions"] == [g["joint_positions"][n] for n in names]
        assert posture[1]["positions"] == [g["squeeze"]["joint_positions"][n] for n in names]
        assert m["pre_grasp_posture"]["points"][0]["positions"] == [
            g["pregrasp"]["joint_positions"][n] for n in names
        ]
        way = np.subtract(g["hand_pose"]["position"], g["pregrasp"]["hand_pose"]["position"])
        approach = m["pre_grasp_approach"]
        assert approach["desired_distance"] == pytest.approx(np.linalg.norm(way), rel=1e-12)
        rotation = np.array(g["hand_pose"]["matrix"]).reshape(4, 4)[:3, :3]
        vector = [approach["direction"]["vector"][a] for a in "xyz"]
        np.testing.assert_allclose(rotation @ vector, way / np.linalg.norm(way), atol=1e-12)
        assert m["post_grasp_retreat"]["direction"]["vector"] == {"x": 0.0, "y": 0.0, "z": 1.0}
        assert m["max_contact_force"] > 0 and m["allowed_touch_objects"] == ["mug"]


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(CASES))
def test_dexgraspbench_files_replay_to_the_same_verdicts(
    planned: dict[str, tuple[Path, Path, str]], case: str, tmp_path: Path
) -> None:
    scenario, plan, task = planned[case]
    args = ["export", str(plan), "-s", str(scenario), "-f", "dexgraspbench", "--task", task,
            "--top", "5", "-o", str(tmp_path / "dgb")]  # fmt: skip
    done = runner.invoke(app, args)
    assert done.exit_code == 0, done.output
    doc = json.loads(plan.read_text())
    by_id = {str(g["id"]): g for g in doc["grasps"]}
    names = json.loads((tmp_path / "dgb" / "joints.json").read_text())["joint_names"]
    rebuilt = []
    for path in sorted((tmp_path / "dgb").glob("grasp-*.npy")):
        data = np.load(path, allow_pickle=True).item()  # as the benchmark loads it
        assert set(data) >= {"obj_path", "obj_scale", "obj_pose", "pregrasp_qpos", "grasp_qpos",
                             "squeeze_qpos"}  # fmt: skip
        assert Path(data["obj_path"]).name == "mug.stl" and data["obj_scale"] == 0.001
        assert data["joint_names"] == names
        T_W_O = _matrix(data["obj_pose"])  # the mesh file's frame is the object frame here
        g = dict(by_id[path.stem.removeprefix("grasp-")])

        def posture(
            qpos: np.ndarray, T_W_O: np.ndarray = T_W_O
        ) -> tuple[dict[str, Any], dict[str, float]]:
            T = np.linalg.solve(T_W_O, _matrix(qpos[:7]))
            w, x, y, z = qpos[3:7]
            pose = {"matrix": T.ravel().tolist(), "position": T[:3, 3].tolist(),
                    "quaternion": [w, x, y, z] if w >= 0 else [-w, -x, -y, -z]}  # fmt: skip
            return pose, dict(zip(names, map(float, qpos[7:]), strict=True))

        g["hand_pose"], g["joint_positions"] = posture(data["grasp_qpos"])
        pre, opened = posture(data["pregrasp_qpos"])
        g["pregrasp"] = {"hand_pose": pre, "joint_positions": opened}
        g["squeeze"] = {"joint_positions": posture(data["squeeze_qpos"])[1], "grip": 1.0}
        lifted = np.array(g["hand_pose"]["matrix"]).reshape(4, 4)
        lifted[2, 3] += 0.1  # the benchmark lifts 0.1 m up
        g["lift"] = {"hand_pose": {"matrix": lifted.ravel().tolist()}}
        for key in ("hand_pose", "pregrasp"):
            original = by_id[str(g["id"])][key]
            original = original.get("hand_pose", original)
            np.testing.assert_allclose(
                (g[key].get("hand_pose", g[key]))["matrix"], original["matrix"], atol=1e-12
            )
        rebuilt.append(g)
    assert 0 < len(rebuilt) <= 5
    (tmp_path / "rebuilt.json").write_text(json.dumps(doc | {"grasps": rebuilt}))
    verdicts = []
    for grasps in (plan, tmp_path / "rebuilt.json"):
        out = tmp_path / f"v-{grasps.stem}"
        args = ["verify", str(grasps), "-s", str(scenario), "--protocol", "lift", "--task", task,
                "--top", "5", "-o", str(out), "-q"]  # fmt: skip
        lifted_run = runner.invoke(app, args)
        assert lifted_run.exit_code == 0, lifted_run.output
        results = json.loads((out / "verify.json").read_text())["results"]
        verdicts.append({str(r["grasp"]): r["held"] for r in results})
    assert verdicts[0] == verdicts[1]


def test_a_plan_without_postures_is_refused(bulb_plan_file: Path, tmp_path: Path) -> None:
    for fmt in ("moveit", "dexgraspbench"):
        done = runner.invoke(app, ["export", str(bulb_plan_file), "-s",
                                   str(SCENARIOS / "bulb.yaml"), "-f", fmt, "-o",
                                   str(tmp_path / fmt)])  # fmt: skip
        assert done.exit_code == 2, done.output
        assert "scene" in done.output and "pregrasp" in done.output
        assert not (tmp_path / fmt).exists()
