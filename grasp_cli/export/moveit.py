"""MoveIt's ``moveit_msgs/msg/Grasp`` messages (ROS 2), as a YAML list, field by field as the
message defines them.

- ``grasp_pose``: the hand's root link in the object's frame (``header.frame_id`` the object's
  name), the grasp's ``hand_pose`` in metres;
- ``pre_grasp_posture``: every joint open (one point); ``grasp_posture``: the grasp's joints,
  then the squeeze's (two points, 1 s apart): the joint trajectories' ``header.frame_id`` is
  the root link;
- ``pre_grasp_approach``: the way in, in the root link's frame: the direction from the plan's
  pre-grasp to the grasp pose, its length both the desired and the least distance (the planner
  checked all of it); ``post_place_retreat`` the same way back out;
- ``post_grasp_retreat``: the lift, in the object's frame, its length both distances;
- ``grasp_quality``: ``1 / (1 + Q)`` for the chosen task's Q (1 for a grasp that needs no
  force, 0.5 at the contacts' force limits, falling as Q grows; 0 where the grasp does not
  balance the task): monotone, larger is better, as MoveIt's planners rank;
- ``max_contact_force``: Q × the largest force limit among the grasp's contacts, in newtons: the
  largest normal force the task needs at any contact (0, MoveIt's "no limit", without a Q);
- ``allowed_touch_objects``: the object.

Lengths in metres, angles in radians, as ROS takes them. The squeeze's joint values are the
servo targets the plan computed (the force over the servo's stiffness past the grasp), which may
lie past a joint's limit where the finger stops at the object.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import yaml

from grasp_cli.arrays import FloatArray
from grasp_cli.export.chosen import Exported
from grasp_cli.export.frames import in_metres, xyz_wxyz

#: the joint trajectories' points, s apart
POINT_TIME = 1.0


def grasp_messages(
    grasps: list[Exported],
    frames: tuple[str, str],
    metres: float,
    prismatic: set[str],
    force_limits: dict[str, float],
) -> str:
    """The messages as YAML. ``frames``: the object's and the root link's names;
    ``force_limits``: per grasp id, the largest force limit of its contacts (N)."""
    obj, root = frames
    names = list(grasps[0].closed) if grasps else []

    def point(joints: dict[str, float], k: int) -> dict[str, Any]:
        seconds = k * POINT_TIME
        values = [float(joints[n] * (metres if n in prismatic else 1.0)) for n in names]
        return {"positions": values, "velocities": [], "accelerations": [], "effort": [],
                "time_from_start": _duration(seconds)}  # fmt: skip

    def trajectory(*postures: dict[str, float]) -> dict[str, Any]:
        return {"header": _header(root), "joint_names": list(names),
                "points": [point(p, k + 1) for k, p in enumerate(postures)]}  # fmt: skip

    out = []
    for g in grasps:
        grasp, start, up = (in_metres(T, metres) for T in (g.grasp, g.pregrasp, g.lift))
        way = grasp[:3, 3] - start[:3, 3]
        rise = up[:3, 3] - grasp[:3, 3]
        into = grasp[:3, :3].T @ way  # the way in, in the root link's frame
        q = g.quality
        out.append({
            "id": g.id,
            "pre_grasp_posture": trajectory(g.open),
            "grasp_posture": trajectory(g.closed, g.squeeze),
            "grasp_pose": {"header": _header(obj), "pose": _pose(grasp)},
            "grasp_quality": 0.0 if q is None else 1.0 / (1.0 + q),
            "pre_grasp_approach": _translation(root, into),
            "post_grasp_retreat": _translation(obj, rise),
            "post_place_retreat": _translation(root, -into),
            "max_contact_force": 0.0 if q is None else float(q * force_limits[g.id]),
            "allowed_touch_objects": [obj],
        })  # fmt: skip
    return yaml.safe_dump(out, sort_keys=False, default_flow_style=None, width=100)


def _header(frame: str) -> dict[str, Any]:
    return {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": frame}


def _duration(seconds: float) -> dict[str, int]:
    whole = int(np.floor(seconds))
    return {"sec": whole, "nanosec": int(round((seconds - whole) * 1e9))}


def _pose(T: FloatArray) -> dict[str, Any]:
    x, y, z, w, qx, qy, qz = (float(v) for v in xyz_wxyz(T))
    return {"position": {"x": x, "y": y, "z": z},
            "orientation": {"x": qx, "y": qy, "z": qz, "w": w}}  # fmt: skip


def _translation(frame: str, vector: FloatArray) -> dict[str, Any]:
    """A ``GripperTranslation`` along ``vector`` (its length both distances; a zero vector: the
    frame's z, no distance)."""
    length = float(np.linalg.norm(vector))
    direction = vector / length if length > 0.0 else np.array([0.0, 0.0, 1.0])
    x, y, z = (float(v) for v in direction)
    return {"direction": {"header": _header(frame), "vector": {"x": x, "y": y, "z": z}},
            "desired_distance": length, "min_distance": length}  # fmt: skip
