"""The postures of a plan in a scene (planning/postures.py), checked from outside.

The squeeze's joint positions are the planner's own (its chains' Jacobian by central
differences); ``grasp verify --protocol pulls`` computes its servos' squeeze targets with MuJoCo's
Jacobian on the model it builds (sim/scene.py). Both must agree at the plan's joint positions.
The pre-grasp and lift poses are the grasp's pose moved along H's z and the table's normal, and
the pre-grasp's joints the open bounds.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from grasp_cli.cli import app

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"


def _in_scene(tmp_path: Path, name: str, scene: str) -> Path:
    source = SCENARIOS / f"{name}.yaml"
    text = (source if source.exists() else Path(__file__).parent / f"{name}.yaml").read_text()
    path = tmp_path / f"{name}.yaml"
    path.write_text(text.replace("\ntasks:", f"\nscene: {scene}\n\ntasks:", 1))
    for folder in ("hands", "meshes"):
        if not (tmp_path / folder).exists():
            (tmp_path / folder).symlink_to(SCENARIOS / folder)
    return path


def _joint(drive: str, fingers: list[str]) -> str:
    """The joint a servo named "finger.joint" drives (finger names may hold dots)."""
    finger = max((f for f in fingers if drive.startswith(f"{f}.")), key=len)
    return drive.removeprefix(f"{finger}.")


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "scene"),
    [
        ("gripper", "{table: {normal: [0, 0, 1], rests: true}}"),
        ("mug_two_link", "{approach: 0}"),
        ("links_ball", "{approach: 10, lift: 10}"),  # links that touch; mm
    ],
)
def test_the_squeeze_is_the_pulls_protocols(tmp_path: Path, name: str, scene: str) -> None:
    import mujoco

    from grasp_cli.model.grasps_file import GraspRecord
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.quality.contacts import contact_sets
    from grasp_cli.quality.grip import grip_forces
    from grasp_cli.sim.scene import _contact_geom, build_scene, hand_frame
    from grasp_cli.sim.settings import sim_settings

    scenario = _in_scene(tmp_path, name, scene)
    # rigid pads: the squeeze of a pad that gives goes on by its sink (tests/test_compliance.py)
    scenario.write_text(scenario.read_text().replace(", compliance: 9.2e-5}", "}"))
    done = CliRunner().invoke(app, ["plan", str(scenario), "-o", str(tmp_path / "p"), "-q"])
    assert done.exit_code in (0, 1), done.output
    doc = json.loads((tmp_path / "p" / "plan.json").read_text())
    scn = load_scenario(scenario)
    assert not scn.friction.default.compliance
    problem = build_problem(scn)
    settings, _ = sim_settings(scn)
    gripping = [g for g in doc["grasps"] if g["squeeze"]["grip"] > 0.0][:12]
    assert len(gripping) >= 2
    records = [GraspRecord.model_validate(g) for g in gripping]
    moved, s = 0, settings.length_scale
    for record, contacts in zip(records, contact_sets(records, scn), strict=True):
        pose = hand_frame(problem.hand, np.array(record.hand_pose["matrix"]).reshape(4, 4))
        beta = np.array([record.joints[n] for n in problem.hand.finger_names])
        built = build_scene(problem, contacts, pose, beta, settings, settings.pulls,
                            record.joint_positions)  # fmt: skip
        assert record.squeeze is not None
        # MuJoCo's Jacobian at the plan's own joint positions (the model's start may re-touch
        # the tips on the pieces), each contact's grip force through its body
        model, data = built.model, mujoco.MjData(built.model)
        data.qpos[:] = built.qpos0
        for drive in built.drives:
            joint = _joint(drive.name, problem.hand.finger_names)
            address = model.jnt_qposadr[model.actuator_trnid[drive.actuator, 0]]
            prismatic = model.jnt_type[model.actuator_trnid[drive.actuator, 0]] == 2
            data.qpos[address] = record.joint_positions[joint] * (s if prismatic else 1.0)
        mujoco.mj_forward(model, data)
        forces, _ = grip_forces(contacts, settings.pulls.mu, settings.pulls.grip)
        torque = np.zeros(model.nv)
        jacp = np.zeros((3, model.nv))
        for k, body in enumerate(contacts.bodies):
            if body in problem.hand.finger_names:
                link = model.geom_bodyid[model.geom(_contact_geom(problem, contacts, k)).id]
                mujoco.mj_jac(model, data, jacp, None, contacts.points[k] * s, link)
                torque += jacp.T @ (forces[k] * settings.force_scale)
        for drive in built.drives:
            joint = _joint(drive.name, problem.hand.finger_names)
            trn = model.actuator_trnid[drive.actuator, 0]
            prismatic = model.jnt_type[trn] == 2
            push = torque[model.jnt_dofadr[trn]] / model.actuator_gainprm[drive.actuator, 0]
            expected = record.joint_positions[joint] + push / (s if prismatic else 1.0)
            found = record.squeeze.joint_positions[joint]
            assert found == pytest.approx(expected, abs=1e-7 * max(1.0, abs(expected))), drive.name
            moved += abs(push) > 1e-9
    assert moved > 0
    # the pre-grasp: the open hand 0.1 m back along H's z (gripper) or where the grasp is
    # (approach 0); the lift 0.1 m (the default) up the table's normal (O's z without one)
    for g in doc["grasps"]:
        pose = np.array(g["hand_pose"]["matrix"]).reshape(4, 4)
        z = hand_frame(problem.hand, pose)[:3, 2]
        back = np.array(g["pregrasp"]["hand_pose"]["matrix"]).reshape(4, 4)
        up = np.array(g["lift"]["hand_pose"]["matrix"]).reshape(4, 4)
        approach = doc["settings"]["scene"]["approach"]
        np.testing.assert_allclose(back[:3, :3], pose[:3, :3], atol=1e-15)
        np.testing.assert_allclose(back[:3, 3], pose[:3, 3] - approach * z, atol=1e-12)
        lift = doc["settings"]["scene"]["lift"]
        np.testing.assert_allclose(up[:3, 3], pose[:3, 3] + [0.0, 0.0, lift], atol=1e-12)
        lo = np.array([f.beta_lo for f in problem.hand.fingers])
        assert g["pregrasp"]["joint_positions"] == problem.hand.joint_positions(lo)
