"""Planned quality against what the simulator holds, over every grasp of the shipped scenarios.

Plans each scenario, runs ``grasp verify`` on every grasp under every task, and prints the table
of docs/method.md: the fraction of trials held per bin of planned Q (−1: cannot balance the task;
above 1: some contact would need more than its limit).

    python docs/verify_study.py [SCENARIO ...] [-o OUT]

A SCENARIO is a shipped scenario's name or a scenario file's path (docs/box_scenarios.py writes
the gripper on public box meshes).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = ["bulb", "bulb_urdf", "bottle", "mug", "mug_two_link", "gripper"]
BINS = [("−1", None, None), ("0–0.5", 0.0, 0.5), ("0.5–0.8", 0.5, 0.8), ("0.8–1", 0.8, 1.0)]
BINS.append(("> 1", 1.0, float("inf")))


def _bin(q: float) -> str:
    if q < 0:
        return "−1"
    for name, lo, hi in BINS[1:]:
        assert lo is not None and hi is not None
        if lo <= q <= hi if name == "0.8–1" else lo <= q < hi:
            return name
    return "> 1"


def run(name: str, out: Path) -> list[dict[str, object]]:
    """Plan and verify one scenario (a shipped one's name, or a path); returns verify.json's
    results."""
    scenario = Path(name) if name.endswith(".yaml") else ROOT / "scenarios" / f"{name}.yaml"
    folder = out / scenario.stem
    grasp = [sys.executable, "-m", "grasp_cli"]
    subprocess.run([*grasp, "plan", str(scenario), "-o", str(folder), "-q"], check=False)
    plan = folder / "plan.json"
    subprocess.run(
        [*grasp, "verify", str(plan), "-s", str(scenario), "-o", str(folder), "-q"], check=True
    )
    results: list[dict[str, object]] = json.loads((folder / "verify.json").read_text())["results"]
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", default=SHIPPED)
    parser.add_argument("-o", "--output", type=Path, default=Path("grasp-out/verify-study"))
    args = parser.parse_args()
    names = [b for b, _, _ in BINS]
    print("| scenario | " + " | ".join(f"Q {b}" for b in names) + " |")
    print("|---|" + "---|" * len(names))
    for name in args.scenarios:
        counts = {b: [0, 0] for b in names}
        for r in run(name, args.output):
            cell = counts[_bin(float(r["quality"]))]  # type: ignore[arg-type]
            cell[0] += bool(r["held"])
            cell[1] += 1
        cells = [f"{h}/{n}" if n else "—" for h, n in counts.values()]
        print(f"| {Path(name).stem} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
