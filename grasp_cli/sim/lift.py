"""The lift protocol (``grasp verify --protocol lift``): DexGraspBench's tabletop test.

The object rests on the scene's table (a plane; the scene's bodies stand around it) under
gravity, the hand is welded to a target the protocol moves, and every moving joint is on a
position servo with the pulls protocol's stiffness, friction and solver
(:func:`grasp_cli.sim.scene.build_scene` with ``tabletop``). The hand replays the plan's postures:

1. ``settle_time`` at the pre-grasp, open, while the object settles on the table;
2. the approach: the hand moves in a straight line from ``pregrasp.hand_pose`` to the grasp's
   ``hand_pose`` at ``approach_speed``, open;
3. the close: the servos' targets go from the open joints to the grasp's over ``close_time``;
4. the squeeze: from the grasp's to ``squeeze.joint_positions`` over the pulls protocol's
   ``squeeze_time``;
5. the lift: the hand moves from the grasp pose to ``lift.hand_pose`` at ``lift_speed``;
6. ``hold_time`` there.

Held when at the end the object's origin is less than ``displacement`` from where the lift takes
it (its planned pose moved by the lift) and it has turned less than ``rotation``. The report says
how far the object had moved before the lift (a hand that topples or pushes it on the way in)
and where it ended.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from grasp_cli import __version__
from grasp_cli.arrays import FloatArray
from grasp_cli.errors import InputError
from grasp_cli.files import number
from grasp_cli.geometry.transforms import quaternion_from_matrix
from grasp_cli.planning.problem import Problem
from grasp_cli.sim.compliance import pads_setting
from grasp_cli.sim.scene import Scene, build_scene, hand_frame
from grasp_cli.sim.settings import SimSettings
from grasp_cli.sim.verify import VERIFY_FORMAT, Case

#: MuJoCo's joint type of a slide (prismatic) joint
PRISMATIC = 2


@dataclass(frozen=True)
class Postures:
    """What the protocol replays (SI): the hand's mocap poses (4, 4) and the servos' targets at
    the open, grasp and squeeze postures (by actuator, in the scene's drive order)."""

    pregrasp: FloatArray
    grasp: FloatArray
    lift: FloatArray
    open: FloatArray
    closed: FloatArray
    squeeze: FloatArray


@dataclass(frozen=True)
class LiftTrial:
    """One grasp's lift: where the object ended against where the lift takes it, and how far it
    had moved from its rest before the lift began."""

    held: bool
    displacement: float  # m, the object's origin from its lifted target, at the end
    rotation: float  # rad, its turn at the end
    before_lift: float  # m, its origin from where it rested, when the lift began
    raised: float  # m, how far the object rose along the table's normal
    steps: int
    mass: float  # kg, the simulated object's

    @property
    def failed(self) -> str | None:
        """Why it was not held: "moved before the lift" (the hand pushed or toppled it on the
        way in or as it closed), "dropped" (it did not rise with the hand), "slipped" (it rose
        but moved or turned too far), or None."""
        if self.held:
            return None
        if self.raised < 0.5 * self.displacement + 1e-12 and self.before_lift < self.displacement:
            return "dropped"
        if self.before_lift >= self.displacement:
            return "moved before the lift"
        return "slipped"


def _stage_steps(distance: float, speed: float, duration: float, timestep: float) -> int:
    """Time steps of one stage: a travel of ``distance`` at ``speed``, or ``duration``."""
    seconds = distance / speed if speed > 0.0 else duration
    return max(1, round(max(seconds, duration) / timestep))


def run_lift(scene: Scene, postures: Postures, settings: SimSettings, up: FloatArray) -> LiftTrial:
    """The lift protocol on one grasp's tabletop scene (hand pose ``postures.pregrasp`` first).
    ``up``: the table's normal in the object frame, the world's here."""
    import mujoco

    lift = settings.lift
    assert lift is not None and settings.pulls is not None
    model, body = scene.model, scene.object_body
    timestep = float(model.opt.timestep)
    data = mujoco.MjData(model)
    data.qpos[:] = scene.qpos0
    actuators = np.array([d.actuator for d in scene.drives], dtype=np.intp)
    joints = model.actuator_trnid[actuators, 0]
    data.qpos[model.jnt_qposadr[joints]] = postures.open
    data.ctrl[actuators] = postures.open
    mocap = int(model.body_mocapid[model.body("hand.target").id])
    free = int(model.jnt_qposadr[model.joint("hand").id])

    def place(pose: FloatArray) -> None:
        data.mocap_pos[mocap] = pose[:3, 3]
        data.mocap_quat[mocap] = quaternion_from_matrix(pose[:3, :3])

    place(postures.pregrasp)
    data.qpos[free : free + 3] = postures.pregrasp[:3, 3]
    data.qpos[free + 3 : free + 7] = quaternion_from_matrix(postures.pregrasp[:3, :3])
    mujoco.mj_forward(model, data)
    steps = 0

    def run(count: int, at: Any) -> None:
        nonlocal steps
        for k in range(count):
            at((k + 1) / count)
            mujoco.mj_step(model, data)
        steps += count

    def travel(start: FloatArray, end: FloatArray) -> Any:
        def at(t: float) -> None:
            pose = start.copy()
            pose[:3, 3] = start[:3, 3] + t * (end[:3, 3] - start[:3, 3])
            place(pose)

        return at

    def targets(start: FloatArray, end: FloatArray) -> Any:
        def at(t: float) -> None:
            data.ctrl[actuators] = start + t * (end - start)

        return at

    run(_stage_steps(0.0, 0.0, lift.settle_time, timestep), lambda t: None)
    rest = data.xpos[body].copy()
    approach = float(np.linalg.norm(postures.grasp[:3, 3] - postures.pregrasp[:3, 3]))
    run(_stage_steps(approach, lift.approach_speed, timestep, timestep),
        travel(postures.pregrasp, postures.grasp))  # fmt: skip
    run(_stage_steps(0.0, 0.0, lift.close_time, timestep), targets(postures.open, postures.closed))
    squeeze_time = settings.pulls.squeeze_time
    run(_stage_steps(0.0, 0.0, squeeze_time, timestep),
        targets(postures.closed, postures.squeeze))  # fmt: skip
    before = float(np.linalg.norm(data.xpos[body] - rest))
    rise = float(np.linalg.norm(postures.lift[:3, 3] - postures.grasp[:3, 3]))
    run(_stage_steps(rise, lift.lift_speed, timestep, timestep),
        travel(postures.grasp, postures.lift))  # fmt: skip
    run(_stage_steps(0.0, 0.0, lift.hold_time, timestep), lambda t: None)
    target = postures.lift[:3, 3] - postures.grasp[:3, 3]  # the planned pose is the origin
    moved = float(np.linalg.norm(data.xpos[body] - target))
    turned = 2.0 * float(np.arccos(min(abs(float(data.xquat[body][0])), 1.0)))
    raised = float((data.xpos[body] - rest) @ up)
    held = moved < lift.displacement and turned < lift.rotation
    return LiftTrial(held, moved, turned, before, raised, steps, scene.mass)


def replayed(problem: Problem, case: Case, scene: Scene, settings: SimSettings) -> Postures:
    """The postures of ``case``'s record in the scene's terms (SI; the hand frame's mocap poses,
    each servo's targets in drive order)."""
    record, s = case.record, settings.length_scale
    if record.pregrasp is None or record.squeeze is None or record.lift is None:
        raise InputError(
            f"grasp {record.id} has no pregrasp, squeeze or lift: the lift protocol replays the "
            "postures a plan in a scene carries; plan with a scene section (scene: {table: "
            "{normal: [0, 0, 1], rests: true}}) and verify that plan"
        )

    def frame(pose: dict[str, list[float]]) -> FloatArray:
        T = hand_frame(problem.hand, np.array(pose["matrix"], dtype=np.float64).reshape(4, 4))
        T[:3, 3] *= s
        return T

    model = scene.model

    def named(drive: str) -> str:  # a servo is named "finger.joint"; finger names have dots
        finger = max((f for f in problem.hand.finger_names if drive.startswith(f"{f}.")), key=len)
        return drive.removeprefix(f"{finger}.")

    def values(joints: dict[str, float]) -> FloatArray:
        out = []
        for d in scene.drives:
            joint = model.actuator_trnid[d.actuator, 0]
            unit = s if model.jnt_type[joint] == PRISMATIC else 1.0
            out.append(joints[named(d.name)] * unit)
        return np.array(out)

    grasp = frame(record.hand_pose or {})
    return Postures(frame(record.pregrasp.hand_pose), grasp, frame(record.lift.hand_pose),
                    values(record.pregrasp.joint_positions), values(record.joint_positions),
                    values(record.squeeze.joint_positions))  # fmt: skip


def _lift_grasp(payload: tuple[Problem, list[Case], SimSettings], index: int) -> LiftTrial:
    """One grasp under the lift protocol."""
    problem, cases, settings = payload
    case = cases[index]
    scene = build_scene(problem, case.contacts, case.pose, case.beta, settings, settings.pulls,
                        case.record.joint_positions or None, tabletop=True)  # fmt: skip
    return run_lift(scene, replayed(problem, case, scene, settings), settings, problem.scene.up)


def verify_lift(
    problem: Problem,
    cases: list[Case],
    settings: SimSettings,
    advance: Callable[[int], None] = lambda n: None,
    workers: int | None = None,
) -> list[LiftTrial]:
    """Every case under the lift protocol, in order, over ``workers`` processes."""
    from grasp_cli.parallel import available_cores, ordered_map

    if problem.scene.table is None:
        raise InputError(
            "the lift protocol lifts the object off its table: give the scenario a scene with a "
            "table (scene: {table: {normal: [0, 0, 1], rests: true}}) and plan it again"
        )
    if workers is None:
        workers = available_cores() if len(cases) > 1 else 1
    out = []
    for trial in ordered_map(_lift_grasp, (problem, cases, settings), list(range(len(cases))),
                             workers):  # fmt: skip
        out.append(trial)
        advance(1)
    return out


def lift_document(
    cases: list[Case],
    found: list[LiftTrial],
    settings: SimSettings,
    scenario: dict[str, str],
    source: str,
) -> dict[str, Any]:
    """The content of verify.json under the lift protocol (SI units)."""
    import mujoco

    assert settings.lift is not None and settings.pulls is not None
    entries = []
    for case, trial in zip(cases, found, strict=True):
        record = case.record
        entries.append({
            "grasp": record.id,
            "quality": {k: None if v is None else number(v) for k, v in record.quality.items()},
            "held": trial.held,
            "failed": trial.failed,
            "displacement": number(trial.displacement),
            "rotation": number(trial.rotation),
            "before_lift": number(trial.before_lift),
            "raised": number(trial.raised),
            "steps": trial.steps,
        })  # fmt: skip
    pulls = settings.pulls
    mass = found[0].mass if found else None
    return {
        "format": VERIFY_FORMAT,
        "generator": f"grasp {__version__}",
        "protocol": "lift",
        "scenario": scenario,
        "grasps_file": source,
        "simulator": {"engine": "MuJoCo", "version": mujoco.__version__},
        "settings": {
            k: None if v is None else number(v) for k, v in asdict(settings.lift).items()
        }  # fmt: skip
        | {
            "servos": {
                "kp_revolute": number(pulls.kp_revolute),
                "kp_prismatic": number(pulls.kp_prismatic),
                "squeeze_time": number(pulls.squeeze_time),
            },  # fmt: skip
            "simulated_mass": number(mass) if mass is not None else None,
            "units": {"length": "m", "mass": "kg", "time": "s", "angle": "rad"},
        }
        | pads_setting(settings.pads),
        "summary": {"grasps": len(found), "held": sum(1 for t in found if t.held)},
        "results": entries,
    }


def lift_table(document: dict[str, Any]) -> str:
    """verify.csv under the lift protocol: one row per grasp."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    rows = document["results"]
    tasks = list(rows[0]["quality"]) if rows else []
    names = ["displacement", "rotation", "before_lift", "raised"]
    writer.writerow(["grasp", "held", "failed", *(f"quality_{t}" for t in tasks), *names])
    for r in rows:
        quality = [("" if r["quality"].get(t) is None else repr(r["quality"][t])) for t in tasks]
        writer.writerow([r["grasp"], "true" if r["held"] else "false", r["failed"] or "",
                         *quality, *(repr(r[n]) for n in names)])  # fmt: skip
    return buffer.getvalue()
