"""Faults handled without losing anything: solver trouble, degenerate grasps, mixed folders."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from grasp_cli.cli import app
from grasp_cli.errors import ExpressionError, SolverError
from grasp_cli.model import expr
from grasp_cli.quality import SigmaProgram, task_quality
from grasp_cli.quality.contacts import edge_wrenches
from grasp_cli.quality.friction import Friction

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
runner = CliRunner()


def test_solver_failure_marks_the_quality_not_computed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A solver that never ends cleanly (HiGHS failing where the pivots leave every sample to
    it): the grasps are still reported, their quality null with the reason; no NaN reaches the
    file."""
    from grasp_cli.quality import dual_simplex

    def broken(self: SigmaProgram, rhs: np.ndarray) -> float:
        raise SolverError("HiGHS ended with status 'Unknown' (simulated)")

    monkeypatch.setattr(SigmaProgram, "solve", broken)
    monkeypatch.setattr(dual_simplex, "MAX_PIVOTS", 0)
    monkeypatch.setattr(dual_simplex, "MAX_COLD_PIVOTS", 0)
    result = runner.invoke(
        app, ["plan", str(SCENARIOS / "bulb.yaml"), "-o", str(tmp_path), "-q", "--best-only"]
    )
    assert result.exit_code == 1  # planned, but no task could be scored
    text = (tmp_path / "plan.json").read_text()
    assert "NaN" not in text and "Infinity" not in text
    doc = json.loads(text)
    first = doc["grasps"][0]
    assert first["quality"]["a"] is None
    assert "not computed" in first["notes"]["a"] and "simulated" in first["notes"]["a"]
    assert doc["tasks"]["a"]["optimal"] is None


def test_collinear_contacts_give_minus_one_with_a_reason() -> None:
    points = np.array([[0, 0, 0.0], [10, 0, 0], [20, 0, 0]])
    normals = np.array([[0, 0, 1.0], [0, 0, -1.0], [0, 0, 1.0]])
    friction = Friction(np.full(3, 0.3), np.full(3, 10.0), (8, 8, 8))
    program = SigmaProgram(edge_wrenches(points, normals, normals, friction))
    result = task_quality(program, np.array([[0, 0, 0, 1.0, 0, 0]]))  # a moment about the line
    assert result.quality == -1
    assert result.reason is not None and "lie on one line" in result.reason


def test_frictionless_few_contacts_reason() -> None:
    points = np.array([[1, 0, 0.0], [-1, 0, 0], [0, 1, 0]])
    normals = np.array([[-1, 0, 0.0], [1, 0, 0], [0, -1, 0]])
    friction = Friction(np.zeros(3), np.full(3, 10.0), (4, 4, 4))
    program = SigmaProgram(edge_wrenches(points, normals, normals, friction))
    result = task_quality(program, np.array([[0, 0, 1.0, 0, 0, 0]]))
    assert result.quality == -1 and "without friction" in (result.reason or "")


def test_output_folder_is_not_mixed(tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("mine\n")
    (tmp_path / "plan.json").write_text("old\n" * 100000)
    result = runner.invoke(app, ["plan", str(SCENARIOS / "bulb.yaml"), "-o", str(tmp_path), "-q"])
    assert result.exit_code == 0
    assert (tmp_path / "notes.txt").read_text() == "mine\n"
    json.loads((tmp_path / "plan.json").read_text())  # replaced whole
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grasps.csv", "notes.txt", "plan.json"]


def test_injected_code_never_runs(tmp_path: Path) -> None:
    marker = tmp_path / "pwned"
    attempts = [
        f"__import__('os').system('touch {marker}')",
        f"open('{marker}', 'w')",
        f"exec(\"open('{marker}', 'w')\")",
    ]
    for text in attempts:
        with pytest.raises(ExpressionError):
            expr.parse(text, ("t",))
    assert not marker.exists()
