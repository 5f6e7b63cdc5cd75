"""The whole plan: feasible grasps, their quality for every task, and each task's optimum."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Protocol

from grasp_cli.contact import edge_wrenches
from grasp_cli.feasible import Grasp, SearchStats, search
from grasp_cli.optimal import Selection, evaluate_all, select_pruned
from grasp_cli.problem import Problem
from grasp_cli.quality import SigmaProgram

log = logging.getLogger(__name__)


class Progress(Protocol):
    """What the planner reports while it works (the terminal shows it as progress bars)."""

    def start(self, phase: str, total: int) -> None: ...

    def advance(self, amount: int = 1) -> None: ...


class _Silent:
    def start(self, phase: str, total: int) -> None:
        pass

    def advance(self, amount: int = 1) -> None:
        pass


@dataclass
class Plan:
    """The result of planning one scenario."""

    problem: Problem
    grasps: list[Grasp]
    stats: SearchStats
    selections: dict[str, Selection]
    best_only: bool
    timings: dict[str, float] = field(default_factory=dict)
    lp_solves: int = 0
    basis_checks: int = 0


def make_programs(problem: Problem, grasps: list[Grasp]) -> list[SigmaProgram]:
    """One σ_min program per grasp (shared by all tasks, so their bases are shared too)."""
    return [
        SigmaProgram(edge_wrenches(g.points, g.normals, g.tangent_hints, problem.friction))
        for g in grasps
    ]


def plan(problem: Problem, best_only: bool = False, progress: Progress | None = None) -> Plan:
    """Search, score and select. ``best_only`` prunes grasps that cannot be optimal."""
    progress = progress or _Silent()
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    progress.start("search", sum(len(f) for f in problem.families))
    grasps, stats = search(
        problem.object, problem.hand, problem.families, problem.joint_samples, progress.advance
    )
    timings["search"] = time.perf_counter() - t0
    log.info("%d feasible grasps from %d placements", len(grasps), stats.placements)

    t1 = time.perf_counter()
    programs = make_programs(problem, grasps)
    progress.start("quality", len(grasps) * len(problem.tasks))
    select = select_pruned if best_only else evaluate_all
    selections = {
        task.name: select(programs, task.wrenches, progress.advance) for task in problem.tasks
    }
    timings["quality"] = time.perf_counter() - t1
    return Plan(
        problem=problem,
        grasps=grasps,
        stats=stats,
        selections=selections,
        best_only=best_only,
        timings=timings,
        lp_solves=sum(p.lp_solves for p in programs),
        basis_checks=sum(p.basis_checks for p in programs),
    )
