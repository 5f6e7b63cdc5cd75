"""Golden results of the shipped scenarios: what is recorded, and how it is compared
(:mod:`grasp_cli.comparison`: borderline placements of either side set aside, everything else to
its stated tolerance).

Regenerate after an intended change (and say why in the commit):

    python tests/golden_results.py
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from grasp_cli.comparison import compare_plans

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = Path(__file__).resolve().parent / "golden"
SCENARIOS = ["bulb", "bottle", "mug", "gripper", "mug_two_link", "allegro_mug", "ability_mug"]

__all__ = ["GOLDEN", "SCENARIOS", "compare", "summarise", "summary_of"]


def summary_of(scenario: Path, name: str) -> dict[str, Any]:
    """The values CI guards for one scenario file."""
    from grasp_cli.comparison import plan_summary
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.report import plan_document

    doc = plan_document(plan(build_problem(load_scenario(scenario))))
    return {"scenario": name} | plan_summary(doc)


def summarise(name: str) -> dict[str, Any]:
    """The values CI guards for one shipped scenario."""
    return summary_of(ROOT / "scenarios" / f"{name}.yaml", name)


def compare(expected: dict[str, Any], actual: dict[str, Any], name: str) -> list[str]:
    """What moved beyond rounding between golden and current results (see grasp_cli.comparison)."""
    return compare_plans(expected, actual, name)


def main() -> None:
    GOLDEN.mkdir(exist_ok=True)
    names = sys.argv[1:] or SCENARIOS
    for name in names:
        path = GOLDEN / f"{name}.json"
        path.write_text(json.dumps(summarise(name), indent=1) + "\n")
        sys.stdout.write(f"wrote {path}\n")


if __name__ == "__main__":
    main()
