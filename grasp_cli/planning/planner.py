"""The whole plan: feasible grasps, their quality for every task, and each task's optimum."""

from __future__ import annotations

import logging
import time
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from grasp_cli import sizes
from grasp_cli.arrays import FloatArray
from grasp_cli.parallel import available_cores, ordered_map, spans
from grasp_cli.planning import budget
from grasp_cli.planning.postures import Postures, postures
from grasp_cli.planning.problem import Problem
from grasp_cli.progress import Progress, Silent
from grasp_cli.quality.optimal import Selection, select_pruned
from grasp_cli.quality.programs import Program, SolverCounts, programs_for
from grasp_cli.quality.task import TaskQuality, task_qualities
from grasp_cli.search.feasible import Grasp, SearchStats, search
from grasp_cli.search.placement import Placements

if TYPE_CHECKING:  # robustness and re-centring are imported only where a plan asks for them
    from grasp_cli.planning.robustness import RobustSelection

log = logging.getLogger(__name__)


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
    #: what each round of ``search.refine`` added (none: the grid alone)
    refined: list[RefineRound] = field(default_factory=list)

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
    progress: Progress,
    samples: int,
) -> dict[str, RobustSelection]:
    """The robust qualities at ``samples`` perturbations (each task's robust optimum only, with
    ``best_only``), over the processes asked for, else over as many as the work is worth."""
    from grasp_cli.planning.robustness import robust_all, robust_pruned

    progress.start("robustness", len(grasps))
    workers = asked or 1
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


def _search(
    problem: Problem, first: int, workers: int, progress: Progress
) -> tuple[list[Grasp], SearchStats]:
    """The feasible grasps of the placement families from ``first`` on (and the near misses
    re-centred, where the problem asks for it). A refinement's few placements go in chunks of
    an eighth of them (:data:`sizes.REFINE_CHUNKS`), so they too are spread over the processes;
    the chunks depend on the count alone, not on the machine."""
    count = sum(len(f) for f in problem.families[first:])
    progress.start("search" if first == 0 else "refine", count)
    chunk = (
        sizes.SEARCH_CHUNK
        if first == 0
        else max(sizes.REFINE_CHUNK_MIN, min(sizes.SEARCH_CHUNK, -(-count // sizes.REFINE_CHUNKS)))
    )
    grasps, stats = search(
        problem.object,
        problem.hand,
        problem.families,
        problem.joint_samples,
        progress.advance,
        workers=workers,
        truth=problem.truth,
        patch_rules=problem.patch_rules,
        recentre=problem.recentre,
        scene=problem.scene,
        first=first,
        chunk=chunk,
    )
    if stats.misses:
        grasps = _with_recentred(problem, grasps, stats, workers)
    return grasps, stats


def _score(
    problem: Problem, grasps: list[Grasp], best_only: bool, workers: int | None, progress: Progress
) -> tuple[dict[str, Selection], SolverCounts]:
    """Every task's selection among ``grasps`` (pruned with ``best_only``), over the processes
    asked for, else over as many as the work is worth: LPs pivot together in batches of
    :data:`sizes.LP_BATCH`, a batch's cost is mostly its steps from sample to sample (not its
    width), so the work is shared only where there is more than one batch."""
    progress.start("quality", len(grasps) * len(problem.tasks))
    work = len(grasps) * sum(len(t.wrenches) for t in problem.tasks)
    if workers is None:
        shared = work >= sizes.PARALLEL_THRESHOLD and len(grasps) > sizes.LP_BATCH
        workers = available_cores() if shared else 1
    if best_only:
        return prune_all(problem, grasps, workers, progress)
    return score_all(problem, grasps, workers, progress)


@dataclass(frozen=True)
class RefineRound:
    """What one round of ``search.refine`` did."""

    angle: float  # rad
    around: int  # placements refined around
    placements: int  # new placements searched
    grasps: int  # feasible grasps among them
    carrying: int  # of those, grasps of at most the refine quality for one of its tasks


def _carrying(problem: Problem, selections: dict[str, Selection], start: int) -> list[int]:
    """The indices (from ``start``) of the grasps whose quality is at most the refine quality for
    one of its tasks (of those evaluated in full), the best first (by their best such quality;
    on ties, in order)."""
    assert problem.refine is not None
    names = [t.name for t in problem.tasks]
    wanted = [n for n in problem.refine.tasks if n in names] or names
    best: dict[int, float] = {}
    for name in wanted:
        for i, q in selections[name].qualities.items():
            if i >= start and 0.0 <= q.quality <= problem.refine.quality:
                best[i] = min(best.get(i, np.inf), q.quality)
    return sorted(best, key=lambda i: (best[i], i))


def _neighbours(
    problem: Problem,
    seeds: list[Grasp],
    angle: float,
    seen: dict[tuple[str, tuple[str, ...]], set[tuple[float, ...]]],
) -> tuple[list[Placements], int]:
    """One round's new placements: the neighbours at ``angle`` of the seeds' placements (the
    best seed first) not in ``seen``, at most the refine's cap, as one family per source family
    (in the order of the source families), and how many placements they were refined around."""
    from grasp_cli.search import refine

    rule = problem.refine
    assert rule is not None
    new: dict[int, list[FloatArray]] = {}
    done: set[tuple[int, int]] = set()
    added = 0
    for g in seeds:
        family = problem.families[g.family]
        if added >= rule.placements or (g.family, g.index) in done or not refine.refinable(family):
            continue
        done.add((g.family, g.index))
        here = seen[(family.part, family.names)]
        values = refine.new_neighbours(family.values, np.array([g.index]), angle,
                                       rule.directions, here, rule.placements - added)  # fmt: skip
        new.setdefault(g.family, []).append(values)
        added += len(new[g.family][-1])
    families = [
        refine.placements_at(
            problem.object, problem.owners, problem.families[index], np.concatenate(parts)
        )
        for index, parts in sorted(new.items())
        if sum(len(p) for p in parts)
    ]
    return families, len(done)


def _take_in(
    into: tuple[list[Grasp], SearchStats, dict[str, Selection]],
    found: list[Grasp],
    found_stats: SearchStats,
    found_selections: dict[str, Selection],
) -> None:
    """Add a round's grasps (their ids counted from 1 in the round, their selections' indices
    from 0), counts and selections to the plan's so far, after them."""
    grasps, stats, selections = into
    offset = len(grasps)
    found_stats.borderline_placements = [
        replace(b, grasps=tuple(offset + k for k in b.grasps))
        for b in found_stats.borderline_placements
    ]
    stats.merge(found_stats)
    stats.feasible = offset + len(found)
    for name, sel in found_selections.items():
        selections[name].qualities.update({offset + i: q for i, q in sel.qualities.items()})
        selections[name].lower_bounds.update({offset + i: b for i, b in sel.lower_bounds.items()})
        selections[name].choose()
    grasps += [replace(g, id=offset + g.id) for g in found]


def _refine(
    problem: Problem,
    into: tuple[list[Grasp], SearchStats, dict[str, Selection]],
    counts: SolverCounts,
    best_only: bool,
    workers: int | None,
    progress: Progress,
) -> tuple[Problem, list[RefineRound], SolverCounts]:
    """``search.refine``'s rounds: each searches the new neighbours of the placements whose
    grasps carry a task (search/refine.py) and scores what it finds, and the next refines
    around those at half the angle. The grasps, stats and selections ``into`` take in what each
    round adds; the problem returned has the rounds' placements as families of their own, after
    the scenario's, and the counts returned add the rounds' solver work to ``counts``. With
    ``workers`` None each round chooses its processes by its own work."""
    from grasp_cli.search import refine

    rule = problem.refine
    assert rule is not None
    grasps, _, selections = into
    seen: dict[tuple[str, tuple[str, ...]], set[tuple[float, ...]]] = {}
    for f in problem.families:
        if refine.refinable(f):
            seen.setdefault((f.part, f.names), set()).update(refine.keys(f.values))
    rounds: list[RefineRound] = []
    start, angle = 0, rule.angle
    for _ in range(rule.rounds):
        seeds = [grasps[i] for i in _carrying(problem, selections, start)]
        added, around = _neighbours(problem, seeds, angle, seen)
        if not added:
            break
        first = len(problem.families)
        problem = replace(problem, families=[*problem.families, *added])
        chosen = workers if workers is not None else budget.search_workers(problem, first)
        found, found_stats = _search(problem, first, chosen, progress)
        found_selections, found_counts = _score(problem, found, best_only, workers, progress)
        start = len(grasps)
        _take_in(into, found, found_stats, found_selections)
        counts += found_counts
        carrying = len(_carrying(problem, selections, start))
        rounds.append(RefineRound(angle, around, sum(len(f) for f in added), len(found), carrying))
        log.info("refine at %.3g rad: %d placements around %d, %d grasps, %d carry a task",
                 angle, rounds[-1].placements, around, len(found), carrying)  # fmt: skip
        angle /= 2.0
    return problem, rounds, counts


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
    progress = progress or Silent()
    asked = workers  # None: choose per phase
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    search_workers = workers if workers is not None else budget.search_workers(problem)
    grasps, stats = _search(problem, 0, search_workers, progress)
    timings["search"] = time.perf_counter() - t0
    log.info("%d feasible grasps from %d placements", len(grasps), stats.placements)

    t1 = time.perf_counter()
    selections, counts = _score(problem, grasps, best_only, workers, progress)
    timings["quality"] = time.perf_counter() - t1
    rounds: list[RefineRound] = []
    if problem.refine is not None:
        t2 = time.perf_counter()
        problem, rounds, counts = _refine(problem, (grasps, stats, selections), counts, best_only,
                                          workers, progress)  # fmt: skip
        timings["refine"] = time.perf_counter() - t2
    postures = _postures(problem, grasps)
    if postures:
        timings["postures"] = time.perf_counter() - t0 - sum(timings.values())
    robust = None
    if problem.robustness is not None:
        t3 = time.perf_counter()
        samples = problem.robustness.samples
        robust = _robust(problem, grasps, selections, best_only, asked, progress, samples)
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
        refined=rounds,
    )
