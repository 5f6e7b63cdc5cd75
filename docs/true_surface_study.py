"""How far plans on decomposed meshes are from the meshes themselves, checked from the outside.

For public meshes this project did not make (shipped in pybullet's wheel, ``pybullet_data``), a
scenario each for two shipped hands (the two-link hand, mm: ball tips and box links; the parallel
gripper, m: box pads), planned by ``grasp plan`` of this checkout and, with ``--before DIR``, of
another checkout (an older version). Each plan is then checked with nothing of the planner's but
plan.json:

- ``outside`` / ``inside``: the planning model's pieces (dumped by each version) against the
  original triangles: true-surface samples outside every piece (their distance to the union) and
  samples of the pieces' outer surface outside the true solid (their distance to the mesh), by
  trimesh;
- ``contact``: the largest distance of a reported contact from the original mesh (trimesh's
  closest point over every triangle);
- ``sunk``: how deep the deepest link body sinks into the original mesh, the hand rebuilt from its
  URDF by MuJoCo at plan.json's hand_pose and joint_positions, each box and sphere sampled on a
  grid (trimesh's inside test and distance), against the collision tolerance.

    python docs/true_surface_study.py [--before ../old-checkout] [--out study-out]

Prints a table per hand; takes a few minutes (CoACD decomposes each mesh once, cached).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent

#: pybullet_data meshes (zlib licence, pybullet's; the duck is COLLADA's sample model, the
#: bunny Stanford's), by name
MESHES = {
    "duck": "duck.obj",
    "bunny": "bunny.obj",
    "torus": "torus/torus_textured.obj",
    "lego": "lego/lego.obj",
    "mug": "objects/mug.obj",
    "random-000": "random_urdfs/000/000.obj",
    "random-001": "random_urdfs/001/001.obj",
}

DUMP = """
import sys, numpy as np
from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.problem import build_object
obj = build_object(load_scenario(sys.argv[1]))[0]
arrays = {}
for k, p in enumerate(obj.parts):
    arrays[f"v{k}"] = p.position + p.hull_vertices @ p.rotation.T
    arrays[f"r{k}"] = np.array(p.extension)
np.savez(sys.argv[2], **arrays)
"""


def _hand(kind: str, mesh: Path, scale: float) -> dict[str, Any]:
    """A scenario for one of the shipped hands on ``mesh``."""
    hands = ROOT / "scenarios" / "hands"
    part = {
        "name": "object", "kind": "mesh", "file": str(mesh), "scale": scale,
        "convex": "decompose",
        "decomposition": {"threshold": 0.08, "max_hulls": 16, "max_vertices": 32, "seed": 0},
    }  # fmt: skip
    if kind == "two_link":
        base = _yaml(ROOT / "scenarios" / "mug_two_link.yaml")
        base["hand"]["urdf"]["file"] = str(hands / "two_link_hand.urdf")
    else:
        base = _yaml(ROOT / "scenarios" / "gripper.yaml")
        base["hand"]["urdf"]["file"] = str(hands / "parallel_gripper.urdf")
    base["object"] = {"parts": [part]}
    base["name"] = f"{kind}-{mesh.stem}"
    return base


def _yaml(path: Path) -> Any:
    import yaml

    return yaml.safe_load(path.read_text(encoding="utf-8"))


def _run(code: Path, args: list[str]) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(code))
    # from the checkout's folder: ``-m`` puts the working folder first on the path
    return subprocess.run(
        [sys.executable, *args], env=env, cwd=code, capture_output=True, text=True, check=False
    )


def _pieces(path: Path) -> list[tuple[np.ndarray, float]]:
    with np.load(path) as data:
        count = len([k for k in data.files if k.startswith("v")])
        return [(data[f"v{k}"], float(data[f"r{k}"])) for k in range(count)]


def surface_errors(mesh: Any, pieces: list[tuple[np.ndarray, float]]) -> tuple[float, float]:
    """outside, inside (see the module's docstring), by trimesh, from 20,000 samples each."""
    import trimesh

    hulls = [trimesh.convex.convex_hull(v) for v, _ in pieces]
    rounding = np.array([r for _, r in pieces])
    true_points, _ = trimesh.sample.sample_surface(mesh, 20000, seed=1)
    depth = np.stack(
        [trimesh.proximity.signed_distance(h, true_points) + r for h, r in zip(hulls, rounding)]
    )  # > 0 inside a piece
    best = depth.max(axis=0)
    outside = float(max(-best.min(), 0.0))
    model_points = []
    for k, h in enumerate(hulls):
        points, faces = trimesh.sample.sample_surface(h, 3000, seed=k)
        model_points.append(points + rounding[k] * h.face_normals[faces])
    samples = np.vstack(model_points)
    depth = np.stack(
        [trimesh.proximity.signed_distance(h, samples) + r for h, r in zip(hulls, rounding)]
    )
    outer = samples[(depth > 1e-9 * mesh.scale).sum(axis=0) == 0]
    outer = outer[~mesh.contains(outer)] if mesh.is_watertight else outer
    _, distance, _ = trimesh.proximity.closest_point(mesh, outer)
    return outside, float(distance.max(initial=0.0))


def contact_gap(mesh: Any, points: np.ndarray) -> float:
    """The largest distance of points from the mesh, over every triangle (exact)."""
    import trimesh

    triangles = np.asarray(mesh.triangles)
    worst = 0.0
    for p in points:
        closest = trimesh.triangles.closest_point(triangles, np.tile(p, (len(triangles), 1)))
        worst = max(worst, float(np.linalg.norm(closest - p, axis=1).min()))
    return worst


def sunk_depth(mesh: Any, plan: dict[str, Any], urdf: Path, root: str) -> float:
    """The deepest a link's collision box or sphere sinks into the mesh, over the plan's grasps
    (MuJoCo's kinematics of the URDF at each grasp's hand_pose and joint_positions)."""
    import mujoco

    spec = mujoco.MjSpec.from_file(str(urdf))
    spec.compiler.boundmass, spec.compiler.boundinertia = 1e-6, 1e-12
    spec.compiler.balanceinertia = True  # some public URDFs break the triangle inequality
    spec.compiler.fusestatic = False  # keep the root link a body of its own
    model = spec.compile()
    data = mujoco.MjData(model)
    grid = np.stack(np.meshgrid(*[np.linspace(-1, 1, 7)] * 3, indexing="ij"), -1).reshape(-1, 3)
    deepest = 0.0
    root_id = model.body(root).id
    for g in plan["grasps"]:
        for name, value in g["joint_positions"].items():
            data.qpos[model.jnt_qposadr[model.joint(name).id]] = value
        mujoco.mj_kinematics(model, data)
        T_O_root = np.array(g["hand_pose"]["matrix"]).reshape(4, 4)
        T_W_root = np.eye(4)
        T_W_root[:3, :3] = data.xmat[root_id].reshape(3, 3)
        T_W_root[:3, 3] = data.xpos[root_id]
        T_O_W = T_O_root @ np.linalg.inv(T_W_root)
        points = []
        for k in range(model.ngeom):
            kind, size = model.geom_type[k], model.geom_size[k]
            if kind == mujoco.mjtGeom.mjGEOM_BOX:
                local = grid * size
            elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
                local = grid[np.linalg.norm(grid, axis=1) <= 1] * size[0]
            elif kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
                local = grid[np.linalg.norm(grid[:, :2], axis=1) <= 1] * [size[0], size[0], size[1]]
            else:
                continue
            world = local @ data.geom_xmat[k].reshape(3, 3).T + data.geom_xpos[k]
            points.append(world @ T_O_W[:3, :3].T + T_O_W[:3, 3])
        if not points:  # a hand whose links are all meshes
            continue
        cloud = np.vstack(points)
        inside = mesh.contains(cloud)
        if inside.any():
            import trimesh

            _, distance, _ = trimesh.proximity.closest_point(mesh, cloud[inside])
            deepest = max(deepest, float(distance.max()))
    return deepest


def study(code: Path, out: Path, label: str) -> list[dict[str, Any]]:
    import pybullet_data
    import trimesh
    import yaml

    rows = []
    source = Path(pybullet_data.getDataPath())
    for name, relative in MESHES.items():
        folder = out / "meshes"
        folder.mkdir(parents=True, exist_ok=True)
        mesh_file = (folder / f"{name}.obj").resolve()
        if not mesh_file.exists():
            shutil.copy(source / relative, mesh_file)
        raw = trimesh.load(mesh_file, force="mesh")
        for hand, size in (("two_link", 50.0), ("gripper", 0.06)):
            scale = size / float(np.max(raw.extents))
            scenario = (out / label / f"{hand}-{name}.yaml").resolve()
            scenario.parent.mkdir(parents=True, exist_ok=True)
            data = _hand(hand, mesh_file, scale)
            scenario.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
            result = (out / label / f"{hand}-{name}").resolve()
            done = _run(code, ["-m", "grasp_cli", "plan", str(scenario), "-q", "-o", str(result)])
            dump = (out / label / f"{hand}-{name}.npz").resolve()
            _run(code, ["-c", DUMP, str(scenario), str(dump)])
            mesh = trimesh.Trimesh(np.asarray(raw.vertices) * scale, raw.faces)
            outside, inside = surface_errors(mesh, _pieces(dump))
            row: dict[str, Any] = {
                "mesh": name, "hand": hand, "faces": len(mesh.faces),
                "closed": bool(mesh.is_watertight), "outside": outside, "inside": inside,
                "grasps": 0, "contact": float("nan"), "sunk": float("nan"), "tolerance": None,
            }  # fmt: skip
            if (result / "plan.json").exists() and done.returncode in (0, 1):
                plan = json.loads((result / "plan.json").read_text())
                row["grasps"] = len(plan["grasps"])
                row["tolerance"] = plan["settings"]["collision_tolerance"]
                if plan["grasps"]:
                    points = np.array(
                        [c["point"] for g in plan["grasps"] for c in g["contacts"]
                         if c["body"] != "palm"]
                    )  # fmt: skip
                    row["contact"] = contact_gap(mesh, points)
                    urdf = Path(data["hand"]["urdf"]["file"])
                    row["sunk"] = sunk_depth(mesh, plan, urdf, data["hand"]["urdf"]["root"])
            rows.append(row)
            print(label, json.dumps(row), flush=True)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--before", type=Path, help="another checkout to compare with")
    parser.add_argument("--out", type=Path, default=Path("study-out"))
    args = parser.parse_args()
    runs = {"after": study(ROOT, args.out, "after")}
    if args.before is not None:
        runs["before"] = study(args.before.resolve(), args.out, "before")
    (args.out / "true_surface_study.json").write_text(json.dumps(runs, indent=1))
    print("| mesh | hand | faces | closed | version | outside | inside | grasps | contact | sunk |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for k in range(len(runs["after"])):
        for label, rows in runs.items():
            r = rows[k]
            print(
                f"| {r['mesh']} | {r['hand']} | {r['faces']} | {r['closed']} | {label} | "
                f"{r['outside']:.3g} | {r['inside']:.3g} | {r['grasps']} | {r['contact']:.3g} | "
                f"{r['sunk']:.3g} (tol {r['tolerance']}) |"
            )


if __name__ == "__main__":
    main()
