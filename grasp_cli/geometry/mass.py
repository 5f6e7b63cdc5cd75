"""The object's mass properties from its geometry and a density: mass, centre of mass, inertia.

The object is a union of convex parts that may overlap, so the parts are made into closed meshes
(a polytope by its own vertices, exactly; a curved or rounded part by the hull of its support
points in many directions, inscribed, converging on the part), joined by a boolean union
(manifold3d, trimesh's engine) and integrated exactly over the union's triangles (trimesh).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.geometry.parts import Polytope
from grasp_cli.geometry.support_distance import fibonacci_directions
from grasp_cli.geometry.union import UnionObject

#: support directions for a curved part's mesh (a ball's volume is then 0.06 % short)
DIRECTIONS = 10000


def union_mesh(obj: UnionObject, directions: int = DIRECTIONS) -> Any:
    """A closed triangle mesh (trimesh) of the union of the object's parts."""
    import trimesh

    meshes = []
    for part in obj.parts:
        if isinstance(part, Polytope) and part.extension == 0:
            points = part.vertices @ part.rotation.T + part.position
        else:
            points = part.support_point(fibonacci_directions(directions))
        meshes.append(trimesh.convex.convex_hull(points))
    if len(meshes) == 1:
        return meshes[0]
    return trimesh.boolean.union(meshes, engine="manifold")


def mass_properties(
    obj: UnionObject, density: float, metres: float
) -> tuple[float, FloatArray, FloatArray]:
    """Mass (kg), centre of mass (object frame, length units) and inertia about it (object
    frame's axes, kg · length unit²) of the object at ``density`` (kg/m³); ``metres`` per unit
    of length."""
    mesh = union_mesh(obj)
    volume = float(mesh.volume)  # length units³
    if not volume > 0:
        raise ValueError("the object has no volume to give a mass")
    per_volume = density * metres**3  # kg per length unit³
    com = np.asarray(mesh.center_mass, dtype=np.float64)
    inertia = np.asarray(mesh.moment_inertia, dtype=np.float64) * per_volume  # about com
    return volume * per_volume, com, inertia
