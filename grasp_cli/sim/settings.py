"""The simulator's settings, from a scenario: its ``simulation`` section, the object's mass, and
the scenario's units (the simulator works in SI, so it must know what a length and a force are)."""

from __future__ import annotations

from dataclasses import dataclass, field

from grasp_cli.model.scenario import Scenario
from grasp_cli.model.units import unit_scale
from grasp_cli.quality.friction import pad_compliance

#: kg/m³ of an object whose scenario gives neither mass nor density (water)
DEFAULT_DENSITY = 1000.0


@dataclass(frozen=True)
class SimSettings:
    """The simulation's settings (SI units; relative ones as fractions of the object's size)."""

    length_scale: float  # metres per length unit of the scenario
    force_scale: float  # newtons per force unit
    density: float | None  # kg/m³ of the object, when its mass is not given
    mass: float | None  # kg
    hand_density: float  # kg/m³ of the hand's bodies
    timestep: float  # s
    settle: float  # s of grip before any load
    sample_time: float  # s per sample of a trajectory task
    ramp: float  # s to bring a box vertex's wrench on
    hold: float  # s to hold it
    closing: float  # travel past the contact at which a servo's force reaches its cap (of size)
    preload: float  # the share of its cap each servo presses with at the planned contact
    displacement: float  # held: the object's origin moves less than this fraction of its size
    rotation: float  # ... and it turns by less than this (rad)
    finger_frequency: float  # Hz: natural frequency of a finger on its servo
    pulls: PullSettings | None = None  # the pulls protocol (grasp verify --protocol pulls)
    lift: LiftSettings | None = None  # the lift protocol (grasp verify --protocol lift)
    #: m: how far each finger's pad gives under its force limit (friction compliance), where
    #: it gives
    pads: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class PullSettings:
    """``grasp verify --protocol pulls`` (SI units), as the scenario's ``simulation.pulls``
    says; ``mu`` and ``torsion`` None keep the scenario's friction, ``object_mass`` None its
    mass."""

    object_mass: float | None
    acceleration: float
    pull_time: float
    grip: float
    squeeze_time: float
    kp_revolute: float
    kp_prismatic: float
    dampratio: float
    servo_frequency: float
    mu: float | None
    torsion: float | None
    displacement: float
    rotation: float
    timestep: float
    impratio: float
    noslip_iterations: int
    solref: tuple[float, float]
    solimp: tuple[float, float, float]


@dataclass(frozen=True)
class LiftSettings:
    """``grasp verify --protocol lift`` (SI units), as the scenario's ``simulation.lift`` says
    (its servos, friction and solver are the pulls protocol's)."""

    settle_time: float
    approach_speed: float
    close_time: float
    lift_speed: float
    hold_time: float
    gravity: float
    displacement: float
    rotation: float
    object_mass: float | None


def sim_settings(scn: Scenario) -> tuple[SimSettings, dict[str, str]]:
    """The settings, and the units as the simulator read them (for the report)."""
    length, length_name = unit_scale(scn, "length", "the simulator")
    force, force_name = unit_scale(scn, "force", "the simulator")
    obj = scn.object
    density = None if obj.mass is not None else (obj.density or DEFAULT_DENSITY)
    # the simulation section's fields are the settings' own names
    settings = SimSettings(
        length_scale=length,
        force_scale=force,
        density=density,
        mass=obj.mass,
        **scn.simulation.model_dump(exclude={"pulls", "lift", "decomposition"}),
        pulls=PullSettings(**scn.simulation.pulls.model_dump()),
        lift=LiftSettings(**scn.simulation.lift.model_dump()),
        pads={name: give * length for name, give in pad_compliance(scn).items() if give > 0.0},
    )
    return settings, {"length": length_name, "force": force_name}
