"""Grasps where the object is: each scenario planned floating and on a table, checked from outside,
then lifted off the table in MuJoCo.

For every scenario given (a URDF hand on a mesh): a copy with ``scene: {table: {normal: [0, 0,
1], rests: true}}`` is planned beside the scenario itself. Every grasp of the table's plan is
rebuilt by MuJoCo's own import of the original URDF (tests/outside_fk.py: nothing of the
planner's but plan.json's poses and joint values) and checked against the original mesh: the
lowest point of every collision element at the grasp, all the way along the approach (from the
plan's ``pregrasp`` to the grasp pose in 1 mm steps with the open joints) and as the fingers
close (15 steps between, each joint linear from open to the grasp's), against the table's
height; and the deepest mesh vertex inside any element on the way in (a scan vertex
more than 1 mm inside the open hand: it passed through the object). Then ``grasp verify
--protocol lift --top N`` lifts each plan's N best grasps of ``--task`` off the table.

    python docs/scene_study.py SCENARIO.yaml ... [--task hold] [--top 10] [--decomposition YAML]

With ``--decomposition`` (CoACD's settings as a YAML mapping, e.g. ``"{threshold: 0.03,
max_hulls: 32, max_vertices: 64}"``) the same table plan is lifted again with the simulator
colliding pieces of its own (``simulation.decomposition``), one more column. Prints one markdown
row per scenario.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
import yaml
from scipy.spatial import cKDTree

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

TABLE = "\nscene:\n  table: {normal: [0, 0, 1], rests: true}\n"
#: a scan vertex this deep inside the open hand means it passed through the object (m)
THROUGH = 1e-3


def _grasp(*args: str) -> None:
    done = subprocess.run([sys.executable, "-m", "grasp_cli", *args], capture_output=True,
                          text=True)  # fmt: skip
    if done.returncode not in (0, 1):
        raise SystemExit(f"grasp {' '.join(args)} failed:\n{done.stdout}{done.stderr}")


def _reach(g: object) -> tuple[np.ndarray, float]:
    """A ball around one collision element: its centre in O and radius."""
    kind, pose, size = g.kind, g.pose, g.size  # type: ignore[attr-defined]
    if kind == "hull":
        points = g.hull.points[g.hull.vertices] @ pose[:3, :3].T + pose[:3, 3]  # type: ignore[attr-defined]
        centre = points.mean(axis=0)
        return centre, float(np.max(np.linalg.norm(points - centre, axis=1)))
    radius = {"sphere": lambda: size[0], "box": lambda: np.linalg.norm(size[:3]),
              "cylinder": lambda: np.hypot(*size)}[kind]()  # fmt: skip
    return pose[:3, 3], float(radius)


def _lowest(g: object) -> float:
    """The least z of one collision element posed in O (tests/test_scene.py's closed forms)."""
    from test_scene import _lowest as lowest

    return float(lowest(g))


def outside(folder: Path, scenario: Path, table: float, tolerance: float) -> dict[str, Any]:
    """A plan's grasps from outside: how many put a hand point below the table (at ``table``)
    at the grasp or on the way in, how many pass the open hand through the scan, and the
    extremes. A plan without postures (no scene) comes in from 0.1 m back along H's z (the
    planner's frame) with every finger at its open bound."""
    from outside_fk import OutsideHand, pose_from_plan

    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem

    scn = yaml.safe_load(scenario.read_text())
    doc = json.loads((folder / "plan.json").read_text())
    model = build_problem(load_scenario(scenario)).hand
    opened = model.joint_positions(np.array([f.beta_lo for f in model.fingers]))
    part = scn["object"]["parts"][0]
    mesh = trimesh.load((scenario.parent / part["file"]).resolve(), force="mesh")
    vertices = np.asarray(mesh.vertices) * part.get("scale", 1.0)
    tree = cKDTree(vertices)
    hand = OutsideHand((scenario.parent / scn["hand"]["urdf"]["file"]).resolve())
    root = scn["hand"]["urdf"]["root"]
    links = [hand.model.body(i).name for i in range(1, hand.model.nbody)]
    found: Counter[str] = Counter(grasps=len(doc["grasps"]))
    lowest, deepest = np.inf, 0.0
    each = []
    for g in doc["grasps"]:
        grasp = pose_from_plan(g)
        if "pregrasp" in g:
            start, joints = pose_from_plan(g["pregrasp"]), g["pregrasp"]["joint_positions"]
        else:
            start, joints = grasp.copy(), opened
            start[:3, 3] -= 0.1 * model.hand_in_object(grasp)[:3, 2]
        hand.set_joints(g["joint_positions"])
        at = min(_lowest(e) for link in links for e in hand.geometry_in_object(link, root, grasp))
        hand.set_joints(joints)
        steps = max(2, int(np.ceil(np.linalg.norm(grasp[:3, 3] - start[:3, 3]) / 1e-3)) + 1)
        way, depth = np.inf, 0.0
        for t in np.linspace(0.0, 1.0, steps):
            pose = start.copy()
            pose[:3, 3] = start[:3, 3] + t * (grasp[:3, 3] - start[:3, 3])
            for link in links:
                for e in hand.geometry_in_object(link, root, pose):
                    way = min(way, _lowest(e))
                    centre, radius = _reach(e)
                    near = tree.query_ball_point(centre, radius)
                    if near:
                        depth = max(depth, -float(e.distance(vertices[near]).min()))
        closed = g["joint_positions"]
        for t in np.linspace(0.0, 1.0, 17)[1:-1]:  # the closing, linear in each joint
            hand.set_joints({k: joints[k] + t * (closed[k] - joints[k]) for k in closed})
            way = min(way, *(_lowest(e) for link in links
                             for e in hand.geometry_in_object(link, root, grasp)))  # fmt: skip
        lowest = min(lowest, at, way)
        deepest = max(deepest, depth)
        each.append((g["id"], at - table, way - table, depth))
        found["below at grasp"] += at < table - tolerance
        found["below on the way"] += way < table - tolerance
        found["through the scan"] += depth > THROUGH
    return {**found, "lowest": lowest - table, "deepest": deepest, "each": each}


def lift(folder: Path, scenario: Path, task: str, top: int) -> tuple[int, int, Counter[str]]:
    """``grasp verify --protocol lift`` on the plan's ``top`` best grasps of ``task``."""
    out = folder.parent / f"{folder.name}-lift-{scenario.stem}"
    _grasp("verify", str(folder / "plan.json"), "-s", str(scenario), "--protocol", "lift",
           "--task", task, "--top", str(top), "-o", str(out), "-q")  # fmt: skip
    results = json.loads((out / "verify.json").read_text())["results"]
    failed = Counter(r["failed"] for r in results if not r["held"])
    return sum(r["held"] for r in results), len(results), failed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="+", type=Path)
    parser.add_argument("--task", default="hold", help="the task whose best grasps are lifted")
    parser.add_argument("--top", type=int, default=10)
    parser.add_argument("--decomposition", help="the simulator's own pieces, a YAML mapping")
    args = parser.parse_args()
    finer = f" | on the simulator's pieces {args.decomposition}" if args.decomposition else ""
    print(
        "| scenario | floating: grasps, below the table (grasp / way in), through the scan | "
        "on the table: grasps | ruled out: table, approach, lift | below the table (grasp / "
        f"way in) | open hand through the scan | lift held (0.1 kg) | at its own mass{finer} | "
        "Q ≤ 1 on the table |"
    )
    print("|---|---|---|---|---|---|---|---|---|" + ("---|" if finer else ""))
    for scenario in args.scenarios:
        scenario = scenario.resolve()
        table = scenario.with_name(f"{scenario.stem}-table.yaml")
        text = scenario.read_text()
        table.write_text(text.replace("\ntasks:", TABLE + "\ntasks:", 1))
        free, on = scenario.with_name(f"{scenario.stem}-free"), scenario.with_name(table.stem)
        _grasp("plan", str(scenario), "-o", str(free), "-q")
        _grasp("plan", str(table), "-o", str(on), "-q")
        doc = json.loads((on / "plan.json").read_text())
        search, ruled = doc["search"], doc["search"]["rejected_by_scene"]
        height = doc["settings"]["scene"]["table"]["height"]
        tolerance = doc["settings"]["collision_tolerance"]
        seen = outside(on, table, height, tolerance)
        was = outside(free, scenario, height, tolerance)
        held, tried, failed = lift(on, table, args.task, args.top)
        why = ", ".join(f"{n} {k}" for k, n in failed.most_common())
        heavy = table.with_name(f"{scenario.stem}-table-mass.yaml")  # at the object's own mass
        heavy.write_text(table.read_text() + "\nsimulation:\n  lift: {object_mass: null}\n")
        real, _, _ = lift(on, heavy, args.task, args.top)
        own = ""
        if args.decomposition:  # the same plan, the simulator on pieces of its own
            pieces = table.with_name(f"{scenario.stem}-table-pieces.yaml")
            setting = yaml.safe_load(args.decomposition)
            pieces.write_text(table.read_text() + "\nsimulation:\n  decomposition: "
                              + json.dumps(setting) + "\n")  # fmt: skip
            finer_held, finer_tried, _ = lift(on, pieces, args.task, args.top)
            own = f"{finer_held}/{finer_tried} | "
        quality = [g["quality"].get(args.task) for g in doc["grasps"]]
        good = sum(1 for q in quality if q is not None and 0 <= q <= 1)
        print(f"| {scenario.parent.name}/{scenario.name} | {was['grasps']}, "
              f"{was['below at grasp']} / {was['below on the way']}, {was['through the scan']} | "
              f"{search['feasible_grasps']} | "
              f"{ruled['table']}, {ruled['approach']}, {ruled['lift']} | "
              f"{seen['below at grasp']} / {seen['below on the way']} (lowest "
              f"{seen['lowest'] * 1000:+.2f} mm) | {seen['through the scan']} (deepest "
              f"{seen['deepest'] * 1000:.2f} mm) | {held}/{tried}{f' ({why})' if why else ''} | "
              f"{real}/{tried} | {own}{good} |", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
