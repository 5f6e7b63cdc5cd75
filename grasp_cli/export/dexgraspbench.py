"""DexGraspBench's grasp files: one ``.npy`` per grasp holding a dict, as that benchmark loads
them (``np.load(path, allow_pickle=True).item()``).

Keys: ``obj_path`` (the mesh file, absolute), ``obj_scale`` (what the file's coordinates are
multiplied by to give metres), ``obj_pose`` (the mesh file's frame in the world: x, y, z and a
quaternion w, x, y, z), and ``pregrasp_qpos``, ``grasp_qpos``, ``squeeze_qpos``: the wrist's 7
values (the hand's root link in the world, ``T_W_O @ hand_pose``, as x, y, z, w, x, y, z)
followed by the hand's joints. The world is the benchmark's tabletop one: the plan's table at
z = 0, its normal up (:func:`grasp_cli.export.frames.world_from_object`); without a table the
object frame. Lengths in metres, angles in radians.

The joints come in the order the URDF lists its moving joints below the root link (plan.json's
``joint_positions`` order, mimic joints included), since a benchmark's own hand model may order
them otherwise: ``joint_names`` in each dict and ``joints.json`` beside the files name them, so a
replay can match them by name.
"""

from __future__ import annotations

import io
import json
from typing import Any

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import InputError
from grasp_cli.export.chosen import Exported
from grasp_cli.export.frames import in_metres, world_from_object, xyz_wxyz
from grasp_cli.geometry.transforms import matrix_from_rpy
from grasp_cli.model.object_model import MeshPart
from grasp_cli.model.scenario import Scenario

#: the benchmark's keys, in the order written
KEYS = ("obj_path", "obj_scale", "obj_pose", "pregrasp_qpos", "grasp_qpos", "squeeze_qpos")


def grasp_files(
    scn: Scenario,
    grasps: list[Exported],
    settings: dict[str, Any],
    metres: float,
    prismatic: set[str],
) -> dict[str, bytes]:
    """The files: ``grasp-ID.npy`` per grasp and ``joints.json`` (file name -> bytes).
    ``prismatic``: the joints whose values are lengths (in the plan's unit)."""
    (part,) = _mesh_part(scn)
    T_W_O = world_from_object(settings, metres)
    T_O_part = np.eye(4)
    T_O_part[:3, :3] = matrix_from_rpy(np.array(part.pose.rpy, dtype=np.float64))
    T_O_part[:3, 3] = np.array(part.pose.position, dtype=np.float64) * metres
    names = list(grasps[0].closed) if grasps else []
    obj = {
        "obj_path": str((scn.base_dir / part.file).resolve()),
        "obj_scale": float(part.scale * metres),
        "obj_pose": xyz_wxyz(T_W_O @ T_O_part),
    }

    def qpos(pose: FloatArray, joints: dict[str, float]) -> FloatArray:
        wrist = xyz_wxyz(T_W_O @ in_metres(pose, metres))
        values = [joints[n] * (metres if n in prismatic else 1.0) for n in names]
        return np.concatenate([wrist, np.array(values, dtype=np.float64)])

    out: dict[str, bytes] = {}
    for g in grasps:
        entry = obj | {
            "pregrasp_qpos": qpos(g.pregrasp, g.open),
            "grasp_qpos": qpos(g.grasp, g.closed),
            "squeeze_qpos": qpos(g.grasp, g.squeeze),
            "joint_names": names,
        }
        buffer = io.BytesIO()
        np.save(buffer, np.array(entry, dtype=object), allow_pickle=True)
        out[f"grasp-{g.id}.npy"] = buffer.getvalue()
    layout = {
        "format": "DexGraspBench grasp files: np.load(path, allow_pickle=True).item()",
        "qpos": "x, y, z, qw, qx, qy, qz of the hand's root link in the world, then the joints",
        "joint_names": names,
        "world": "the table at z = 0, its normal up" if "scene" in settings else "the object frame",
        "units": {"length": "m", "angle": "rad"},
    }
    out["joints.json"] = (json.dumps(layout, indent=2) + "\n").encode()
    return out


def _mesh_part(scn: Scenario) -> list[MeshPart]:
    parts = scn.object.parts
    if len(parts) != 1 or not isinstance(parts[0], MeshPart):
        raise InputError(
            f"{scn.where('object', 'parts')}DexGraspBench replays an object from one mesh file, "
            f"and this object has {len(parts)} part(s) of kinds "
            f"{', '.join(sorted({p.kind for p in parts}))}: export a plan of a single mesh part "
            "(convex: hull or decompose)"
        )
    return [parts[0]]
