"""A generated object set for batch benchmarks: primitives, random convex blobs and non-convex
solids (unions of boxes, solids of revolution with a waist, tori), written as STL files.

    python benchmarks/objects.py OUT --count 200 --seed 0

Every third object is of each family, the kinds within a family in turn; sizes and proportions
vary at random (seeded, so the same seed writes the same files). All meshes are closed and
consistently oriented.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

import numpy as np
import trimesh
from trimesh import creation

Maker = Callable[[np.random.Generator], trimesh.Trimesh]


def _box(rng: np.random.Generator) -> trimesh.Trimesh:
    return creation.box(extents=rng.uniform(0.4, 1.0, 3))


def _cylinder(rng: np.random.Generator) -> trimesh.Trimesh:
    return creation.cylinder(radius=rng.uniform(0.2, 0.5), height=rng.uniform(0.5, 1.0))


def _capsule(rng: np.random.Generator) -> trimesh.Trimesh:
    return creation.capsule(height=rng.uniform(0.3, 0.8), radius=rng.uniform(0.15, 0.3))


def _ellipsoid(rng: np.random.Generator) -> trimesh.Trimesh:
    mesh = creation.icosphere(subdivisions=3)
    mesh.apply_scale(rng.uniform(0.25, 0.5, 3))
    return mesh


def _cone(rng: np.random.Generator) -> trimesh.Trimesh:
    return creation.cone(radius=rng.uniform(0.2, 0.5), height=rng.uniform(0.5, 1.0))


def _blob(rng: np.random.Generator) -> trimesh.Trimesh:
    """The hull of 12 to 60 Gaussian points, stretched differently along each axis."""
    points = rng.normal(size=(int(rng.integers(12, 61)), 3)) * rng.uniform(0.3, 1.0, 3)
    return trimesh.convex.convex_hull(points)


def _polyomino(rng: np.random.Generator) -> trimesh.Trimesh:
    """A prism over 3 to 7 unit squares grown at random from one (an L, T, S, U... union of
    boxes), each square two triangles of the cross-section."""
    cells = {(0, 0)}
    while len(cells) < int(rng.integers(3, 8)):
        x, y = sorted(cells)[int(rng.integers(len(cells)))]
        dx, dy = [(1, 0), (-1, 0), (0, 1), (0, -1)][int(rng.integers(4))]
        cells.add((x + dx, y + dy))
    corners: dict[tuple[int, int], int] = {}
    faces = []
    for x, y in sorted(cells):
        ids = [
            corners.setdefault(c, len(corners))
            for c in ((x, y), (x + 1, y), (x + 1, y + 1), (x, y + 1))
        ]
        faces += [[ids[0], ids[1], ids[2]], [ids[0], ids[2], ids[3]]]
    vertices = np.array(sorted(corners, key=corners.__getitem__), dtype=float)
    mesh = creation.extrude_triangulation(vertices, np.array(faces), height=rng.uniform(0.4, 1.2))
    mesh.merge_vertices()
    return mesh


def _revolved(rng: np.random.Generator) -> trimesh.Trimesh:
    """A vase, bottle or dumbbell: a profile with one or two waists turned about z."""
    z = np.linspace(0.0, rng.uniform(1.0, 2.0), 24)
    waves = rng.uniform(0.5, 2.0)
    radius = 0.35 + 0.18 * np.sin(2 * np.pi * waves * z / z[-1] + rng.uniform(0, np.pi))
    profile = np.column_stack([np.r_[0.0, radius, 0.0], np.r_[z[0], z, z[-1]]])
    return creation.revolve(profile, sections=32)


def _torus(rng: np.random.Generator) -> trimesh.Trimesh:
    major = rng.uniform(0.5, 0.8)
    return creation.torus(
        major, major * rng.uniform(0.25, 0.5), major_sections=32, minor_sections=16
    )


FAMILIES: dict[str, list[tuple[str, Maker]]] = {
    "primitive": [
        ("box", _box),
        ("cylinder", _cylinder),
        ("capsule", _capsule),
        ("ellipsoid", _ellipsoid),
        ("cone", _cone),
    ],
    "blob": [("blob", _blob)],
    "nonconvex": [("blocks", _polyomino), ("revolved", _revolved), ("torus", _torus)],
}


def make_objects(folder: Path, count: int, seed: int = 0) -> list[Path]:
    """Write ``count`` meshes into ``folder``/FAMILY/NAME-K.stl; return their paths."""
    rng = np.random.default_rng(seed)
    families = list(FAMILIES)
    paths = []
    for k in range(count):
        family = families[k % len(families)]
        kinds = FAMILIES[family]
        name, make = kinds[(k // len(families)) % len(kinds)]
        mesh = make(rng)
        assert mesh.is_watertight, (name, k)
        path = folder / family / f"{name}-{k:04d}.stl"
        path.parent.mkdir(parents=True, exist_ok=True)
        mesh.export(path)
        paths.append(path)
    return paths


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--count", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    paths = make_objects(args.folder, args.count, args.seed)
    print(f"wrote {len(paths)} meshes into {args.folder}")


if __name__ == "__main__":
    main()
