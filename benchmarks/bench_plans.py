"""Whole plans: the shipped scenarios, meshes, how the cost grows, robust quality."""

from __future__ import annotations

import itertools
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import (  # noqa: E402
    BULB,
    ROOT,
    _scaled_bulb,
    linprog_sigma,
    median_time,
    run_plan,
)


def bench_plans() -> None:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], check=True)
    baseline = time.perf_counter() - t0
    for name in ("bulb", "bottle"):
        walls = [run_plan(ROOT / "scenarios" / f"{name}.yaml")[0] for _ in range(5)]
        print(
            f"grasp plan scenarios/{name}.yaml: median {statistics.median(walls):.2f} s wall "
            f"(bare Python start-up {baseline:.2f} s)"
        )


def bench_startup(quick: bool = False) -> None:
    """What a command costs before it works: `grasp --help` and the bulb's whole `grasp plan`
    against a bare `import numpy, yaml` in a fresh interpreter (medians of 7, interleaved); and
    the whole plan against scoring its grasps by per-sample linprog."""
    stride = 36 if quick else 6

    def wall(*command: str) -> float:
        t0 = time.perf_counter()
        subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return time.perf_counter() - t0

    grasp = [sys.executable, "-m", "grasp_cli"]
    with tempfile.TemporaryDirectory() as tmp:
        runs: dict[str, list[float]] = {"bare": [], "help": [], "bulb": []}
        for _ in range(7):
            runs["bare"].append(wall(sys.executable, "-c", "import numpy, yaml"))
            runs["help"].append(wall(*grasp, "--help"))
            runs["bulb"].append(wall(*grasp, "plan", str(BULB), "-q", "-o", tmp))
    bare, help_, bulb = (statistics.median(runs[k]) for k in ("bare", "help", "bulb"))
    print(
        f"start-up: bare `import numpy, yaml` {bare:.3f} s; `grasp --help` {help_:.3f} s "
        f"({help_ / bare:.2f}x the bare import); `grasp plan scenarios/bulb.yaml -q` {bulb:.2f} s"
    )
    scoring = _linprog_scoring(stride)
    print(
        f"  the bulb's plan scored by per-sample linprog (every grasp, both tasks, "
        f"{scoring[1]:,} LPs; timed on every {stride}th grasp): {scoring[0]:.0f} s, "
        f"{scoring[0] / bulb:.0f}x the whole `grasp plan`"
    )


def _linprog_scoring(stride: int) -> tuple[float, int]:
    """Seconds the bulb's plan would take to score by one fresh linprog per grasp, task and
    sample (:func:`common.linprog_sigma`), timed on every ``stride``-th grasp and scaled to all;
    and how many LPs that is."""
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem

    problem = build_problem(load_scenario(BULB))
    grasps = plan(problem, workers=1).grasps
    timed = grasps[::stride]
    t0 = time.perf_counter()
    for g in timed:
        for task in problem.tasks:
            linprog_sigma(g, problem.friction, task.wrenches)
    seconds = (time.perf_counter() - t0) * len(grasps) / len(timed)
    return seconds, len(grasps) * sum(len(t.wrenches) for t in problem.tasks)


def bench_mesh_plans() -> None:
    """The mesh scenarios' whole `grasp plan` (decomposition cached), against a bare Python
    start-up; then CoACD's own cost on the mug at its settings and at coarser ones, with how far
    the mesh's vertices lie outside the pieces (the accuracy that time buys)."""
    import trimesh

    from grasp_cli.geometry.mesh import _run_coacd, load_vertices_faces
    from grasp_cli.geometry.parts import Polytope

    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], check=True)
    bare = time.perf_counter() - t0
    for name in ("mug", "mug_two_link", "gripper"):
        runs = [run_plan(ROOT / "scenarios" / f"{name}.yaml") for _ in range(3)]
        wall = statistics.median(r[0] for r in runs)
        peak = statistics.median(r[1] for r in runs)
        print(f"grasp plan scenarios/{name}.yaml: median {wall:.2f} s wall, {peak:.0f} MiB "
              f"(bare Python start-up {bare:.2f} s)")  # fmt: skip
    vertices, faces = load_vertices_faces(ROOT / "scenarios" / "meshes" / "mug.stl", 0.6)
    mesh = trimesh.Trimesh(vertices, faces)
    base = {"threshold": 0.08, "max_hulls": 16, "resolution": 50, "max_vertices": 32,
            "iterations": 60, "seed": 0}  # fmt: skip
    print(f"CoACD on the mug ({len(faces):,} faces, {mesh.extents.max():.0f} mm across):")
    print("| settings | time (s) | pieces | farthest mesh vertex outside the pieces (mm) |")
    print("|---|---|---|---|")
    changes: list[dict[str, float]] = [
        {},
        {"threshold": 0.15},
        {"threshold": 0.3},
        {"resolution": 30},
        {"iterations": 20},
        {"threshold": 0.15, "resolution": 30, "iterations": 20},
    ]
    for change in changes:
        settings = base | change
        started = time.perf_counter()
        pieces = _run_coacd(vertices, faces, settings)
        seconds = time.perf_counter() - started
        parts = [Polytope(vertices=v) for v in pieces]
        sd = np.min([q.signed_distance(vertices)[0] for q in parts], axis=0)
        label = ", ".join(f"{k} {v}" for k, v in change.items()) or "the mug's own (threshold 0.08)"
        print(f"| {label} | {seconds:.2f} | {len(pieces)} | {max(float(sd.max()), 0.0):.2f} |")


def bench_scaling(quick: bool) -> None:
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        grids = [("pi/8", "pi/4"), ("pi/16", "pi/8"), ("pi/32", "pi/16")]
        if not quick:
            grids.append(("pi/64", "pi/60"))
        for lat, lon in grids:
            path = _scaled_bulb(folder, lat, lon)
            n = sum(len(f) for f in build_problem(load_scenario(path)).families)
            rows.append(("placements", n, *run_plan(path)))
        for k in (500, 2000) + (() if quick else (10_000,)):
            rows.append(("samples K", k, *run_plan(_scaled_bulb(folder, "pi/8", "pi/4", k))))
        for m in (2, 3, 4, 5):
            rows.append(("fingers", m, *run_plan(_scaled_bulb(folder, "pi/8", "pi/4", 500, m))))
    print("scaling (bulb; whole `grasp plan`, both tasks):")
    print("| varied | value | wall (s) | peak memory (MiB) |")
    print("|---|---|---|---|")
    for what, value, wall, peak in rows:
        print(f"| {what} | {value:,} | {wall:.2f} | {peak:.0f} |")


def bench_robust() -> None:
    """The bulb planned with robust qualities (24 perturbed poses a grasp, the plan's own
    defaults) against the plan without them, in full and with --best-only, on one process and
    on the cores; and where a robust plan's time goes (closing the fingers again, the LPs)."""
    from grasp_cli.hand.collision import CollisionCounts
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.planning.robustness import reclose, robust_qualities

    scn = load_scenario(BULB)
    plain, robust = build_problem(scn), build_problem(scn, robust=True)
    assert robust.robustness is not None
    for best_only, workers in itertools.product((False, True), (1, None)):

        def planned(problem: object, b: bool = best_only, w: int | None = workers) -> object:
            return plan(problem, best_only=b, workers=w)  # type: ignore[arg-type]

        t_plain = median_time(lambda: planned(plain), 3)
        t_robust = median_time(lambda: planned(robust), 3)
        mode = "--best-only" if best_only else "every grasp"
        cores = "1 process" if workers == 1 else f"{os.cpu_count()} cores"
        print(
            f"robust plan, bulb, {mode}, {cores}: plan {t_plain:.2f} s, with robust qualities "
            f"{t_robust:.2f} s: {t_robust / t_plain:.1f}x"
        )
    grasps = plan(plain, workers=1).grasps
    shift, turn = robust.robustness.draws()
    t_close = median_time(lambda: reclose(robust, grasps, shift, turn, CollisionCounts()), 3)
    t_all = median_time(lambda: robust_qualities(robust, grasps, robust.robustness), 3)
    print(
        f"robust qualities of the bulb's {len(grasps)} grasps at {len(shift) - 1} perturbations: "
        f"{t_all:.2f} s, of which closing the fingers again {t_close:.2f} s and the LPs "
        f"{t_all - t_close:.2f} s ({len(grasps) * len(shift)} grasps × 1,000 samples)"
    )
