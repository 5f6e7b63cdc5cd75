"""Ranked grasps under a peer's physics test: the share of each object's best grasps that hold
under ``grasp verify --protocol pulls``, ranked by Q and by robust quality.

For every object mesh given: ``grasp init`` writes the scenario for the hand (its URDF
untouched), the placements are set to ``--directions`` directions, ``grasp plan --robust``
plans it (with the scenario's robustness section when ``--robustness`` gives one), and
``grasp verify --protocol pulls --top N`` tests each ranking's N best grasps of the ``hold`` task.

    python docs/pulls_study.py --hand HAND.urdf --objects MESH ... [--directions 100] [--top 10]

Prints one markdown row per object: feasible grasps, how many balance ``hold`` (by Q and
robustly), and for each ranking how many of its best grasps held, with the pulls that let go.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import tempfile
import time
from collections import Counter
from pathlib import Path


def _run(*command: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(command, capture_output=True, text=True)


def _label(mesh: Path) -> str:
    """A mesh's name: its file's, or its folder's for a scan saved as model.obj."""
    return mesh.parent.name if mesh.stem in ("model", "textured_simple_reoriented") else mesh.stem


def study(
    hand: Path, mesh: Path, directions: int, top: int, folder: Path, robustness: str | None
) -> str:
    name = _label(mesh)
    scenario = folder / f"{hand.stem}-{name}.yaml"
    init = _run("grasp", "init", str(scenario), "--hand", str(hand), "--object", str(mesh),
                "--force")  # fmt: skip
    if init.returncode != 0:
        return f"| {name} | init failed: {init.stderr.strip()[:120]} |"
    text = re.sub(r"near_uniform: \{count: \d+\}", f"near_uniform: {{count: {directions}}}",
                  scenario.read_text())  # fmt: skip
    if robustness:
        text += f"\nrobustness: {robustness}\n"
    scenario.write_text(text)
    out = folder / f"out-{name}"
    start = time.perf_counter()
    plan = _run("grasp", "plan", str(scenario), "-o", str(out), "-q", "-y", "--robust")
    wall = time.perf_counter() - start
    if plan.returncode not in (0, 1):
        return f"| {name} | plan failed: {plan.stderr.strip()[:120]} |"
    document = json.loads((out / "plan.json").read_text())
    grasps = document["grasps"]
    balanced = sum(1 for g in grasps if (g["quality"]["hold"] or -1) >= 0)
    robust = sum(1 for g in grasps if (g["robust_quality"]["hold"] or -1) >= 0)
    cells = []
    for rank in ("quality", "robust"):
        folder_v = out / f"pulls-{rank}"
        verify = _run("grasp", "verify", str(out / "plan.json"), "-s", str(scenario), "-q",
                      "--protocol", "pulls", "--top", str(top), "--by", rank, "-t", "hold",
                      "-o", str(folder_v))  # fmt: skip
        if verify.returncode != 0:
            cells.append(f"— ({verify.stderr.strip()[:60]})")
            continue
        results = json.loads((folder_v / "verify.json").read_text())["results"]
        held = sum(1 for r in results if r["held"])
        failed = Counter(r["failed"] for r in results if not r["held"])
        why = ", ".join(f"{d} {n}" for d, n in sorted(failed.items()))
        cells.append(f"{held}/{len(results)}" + (f" (let go: {why})" if why else ""))
    return (
        f"| {name} | {len(grasps)} | {balanced} | {robust} | {cells[0]} | {cells[1]} "
        f"| {wall:.0f} s |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hand", type=Path, required=True)
    parser.add_argument("--objects", type=Path, nargs="+", required=True)
    parser.add_argument("--directions", type=int, default=100)
    parser.add_argument("--top", type=int, default=10)
    parser.add_argument("--robustness", help="the scenario's robustness section, as YAML")
    parser.add_argument("--keep", type=Path, help="keep the scenarios and plans here")
    args = parser.parse_args()
    print("| object | feasible | balance hold | robustly | held, top by Q | held, top by robust "
          "quality | plan |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.keep or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        for mesh in args.objects:
            print(study(args.hand, mesh, args.directions, args.top, folder, args.robustness),
                  flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
