"""A robot's view of a plan: the hand's URDF loaded by MuJoCo (not this project's kinematics),
its root link placed at a grasp's ``hand_pose`` and every joint set from ``joint_positions``.

What it gives back is computed by MuJoCo alone: each link's frame in the object frame O, and each
link's collision geometry there (spheres, boxes, cylinders, mesh hulls), with distances to it
written here from closed forms and scipy's hull, so nothing of ``grasp_cli`` is shared.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import ConvexHull


def _matrix(position: Any, rotation: Any) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = np.asarray(rotation, dtype=float).reshape(3, 3)
    out[:3, 3] = position
    return out


def _quaternion_matrix(w: float, x: float, y: float, z: float) -> np.ndarray:
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


@dataclass
class Geometry:
    """One collision element: its kind, its pose in the frame it is given in, and its size."""

    kind: str  # "sphere", "box", "cylinder", "hull"
    pose: np.ndarray  # (4, 4)
    size: np.ndarray  # sphere (r,), box (x, y, z) half extents, cylinder (half length, r)
    hull: ConvexHull | None = None  # mesh: the hull of its vertices, in its own frame

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of points (n, 3), given in the frame of ``pose``, to the element
        (for hulls: the largest facet-plane value, exact on and inside the surface)."""
        local = (points - self.pose[:3, 3]) @ self.pose[:3, :3]
        if self.kind == "sphere":
            return np.asarray(np.linalg.norm(local, axis=1) - self.size[0])
        if self.kind == "box":
            q = np.abs(local) - self.size
            outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
            return np.asarray(outside + np.minimum(q.max(axis=1), 0.0))
        if self.kind == "cylinder":
            radial = np.linalg.norm(local[:, :2], axis=1) - self.size[1]
            axial = np.abs(local[:, 2]) - self.size[0]
            q = np.stack([radial, axial], axis=1)
            outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
            return np.asarray(outside + np.minimum(q.max(axis=1), 0.0))
        assert self.hull is not None
        eq = self.hull.equations
        return np.asarray((local @ eq[:, :3].T + eq[:, 3]).max(axis=1))


def _resolve(name: str, urdf: Path) -> Path:
    """A URDF mesh file name as ROS tools find it without an index: ``package://NAME/rest`` in a
    folder NAME beside the URDF or beside a folder above it; other names relative to the URDF."""
    if not name.startswith("package://"):
        return urdf.parent / name
    package, _, rest = name[len("package://") :].partition("/")
    for folder in [urdf.parent, *urdf.parent.parents]:
        for base in (folder / package, folder) if folder.name == package else (folder / package,):
            if (base / rest).exists():
                return base / rest
    raise AssertionError(f"cannot find {name} for {urdf}")


class OutsideHand:
    """A URDF compiled by MuJoCo's own importer (static links kept as bodies, visuals dropped),
    its base at the identity; links by name."""

    def __init__(self, urdf: Path) -> None:
        import mujoco

        self.mujoco = mujoco
        spec = mujoco.MjSpec.from_file(str(urdf))
        spec.compiler.fusestatic = False
        spec.compiler.discardvisual = True
        spec.compiler.boundmass = 1e-6
        spec.compiler.boundinertia = 1e-12
        spec.compiler.balanceinertia = True  # some public URDFs break the triangle inequality
        for mesh in spec.meshes:
            mesh.file = str(_resolve(mesh.file, urdf))
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self._hulls: dict[int, ConvexHull] = {}
        self._files = {m.name: m.file for m in spec.meshes}

    def close(self) -> None:
        pass

    def set_joints(self, values: dict[str, float]) -> None:
        m, d = self.model, self.data
        for name, value in values.items():
            d.qpos[m.jnt_qposadr[m.joint(name).id]] = value
        self.mujoco.mj_kinematics(m, d)

    def _frame(self, link: str) -> np.ndarray:
        body = self.model.body(link).id
        return _matrix(self.data.xpos[body], self.data.xmat[body])

    def link_in_object(self, link: str, root: str, T_O_root: np.ndarray) -> np.ndarray:
        """The link's frame in O when the root link is at ``T_O_root``."""
        return T_O_root @ np.linalg.inv(self._frame(root)) @ self._frame(link)

    def geometry_in_object(self, link: str, root: str, T_O_root: np.ndarray) -> list[Geometry]:
        """The link's collision elements, posed in O (a mesh in its file's own frame)."""
        m, d = self.model, self.data
        T_O_W = T_O_root @ np.linalg.inv(self._frame(root))
        body = m.body(link).id
        out = []
        for g in np.flatnonzero(m.geom_bodyid == body):
            kind, size = int(m.geom_type[g]), np.array(m.geom_size[g])
            pose = T_O_W @ _matrix(d.geom_xpos[g], d.geom_xmat[g])
            types = self.mujoco.mjtGeom
            if kind == types.mjGEOM_SPHERE:
                out.append(Geometry("sphere", pose, size[:1]))
            elif kind == types.mjGEOM_BOX:
                out.append(Geometry("box", pose, size[:3]))
            elif kind == types.mjGEOM_CYLINDER:
                out.append(Geometry("cylinder", pose, np.array([size[1], size[0]])))
            elif kind == types.mjGEOM_MESH:
                mesh = int(m.geom_dataid[g])
                # MuJoCo centres a mesh on its inertia: back to the file's frame
                centring = _matrix(m.mesh_pos[mesh], _quaternion_matrix(*m.mesh_quat[mesh]))
                out.append(Geometry("hull", pose @ np.linalg.inv(centring), size, self._hull(mesh)))
            else:
                raise AssertionError(f"geometry type {kind} of link {link!r} not handled")
        return out

    def _hull(self, mesh: int) -> ConvexHull:
        import trimesh

        if mesh not in self._hulls:
            m = self.model
            name = m.mesh(mesh).name
            loaded = trimesh.load(self._files[name], force="mesh", process=False)
            self._hulls[mesh] = ConvexHull(np.asarray(loaded.vertices) * m.mesh_scale[mesh])
        return self._hulls[mesh]


def pose_from_plan(entry: dict[str, Any]) -> np.ndarray:
    """A plan.json grasp's ``hand_pose`` as a 4 × 4 matrix, from its position and quaternion
    (so the matrix and the quaternion are checked against each other by the caller)."""
    w, x, y, z = entry["hand_pose"]["quaternion"]
    return _matrix(entry["hand_pose"]["position"], _quaternion_matrix(w, x, y, z))
