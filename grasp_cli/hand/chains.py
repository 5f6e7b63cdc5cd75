"""The hand: finger chains driven by one closing variable each, the palm, and the coupling.

Each finger is a serial chain of joints. Joint ``j`` sits at ``origin`` (a rigid transform from the
previous link) and moves about or along its ``axis`` by ``q_j = gain_j · β + offset_j``, the way
URDF mimic joints follow a driving joint (a fixed joint does not move). The fingertip is a convex
part placed in the last link's frame (a ball in the paper); its working side faces along
``approach`` (also in that frame), or, without one, the way the tip moves as β grows. The hand's
links carry collision bodies, each moving with one finger's β or rigid with the palm.
Everything is computed in the hand frame H, batch-first over many values of β.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray
from grasp_cli.geometry.parts import ConvexPart, Sphere
from grasp_cli.geometry.transforms import matrices_from_axis_angles


@dataclass(frozen=True)
class Joint:
    """One joint of a finger chain."""

    name: str
    kind: str  # "revolute", "prismatic" or "fixed"
    origin_position: FloatArray  # (3,)
    origin_rotation: FloatArray  # (3, 3)
    axis: FloatArray  # (3,) unit, in the joint's own frame
    gain: float = 1.0
    offset: float = 0.0


def chain_poses(joints: tuple[Joint, ...], beta: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Pose in H of the frame at the end of a chain. beta : (n,) every moving joint at it, or
    (n, k) the i-th moving joint at column i (a finger's joints held where its links stopped,
    see :func:`held_beta`) -> rotation (n, 3, 3), position (n, 3)"""
    n = len(beta)
    rot = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    pos = np.zeros((n, 3))
    moving = 0
    for joint in joints:
        pos = pos + rot @ joint.origin_position
        rot = rot @ joint.origin_rotation
        if joint.kind == "fixed":
            continue
        b = beta[:, moving] if beta.ndim == 2 else beta
        moving += 1
        q = joint.gain * b + joint.offset
        if joint.kind == "revolute":
            rot = rot @ matrices_from_axis_angles(joint.axis, q)
        else:
            pos = pos + (rot @ joint.axis) * q[:, None]
    return rot, pos


def moving_count(joints: tuple[Joint, ...]) -> int:
    """How many of a chain's joints move."""
    return sum(1 for j in joints if j.kind != "fixed")


def held_beta(t: FloatArray, holds: FloatArray) -> FloatArray:
    """A finger's joints on its closing path: each follows the closing variable ``t`` until it
    stops where its link (or one after it) touched, ``holds``. t : (n,), holds : (n, k) ->
    (n, k)"""
    return np.asarray(np.minimum(t[:, None], holds))


@dataclass(frozen=True)
class Body:
    """The collision geometry of one link and how it moves: with finger ``finger``'s β along
    ``joints`` (the chain from H to the link's frame), or rigid with the palm (``finger`` None)."""

    name: str
    finger: int | None
    joints: tuple[Joint, ...]
    shapes: tuple[ConvexPart, ...]  # in the link's frame
    #: its moving joints are the first of its finger's chain to the tip (not on a side branch),
    #: so where links hold the finger's joints, its own follow the first columns of the holds
    tip_chain: bool = True

    def poses(self, beta: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Link poses in H. beta : (n,) (ignored for a palm body), or (n, k) its finger's
        moving joints in order (the body's chain is a start of its finger's) -> (n, 3, 3),
        (n, 3)"""
        return chain_poses(self.joints, beta)


@dataclass(frozen=True)
class JointDrive:
    """How a named joint of the hand follows the fingers: ``gain · β_finger + offset`` (a
    constant ``offset`` when ``finger`` is None). For reporting joint positions."""

    name: str
    finger: int | None
    gain: float
    offset: float
    depth: int = -1  # which of its finger's moving joints it is (−1: not on the tip's chain)


@dataclass(frozen=True)
class Finger:
    """A finger: its chain, its fingertip, its approach direction and the bounds of β."""

    name: str
    joints: tuple[Joint, ...]
    tip_shape: ConvexPart  # placed in the last link's frame
    approach: FloatArray | None  # (3,) unit, in the last link's frame; None: the closing motion
    beta_lo: float
    beta_hi: float
    tip_body: str | None = None  # the link body whose collision geometry the tip is, if any
    link: str = ""  # the name of the link the tip is on (the URDF link, or the chain's last)

    @property
    def moving(self) -> int:
        """How many of the finger's joints move."""
        return moving_count(self.joints)

    @property
    def ball_radius(self) -> float | None:
        """The radius when the tip is a ball (the fast point-distance path), else None."""
        if isinstance(self.tip_shape, Sphere):
            return self.tip_shape.radius + self.tip_shape.extension
        return None

    @property
    def angular(self) -> bool:
        """Whether β is an angle (every joint revolute); else it is a length."""
        return all(j.kind == "revolute" for j in self.joints)

    @property
    def tip_center(self) -> FloatArray:
        """The tip's reference point (its part origin) in the last link's frame. (3,)"""
        return self.tip_shape.position

    def link_poses(self, beta: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Pose of the last link in H. beta : (n,) -> rotation (n, 3, 3), position (n, 3)"""
        return chain_poses(self.joints, beta)

    def chain_points(self, beta: float | FloatArray) -> FloatArray:
        """Joint positions and the fingertip centre in H, for drawing; ``beta``: the finger's
        β, or each moving joint's (k,) where links held them. returns : (joints + 1, 3)"""
        row = np.array([beta]) if np.ndim(beta) == 0 else np.asarray(beta, dtype=np.float64)[None]
        points = [
            chain_poses(self.joints[:k] + (_origin_only(j),), row)[1][0]
            for k, j in enumerate(self.joints)
            if j.kind != "fixed"
        ]
        rot, pos = self.link_poses(row)
        points.append(pos[0] + rot[0] @ self.tip_center)
        return np.array(points)

    def tip(self, beta: FloatArray) -> tuple[FloatArray, FloatArray | None]:
        """Fingertip centre and approach direction (None without one) in H.

        beta : (n,) -> (n, 3), (n, 3) or None"""
        rot, pos = self.link_poses(beta)
        approach = None if self.approach is None else rot @ self.approach
        return pos + rot @ self.tip_center, approach

    def closing_velocity(self, beta: FloatArray, points: FloatArray) -> FloatArray:
        """How points fixed to the tip's link move in H as β grows (a central difference).

        beta : (n,), points : (n, 3) in H at β -> d point / dβ (n, 3)"""
        rot, pos = self.link_poses(beta)
        local = np.einsum("nji,nj->ni", rot, points - pos)
        step = 1e-6 * max(self.beta_hi - self.beta_lo, 1e-300)
        ends = []
        for sign in (1.0, -1.0):
            r, p = self.link_poses(beta + sign * step)
            ends.append(p + np.einsum("nij,nj->ni", r, local))
        return np.asarray((ends[0] - ends[1]) / (2.0 * step))


def _origin_only(joint: Joint) -> Joint:
    """A fixed joint at ``joint``'s origin (where the joint itself sits)."""
    return Joint(
        joint.name, "fixed", joint.origin_position, joint.origin_rotation, joint.axis, 0.0, 0.0
    )


@dataclass(frozen=True)
class Coupling:
    """Linear equalities ``A β = b`` on the fingers' closing variables, met within ``tolerance``."""

    matrix: FloatArray  # (k, m)
    rhs: FloatArray  # (k,)
    tolerance: float

    def satisfied(self, beta: FloatArray) -> BoolArray:
        """Which joint combinations meet every equality. beta : (n, m) -> (n,) bool"""
        if len(self.rhs) == 0:
            return np.ones(len(beta), dtype=bool)
        residual = np.abs(beta @ self.matrix.T - self.rhs)
        return np.asarray(np.all(residual <= self.tolerance, axis=1))

    @staticmethod
    def all_equal(fingers: int, members: list[int], tolerance: float) -> Coupling:
        """β equal across ``members``: one row per pair, so ``tolerance`` bounds the spread."""
        rows = []
        for a_pos, a in enumerate(members):
            for b in members[a_pos + 1 :]:
                row = np.zeros(fingers)
                row[a], row[b] = 1.0, -1.0
                rows.append(row)
        matrix = np.array(rows).reshape(len(rows), fingers)
        return Coupling(matrix=matrix, rhs=np.zeros(len(rows)), tolerance=tolerance)


#: where a finger that touches nothing stands: at its closing bound β_hi, or its open one β_lo
IDLE_STANDS = ("closed", "open")


@dataclass(frozen=True)
class TouchRule:
    """Which fingers a grasp needs touching. The paper's rule (``at_least`` None): every
    finger's tip touches. Otherwise a grasp has at least ``at_least`` contacts (fingers that
    touch, and the palm), every finger in ``required`` touches, and each other finger either
    touches or stands idle: ``closed`` (it closed to β_hi and met nothing on the way, so it
    may stand idle only where its tip clears the object over its whole range) or ``open``
    (held at β_lo, clear of the object there)."""

    at_least: int | None = None
    required: tuple[int, ...] = ()  # finger indices
    idle: str = "closed"
    #: links touch (GraspIt!'s closing, search/staged.py): any link of a finger may touch, and
    #: stops the joints before it while the joints after it close on
    links: bool = False

    @property
    def every_finger(self) -> bool:
        """Whether every finger must touch (the paper's rule)."""
        return self.at_least is None

    def idle_beta(self, finger: Finger) -> float:
        """Where ``finger`` stands when it touches nothing."""
        return finger.beta_hi if self.idle == "closed" else finger.beta_lo


@dataclass(frozen=True)
class Hand:
    """Fingers, the palm (a plane at ``palm_offset`` along H's z axis) and the coupling; the
    links' collision bodies, the pose of the hand's root link in H (``T_H_root``: identity for a
    hand written as chains; a point in the root link's frame maps to H by it), and how every
    named joint follows the fingers.

    Frames are named ``T_A_B``: frame B in frame A, so ``T_A_B @ T_B_C = T_A_C``. The search
    places H in the object frame O (``T_O_H``); what a robot executes is its root link there,
    ``T_O_root = T_O_H @ T_H_root`` (:meth:`root_in_object`)."""

    fingers: tuple[Finger, ...]
    palm_offset: float
    palm_contact: bool
    coupling: Coupling
    bodies: tuple[Body, ...] = ()
    T_H_root: FloatArray = field(default_factory=lambda: np.eye(4))  # (4, 4) root link in H
    drives: tuple[JointDrive, ...] = ()
    collision_tolerance: float = 0.0  # a body may sink this deep into the object (a length)
    check_fingers: bool = True  # also reject grasps where two fingers' bodies intersect
    touch: TouchRule = field(default_factory=TouchRule)  # which fingers a grasp needs touching
    palm_link: str = "palm"  # the link a palm contact is on (a URDF hand's root link)

    @property
    def finger_names(self) -> list[str]:
        return [f.name for f in self.fingers]

    @property
    def palm_seats(self) -> bool:
        """Whether the palm touches with its own collision geometry (links that touch, and a
        palm with bodies: search/staged.py's :func:`seat_palm`), not at the placement's point
        of its face plane."""
        return self.palm_contact and self.touch.links and any(b.finger is None for b in self.bodies)

    def root_in_object(self, T_O_H: FloatArray) -> FloatArray:
        """The root link's pose in O from the hand frame's. (4, 4) -> (4, 4)"""
        return np.asarray(T_O_H @ self.T_H_root)

    def hand_in_object(self, T_O_root: FloatArray) -> FloatArray:
        """The hand frame's pose in O from the root link's (the inverse of
        :meth:`root_in_object`). (4, 4) -> (4, 4)"""
        return np.asarray(T_O_root @ np.linalg.inv(self.T_H_root))

    @property
    def prismatic_joints(self) -> frozenset[str]:
        """The named joints whose values are lengths (the rest are angles)."""
        chains = [f.joints for f in self.fingers] + [b.joints for b in self.bodies]
        return frozenset(j.name for c in chains for j in c if j.kind == "prismatic")

    def joint_positions(
        self, beta: FloatArray, holds: tuple[FloatArray, ...] = ()
    ) -> dict[str, float]:
        """The value of every named joint at the fingers' β. beta : (m,); holds: per finger the
        β of each moving joint (k,), where a grasp's links stopped them (() : every joint at its
        finger's β)"""
        return {d.name: float(d.offset + d.gain * self._drive_beta(d, beta, holds))
                for d in self.drives}  # fmt: skip

    def holds_from(
        self, beta: FloatArray, joint_positions: dict[str, float]
    ) -> tuple[FloatArray, ...]:
        """Per finger, each moving joint's β (k,) from a grasp's joint positions (the inverse
        of :meth:`joint_positions`; a joint that does not move with β, or is not named, stands
        at its finger's β). beta : (m,)"""
        out = []
        for k, finger in enumerate(self.fingers):
            row = []
            for j in (j for j in finger.joints if j.kind != "fixed"):
                q = joint_positions.get(j.name)
                row.append(float(beta[k]) if q is None or j.gain == 0 else (q - j.offset) / j.gain)
            out.append(np.array(row))
        return tuple(out)

    @staticmethod
    def _drive_beta(d: JointDrive, beta: FloatArray, holds: tuple[FloatArray, ...]) -> float:
        if d.finger is None:
            return 0.0
        if holds and d.depth >= 0:
            return float(holds[d.finger][d.depth])
        return float(beta[d.finger])
