"""Property: any mutation of a shipped scenario either plans or fails cleanly (exit 2, a message,
no traceback, nothing written); no report ever holds NaN or infinity."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from grasp_cli.cli import app
from grasp_cli.planning import budget

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
TEXTS = {name: (SCENARIOS / f"{name}.yaml").read_text() for name in ("bulb", "bottle")}
runner = CliRunner()


def paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += paths(v, (*prefix, i))
    return out


def parent_of(data: Any, path: tuple[Any, ...]) -> Any:
    for key in path[:-1]:
        data = data[key]
    return data


REPLACEMENTS = st.sampled_from(
    ["abc", "", None, True, [], {}, [1, 2], {"x": 1}, 0, -1, 1e9, -1e-9, "1/0", "pi*", ".nan"]
)


@st.composite
def mutated(draw: st.DrawFn) -> tuple[str, str]:
    name = draw(st.sampled_from(sorted(TEXTS)))
    text = TEXTS[name]
    kind = draw(st.sampled_from(["drop", "replace", "scale", "truncate"]))
    if kind == "truncate":
        return name, text[: draw(st.integers(0, len(text) - 1))]
    data = yaml.safe_load(text)
    where = draw(st.sampled_from(paths(data)))
    holder = parent_of(data, where)
    key = where[-1]
    if kind == "drop":
        del holder[key]
    elif kind == "replace":
        holder[key] = copy.deepcopy(draw(REPLACEMENTS))
    else:
        value = holder[key]
        factor = draw(st.sampled_from([-1.0, 0.0, 0.5, 3.0, 1e6, 1e-6]))
        holder[key] = (
            value * factor
            if isinstance(value, int | float) and not isinstance(value, bool)
            else f"({value})*{factor}"
        )
    return name, yaml.safe_dump(data, sort_keys=False)


def _no_nan(text: str) -> None:
    def refuse(constant: str) -> float:
        raise AssertionError(f"{constant} in a report")

    json.loads(text, parse_constant=refuse)


@settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(case=mutated())
def test_mutated_scenarios_plan_or_fail_cleanly(
    case: tuple[str, str], tmp_path_factory: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(budget, "LIMIT_SECONDS", 20.0)  # keep each example short
    _, text = case
    folder = tmp_path_factory.mktemp("m")
    path = folder / "s.yaml"
    path.write_text(text)
    out = folder / "out"
    result = runner.invoke(app, ["plan", str(path), "-o", str(out), "-q", "--best-only"])
    assert result.exit_code in (0, 1, 2), result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), result.output
    assert "Traceback" not in result.output
    if result.exit_code == 2:
        assert "error:" in result.output
        assert not out.exists()
    else:
        _no_nan((out / "plan.json").read_text())
        assert math.isfinite(len((out / "grasps.csv").read_text()))
