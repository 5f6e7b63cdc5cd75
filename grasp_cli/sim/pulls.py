"""The pulls protocol (``grasp verify --protocol pulls``): DexGraspBench's force-closure test.

The object is free and weightless, the hand fixed at its pose, every moving joint on a position
servo (:func:`grasp_cli.sim.scene.build_scene` with the protocol's settings). For each of six
directions (+x, −x, +y, −y, +z, −z of the object frame) the model starts again from the plan:
the servos' targets go linearly from the planned joint values to the squeeze over
``squeeze_time``, then a force of ``acceleration`` × the object's mass pulls the object's centre
of mass that way for ``pull_time``. The grasp is held when, at the end of the squeeze and at
every step of every pull, the object frame's origin is less than ``displacement`` from where the
plan put it and the object has turned less than ``rotation`` (what the squeeze moved counts).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.sim.scene import Scene
from grasp_cli.sim.settings import PullSettings

#: the pulls' directions, in this order, and their names
DIRECTIONS = np.array(
    [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64
)
NAMES = ("+x", "-x", "+y", "-y", "+z", "-z")


@dataclass(frozen=True)
class Pull:
    """One pull: the largest displacement (m) and turn (rad) from the planned pose, and whether
    the object stayed within the thresholds throughout."""

    direction: str
    held: bool
    displacement: float
    rotation: float
    steps: int  # simulated (the squeeze's included), up to where it let go
    moved: tuple[float, float, float] = (0.0, 0.0, 0.0)  # m, the object's origin at the end
    squeezed_out: bool = False  # it was too far already when the squeeze ended


@dataclass(frozen=True)
class PullTrial:
    """The six pulls of one grasp; held when every one held."""

    pulls: tuple[Pull, ...]
    force: float  # N, each pull's size

    @property
    def held(self) -> bool:
        return all(p.held for p in self.pulls)

    @property
    def failed(self) -> str | None:
        """The first direction that let go, or "squeeze" when the squeeze alone moved the
        object too far."""
        first = next((p for p in self.pulls if not p.held), None)
        if first is None:
            return None
        return "squeeze" if first.squeezed_out else first.direction


def pull_force(scene: Scene, pulls: PullSettings) -> float:
    """The size of each pull, N."""
    return pulls.acceleration * scene.mass


def run_pulls(scene: Scene, pulls: PullSettings) -> PullTrial:
    """The six pulls of one grasp (its scene built for the protocol)."""
    force = pull_force(scene, pulls)
    found = tuple(
        _pull(scene, pulls, force * direction, name)
        for direction, name in zip(DIRECTIONS, NAMES, strict=True)
    )
    return PullTrial(found, force)


def squeeze(scene: Scene, pulls: PullSettings) -> Any:
    """A new simulation of ``scene`` from the plan through the squeeze: the servos' targets go
    linearly from the planned joint values to the grip's over ``squeeze_time``. -> MjData"""
    import mujoco

    model = scene.model
    data = mujoco.MjData(model)
    data.qpos[:] = scene.qpos0
    start = np.array([d.target if d.start is None else d.start for d in scene.drives])
    target = np.array([d.target for d in scene.drives])
    actuators = np.array([d.actuator for d in scene.drives], dtype=np.intp)
    data.ctrl[actuators] = start
    mujoco.mj_forward(model, data)
    for k in range(squeeze_steps(pulls)):
        data.ctrl[actuators] = start + (target - start) * ((k + 1) / squeeze_steps(pulls))
        mujoco.mj_step(model, data)
    return data


def squeeze_steps(pulls: PullSettings) -> int:
    """Time steps of the squeeze."""
    return max(1, round(pulls.squeeze_time / pulls.timestep))


def _pull(scene: Scene, pulls: PullSettings, force: FloatArray, name: str) -> Pull:
    import mujoco

    body = scene.object_body
    data = squeeze(scene, pulls)
    steps = squeeze_steps(pulls)
    worst = [0.0, 0.0]
    held = _within(data, body, pulls, worst)
    squeezed_out = not held
    data.xfrc_applied[body, :3] = force
    for _ in range(max(1, round(pulls.pull_time / pulls.timestep))):
        if not held:
            break
        mujoco.mj_step(scene.model, data)
        steps += 1
        held = _within(data, body, pulls, worst)
    moved = tuple(float(v) for v in data.xpos[body])
    return Pull(name, held, worst[0], worst[1], steps, (moved[0], moved[1], moved[2]), squeezed_out)


def _within(data: Any, body: int, pulls: PullSettings, worst: list[float]) -> bool:
    """Update the largest motion from the planned pose (the identity); True while held."""
    position = data.xpos[body]
    moved = float(np.sqrt(position @ position))
    turned = 2.0 * float(np.arccos(min(abs(float(data.xquat[body][0])), 1.0)))
    worst[0], worst[1] = max(worst[0], moved), max(worst[1], turned)
    return moved < pulls.displacement and turned < pulls.rotation
