"""Ranked grasps under a peer's physics test: the share of each object's best grasps that hold
under ``grasp verify --protocol pulls``, ranked by Q and by robust quality.

For every object mesh given: ``grasp init`` writes the scenario for the hand (its URDF
untouched), the placements are set to ``--directions`` directions, a task ``pulls`` is added (the
protocol's six pulls, 10 m/s² × 0.1 kg along ±x, ±y, ±z through the centre of mass, which
``grasp init`` reads from the mesh, one a sample), ``grasp plan --robust`` plans it (with
the scenario's robustness section when ``--robustness`` gives one), and ``grasp verify --protocol
pulls --top N -t TASK`` tests each ranking's N best grasps of ``--task`` (``pulls`` by default,
or the ``hold`` task that ``grasp init`` writes).

    python docs/pulls_study.py --hand HAND.urdf --objects MESH ... [--directions 100] [--top 10]

Prints one markdown row per object: feasible grasps, how many balance the task (by Q and
robustly), and for each ranking how many of its best grasps held, with the pulls that let go.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

#: the protocol's pull (N): its 0.1 kg object at 10 m/s²
PULL = 1.0


def pulls_task(mesh: Path) -> str:
    """The task ``pulls``: the protocol's six pulls, one per sample (+x, −x, +y, −y, +z, −z),
    each PULL newtons through the centre of mass c (which ``grasp init`` reads from the mesh),
    as wrenches about O's origin: (f, c × f)."""
    from grasp_cli.commands.init import read_object

    c = [f"{v:.6g}" for v in read_object(mesh).centre]

    def pick(k: int) -> str:  # 1 at sample k, 0 at the others (samples at t = 0, 1, ..., 5)
        return f"max(0, 1 - abs(t - {k}))"

    f = [f"{PULL:g}*({pick(2 * i)} - {pick(2 * i + 1)})" for i in range(3)]
    moment = [
        f"({c[1]})*{f[2]} - ({c[2]})*{f[1]}",
        f"({c[2]})*{f[0]} - ({c[0]})*{f[2]}",
        f"({c[0]})*{f[1]} - ({c[1]})*{f[0]}",
    ]
    lines = "".join(f"      - {e}\n" for e in (*f, *moment))
    return (
        "  - name: pulls\n    kind: trajectory   # the pulls protocol's six pulls, one a sample\n"
        f"    period: 6\n    samples: 6\n    wrench:\n{lines}"
    )


def _run(*command: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(command, capture_output=True, text=True)


def _label(mesh: Path) -> str:
    """A mesh's name: its file's, or its folder's for a scan saved as model.obj."""
    return mesh.parent.name if mesh.stem in ("model", "textured_simple_reoriented") else mesh.stem


def study(
    hand: Path,
    mesh: Path,
    directions: int,
    top: int,
    folder: Path,
    robustness: str | None,
    task: str,
    reuse: bool = False,
) -> str:
    name = _label(mesh)
    scenario = folder / f"{hand.stem}-{name}.yaml"
    out = folder / f"out-{name}"
    if reuse and (out / "plan.json").exists():
        return _verdicts(name, scenario, out, top, task, wall=None)
    init = _run("grasp", "init", str(scenario), "--hand", str(hand), "--object", str(mesh),
                "--force")  # fmt: skip
    if init.returncode != 0:
        return f"| {name} | init failed: {init.stderr.strip()[:120]} |"
    text = re.sub(r"near_uniform: \{count: \d+\}", f"near_uniform: {{count: {directions}}}",
                  scenario.read_text())  # fmt: skip
    text = text.replace("\ntasks:\n", "\ntasks:\n" + pulls_task(mesh), 1)
    if robustness:
        text += f"\nrobustness: {robustness}\n"
    scenario.write_text(text)
    start = time.perf_counter()
    plan = _run("grasp", "plan", str(scenario), "-o", str(out), "-q", "-y", "--robust")
    wall = time.perf_counter() - start
    if plan.returncode not in (0, 1):
        return f"| {name} | plan failed: {plan.stderr.strip()[:120]} |"
    return _verdicts(name, scenario, out, top, task, wall)


def _verdicts(name: str, scenario: Path, out: Path, top: int, task: str, wall: float | None) -> str:
    """The row of one object whose plan is made: each ranking's best grasps under the pulls."""
    document = json.loads((out / "plan.json").read_text())
    grasps = document["grasps"]
    balanced = sum(1 for g in grasps if (g["quality"][task] or -1) >= 0)
    robust = sum(1 for g in grasps if (g["robust_quality"][task] or -1) >= 0)
    cells = []
    for rank in ("quality", "robust"):
        if balanced == 0:
            cells.append("—")
            continue
        folder_v = out / f"pulls-{rank}"
        verify = _run("grasp", "verify", str(out / "plan.json"), "-s", str(scenario), "-q",
                      "--protocol", "pulls", "--top", str(top), "--by", rank, "-t", task,
                      "-o", str(folder_v))  # fmt: skip
        if verify.returncode != 0:
            cells.append(f"— ({verify.stderr.strip()[:60]})")
            continue
        results = json.loads((folder_v / "verify.json").read_text())["results"]
        held = sum(1 for r in results if r["held"])
        failed = Counter(r["failed"] for r in results if not r["held"])
        why = ", ".join(f"{d} {n}" for d, n in sorted(failed.items()))
        cells.append(f"{held}/{len(results)}" + (f" (let go: {why})" if why else ""))
    took = "—" if wall is None else f"{wall:.0f} s"
    return f"| {name} | {len(grasps)} | {balanced} | {robust} | {cells[0]} | {cells[1]} | {took} |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hand", type=Path, required=True)
    parser.add_argument("--objects", type=Path, nargs="+", required=True)
    parser.add_argument("--directions", type=int, default=100)
    parser.add_argument("--top", type=int, default=10)
    parser.add_argument("--robustness", help="the scenario's robustness section, as YAML")
    parser.add_argument("--keep", type=Path, help="keep the scenarios and plans here")
    parser.add_argument("--task", default="pulls", help="the task that ranks the grasps")
    parser.add_argument(
        "--reuse", action="store_true", help="with --keep: test the plans made already again"
    )
    args = parser.parse_args()
    print(f"| object | feasible | balance {args.task} | robustly | held, top by Q | held, top by "
          "robust quality | plan |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.keep or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        for mesh in args.objects:
            row = study(args.hand, mesh, args.directions, args.top, folder, args.robustness,
                        args.task, args.reuse)  # fmt: skip
            print(row, flush=True)


if __name__ == "__main__":
    main()
