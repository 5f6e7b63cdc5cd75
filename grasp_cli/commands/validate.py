"""``grasp validate``: a scenario checked and described, without planning."""

from __future__ import annotations

from pathlib import Path

from rich.console import Console

from grasp_cli.commands.session import guard, inputs_loaded


def run(scenario: Path, debug: bool = False) -> None:
    """The whole of ``grasp validate``."""
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.terminal import describe

    with guard(debug):
        scn = load_scenario(scenario)
        inputs_loaded()
        problem = build_problem(scn)
    for item in describe(scn, problem):
        Console().print(item)
