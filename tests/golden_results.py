"""Golden results of the shipped scenarios: what is recorded, and how it is compared.

Regenerate after an intended change (and say why in the commit):

    python tests/golden_results.py
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = Path(__file__).resolve().parent / "golden"
SCENARIOS = ["bulb", "bottle", "mug", "gripper", "mug_two_link", "allegro_mug", "ability_mug"]

#: stated tolerances, by the kind of value
TOLERANCE = {"quality": 1e-9, "joint": 1e-10, "length": 1e-9, "count": 0}


def summarise(name: str) -> dict[str, Any]:
    """The values CI guards for one shipped scenario."""
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.report import plan_document

    doc = plan_document(plan(build_problem(load_scenario(ROOT / "scenarios" / f"{name}.yaml"))))
    by_id = {g["id"]: g for g in doc["grasps"]}
    tasks = {}
    for task, entry in doc["tasks"].items():
        g = by_id[entry["optimal"]] if entry["optimal"] is not None else None
        tasks[task] = {
            "optimal": entry["optimal"],
            "quality": entry["quality"],
            "placement": None if g is None else g["placement"],
            "joints": None if g is None else g["joints"],
            "contacts": None
            if g is None
            else [
                {"body": c["body"], "point": c["point"], "normal": c["normal"]}
                for c in g["contacts"]
            ],
            "cross": None if g is None else g["quality"],
        }
    return {
        "scenario": name,
        "counts": doc["search"],
        "tasks": tasks,
        "qualities": {t: [g["quality"][t] for g in doc["grasps"]] for t in doc["tasks"]},
        "ids": [g["id"] for g in doc["grasps"]],
    }


def compare(expected: Any, actual: Any, path: str, kind: str = "") -> list[str]:
    """Every value that moved beyond its tolerance, as 'path: from A to B (by D, tolerance T)'."""
    key = path.rsplit(".", 1)[-1]
    kind = {
        "quality": "quality",
        "cross": "quality",
        "qualities": "quality",
        "joints": "joint",
        "point": "length",
        "normal": "length",
        "placement": "joint",
    }.get(key, kind)
    if isinstance(expected, dict) and isinstance(actual, dict):
        problems = []
        for k in expected.keys() | actual.keys():
            if k not in actual or k not in expected:
                problems.append(f"{path}.{k}: present in only one of golden and current results")
                continue
            problems += compare(expected[k], actual[k], f"{path}.{k}", kind)
        return problems
    if isinstance(expected, list) and isinstance(actual, list):
        if len(expected) != len(actual):
            return [f"{path}: length changed from {len(expected)} to {len(actual)}"]
        out = []
        for i, (e, a) in enumerate(zip(expected, actual, strict=True)):
            out += compare(e, a, f"{path}[{i}]", kind)
        return out
    if isinstance(expected, float) or isinstance(actual, float):
        if expected is None or actual is None:
            return [f"{path}: changed from {expected} to {actual}"]
        tolerance = TOLERANCE.get(kind, 1e-9)
        if abs(expected - actual) > tolerance:
            return [
                f"{path}: moved from {expected!r} to {actual!r} (by {actual - expected:+.3g}, "
                f"tolerance {tolerance:g})"
            ]
        return []
    return [] if expected == actual else [f"{path}: changed from {expected!r} to {actual!r}"]


def main() -> None:
    GOLDEN.mkdir(exist_ok=True)
    for name in SCENARIOS:
        path = GOLDEN / f"{name}.json"
        path.write_text(json.dumps(summarise(name), indent=1) + "\n")
        sys.stdout.write(f"wrote {path}\n")


if __name__ == "__main__":
    main()
