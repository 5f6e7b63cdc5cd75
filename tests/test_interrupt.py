"""An interrupted plan leaves the previous report intact and no partial file."""

from __future__ import annotations

import signal
import sys
import time
from pathlib import Path

import pytest
from processes import start

pytestmark = pytest.mark.slow  # signals sent to running plans

ROOT = Path(__file__).resolve().parent.parent


def _slow_scenario(tmp_path: Path) -> Path:
    """The bulb on a grid 99× finer (31,680 placements): several seconds of work."""
    text = (ROOT / "scenarios" / "bulb.yaml").read_text()
    text = text.replace("step: pi/8}", "step: pi/64}").replace(
        "step: pi/4,  endpoint", "step: pi/60,  endpoint"
    )
    path = tmp_path / "slow.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_interrupt_midway_keeps_the_previous_report(tmp_path: Path, sig: signal.Signals) -> None:
    out = tmp_path / "out"
    out.mkdir()
    previous = '{"previous": true}\n'
    (out / "plan.json").write_text(previous)
    process = start("plan", str(_slow_scenario(tmp_path)), "-o", str(out), "-q")
    time.sleep(2.0)
    assert process.poll() is None, "the plan finished before it could be interrupted"
    process.send_signal(sig)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr[-2000:]
    assert "Traceback" not in stderr
    assert "interrupted" in stderr
    assert (out / "plan.json").read_text() == previous
    assert sorted(p.name for p in out.iterdir()) == ["plan.json"]  # no partial or temporary file


def test_an_interrupt_swallowed_by_a_finaliser_is_not_lost(monkeypatch: pytest.MonkeyPatch) -> None:
    """Python prints and drops a KeyboardInterrupt raised while a finaliser runs (the signal
    handler can fire there); the command remembers it, prints nothing, and stops before it
    writes any report."""

    from grasp_cli.commands import session

    monkeypatch.setattr(session, "_interrupted", False)
    monkeypatch.setattr(sys, "unraisablehook", session.unraisable)
    printed: list[str] = []
    monkeypatch.setattr(sys, "__unraisablehook__", lambda info: printed.append(str(info)))

    class Finalised:
        def __del__(self) -> None:
            session.terminate(signal.SIGTERM, None)

    Finalised()  # dropped at once: the interruption happens inside __del__
    assert session._interrupted
    assert printed == []
    with pytest.raises(KeyboardInterrupt):
        session.check_interrupt()
    with pytest.raises(KeyboardInterrupt):
        session.Checked(type("Quiet", (), {"advance": lambda self, n=1: None})()).advance(1)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_long_verify_stops_when_asked(
    bulb_plan_file: Path, tmp_path: Path, sig: signal.Signals
) -> None:
    """Every bulb grasp in MuJoCo (288 trials, over worker processes, about 20 s): the signal
    stops it within a few seconds, exit 130, and no verify.json or partial file is written."""
    out = tmp_path / "out"
    bulb = str(ROOT / "scenarios" / "bulb.yaml")
    process = start("verify", str(bulb_plan_file), "-s", bulb, "-o", str(out), "-q")
    time.sleep(4.0)
    assert process.poll() is None, "the verification finished before it could be interrupted"
    sent = time.monotonic()
    process.send_signal(sig)
    _, stderr = process.communicate(timeout=60)
    assert time.monotonic() - sent < 5.0
    assert process.returncode == 130, stderr[-2000:]
    assert "Traceback" not in stderr
    assert not out.exists()


def test_init_stops_while_it_decomposes_and_writes_nothing(tmp_path: Path) -> None:
    """`grasp init` decomposes the mesh (a minute for the mug, uncached): Ctrl-C stops it, and
    neither the scenario, its draft nor a cache file is left."""
    mesh = tmp_path / "mug.stl"
    mesh.write_bytes((ROOT / "scenarios" / "meshes" / "mug.stl").read_bytes())
    hand = ROOT / "scenarios" / "hands" / "allegro" / "allegro_hand_right.urdf"
    process = start("init", str(tmp_path / "mug.yaml"), "--hand", str(hand), "--object", str(mesh))
    time.sleep(8.0)
    assert process.poll() is None, "init finished before it could be interrupted"
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr[-2000:]
    assert "Traceback" not in stderr and "interrupted" in stderr
    left = sorted(p.name for p in tmp_path.rglob("*") if p.is_file())
    assert left == ["mug.stl"], left


def test_interrupt_while_perturbing_stops_cleanly(tmp_path: Path) -> None:
    """Ctrl-C during the robust qualities (the bulb at 2,000 perturbed poses a grasp: a minute
    of work after a fraction of a second of plan) stops with nothing written."""
    text = (ROOT / "scenarios" / "bulb.yaml").read_text()
    scenario = tmp_path / "robust.yaml"
    scenario.write_text(text + "\nrobustness: {samples: 2000}\n")
    out = tmp_path / "out"
    process = start("plan", str(scenario), "-o", str(out), "-q")
    time.sleep(4.0)
    assert process.poll() is None, "the plan finished before it could be interrupted"
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr[-2000:]
    assert "Traceback" not in stderr and "interrupted" in stderr
    assert not out.exists()


def test_a_long_view_stops_when_asked(bulb_plan_file: Path, tmp_path: Path) -> None:
    """The page of 5,000 grasps (the bulb's again and again: about 10 s of scoring over worker
    processes): Ctrl-C stops it within a few seconds, exit 130, and no page is written."""
    import json

    plan = json.loads(bulb_plan_file.read_text())
    base = plan["grasps"]
    plan["grasps"] = [{**base[k % len(base)], "id": k + 1} for k in range(5_000)]
    big = tmp_path / "plan.json"
    big.write_text(json.dumps(plan))
    page = tmp_path / "view.html"
    bulb = str(ROOT / "scenarios" / "bulb.yaml")
    process = start("view", str(big), "-s", bulb, "-o", str(page), "-q")
    time.sleep(4.0)
    assert process.poll() is None, "the page was written before it could be interrupted"
    sent = time.monotonic()
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert time.monotonic() - sent < 5.0
    assert process.returncode == 130, stderr[-2000:]
    assert "Traceback" not in stderr and "interrupted" in stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]
