"""Pads that give on scanned boxes: the rows of docs/method.md's table ("Pads that give").

Plans each scenario (docs/box_scenarios.py writes them, with and without ``--compliance``),
verifies every ``lift`` grasp with Q < 1 under the tasks protocol and the ten best under the
pulls protocol, and prints one markdown row per scenario.

    python docs/compliance_study.py SCENARIO ... [-o OUT]
"""

from __future__ import annotations

import argparse
import json
import subprocess
from pathlib import Path
from typing import Any


def _verify(plan: Path, scenario: Path, out: Path, *extra: str) -> list[dict[str, Any]]:
    args = ["grasp", "verify", str(plan), "-s", str(scenario), "-t", "lift", "-q", "-o", str(out)]
    subprocess.run([*args, *extra], check=True)
    results: list[dict[str, Any]] = json.loads((out / "verify.json").read_text())["results"]
    return results


def row(scenario: Path, out: Path) -> str:
    """Plan and verify one scenario; its table row."""
    folder = out / scenario.stem
    subprocess.run(["grasp", "plan", str(scenario), "-q", "-o", str(folder)], check=True)
    plan = folder / "plan.json"
    grasps = json.loads(plan.read_text())["grasps"]
    lift = {g["id"]: g["quality"]["lift"] for g in grasps}
    patches = sum(1 for g in grasps for c in g["contacts"] if "patch" in c)
    under = [k for k, q in lift.items() if 0 <= q < 1]
    tasks = {}
    if under:
        ids = [arg for k in under for arg in ("-g", str(k))]
        found = _verify(plan, scenario, folder / "tasks", *ids)
        tasks = {int(r["grasp"]): bool(r["held"]) for r in found}
    pulls = _verify(plan, scenario, folder / "pulls", "--protocol", "pulls", "--top", "10")
    pulled = [bool(r["held"]) for r in pulls if 0 <= lift[int(r["grasp"])] < 1]
    held = [tasks[k] for k in under]
    half = [tasks[k] for k in under if lift[k] < 0.5]
    best = min((q for q in lift.values() if q >= 0), default=float("nan"))
    counts = [f"{sum(held)} / {len(held)}", f"{sum(half)} / {len(half)}"]
    counts.append(f"{sum(pulled)} / {len(pulled)}")
    cells = [scenario.stem, str(len(grasps)), f"{patches} / {2 * len(grasps)}", f"{best:.3g}"]
    cells += counts
    return "| " + " | ".join(cells) + " |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="+", type=Path)
    parser.add_argument("-o", "--output", type=Path, default=Path("grasp-out/compliance"))
    args = parser.parse_args()
    print("| scenario | grasps | patches / contacts | `lift` optimum | tasks, Q < 1: held "
          "| tasks, Q < 0.5: held | pulls, ten best with Q < 1: held |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for scenario in args.scenarios:
        print(row(scenario, args.output), flush=True)


if __name__ == "__main__":
    main()
