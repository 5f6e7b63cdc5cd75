"""Writes mug.stl: a cup (a revolved wall and bottom) with a ring handle, in mm, z up, the cup's
bottom at z = 0. Run from this folder: python make_mug.py"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

# (radius, height) outline of the cup's wall and bottom, revolved about z
PROFILE = np.array([[0, 0], [30, 0], [30, 80], [26, 80], [26, 5], [0, 5]], dtype=float)


def mug() -> trimesh.Trimesh:
    cup = trimesh.creation.revolve(PROFILE, sections=48)
    handle = trimesh.creation.torus(major_radius=16, minor_radius=4.5, major_sections=32,
                                    minor_sections=12)
    handle.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    handle.apply_translation([46.0, 0.0, 45.0])
    return trimesh.util.concatenate([cup, handle])


if __name__ == "__main__":
    out = Path(__file__).with_name("mug.stl")
    mug().export(out)
    print(f"wrote {out}")
