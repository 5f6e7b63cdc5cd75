"""The whole plan: feasible grasps, their quality for every task, and each task's optimum."""

from __future__ import annotations

import logging
import time
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Protocol

import numpy as np

from grasp_cli import sizes
from grasp_cli.parallel import available_cores, ordered_map, spans
from grasp_cli.planning import budget
from grasp_cli.planning.postures import Postures, postures
from grasp_cli.planning.problem import Problem
from grasp_cli.quality.optimal import Selection, select_pruned
from grasp_cli.quality.programs import Program, SolverCounts, programs_for
from grasp_cli.quality.task import TaskQuality, task_qualities
from grasp_cli.search.feasible import Grasp, SearchStats, search

if TYPE_CHECKING:  # robustness and re-centring are imported only where a plan asks for them
    from grasp_cli.planning.robustness import RobustSelection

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
    counts: SolverCounts = field(default_factory=SolverCounts)
    metrics: list[dict[str, float]] = field(default_factory=list)  # per grasp, when asked for
    torque_length: float | None = None  # the metrics' torque scale
    #: per task, robust qualities and the robust optimum (when the problem asks for them)
    robust: dict[str, RobustSelection] | None = None
    #: per grasp, the pre-grasp, squeeze and lift postures (in a scene; planning/postures.py)
    postures: list[Postures] = field(default_factory=list)
    #: what the planner warned of while planning (the command collects them), for plan.json
    warnings: list[str] = field(default_factory=list)

    @property
    def has_optimum(self) -> bool:
        """Some task has an optimum (a feasible grasp that balances it)."""
        return any(s.optimal is not None for s in self.selections.values())


def _postures(problem: Problem, grasps: list[Grasp]) -> list[Postures]:
    """Each grasp's pre-grasp, squeeze and lift, where the problem has a scene (else none)."""
    units = problem.units
    if units is None:
        return []
    of = problem.friction.of
    return [postures(problem.hand, problem.scene, g, of(g.bodies, g.links), units, problem.object)
            for g in grasps]  # fmt: skip


def _with_recentred(
    problem: Problem, grasps: list[Grasp], stats: SearchStats, workers: int
) -> list[Grasp]:
    """The search's grasps and, after them, its near misses re-centred (planning/closing.py),
    each pose once: a re-centred grasp that lands where a grasp already stands is dropped."""
    scale = 1e-6 * max(problem.object.bounding_radius, 1e-300)

    def key(g: Grasp) -> tuple[int, ...]:
        values = np.concatenate([g.hand_pose[:3, 3] / scale, g.hand_pose[:3, :3].ravel() * 1e6])
        return tuple(np.round(values).astype(np.int64).tolist())

    seen = {key(g) for g in grasps}
    out = list(grasps)
    from grasp_cli.planning.closing import recentre

    for g in recentre(problem, stats.misses, stats.collisions, workers):
        if key(g) not in seen:
            seen.add(key(g))
            out.append(replace(g, id=len(out) + 1))
    stats.recentred = len(out) - len(grasps)
    stats.feasible = len(out)
    stats.misses = []
    return out


def make_programs(problem: Problem, grasps: list[Grasp]) -> list[Program]:
    """One σ_min program per grasp, shared by all tasks (so their bases are shared too). Each
    grasp's values depend on that grasp alone, so re-scoring it anywhere gives the same bits."""
    return programs_for(
        [(g.points, g.normals, g.tangents, problem.friction.of(g.bodies, g.links)) for g in grasps],
        [g.patches for g in grasps],
    )


def _score_unit(
    work: tuple[Problem, list[Grasp]], bounds: tuple[int, int]
) -> tuple[list[list[TaskQuality]], SolverCounts]:
    """Full qualities of grasps [start, stop) for every task (in a worker or in-process)."""
    problem, grasps = work
    programs = make_programs(problem, grasps[bounds[0] : bounds[1]])
    per_task = [task_qualities(programs, task.wrenches) for task in problem.tasks]
    return [list(row) for row in zip(*per_task, strict=True)], SolverCounts.of(programs)


def _score_units(
    problem: Problem, grasps: list[Grasp], workers: int
) -> Iterator[tuple[list[list[TaskQuality]], SolverCounts]]:
    """Score all grasps in order, over ``workers`` processes: in units of at most
    ``sizes.SCORE_UNIT`` grasps, and at least one unit per worker (a grasp's values depend on
    it alone, so the units do not change them)."""
    units = spans(len(grasps), max(1, min(sizes.SCORE_UNIT, -(-len(grasps) // max(workers, 1)))))
    return ordered_map(_score_unit, (problem, grasps), units, workers)


def score_all(
    problem: Problem, grasps: list[Grasp], workers: int, progress: Progress
) -> tuple[dict[str, Selection], SolverCounts]:
    """Every grasp's full quality for every task, then each task's optimum."""
    selections = {task.name: Selection() for task in problem.tasks}
    counts = SolverCounts()
    index = 0
    for unit, unit_counts in _score_units(problem, grasps, workers):
        for per_task in unit:
            for task, result in zip(problem.tasks, per_task, strict=True):
                selections[task.name].qualities[index] = result
            index += 1
        counts += unit_counts
        progress.advance(len(unit) * len(problem.tasks))
    for sel in selections.values():
        sel.choose()
    return selections, counts


def _prune_unit(
    work: tuple[Problem, list[Grasp]], bounds: tuple[int, int]
) -> tuple[dict[str, Selection], SolverCounts]:
    """Each task's optimum among grasps [start, stop) with pruning (indices local)."""
    problem, grasps = work
    programs = make_programs(problem, grasps[bounds[0] : bounds[1]])
    out = {}
    for task in problem.tasks:
        out[task.name] = select_pruned(programs, task.wrenches)
    counts = SolverCounts.of(programs)
    for program in programs:
        program.release()
    return out, counts


def prune_all(
    problem: Problem, grasps: list[Grasp], workers: int, progress: Progress
) -> tuple[dict[str, Selection], SolverCounts]:
    """Each task's optimum with pruning, units of grasps spread over the processes.

    Every unit finds its own optimum exactly; the best of those (the first on ties) is the
    optimum of all, and a grasp pruned in a unit has a bound at least its unit's optimum, so at
    least the optimum of all. Units are fixed, so the report does not depend on ``workers``.
    """
    units = spans(len(grasps), sizes.PRUNE_UNIT)
    selections = {task.name: Selection() for task in problem.tasks}
    counts = SolverCounts()
    for (start, stop), (found, unit_counts) in zip(
        units, ordered_map(_prune_unit, (problem, grasps), units, workers), strict=True
    ):
        for name, sel in found.items():
            selections[name].qualities.update({start + i: q for i, q in sel.qualities.items()})
            selections[name].lower_bounds.update(
                {start + i: b for i, b in sel.lower_bounds.items()}
            )
        counts += unit_counts
        progress.advance((stop - start) * len(problem.tasks))
    for sel in selections.values():
        sel.choose()
    return selections, counts


def _robust(
    problem: Problem,
    grasps: list[Grasp],
    selections: dict[str, Selection],
    best_only: bool,
    asked: int | None,
    workers: int,
    progress: Progress,
    samples: int,
) -> dict[str, RobustSelection]:
    """The robust qualities at ``samples`` perturbations (each task's robust optimum only, with
    ``best_only``), over the processes asked for, else over as many as the work is worth."""
    from grasp_cli.planning.robustness import robust_all, robust_pruned

    progress.start("robustness", len(grasps))
    if asked is None:
        rhs = sum(len(t.wrenches) for t in problem.tasks) * (samples + 1)
        workers = available_cores() if len(grasps) * rhs >= sizes.PARALLEL_THRESHOLD else 1
    if best_only:
        return robust_pruned(problem, grasps, selections, workers, progress.advance)
    return robust_all(problem, grasps, workers, progress.advance)


def _metrics(
    problem: Problem,
    grasps: list[Grasp],
    metrics: tuple[str, ...],
    torque_length: float | None,
    asked: int | None,
    progress: Progress,
) -> tuple[list[dict[str, float]], float]:
    """Every grasp's classic metrics, and the torque scale they used (the object's reach when
    none is given)."""
    from grasp_cli.quality import metrics as classic

    if torque_length is None:
        torque_length = classic.torque_length(problem.object)
    progress.start("metrics", len(grasps))
    found = classic.metrics_of(
        [(g.points, g.normals, g.tangents, problem.friction.of(g.bodies, g.links)) for g in grasps],
        metrics,
        torque_length,
        workers=(available_cores() if len(grasps) > 8 else 1) if asked is None else asked,
        advance=progress.advance,
    )
    return found, torque_length


def plan(
    problem: Problem,
    best_only: bool = False,
    progress: Progress | None = None,
    workers: int | None = None,
    metrics: tuple[str, ...] = (),
    torque_length: float | None = None,
) -> Plan:
    """Search, score and select.

    best_only     : prune grasps that cannot be optimal (sequential by nature: one process)
    workers       : processes for scoring; None chooses by the amount of work and the cores
    metrics       : classic metrics to compute for every grasp (metrics.METRICS)
    torque_length : their torque scale; None: the largest distance from the origin to the object
    """
    progress = progress or _Silent()
    asked = workers  # None: choose per phase
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    progress.start("search", sum(len(f) for f in problem.families))
    search_workers = workers if workers is not None else budget.search_workers(problem)
    grasps, stats = search(
        problem.object,
        problem.hand,
        problem.families,
        problem.joint_samples,
        progress.advance,
        workers=search_workers,
        truth=problem.truth,
        patch_rules=problem.patch_rules,
        recentre=problem.recentre,
        scene=problem.scene,
    )
    if stats.misses:
        grasps = _with_recentred(problem, grasps, stats, search_workers)
    timings["search"] = time.perf_counter() - t0
    log.info("%d feasible grasps from %d placements", len(grasps), stats.placements)
    postures = _postures(problem, grasps)
    if postures:
        timings["postures"] = time.perf_counter() - t0 - timings["search"]

    t1 = time.perf_counter()
    progress.start("quality", len(grasps) * len(problem.tasks))
    work = len(grasps) * sum(len(t.wrenches) for t in problem.tasks)
    if workers is None:
        workers = available_cores() if work >= sizes.PARALLEL_THRESHOLD else 1
    if best_only:
        selections, counts = prune_all(problem, grasps, workers, progress)
    else:
        selections, counts = score_all(problem, grasps, workers, progress)
    timings["quality"] = time.perf_counter() - t1
    robust = None
    if problem.robustness is not None:
        t3 = time.perf_counter()
        samples = problem.robustness.samples
        robust = _robust(problem, grasps, selections, best_only, asked, workers, progress, samples)
        timings["robustness"] = time.perf_counter() - t3
    per_grasp: list[dict[str, float]] = []
    if metrics:
        t2 = time.perf_counter()
        per_grasp, torque_length = _metrics(
            problem, grasps, metrics, torque_length, asked, progress
        )
        timings["metrics"] = time.perf_counter() - t2
    return Plan(
        problem=problem,
        grasps=grasps,
        stats=stats,
        selections=selections,
        best_only=best_only,
        timings=timings,
        counts=counts,
        metrics=per_grasp,
        torque_length=torque_length if metrics else None,
        robust=robust,
        postures=postures,
    )
