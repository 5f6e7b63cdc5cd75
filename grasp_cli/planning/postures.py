"""The postures a robot replays for a grasp in a scene: pre-grasp, grasp, squeeze, lift.

- **pregrasp**: the hand's root link where the approach starts (``T_O_root`` moved back
  ``approach`` along H's z), every finger at its open bound β_lo or the scene's pre-shape;
- **grasp**: the grasp's own ``hand_pose`` and ``joint_positions``;
- **squeeze**: joint positions past the grasp at which each moving joint's position servo, of
  stiffness ``simulation.pulls.kp_revolute`` or ``kp_prismatic`` by its kind, presses the
  contacts with the grasp's grip forces f (:mod:`grasp_cli.quality.grip`, what ``grasp verify
  --protocol pulls`` squeezes with): ``q + τ / kp`` with ``τ = Jᵀ f``, J each contact point's
  velocity per unit of each joint on the link it is on (central differences of the link's
  chain), every moving joint included, as the protocol servos each one;
- **lift**: the root link moved ``lift`` along the scene's up (the table's normal).

Joint values are in the scenario's units (radians, and lengths for prismatic joints), as
``joint_positions`` are; the servos' stiffness is SI, converted with the scenario's units.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.geometry.union import UnionObject
from grasp_cli.hand.chains import Hand, Joint, chain_poses
from grasp_cli.quality.contacts import ContactSet
from grasp_cli.quality.friction import Friction
from grasp_cli.search.feasible import Grasp
from grasp_cli.search.patches import pressed_sink
from grasp_cli.search.scene import Scene

#: the step of the central differences, in a joint's own value
STEP = 1e-6


@dataclass(frozen=True)
class Postures:
    """One grasp's postures besides the grasp itself (poses ``T_O_root`` (4, 4))."""

    pregrasp_pose: FloatArray
    pregrasp_joints: dict[str, float]
    squeeze_joints: dict[str, float]
    lift_pose: FloatArray
    grip: float  # the squeeze's least normal force relative to its limit (0: no force closure)


@dataclass(frozen=True)
class Units:
    """What the squeeze needs of the scenario: SI per unit of length and force, and the pulls
    protocol's servos (simulation.pulls: stiffness, friction coefficient, grip)."""

    metres: float
    newtons: float
    kp_revolute: float
    kp_prismatic: float
    mu: float | None
    grip: float
    #: per finger that gives, how far its pad sinks under its force limit (friction compliance,
    #: scenario lengths)
    pads: dict[str, float] = field(default_factory=dict)


def postures(
    hand: Hand,
    scene: Scene,
    grasp: Grasp,
    friction: Friction,
    units: Units,
    obj: UnionObject | None = None,
) -> Postures:
    """The postures of ``grasp`` (its contacts' ``friction``) in ``scene``, on ``obj`` (where
    a pad that gives sinks into it: see :func:`squeeze_joints`)."""
    T_O_H = hand.hand_in_object(grasp.hand_pose)
    back = np.eye(4)
    back[:3, 3] = -scene.approach * T_O_H[:3, 2]
    up = np.eye(4)
    up[:3, 3] = scene.lift * scene.up
    lo = scene.open_beta(hand)
    squeeze, grip = squeeze_joints(hand, grasp, friction, units, obj)
    return Postures(back @ grasp.hand_pose, hand.joint_positions(lo), squeeze,
                    up @ grasp.hand_pose, grip)  # fmt: skip


def squeeze_joints(
    hand: Hand, grasp: Grasp, friction: Friction, units: Units, obj: UnionObject | None = None
) -> tuple[dict[str, float], float]:
    """The squeeze's joint positions (every named joint) and the grip's least relative normal
    force (:func:`grasp_cli.quality.grip.grip_forces`). A pad that gives goes on in by its
    sink under its normal force: on ``obj``'s part it touches by the bed of springs
    (:func:`grasp_cli.search.patches.pressed_sink`), else (no object, or links held the finger)
    its compliance times the force over its limit, as on a flat face."""
    from grasp_cli.quality.grip import grip_forces

    contacts = ContactSet(grasp.id, grasp.bodies, grasp.points, grasp.normals, grasp.tangents,
                          friction, patches=grasp.patches, links=grasp.links)  # fmt: skip
    forces, grip = grip_forces(contacts, units.mu, units.grip)
    T_O_H = hand.hand_in_object(grasp.hand_pose)
    out = dict(grasp.joint_positions)
    torque: dict[str, float] = {}
    for k, body in enumerate(grasp.bodies):
        if body not in hand.finger_names:
            continue  # the palm is rigid with the hand
        finger = hand.finger_names.index(body)
        joints = _chain(hand, finger, grasp.links[k] if grasp.links else "")
        column = _column(grasp, finger, joints)
        point = T_O_H[:3, :3].T @ (grasp.points[k] - T_O_H[:3, 3])  # in H
        velocity = _point_velocity(joints, column, point)  # (moving, 3), H per β of the joint
        moving = [j for j in joints if j.kind != "fixed"]
        push = T_O_H[:3, :3].T @ forces[k]
        for j, v in zip(moving, velocity, strict=True):
            if j.name in out:
                torque[j.name] = torque.get(j.name, 0.0) + float(v @ push)
        if body in units.pads:  # the pad sinks in by its share of its limit: the joints follow
            inward = -(T_O_H[:3, :3].T @ grasp.normals[k])
            sink = units.pads[body] * float(push @ inward) / float(friction.force_limit[k])
            if obj is not None and not grasp.holds:
                sink = pressed_sink(obj, hand.fingers[finger], T_O_H[:3, :3], T_O_H[:3, 3],
                                    float(grasp.beta[finger]), grasp.points[k], -grasp.normals[k],
                                    sink, obj.part_index(grasp.parts[k]))  # fmt: skip
            along = np.array([float(v @ inward) for v in velocity])
            for j, a in zip(moving, along, strict=True):
                if j.name in out and float(along @ along) > 0.0:
                    out[j.name] += a * sink / float(along @ along)
    prismatic = hand.prismatic_joints
    for name, tau in torque.items():
        if name not in prismatic:  # τ in force × length units per radian
            out[name] += tau * units.newtons * units.metres / units.kp_revolute
        else:  # a force; the servo's travel back in length units
            out[name] += tau * units.newtons / units.kp_prismatic / units.metres
    return out, grip


def _chain(hand: Hand, finger: int, link: str) -> tuple[Joint, ...]:
    """The joints from H to the link a contact is on: the link body's chain, or the finger's
    (its tip's link) where the contact names no other."""
    for b in hand.bodies:
        if b.name == link and b.finger == finger:
            return b.joints
    return hand.fingers[finger].joints


def _column(grasp: Grasp, finger: int, joints: tuple[Joint, ...]) -> FloatArray:
    """Each moving joint's β on the chain (k,): where links held them, else the finger's β."""
    k = sum(1 for j in joints if j.kind != "fixed")
    if grasp.holds:
        return np.asarray(grasp.holds[finger][:k], dtype=np.float64)
    return np.full(k, float(grasp.beta[finger]))


def _point_velocity(joints: tuple[Joint, ...], column: FloatArray, point: FloatArray) -> FloatArray:
    """How a point fixed to the chain's last link (at ``point`` in H) moves per unit of each
    moving joint's own value q (its offset moved, so a joint that does not follow β counts too),
    by central differences. column (k,) each moving joint's β, point (3,) -> (k, 3)"""
    rot, pos = chain_poses(joints, column[None])
    local = rot[0].T @ (point - pos[0])
    moving = [i for i, j in enumerate(joints) if j.kind != "fixed"]
    out = []
    for i in moving:
        ends = []
        for step in (STEP, -STEP):
            nudged = list(joints)
            nudged[i] = replace(joints[i], offset=joints[i].offset + step)
            r, p = chain_poses(tuple(nudged), column[None])
            ends.append(p[0] + r[0] @ local)
        out.append((ends[0] - ends[1]) / (2.0 * STEP))
    return np.array(out).reshape(len(moving), 3)
