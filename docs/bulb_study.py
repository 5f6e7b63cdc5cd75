"""Prints the tables of docs/method.md for the bulb: counts against the coupling tolerance, and the
optima's qualities beside the paper's with the exact-cone bounds.

    python docs/bulb_study.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from grasp_cli.geometry.transforms import tangent_frames
from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.planner import plan
from grasp_cli.planning.problem import build_problem
from grasp_cli.quality import SigmaProgram, task_quality
from grasp_cli.quality.contacts import edge_wrenches
from grasp_cli.quality.friction import Friction
from grasp_cli.search.feasible import Grasp, search

BULB = Path(__file__).resolve().parent.parent / "scenarios" / "bulb.yaml"
PAPER = {("a", "a"): 0.8322, ("b", "b"): 0.8321, ("a", "b"): 1.1020, ("b", "a"): 1.1022}


def quality(g: Grasp, wrenches: np.ndarray, mu: float, edges: int, turn: float = 0.0) -> float:
    c = len(g.points)
    o, t = tangent_frames(g.normals, g.tangents)
    hints = np.cos(turn) * o + np.sin(turn) * t
    friction = Friction(np.full(c, mu), np.full(c, 10.0), (edges,) * c)
    return task_quality(
        SigmaProgram(edge_wrenches(g.points, g.normals, hints, friction)), wrenches
    ).quality


def main() -> None:
    problem = build_problem(load_scenario(BULB))
    _, stats = search(problem.object, problem.hand, problem.families, problem.joint_samples)
    spreads = np.sort(stats.spreads)
    print("coupling tolerance (rad) | feasible grasps")
    for tol in (1e-9, 1e-3, 2e-3, 5e-3, 1e-2, 1.5e-2, 2e-2, 5e-2, 0.1, 0.2, 0.5):
        print(f"{tol:g} | {int(np.sum(spreads <= tol))}")
    below, above = spreads[spreads < 0.016], spreads[spreads >= 0.016]
    print(
        f"the count jumps from {len(below)} to {len(below) + int(np.sum(above - above[0] < 1e-9))} "
        f"at {above[0]:.5f} rad: 176 is not reachable"
    )

    result = plan(problem)
    grasps = {t: result.grasps[result.selections[t].optimal] for t in ("a", "b")}
    wrenches = {t.name: t.wrenches for t in problem.tasks}
    mu, edges, big = 0.2, 10, 720
    print("grasp, task | paper | tool (l=10) | exact cone | l=10 range over edge turns | K=5000")
    for g_name, g in grasps.items():
        for t_name, w in wrenches.items():
            tool = result.selections[t_name].qualities[result.selections[g_name].optimal].quality
            exact = quality(g, w, mu, big)
            upper = quality(g, w, mu * np.cos(np.pi / edges), big)
            times = np.linspace(0, 5, 5000, endpoint=False)
            fine = _resample(problem, t_name, times)
            print(
                f"G_{g_name}, w_{t_name} | {PAPER[(g_name, t_name)]:.4f} | {tool:.4f} | "
                f"{exact:.4f} | [{exact:.4f}, {upper:.4f}] | {quality(g, fine, mu, edges):.4f}"
            )


def _resample(problem, task: str, times: np.ndarray) -> np.ndarray:
    from grasp_cli.model import expr

    scn = load_scenario(BULB)
    spec = next(t for t in scn.tasks if t.name == task)
    cols = [
        np.broadcast_to(expr.parse(e, ("t",), scn.constants).evaluate({"t": times}), times.shape)
        for e in spec.wrench
    ]
    return np.stack(cols, axis=1)


if __name__ == "__main__":
    main()
