"""Shared fixtures: the shipped bulb scenario, planned once per test session, and its plan.json."""

from __future__ import annotations

from pathlib import Path

import pytest

from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.planner import Plan, plan
from grasp_cli.planning.problem import Problem, build_problem

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"


@pytest.fixture(scope="session")
def bulb_problem() -> Problem:
    return build_problem(load_scenario(SCENARIOS / "bulb.yaml"))


@pytest.fixture(scope="session")
def bulb_plan(bulb_problem: Problem) -> Plan:
    return plan(bulb_problem)


@pytest.fixture(scope="session")
def bulb_plan_file(bulb_plan: Plan, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The bulb's plan.json, as `grasp plan scenarios/bulb.yaml` writes it (read only)."""
    from grasp_cli.report import write_plan

    return write_plan(bulb_plan, tmp_path_factory.mktemp("bulb-plan"))["plan"]
