"""Start-up: a command imports what it uses and nothing more. The light bulb (the paper's case:
primitives, ball tips, no robustness, no metrics) plans without scipy, the mesh, patch, robust,
simulation, picture and batch code; ``grasp --help`` without numpy."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parent.parent

#: what the bulb's plan has no use for: a library (any module of it) or one of the package's
NOT_FOR_THE_BULB = (
    "scipy", "mujoco", "shapely", "dask", "distributed", "trimesh", "matplotlib", "clarabel",
    "coacd", "coal", "yourdfpy", "manifold3d", "fast_simplification",
    "grasp_cli.planning.robustness", "grasp_cli.planning.closing", "grasp_cli.quality.metrics",
    "grasp_cli.sim", "grasp_cli.viewer", "grasp_cli.batch", "grasp_cli.picture",
    "grasp_cli.hand.urdf", "grasp_cli.hand.anatomy",
)  # fmt: skip
NOT_FOR_HELP = ("numpy", "yaml", "pydantic", "grasp_cli.model", "grasp_cli.planning")
#: and with -q, nothing to show and one process: no terminal output, no worker pool
NOT_FOR_THE_QUIET_BULB = ("rich", "grasp_cli.terminal", "multiprocessing", "threadpoolctl")


def _after(args: tuple[str, ...], cwd: Path, report: str) -> Any:
    """The value of the expression ``report`` once ``grasp ARGS`` has run to its end in a fresh
    interpreter (``gc``, ``json`` and ``sys`` are imported for it)."""
    code = (
        "import gc, json, sys\n"
        f"sys.argv = ['grasp', *{list(args)!r}]\n"
        "from grasp_cli.cli import main\n"
        "try:\n    main()\nexcept SystemExit:\n    pass\n"
        f"sys.stderr.write('\\nREPORT ' + json.dumps({report}))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=cwd, timeout=300
    )
    assert "REPORT " in done.stderr, done.stderr[-2000:]
    return json.loads(done.stderr.rsplit("REPORT ", 1)[1])


def _imported(*args: str, cwd: Path) -> list[str]:
    """The modules loaded by ``grasp ARGS`` run to its end in a fresh interpreter."""
    return list(_after(args, cwd, "sorted(sys.modules)"))


def _unneeded(modules: list[str], names: tuple[str, ...]) -> list[str]:
    return sorted(m for m in modules if any(m == n or m.startswith(n + ".") for n in names))


@pytest.mark.parametrize("quiet", [(), ("-q",)])
def test_planning_the_bulb_imports_only_what_it_uses(tmp_path: Path, quiet: tuple[str]) -> None:
    modules = _imported("plan", str(ROOT / "scenarios" / "bulb.yaml"), *quiet, "-o",
                        str(tmp_path / "out"), cwd=tmp_path)  # fmt: skip
    assert (tmp_path / "out" / "plan.json").is_file()
    assert "grasp_cli.search.feasible" in modules  # it did plan
    assert _unneeded(modules, NOT_FOR_THE_BULB) == []
    if quiet:
        assert _unneeded(modules, NOT_FOR_THE_QUIET_BULB) == []
    else:
        assert "rich" in modules  # the summary table


def test_help_imports_no_numerical_code(tmp_path: Path) -> None:
    modules = _imported("--help", cwd=tmp_path)
    assert "typer" in modules
    assert _unneeded(modules, NOT_FOR_HELP) == []


@pytest.mark.parametrize("name", ["NOT_FOR_THE_BULB", "NOT_FOR_HELP", "NOT_FOR_THE_QUIET_BULB"])
def test_the_lists_name_real_modules(name: str) -> None:
    """A name that no longer exists would make its check pass for nothing."""
    import importlib.util

    for module in globals()[name]:
        assert importlib.util.find_spec(module) is not None, module


def _collector_after(*args: str, cwd: Path) -> dict[str, int]:
    """The collector's state once ``grasp ARGS`` has run to its end in a fresh interpreter."""
    report = ("{'enabled': gc.isenabled(), 'frozen': gc.get_freeze_count(), "
              "'tracked': len(gc.get_objects())}")  # fmt: skip
    return dict(_after(args, cwd, report))


def test_the_start_up_heap_is_left_out_of_collections(tmp_path: Path) -> None:
    """The plan collects again once its inputs are loaded, and its modules and models (tens of
    thousands of objects) are frozen: neither the work's collections nor the exit's scan them."""
    state = _collector_after("plan", str(ROOT / "scenarios" / "bulb.yaml"), "-q", "-o",
                             str(tmp_path / "out"), cwd=tmp_path)  # fmt: skip
    assert (tmp_path / "out" / "plan.json").is_file()
    assert state["enabled"] == 1
    assert state["frozen"] > 20_000
    assert state["tracked"] == 0  # frozen at the end as well

    help_ = _collector_after("--help", cwd=tmp_path)
    assert help_["frozen"] > 5_000 and help_["tracked"] == 0


def test_a_library_caller_s_collector_is_left_alone() -> None:
    import gc

    from grasp_cli.commands.session import inputs_loaded

    assert gc.isenabled()
    before = gc.get_freeze_count()
    inputs_loaded()
    assert gc.isenabled() and gc.get_freeze_count() == before
