"""`grasp init` on public hands and objects, each plan checked from the outside.

For every URDF hand and object mesh given: ``grasp init`` writes the scenario (the hand's URDF
untouched), the placements are set to ``--directions`` directions (the scenario's comment says
where), ``grasp plan`` plans it, and every grasp's contacts are checked against MuJoCo's own
import of the URDF, posed by plan.json's ``hand_pose`` and ``joint_positions`` (nothing of the
planner's but plan.json): the largest distance of a contact from the geometry of the link it
names (its finger's tip link where it names none).

    python docs/hand_study.py --hands HAND.urdf ... --objects MESH ... [--directions 60]

Prints one row per hand and object: fingers, the thumb, the palm normal in the root link,
feasible grasps, how many balance the hold task and the best Q, the search time and the largest
contact distance from the fingertips.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))


def study(hand: Path, mesh: Path, directions: int, folder: Path) -> str:
    from outside_fk import OutsideHand, pose_from_plan

    from grasp_cli.hand.anatomy import analyse

    scenario = folder / f"{hand.stem}-{mesh.stem}.yaml"
    init = subprocess.run(
        ["grasp", "init", str(scenario), "--hand", str(hand), "--object", str(mesh), "--force"],
        capture_output=True, text=True,
    )  # fmt: skip
    if init.returncode != 0:
        return f"| {hand.stem} | {mesh.stem} | init failed: {init.stderr.strip()[:120]} |"
    text = re.sub(r"near_uniform: \{count: \d+\}", f"near_uniform: {{count: {directions}}}",
                  scenario.read_text())  # fmt: skip
    scenario.write_text(text)
    out = folder / f"out-{hand.stem}-{mesh.stem}"
    start = time.perf_counter()
    plan = subprocess.run(
        ["grasp", "plan", str(scenario), "-o", str(out), "-q", "-y"], capture_output=True, text=True
    )
    wall = time.perf_counter() - start
    if plan.returncode not in (0, 1):
        return f"| {hand.stem} | {mesh.stem} | plan failed: {plan.stderr.strip()[:120]} |"
    document = json.loads((out / "plan.json").read_text())
    data = yaml.safe_load(text)
    tips = {f["name"]: f["tip_link"] for f in data["hand"]["fingers"]}
    anatomy = analyse(hand)
    outside = OutsideHand(hand)
    gap = 0.0
    try:
        for g in document["grasps"]:
            outside.set_joints(g["joint_positions"])
            pose = pose_from_plan(g)
            for c in g["contacts"]:
                link = c.get("link") or tips[c["body"]]  # links that touch name their link
                geoms = outside.geometry_in_object(link, data["hand"]["urdf"]["root"], pose)
                point = np.array([c["point"]])
                gap = max(gap, min(abs(float(x.distance(point)[0])) for x in geoms))
    finally:
        outside.close()
    qualities = [g["quality"]["hold"] for g in document["grasps"]]
    balanced = [q for q in qualities if q is not None and q >= 0]
    thumb = next((f.name for f in anatomy.fingers if f.opposes), "—")
    n = ", ".join(f"{v:.2f}" for v in anatomy.normal)
    return (
        f"| {hand.stem} | {mesh.stem} | {len(anatomy.fingers)} | {thumb} | ({n}) | "
        f"{document['search']['feasible_grasps']} of {document['search']['placements']} | "
        f"{len(balanced)} | {min(balanced):.3g} | {wall:.0f} s | {gap:.1e} m |"
        if balanced
        else f"| {hand.stem} | {mesh.stem} | {len(anatomy.fingers)} | {thumb} | ({n}) | "
        f"{document['search']['feasible_grasps']} of {document['search']['placements']} | 0 | — | "
        f"{wall:.0f} s | {gap:.1e} m |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--hands", nargs="+", type=Path, required=True)
    parser.add_argument("--objects", nargs="+", type=Path, required=True)
    parser.add_argument("--directions", type=int, default=60)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    folder = args.out or Path(tempfile.mkdtemp(prefix="grasp-hand-study-"))
    folder.mkdir(parents=True, exist_ok=True)
    print("| hand | object | fingers | thumb | palm normal | feasible | balance hold | best Q | "
          "plan | contact off its tip |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|")
    for hand in args.hands:
        for mesh in args.objects:
            print(study(hand.resolve(), mesh.resolve(), args.directions, folder), flush=True)


if __name__ == "__main__":
    main()
