"""The test of one grasp under one task: let the grip settle, load the object with the task's
wrenches, and watch whether it stays in the hand.

Quasi-static replay: the planner's quality is static (every sample must be balanced on its own),
so time in the simulator is not the task's time. A trajectory's samples are visited in order, the
wrench going linearly from one sample to the next over ``sample_time`` (the first reached from
zero over ``ramp``); a box task's vertices are tried one at a time, each from the settled grip:
the wrench rises from zero to the vertex over ``ramp`` and is held for ``hold``. Both intervals
are many periods of the grip's own vibration (the fingers' ``finger_frequency`` and the object on
its contacts), so inertia plays no part in what is held.

The wrench is applied to the object as ``xfrc_applied``: its force, and its moment taken about
the object frame's origin (where the planner takes moments), moved to the centre of mass where
MuJoCo applies it. Directions stay fixed in O as the object moves.

Held: the object frame's origin never moves more than ``displacement`` × the object's size (the
diameter of its bounding ball) from where the plan put it, and the object never turns more than
``rotation`` radians from it, settling included.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.quality.task import TaskSamples
from grasp_cli.sim.scene import Scene
from grasp_cli.sim.settings import SimSettings


@dataclass(frozen=True)
class Trial:
    """What one test showed (lengths in metres)."""

    held: bool
    displacement: float  # m, the largest over the test
    rotation: float  # rad, the largest over the test
    settled_displacement: float  # m, after settling, before any load
    slip_sample: int | None  # the sample (or box vertex) at which it first moved too far
    steps: int
    settled: bool = True  # False: the grip alone, before any load, moved it too far
    #: per sample (or vertex) reached, the largest displacement and rotation, each relative to
    #: its limit (1: the edge of held); the test stops at the first slip
    motion: tuple[tuple[float, float], ...] = ()


class _Watch:
    """The object's largest motion away from its planned pose, and whether it is too far."""

    def __init__(self, scene: Scene, settings: SimSettings) -> None:
        self.body = scene.object_body
        self.limit = settings.displacement * scene.size
        self.angle_limit = settings.rotation
        self.displacement = 0.0
        self.rotation = 0.0
        self.peak = (0.0, 0.0)  # since the last ``take_peak``, relative to the limits

    def take_peak(self) -> tuple[float, float]:
        """The largest relative motion since the last call."""
        peak, self.peak = self.peak, (0.0, 0.0)
        return peak

    def check(self, data: Any) -> bool:
        """Update the largest motion; True when the object is still held."""
        position = data.xpos[self.body]
        w = min(abs(float(data.xquat[self.body][0])), 1.0)
        moved = float(np.sqrt(position @ position))
        turned = 2.0 * float(np.arccos(w))
        self.displacement = max(self.displacement, moved)
        self.rotation = max(self.rotation, turned)
        self.peak = (
            max(self.peak[0], moved / self.limit),
            max(self.peak[1], turned / self.angle_limit),
        )
        return moved <= self.limit and turned <= self.angle_limit


def task_wrenches(task: TaskSamples, settings: SimSettings) -> FloatArray:
    """The task's wrenches in SI (N, N·m about O's origin). returns (K, 6)"""
    scale = np.r_[
        np.full(3, settings.force_scale), np.full(3, settings.force_scale * settings.length_scale)
    ]
    out: FloatArray = task.wrenches * scale
    return out


def applied_wrench(data: Any, body: int, wrench: FloatArray, weight: FloatArray) -> FloatArray:
    """What goes into ``xfrc_applied``: the task's wrench (about O's origin, in O) less the
    weight the simulator already applies, with the moment moved to the centre of mass.

    wrench (6,) SI; weight (3,) the gravity force m g, N -> (6,)"""
    lever = data.xipos[body] - data.xpos[body]  # origin to centre of mass
    force = wrench[:3] - weight
    # the task's moment about O's origin includes the weight's lever × m g; about the centre of
    # mass, a force at the origin adds −lever × force
    out: FloatArray = np.empty(6)
    out[:3] = force
    out[3:] = wrench[3:] - _cross(lever, weight) - _cross(lever, force)
    return out


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """a × b for two 3-vectors (np.cross costs ten times as much on so small a pair)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def run_trial(
    scene: Scene, task: TaskSamples, settings: SimSettings, gravity: FloatArray | None
) -> Trial:
    """Settle, then load the object with ``task``'s wrenches; ``gravity`` (3,) m/s² in O turns
    the object's weight on (the task's wrench then includes it)."""
    import mujoco

    model = scene.model
    model.opt.gravity[:] = np.zeros(3) if gravity is None else gravity
    weight = np.zeros(3) if gravity is None else scene.mass * np.asarray(gravity)
    data = mujoco.MjData(model)
    data.qpos[:] = scene.qpos0
    for drive in scene.drives:
        data.ctrl[drive.actuator] = drive.target
    watch = _Watch(scene, settings)
    body = scene.object_body
    steps = 0

    def advance(start: FloatArray, end: FloatArray, duration: float) -> bool:
        nonlocal steps
        count = max(1, round(duration / settings.timestep))
        for k in range(1, count + 1):
            wrench = start + (end - start) * (k / count)
            data.xfrc_applied[body] = applied_wrench(data, body, wrench, weight)
            mujoco.mj_step(model, data)
            steps += 1
            if not watch.check(data):
                return False
        return True

    zero = np.zeros(6)
    wrenches = task_wrenches(task, settings)
    settled = held = advance(zero, zero, settings.settle)  # no net load: a weight is cancelled
    settled_at = watch.displacement
    watch.take_peak()
    slip: int | None = None
    motion: list[tuple[float, float]] = []
    if held and task.kind == "box":
        state = _save(data)
        for k, w in enumerate(wrenches):
            _restore(data, state)
            ok = advance(zero, w, settings.ramp) and advance(w, w, settings.hold)
            motion.append(watch.take_peak())
            if not ok:
                slip = k
                break
    elif held:
        previous = zero
        for k, w in enumerate(wrenches):
            ok = advance(previous, w, settings.ramp if k == 0 else settings.sample_time)
            motion.append(watch.take_peak())
            if not ok:
                slip = k
                break
            previous = w
    held = held and slip is None
    return Trial(
        held, watch.displacement, watch.rotation, settled_at, slip, steps, settled, tuple(motion)
    )


_STATE = ("qpos", "qvel", "act", "qacc_warmstart", "ctrl")


def _save(data: Any) -> dict[str, FloatArray]:
    return {name: np.array(getattr(data, name)) for name in _STATE} | {"time": np.array(data.time)}


def _restore(data: Any, state: dict[str, FloatArray]) -> None:
    for name in _STATE:
        getattr(data, name)[:] = state[name]
    data.time = float(state["time"])
