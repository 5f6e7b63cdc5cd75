"""The poses an object comes to rest in on a table, and how likely each is.

The object (its planning model: the union of its convex parts) is meshed
(:func:`grasp_cli.geometry.mass.union_mesh`; a curved part by the hull of its support points in
``DIRECTIONS`` directions, so its poses are those facets': a curved object rests in a continuum
of poses, and a rank among them means little) and handed to trimesh's quasi-static estimate
(``trimesh.poses.compute_stable_poses``, without noise: deterministic): each face of the convex
hull that the centre of mass (of the union, at uniform density) projects into is a pose, its
probability the share of directions from which a drop ends on it. A pose is kept as the table's
normal in the object frame (up, out of the table): poses of equal probability (to 1e−9, as a
symmetric object's come) are ordered by that normal's coordinates, so a pose's rank names the
same pose on every machine.
"""

from __future__ import annotations

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.geometry.union import UnionObject

#: probabilities this close count as a tie (then the normal orders the poses)
TIED = 1e-9
#: support directions of a curved part's mesh here (its poses are that mesh's facets': a ball
#: has hundreds, nearly as likely as each other; polytopes and meshes are exact)
DIRECTIONS = 1000


def stable_poses(obj: UnionObject) -> tuple[FloatArray, FloatArray]:
    """The object's stable poses, most probable first: each table's unit normal in the object
    frame (n, 3) and the pose's probability (n,)."""
    import trimesh

    from grasp_cli.geometry.mass import union_mesh

    transforms, probabilities = trimesh.poses.compute_stable_poses(union_mesh(obj, DIRECTIONS))
    # a pose's transform takes the object onto the plane z = 0 from above: the table's normal
    # in the object frame is the transform's third row
    normals = np.asarray(transforms, dtype=np.float64)[:, 2, :3]
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    shares = np.asarray(probabilities, dtype=np.float64)
    key = np.round(shares / TIED)
    order = np.lexsort((np.round(normals[:, 2], 9), np.round(normals[:, 1], 9),
                        np.round(normals[:, 0], 9), -key))  # fmt: skip
    return normals[order], shares[order]
