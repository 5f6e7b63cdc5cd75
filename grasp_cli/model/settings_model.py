"""The scenario's settings: ``search``, ``simulation`` (and its pulls protocol), ``robustness``.

Part of the scenario file's models (:mod:`grasp_cli.model.scenario`).
"""

from __future__ import annotations

import math
from typing import Annotated

from pydantic import Field, model_validator

from grasp_cli.model.fields import NonNegative, Number, Positive
from grasp_cli.model.object_model import Decomposition
from grasp_cli.model.validation import StrictModel


class RefineModel(StrictModel):
    """Placements refined around the grasps that carry a task (``search.refine``): after the
    grid's grasps are scored, every outward_normal placement with a grasp of quality at most
    ``quality`` for one of ``tasks`` gets neighbours: the palm's direction turned by ``angle``
    toward ``directions`` points around it, and the hand turned by ``angle`` either way about
    the normal (the same standoff). Each round searches and scores its new placements (at most
    ``placements``, around the best grasps first) and refines again around what they found, at
    half the angle."""

    rounds: int = Field(2, ge=1, le=6, description="refinements, each at half the angle before")
    angle: Annotated[Number, Field(gt=0, le=0.8)] = Field(
        0.12, description="rad: how far the first round's neighbours are turned (at most 0.8)"
    )
    directions: int = Field(
        6, ge=3, le=32, description="neighbouring palm directions around each placement"
    )
    quality: Positive = Field(
        1.0,
        description="refine around grasps of at most this quality (1: the task within the "
        "force limits)",
    )
    tasks: list[str] | None = Field(
        None, description="the tasks whose grasps count (default: every task planned)"
    )
    placements: int = Field(
        2000,
        ge=1,
        le=1_000_000,
        description="new placements a round at most: around the best grasps first",
    )


class SearchModel(StrictModel):
    joint_samples: int = Field(
        256, ge=8, description="grid points per finger used to bracket the contact roots"
    )
    recentre: bool = Field(
        False,
        description="where coupled fingers all touch but their β miss the coupling (and the "
        "palm does not touch), let them push the free object until it holds: the hand shifts "
        "from its placement (plan.json's shift), as a parallel jaw centres a box",
    )
    refine: RefineModel | None = Field(
        None,
        description="search again around the placements whose grasps carry a task, at finer "
        "angles (outward_normal placements; null: the grid alone)",
    )


class PullsModel(StrictModel):
    """``grasp verify --protocol pulls``, the force-closure test of DexGraspBench (SI units):
    the object free and without gravity, the hand fixed at its pose, every moving joint on a
    position servo; the servos' targets go from the plan to a squeeze past it, then the object
    is pulled with ``acceleration`` × its mass along +x, −x, +y, −y, +z, −z (each from the
    planned state again). Held: under every pull the object moves less than ``displacement``
    and turns less than ``rotation``. The defaults are the benchmark's (its object mass, pull,
    thresholds, friction and solver); the squeeze and the servos' stiffness are this tool's, as
    the benchmark takes them from the hand's own model and the grasp's data."""

    object_mass: Positive | None = Field(
        0.1, description="kg; null: the scenario's (object.mass, or its density)"
    )
    acceleration: Positive = Field(10.0, description="m/s²: each pull is this times the mass")
    pull_time: Positive = Field(2.0, description="s each pull lasts")
    grip: float = Field(
        1.0,
        gt=0,
        le=1,
        description="the squeeze presses each contact with at most this share of its force "
        "limit: the grasp's own grip, contact forces in equilibrium with no load",
    )
    squeeze_time: Positive = Field(0.4, description="s from the plan's targets to the squeeze")
    kp_revolute: Positive = Field(5.0, description="N·m/rad, a revolute joint's servo")
    kp_prismatic: Positive = Field(1000.0, description="N/m, a prismatic joint's servo")
    dampratio: Positive = Field(1.0, description="the servos' damping (1: critical)")
    servo_frequency: Positive = Field(
        20.0,
        description="Hz: each joint gets the armature (the motor's inertia seen at the joint) "
        "that keeps its servo's natural frequency at most this, so the time step resolves it",
    )
    mu: NonNegative | None = Field(0.6, description="friction coefficient; null: the scenario's")
    torsion: NonNegative | None = Field(
        0.02, description="m, torsional friction (MuJoCo's); null: the scenario's"
    )
    displacement: Positive = Field(0.05, description="m: held if the object moves less")
    rotation: Positive = Field(math.radians(15.0), description="rad: and turns less")
    timestep: Positive = Field(0.004, description="s")
    impratio: Positive = Field(10.0, description="MuJoCo's ratio of frictional to normal impedance")
    noslip_iterations: int = Field(2, ge=0, description="MuJoCo's no-slip solver iterations")
    solref: tuple[Positive, Positive] = Field(
        (0.005, 1.0), description="the hand's contacts: time constant (s), damping ratio"
    )
    solimp: tuple[Positive, Positive, Positive] = Field(
        (0.5, 0.99, 0.0001), description="the hand's contacts: impedance from, to, and width (m)"
    )


class LiftModel(StrictModel):
    """``grasp verify --protocol lift``, DexGraspBench's tabletop test (SI units): the object
    rests on the scene's table under gravity; the hand, welded to a target the protocol moves,
    comes in open from the plan's pre-grasp, closes to the grasp, squeezes to the plan's
    squeeze, and rises by the scene's lift, the object with it. Held: at the end the object is
    less than ``displacement`` from where the lift takes it and has turned less than
    ``rotation``. The servos, friction and solver are the pulls protocol's (simulation.pulls);
    the object weighs ``object_mass``."""

    settle_time: Positive = Field(0.2, description="s the object rests before the hand moves")
    approach_speed: Positive = Field(0.2, description="m/s of the open hand on its way in")
    close_time: Positive = Field(0.5, description="s from the open joints to the grasp's")
    lift_speed: Positive = Field(0.2, description="m/s of the lift")
    hold_time: Positive = Field(0.5, description="s the lifted object is held before it is judged")
    gravity: Positive = Field(9.81, description="m/s², along the table's normal, down")
    displacement: Positive = Field(0.05, description="m: held if the object ends nearer")
    rotation: Positive = Field(math.radians(15.0), description="rad: and turned less")
    object_mass: Positive | None = Field(
        0.1,
        description="kg (DexGraspBench's, as the pulls protocol's); null: the scenario's "
        "(object.mass, or its density)",
    )


class SimulationModel(StrictModel):
    """How ``grasp verify`` tests a grasp in MuJoCo (SI units; sizes relative to the diameter of
    the object's bounding ball)."""

    timestep: Positive = Field(0.001, description="s, the simulator's fixed time step")
    settle: Positive = Field(0.2, description="s of grip before any load")
    sample_time: Positive = Field(
        0.02, description="s from one sample of a trajectory task to the next"
    )
    ramp: Positive = Field(0.05, description="s to bring a load on (a box vertex, a first sample)")
    hold: Positive = Field(0.1, description="s a box vertex's wrench is held")
    closing: Positive = Field(
        0.005,
        description="a servo's compliance: how far its tip would travel past the contact for "
        "its force to reach the cap, relative to the object's size",
    )
    preload: float = Field(
        1.0,
        gt=0,
        le=1,
        description="the share of its cap each servo (finger or palm) presses with at the "
        "planned contact: 1 grips as hard as the force limits allow",
    )
    displacement: Positive = Field(
        0.02, description="held: the object moves less than this, relative to its size"
    )
    rotation: Positive = Field(0.05, description="held: and turns by less than this (rad)")
    finger_frequency: Positive = Field(
        30.0, description="Hz, natural frequency of a finger on its servo (critically damped)"
    )
    hand_density: Positive = Field(1000.0, description="kg/m³ of the hand's links")
    pulls: PullsModel = Field(
        default_factory=PullsModel, description="grasp verify --protocol pulls"
    )
    lift: LiftModel = Field(
        default_factory=LiftModel, description="grasp verify --protocol lift (with a scene)"
    )
    decomposition: Decomposition | None = Field(
        None,
        description="CoACD's settings for the convex pieces the simulator collides each mesh "
        "part with (every mesh part decomposed so); null: the planner's own pieces. Pieces that "
        "stand far out of the mesh tilt the simulated contacts: give finer ones here without "
        "planning on them",
    )

    @model_validator(mode="after")
    def _steps(self) -> SimulationModel:
        for name in ("settle", "sample_time", "ramp", "hold"):
            if getattr(self, name) < self.timestep:
                raise ValueError(f"{name} is shorter than one time step ({self.timestep} s)")
        if 2.0 * self.finger_frequency * self.timestep > 0.25:
            raise ValueError(
                "finger_frequency is too high for the time step: keep it below "
                f"{0.125 / self.timestep:g} Hz (8 steps per period)"
            )
        return self


class RobustnessModel(StrictModel):
    """How ``robust_quality`` perturbs the hand's pose (``grasp plan --robust``): every sample
    shifts the hand frame by exactly ``translation`` along a random direction and turns it by
    exactly ``rotation`` about a random axis through its origin."""

    translation: NonNegative | None = Field(
        None,
        description="length units; default: 1 % of the diagonal of the object's bounding box",
    )
    rotation: NonNegative = Field(0.02, description="rad")
    samples: int = Field(24, ge=1, le=10_000, description="perturbed poses per grasp")
    seed: int = Field(0, ge=0, description="seed of the generator that draws the perturbations")
