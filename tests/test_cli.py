"""The real command line, driven through typer's runner, on the shipped bulb."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest
from typer.testing import CliRunner

from grasp_cli.cli import app

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"

runner = CliRunner()


@pytest.fixture(scope="module")
def bulb_out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("bulb")
    result = runner.invoke(app, ["plan", str(SCENARIOS / "bulb.yaml"), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "Optimal grasp per task" in result.output
    return out


def _grasp(doc: dict, grasp_id: int) -> dict:
    return next(g for g in doc["grasps"] if g["id"] == grasp_id)


def test_plan_json_has_the_papers_optima(bulb_out: Path) -> None:
    doc = json.loads((bulb_out / "plan.json").read_text())
    assert doc["format"] == "grasp-plan/1"
    assert doc["search"]["placements"] == 320
    assert doc["search"]["feasible_grasps"] == len(doc["grasps"]) == 144
    expected = {"a": (0.0, math.pi, 0.0), "b": (0.0, 0.0, 0.0)}
    for task, (phi, psi, theta) in expected.items():
        entry = doc["tasks"][task]
        g = _grasp(doc, entry["optimal"])
        assert (
            g["placement"]["phi"],
            g["placement"]["psi"],
            g["placement"]["theta"],
        ) == pytest.approx((phi, psi, theta), abs=1e-12)
        assert entry["quality"] == g["quality"][task]
        for beta in g["joints"].values():
            assert abs(beta / math.pi - 0.0724) < 0.0002
        assert [c["body"] for c in g["contacts"]] == ["f1", "f2", "f3", "palm"]
        for c in g["contacts"]:
            assert math.isclose(math.hypot(*c["normal"]), 1.0, abs_tol=1e-9)
    for g in doc["grasps"]:
        assert set(g) == {
            "id",
            "placement",
            "joints",
            "fingers",
            "hand_pose",
            "joint_positions",
            "contacts",
            "quality",
        }
        assert set(g["quality"]) == {"a", "b"}
        assert g["fingers"] == {"f1": "touch", "f2": "touch", "f3": "touch"}


def test_grasps_csv_has_a_row_per_grasp(bulb_out: Path) -> None:
    with (bulb_out / "grasps.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    doc = json.loads((bulb_out / "plan.json").read_text())
    assert len(rows) == len(doc["grasps"])
    assert list(rows[0]) == [
        "id",
        "phi",
        "psi",
        "theta",
        "beta_f1",
        "beta_f2",
        "beta_f3",
        *(f"hand_{c}" for c in ("x", "y", "z", "qw", "qx", "qy", "qz")),
        "joint_f1_hinge",
        "joint_f2_hinge",
        "joint_f3_hinge",
        "quality_a",
        "quality_b",
    ]
    first = doc["grasps"][0]
    assert float(rows[0]["quality_a"]) == first["quality"]["a"]


def test_same_input_same_bytes(bulb_out: Path, tmp_path: Path) -> None:
    result = runner.invoke(app, ["plan", str(SCENARIOS / "bulb.yaml"), "-o", str(tmp_path), "-q"])
    assert result.exit_code == 0
    assert result.output == ""
    for name in ("plan.json", "grasps.csv"):
        assert (tmp_path / name).read_bytes() == (bulb_out / name).read_bytes()


def test_best_only_reports_bounds_and_the_same_optimum(bulb_out: Path, tmp_path: Path) -> None:
    result = runner.invoke(
        app, ["plan", str(SCENARIOS / "bulb.yaml"), "-o", str(tmp_path), "--best-only", "-q"]
    )
    assert result.exit_code == 0
    full = json.loads((bulb_out / "plan.json").read_text())
    best = json.loads((tmp_path / "plan.json").read_text())
    pruned = 0
    for task in ("a", "b"):
        assert best["tasks"][task]["optimal"] == full["tasks"][task]["optimal"]
        assert best["tasks"][task]["quality"] == pytest.approx(
            full["tasks"][task]["quality"], abs=1e-11
        )
        for g_best, g_full in zip(best["grasps"], full["grasps"], strict=True):
            if g_best["quality"][task] is None:
                pruned += 1
                bound = g_best["lower_bound"][task]
                assert full["tasks"][task]["quality"] <= bound <= g_full["quality"][task] + 1e-11
    assert pruned > 0
    assert best["tasks"]["a"]["pruned"] + best["tasks"]["b"]["pruned"] == pruned


def test_coupling_tolerance_override(tmp_path: Path) -> None:
    result = runner.invoke(
        app,
        [
            "plan",
            str(SCENARIOS / "bulb.yaml"),
            "-o",
            str(tmp_path),
            "-q",
            "--coupling-tolerance",
            "1e-9",
            "--best-only",
        ],
    )
    assert result.exit_code == 0
    doc = json.loads((tmp_path / "plan.json").read_text())
    assert doc["settings"]["coupling_tolerance"] == 1e-9
    assert doc["search"]["feasible_grasps"] == 80


def test_bad_scenario_exits_2_without_traceback_or_output(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text((SCENARIOS / "bulb.yaml").read_text().replace("mu: 0.2", "mu: -1"))
    out = tmp_path / "out"
    result = runner.invoke(app, ["plan", str(bad), "-o", str(out)])
    assert result.exit_code == 2
    assert "Traceback" not in result.output
    assert f"{bad}:" in result.output and "friction.default.mu" in result.output
    assert not out.exists()


def test_help_teaches() -> None:
    result = runner.invoke(app, ["plan", "--help"])
    assert result.exit_code == 0
    for option in ("--output", "--best-only", "--coupling-tolerance", "--quiet"):
        assert option in result.output


def test_version_prints_the_version() -> None:
    """`grasp --version`, listed in `grasp --help`, needs no command."""
    from grasp_cli import __version__

    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0, result.output
    assert result.output.strip() == f"grasp {__version__}"


@pytest.mark.slow
def test_quiet_prints_nothing_and_plan_json_keeps_the_warnings(tmp_path: Path) -> None:
    """-q on an open mesh (a ball with a hole): nothing on stderr or stdout, and the warning
    that its triangles do not close a solid in plan.json's ``warnings``; without -q it is
    printed as well."""
    import subprocess
    import sys

    import numpy as np
    import trimesh

    ball = trimesh.creation.icosphere(2, radius=0.03)
    ball.update_faces(ball.face_normals[:, 2] < 0.95)  # a hole at the top
    ball.remove_unreferenced_vertices()
    ball.export(tmp_path / "shell.stl")
    text = (SCENARIOS / "gripper.yaml").read_text()
    start = text.index("    - name: mug")
    end = text.index("\nhand:")
    part = "    - {name: shell, kind: mesh, file: shell.stl, convex: hull}\n"
    (tmp_path / "s.yaml").write_text(text[:start] + part + text[end:])
    (tmp_path / "hands").symlink_to(SCENARIOS / "hands")
    assert np.isfinite(ball.vertices).all()
    for quiet, out in ((True, "q"), (False, "loud")):
        args = [sys.executable, "-m", "grasp_cli", "plan", str(tmp_path / "s.yaml"),
                "-o", str(tmp_path / out)] + (["-q"] if quiet else [])  # fmt: skip
        done = subprocess.run(args, capture_output=True, text=True, timeout=600)
        assert done.returncode in (0, 1), done.stderr
        doc = json.loads((tmp_path / out / "plan.json").read_text())
        assert any("do not close a solid" in w for w in doc["warnings"])
        if quiet:
            assert done.stdout == "" and "do not close" not in done.stderr, done.stderr
        else:
            assert "do not close a solid" in done.stderr + done.stdout


@pytest.mark.parametrize("command", ["plan", "score"])
def test_an_output_folder_that_is_a_file_is_refused_before_the_work(
    command: str, bulb_out: Path, tmp_path: Path
) -> None:
    taken = tmp_path / "notes.txt"
    taken.write_text("kept\n")
    args = {
        "plan": ["plan", str(SCENARIOS / "bulb.yaml"), "-o", str(taken)],
        "score": ["score", str(bulb_out / "plan.json"), "-s", str(SCENARIOS / "bulb.yaml"),
                  "-o", str(taken)],
    }[command]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    assert f"{taken} is a file, not a folder" in result.output
    assert "Traceback" not in result.output and "search" not in result.output
    assert taken.read_text() == "kept\n"
