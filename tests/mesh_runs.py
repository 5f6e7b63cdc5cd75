"""Helpers shared by the large-mesh tests and benchmarks: a scenario around a mesh file, and a
whole ``grasp plan`` in a child process with its own peak memory."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent

#: runs ``grasp plan`` and prints the process's own peak resident memory (VmHWM, KiB) as it ends:
#: a child's ru_maxrss would count the parent's pages it was forked with
_PEAK = (
    "import runpy, sys\n"
    "sys.argv = ['grasp', 'plan', sys.argv[1], '-o', sys.argv[2], '-q']\n"
    "try:\n"
    "    runpy.run_module('grasp_cli', run_name='__main__')\n"
    "finally:\n"
    "    peak = [l for l in open('/proc/self/status') if l.startswith('VmHWM')]\n"
    "    print('PEAK', peak[0].split()[1], file=sys.stderr)\n"
)


def mesh_scenario(mesh: Path, part: str, name: str) -> Path:
    """The three-finger hand of tests/bad_inputs/mesh_nan_vertex.yaml around ``mesh`` (in the
    same folder); ``part`` is the rest of the mesh part's fields, e.g. ``convex: hull``."""
    text = (HERE / "bad_inputs" / "mesh_nan_vertex.yaml").read_text()
    text = text.replace("file: meshes/nan_vertex.obj}", f"file: {mesh.name}, {part}}}")
    text = text.replace("tolerance: 0.01", "tolerance: 0.2")  # a faceted ball breaks symmetry
    path = mesh.with_name(f"{name}.yaml")
    path.write_text(text)
    return path


def plan_with_peak(scenario: Path, out: Path, timeout: float = 600) -> tuple[str, float, float]:
    """A whole ``grasp plan``: its stderr, wall seconds and peak memory (MiB)."""
    started = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-c", _PEAK, str(scenario), str(out)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    wall = time.perf_counter() - started
    return done.stderr, wall, int(done.stderr.split("PEAK")[-1].split()[0]) / 1024
