"""An up-front estimate of a plan's work, so a grid that would take hours is refused before it
starts (unless the user says to go on)."""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from grasp_cli import sizes
from grasp_cli.errors import InputError
from grasp_cli.parallel import available_cores
from grasp_cli.planning.problem import Problem
from grasp_cli.sizes import SEARCH_CHUNK

#: rough costs on a 2-core machine of 2026 (single process): one signed distance from a point to
#: one part, in the bracketing grid (root refinement adds about a third) ...
SECONDS_PER_DISTANCE = 1.0e-6
#: ... and one task sample of one grasp, with basis reuse
SECONDS_PER_SAMPLE = 5.0e-6
#: a polytope part costs more per distance the more facets it has (the facets a point near it
#: sees); measured: a 128-vertex hull (252 facets) about 8 µs a distance in the search
FACETS_PER_UNIT_COST = 32.0
#: a plan refused above these, unless --yes
LIMIT_SECONDS = 600.0
LIMIT_BYTES = 8 * 2**30


@dataclass(frozen=True)
class Estimate:
    placements: int
    distance_evaluations: int
    samples_upper_bound: int  # grasps × samples, counting one grasp per placement
    seconds: float
    bytes: int
    refined: int = 0  # search.refine's placements at most (its rounds × its cap)

    def describe(self) -> str:
        refined = f" (and up to {self.refined:,} refined)" if self.refined else ""
        return (
            f"{self.placements:,} placements{refined}, {self.distance_evaluations:,} distance "
            "evaluations "
            f"and up to {self.samples_upper_bound:,} LP right-hand sides: about "
            f"{_duration(self.seconds)} and {self.bytes / 2**30:.1f} GiB"
        )


def estimate(problem: Problem) -> Estimate:
    """The plan's work up front. search.refine's rounds count at their cap of placements each,
    a refined placement as :data:`sizes.REFINE_COST` of the grid's."""
    placements = sum(len(f) for f in problem.families)
    refined = problem.refine.rounds * problem.refine.placements if problem.refine else 0
    weighted = placements + sizes.REFINE_COST * refined
    per_part = weighted * len(problem.hand.fingers) * problem.joint_samples
    distances = per_part * len(problem.object.parts)
    # a mesh's pieces cost by their facets (after the hull reduction that bounds them)
    work = per_part * sum(
        1.0 + len(getattr(part, "triangles", ())) / FACETS_PER_UNIT_COST
        for part in problem.object.parts
    )
    samples = (placements + refined) * sum(len(t.wrenches) for t in problem.tasks)
    seconds = 1.33 * work * SECONDS_PER_DISTANCE + samples * SECONDS_PER_SAMPLE
    memory = samples * 8 + 256 * problem.joint_samples * 3 * 8 * 16  # σ kept per sample; one chunk
    return Estimate(placements, distances, samples, seconds, memory, refined)


def check(problem: Problem, go_on: bool) -> Estimate:
    """Refuse a plan that would take longer than LIMIT_SECONDS or more than LIMIT_BYTES."""
    found = estimate(problem)
    if not go_on and (found.seconds > LIMIT_SECONDS or found.bytes > LIMIT_BYTES):
        meshes = ", a mesh part's max_vertices" if problem.meshes else ""
        raise InputError(
            f"this plan is large: {found.describe()}. Coarsen the placement grid, the task "
            f"samples or search.joint_samples{meshes}, or pass --yes to go on anyway"
        )
    return found


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


#: placements the search is timed on to measure its cost per placement (one chunk of the
#: search, as a worker runs it: smaller batches cost more a placement), after a few untimed
#: ones (the first calls of coal and numpy warm caches)
PROBE_PLACEMENTS, PROBE_WARMUP = SEARCH_CHUNK, 6
#: of the probe's placements with a grasp, at most this many are timed again for the cost of a
#: refinement round's placement (search.refine)
PROBE_TOUCHING = 16
#: what starting the search's worker processes costs (s: each imports the package and unpickles
#: the problem; measured on two cores, docs/performance.md)
POOL_START = 1.0


@dataclass(frozen=True)
class SearchTime:
    """How long a problem's search takes on this machine (s), measured on a sample."""

    grid: float  # the scenario's placements
    refine: float  # search.refine's rounds at most (0 without it, or where the probe has no grasp)
    probed: int  # placements timed
    touching: int  # of them, those with a grasp: timed again for the refinement's cost

    @property
    def seconds(self) -> float:
        return self.grid + self.refine


def measured_search_time(problem: Problem) -> SearchTime:
    """How long the problem's search takes on this machine: the search timed in this process on
    PROBE_PLACEMENTS placements spread evenly over the largest family (with the re-centring of
    its near misses, where ``search.recentre`` asks for it), then scaled as the planner runs
    it: chunks of SEARCH_CHUNK placements shared by as many workers as it would start (rounds
    of chunks, plus starting them). Where the problem refines, the probe's placements with a
    grasp (at most PROBE_TOUCHING) are timed again on their own: a refined placement is a
    neighbour of one with a grasp, and costs as they do (its fingers touch, so it is settled
    and its links checked). Each round then searches at most ``refine.placements``; the
    refinement's time is that bound, so it is an upper bound where the grasps are few."""
    from grasp_cli.planning.closing import recentre
    from grasp_cli.search.feasible import search

    family = max(problem.families, key=len)
    spread = np.linspace(0, len(family) - 1, PROBE_PLACEMENTS + PROBE_WARMUP).round()
    rows = np.unique(spread.astype(np.intp))
    warm, timed = rows[:PROBE_WARMUP], rows[PROBE_WARMUP:]

    def run(take: np.ndarray) -> tuple[float, np.ndarray]:
        """Seconds a placement, and the rows (of ``take``) with a feasible grasp."""
        probe = replace(problem, families=[family.take(take)])  # the misses index into it
        start = time.perf_counter()
        grasps, stats = search(probe.object, probe.hand, probe.families, probe.joint_samples,
                               truth=probe.truth, patch_rules=probe.patch_rules,
                               recentre=probe.recentre)  # fmt: skip
        if stats.misses:
            grasps += recentre(probe, stats.misses, stats.collisions)
        seconds = (time.perf_counter() - start) / max(len(take), 1)
        return seconds, take[sorted({g.index for g in grasps})]

    run(warm)
    per_placement, touching = run(timed)
    chunks = [len(range(0, len(f), SEARCH_CHUNK)) for f in problem.families]
    placements = sum(len(f) for f in problem.families)
    workers = search_workers(problem)
    if workers == 1:
        grid = per_placement * placements
    else:
        grid = -(-sum(chunks) // workers) * min(SEARCH_CHUNK, placements) * per_placement
        grid += POOL_START
    rule, refine = problem.refine, 0.0
    if rule is not None and len(touching):
        touching = touching[np.linspace(0, len(touching) - 1, PROBE_TOUCHING).round().astype(int)]
        touching = np.unique(touching)
        per_touching, _ = run(touching)
        cores = available_cores() if rule.placements >= 2 * sizes.REFINE_CHUNK_MIN else 1
        one_round = rule.placements * per_touching / cores + (POOL_START if cores > 1 else 0.0)
        refine = rule.rounds * one_round
    return SearchTime(grid, refine, len(timed), len(touching) if rule is not None else 0)


def search_workers(problem: Problem, first: int = 0) -> int:
    """The processes the planner's search of the placement families from ``first`` on runs on
    (one where they are few). A refinement round's placements (``first`` > 0) go on every core
    once they fill two chunks of :data:`sizes.REFINE_CHUNK_MIN`: their fingers touch, so each
    is settled and its links checked, 50-300 ms on one core."""
    count = sum(len(f) for f in problem.families[first:])
    if first > 0:
        return available_cores() if count >= 2 * sizes.REFINE_CHUNK_MIN else 1
    work = count * len(problem.hand.fingers) * problem.joint_samples * len(problem.object.parts)
    return available_cores() if work >= sizes.PARALLEL_SEARCH else 1
