"""The hand: finger chains driven by one closing variable each, the palm, and the coupling.

Each finger is a serial chain of joints. Joint ``j`` sits at ``origin`` (a rigid transform from the
previous link) and moves about or along its ``axis`` by ``q_j = gain_j · β + offset_j``, the way
URDF mimic joints follow a driving joint. The fingertip is a convex part placed in the last link's
frame (a ball in the paper); its working side faces along ``approach`` (also in that frame).
Everything is computed in the hand frame H, batch-first over many values of β.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.geometry.parts import ConvexPart, Sphere
from grasp_cli.geometry.transforms import matrices_from_axis_angles


@dataclass(frozen=True)
class Joint:
    """One joint of a finger chain."""

    name: str
    kind: str  # "revolute" or "prismatic"
    origin_position: FloatArray  # (3,)
    origin_rotation: FloatArray  # (3, 3)
    axis: FloatArray  # (3,) unit, in the joint's own frame
    gain: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class Finger:
    """A finger: its chain, its fingertip, its approach direction and the bounds of β."""

    name: str
    joints: tuple[Joint, ...]
    tip_shape: ConvexPart  # placed in the last link's frame
    approach: FloatArray  # (3,) unit, in the last link's frame
    beta_lo: float
    beta_hi: float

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
        n = len(beta)
        rot = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
        pos = np.zeros((n, 3))
        for joint in self.joints:
            pos = pos + rot @ joint.origin_position
            rot = rot @ joint.origin_rotation
            q = joint.gain * beta + joint.offset
            if joint.kind == "revolute":
                rot = rot @ matrices_from_axis_angles(joint.axis, q)
            else:
                pos = pos + (rot @ joint.axis) * q[:, None]
        return rot, pos

    def chain_points(self, beta: float) -> FloatArray:
        """Joint positions and the fingertip centre in H, for drawing. returns : (joints + 1, 3)"""
        rot, pos = np.eye(3), np.zeros(3)
        points = []
        for joint in self.joints:
            pos = pos + rot @ joint.origin_position
            rot = rot @ joint.origin_rotation
            points.append(pos)
            q = joint.gain * beta + joint.offset
            if joint.kind == "revolute":
                rot = rot @ matrices_from_axis_angles(joint.axis, np.array([q]))[0]
            else:
                pos = pos + rot @ joint.axis * q
        points.append(pos + rot @ self.tip_center)
        return np.array(points)

    def tip(self, beta: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Fingertip centre and approach direction in H. beta : (n,) -> (n, 3), (n, 3)"""
        rot, pos = self.link_poses(beta)
        return pos + rot @ self.tip_center, rot @ self.approach


@dataclass(frozen=True)
class Coupling:
    """Linear equalities ``A β = b`` on the fingers' closing variables, met within ``tolerance``."""

    matrix: FloatArray  # (k, m)
    rhs: FloatArray  # (k,)
    tolerance: float

    def satisfied(self, beta: FloatArray) -> FloatArray:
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


@dataclass(frozen=True)
class Hand:
    """Fingers, the palm (a plane at ``palm_offset`` along H's z axis) and the coupling."""

    fingers: tuple[Finger, ...]
    palm_offset: float
    palm_contact: bool
    coupling: Coupling

    @property
    def finger_names(self) -> list[str]:
        return [f.name for f in self.fingers]
