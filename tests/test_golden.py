"""CI regression: every shipped scenario's results against the golden files."""

from __future__ import annotations

import json

import pytest
from golden_results import GOLDEN, SCENARIOS, compare, summarise

#: the dexterous hands' scenarios plan for half a minute each: the full suite only
SLOW = ("allegro_mug", "ability_mug")


@pytest.mark.parametrize(
    "name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW else n for n in SCENARIOS]
)
def test_shipped_scenario_matches_its_golden_results(name: str) -> None:
    expected = json.loads((GOLDEN / f"{name}.json").read_text())
    problems = compare(expected, summarise(name), name)
    assert not problems, (
        "results moved (regenerate with `python tests/golden_results.py` if intended):\n"
        + "\n".join(problems[:40])
    )


def test_compare_names_what_moved() -> None:
    from grasp_cli.comparison import compare_values

    old = {"tasks": {"a": {"quality": 0.5, "optimal": 3}}}
    new = {"tasks": {"a": {"quality": 0.5000001, "optimal": 4}}}
    problems = compare_values(old, new, "bulb")
    assert (
        "bulb.tasks.a.quality: moved from 0.5 to 0.5000001 (by +1e-07, tolerance 1e-09)" in problems
    )
    assert "bulb.tasks.a.optimal: changed from 3 to 4" in problems
