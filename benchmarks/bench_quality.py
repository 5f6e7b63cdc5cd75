"""Quality: one grasp's LPs with basis reuse against per-sample linprog, many grasps batched,
exact cones."""

from __future__ import annotations

import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import (  # noqa: E402
    BULB,
    _scaled_bulb,
    linprog_sigma,
    median_time,
)


def bench_quality() -> None:
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.quality import SigmaProgram, task_quality
    from grasp_cli.quality.contacts import edge_wrenches

    problem = build_problem(load_scenario(BULB))
    result = plan(problem, workers=1)
    g = result.grasps[result.selections["a"].optimal]
    w = problem.tasks[0].wrenches
    edges = edge_wrenches(g.points, g.normals, g.tangents, problem.friction)

    def baseline() -> np.ndarray:
        return linprog_sigma(g, problem.friction, w)

    def reuse() -> np.ndarray:
        return task_quality(SigmaProgram(edges), w).sigma

    t_base, t_reuse = median_time(baseline, 3), median_time(reuse, 15)
    diff = float(np.max(np.abs(baseline() - reuse())))
    print(
        f"quality, one grasp, {len(w)} samples: per-sample linprog {t_base * 1e3:.1f} ms, "
        f"basis reuse {t_reuse * 1e3:.2f} ms: {t_base / t_reuse:.0f}x faster; "
        f"max |difference| {diff:.1e}"
    )


def bench_batched_quality() -> None:
    """Scoring many grasps: each grasp's LPs pivoted alone (a batch of one, the plain
    baseline) against the grasps of one LP shape pivoted together, one process."""
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import make_programs
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.quality import task_qualities
    from grasp_cli.search.feasible import search

    with tempfile.TemporaryDirectory() as tmp:
        problem = build_problem(load_scenario(_scaled_bulb(Path(tmp), "pi/32", "pi/16")))
    grasps = search(problem.object, problem.hand, problem.families, problem.joint_samples)[0]

    def score(batch: int) -> list[float]:
        programs = make_programs(problem, grasps)
        out = []
        for task in problem.tasks:
            for start in range(0, len(programs), batch):
                found = task_qualities(programs[start : start + batch], task.wrenches)
                out += [q.quality for q in found]
        return out

    t_one, t_batch = median_time(lambda: score(1), 1), median_time(lambda: score(256), 3)
    same = score(1) == score(256)
    print(
        f"quality of {len(grasps)} grasps x 2 tasks x 500 samples: one grasp at a time "
        f"{t_one:.2f} s, 256 at a time {t_batch:.2f} s: {t_one / t_batch:.1f}x faster; "
        f"the same values bit for bit: {same}"
    )


def bench_exact() -> None:
    """A 500-sample exact-cone Q of one grasp (the bulb's optimum for task a) against the LP
    path: the 10-edge pyramid with basis reuse, and the 720-edge pyramid that stood in for the
    cone before; and the cone program rebuilt for every sample (no in-place update)."""
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.quality import SigmaProgram, task_quality
    from grasp_cli.quality.conic import ConicProgram
    from grasp_cli.quality.contacts import edge_wrenches
    from grasp_cli.quality.friction import EXACT, Friction

    problem = build_problem(load_scenario(BULB))
    result = plan(problem, workers=1)
    g = result.grasps[result.selections["a"].optimal]
    w = problem.tasks[0].wrenches
    base = problem.friction.of(g.bodies)
    c = len(base.mu)

    def edged(count: int) -> Friction:
        return Friction(base.mu, base.force_limit, (count,) * c, base.bodies, base.torsions)

    args = (g.points, g.normals, g.tangents)

    def pyramid(count: int) -> Callable[[], float]:
        return lambda: task_quality(SigmaProgram(edge_wrenches(*args, edged(count))), w).quality

    def cone() -> float:
        return task_quality(ConicProgram(*args, edged(EXACT)), w).quality

    def rebuilt() -> float:
        return max(ConicProgram(*args, edged(EXACT)).sigmas(wk[None])[0] for wk in w)

    times = {
        "LP, 10 edges (shipped)": median_time(pyramid(10), 15),
        "LP, 720 edges": median_time(pyramid(720), 3),
        "cone program (edges: exact)": median_time(cone, 5),
        "cone program rebuilt per sample": median_time(rebuilt, 3),
    }
    values = {"10": pyramid(10)(), "720": pyramid(720)(), "exact": cone(), "rebuilt": rebuilt()}
    print(f"exact cones, one grasp, {len(w)} samples (median s, and × the 10-edge LP):")
    for name, t in times.items():
        print(f"  {name:34s} {t:8.4f} s  {t / times['LP, 10 edges (shipped)']:7.1f}×")
    print("  Q: " + ", ".join(f"{k} {v:.6f}" for k, v in values.items()))
