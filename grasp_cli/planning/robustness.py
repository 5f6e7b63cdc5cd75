"""Robust quality: a grasp's worst task quality over errors in the hand's pose.

Q is a promise about one exact pose, and a robot never reaches it exactly. Each grasp is tried
again at ``samples`` perturbed poses of the hand frame H: a shift by ``translation`` along a
random direction and a turn by ``rotation`` about a random axis through H's origin, both of
exactly these sizes (the largest error the robot is said to make), drawn by a generator seeded
with ``seed`` (the same input gives the same bytes). The planned pose itself is a perturbation
of size zero and counts too, so the robust quality is never below Q.

At a perturbed pose the grasp forms again as a robot's would
(:func:`grasp_cli.planning.closing.reclose`), and its contact patches with it:

- a palm that touched the object is pressed back onto it along its normal (it touches the
  support point of its part in its new direction);
- every finger closes, or opens, from its planned β until its tip touches the object: a tip that
  moved less than its rounding (or not at all) marches on the surface it touched (a mesh's own
  triangles, or the model), one that moved more first finds the model's surface, whose signed
  distance tells inside from outside, and settles on the mesh from there, as the search does
  (:func:`grasp_cli.search.settle.march`); a tip whose link travels further than four times the
  perturbation's reach, or leaves the finger's bounds, misses;
- the contacts must face the tips, the fingers' β meet the coupling within its tolerance and no
  link collide, as in the search.

Where links touch (``hand.touch.links``) the hand closes again the way the search closes it
instead (:func:`grasp_cli.search.feasible.close_hand`): the palm seats again where it touched,
every finger closes from its open bound and each of its links stops where it meets the object,
so a perturbed grasp may touch with other links, or fewer, than the planned one; it must meet the
touch rule, the coupling and clear the links and the scene as in the search.

The grasp's contacts are then those new ones, scored for every task like any grasp. The robust
quality is the largest Q over the samples, or −1 (written as a quality is: unbalanceable) when at
some sample a finger misses, a link collides, the coupling fails or the task cannot be balanced;
the report names the first such sample and why.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from grasp_cli import sizes
from grasp_cli.arrays import FloatArray
from grasp_cli.hand.collision import CollisionCounts
from grasp_cli.parallel import ordered_map, spans
from grasp_cli.planning.closing import Reclosed, perturbed_poses, planned_poses, reclose
from grasp_cli.planning.perturbations import Perturbations
from grasp_cli.planning.problem import Problem
from grasp_cli.quality.contacts import Contacts
from grasp_cli.quality.dual_simplex import INFEASIBLE
from grasp_cli.quality.optimal import Selection, best_of
from grasp_cli.quality.programs import programs_for
from grasp_cli.quality.task import task_qualities
from grasp_cli.search.feasible import Grasp


@dataclass(frozen=True)
class RobustQuality:
    """A grasp's robust quality for one task: the worst Q over the samples (−1: some sample
    fails), the sample where it is reached (0 is the planned pose), why it fails, and the share
    of the samples at which the grasp forms and balances the task."""

    quality: float
    sample: int
    reason: str | None = None
    share: float = 1.0

    @property
    def balanced(self) -> bool:
        return self.quality >= 0


def robust_qualities(
    problem: Problem,
    grasps: Sequence[Grasp],
    perturbations: Perturbations,
    counts: CollisionCounts | None = None,
) -> dict[str, list[RobustQuality]]:
    """Each task's robust quality of every grasp (in order); each grasp's values depend on it
    alone."""
    shift, turn = perturbations.draws()
    s = len(shift)
    if problem.hand.touch.links:
        return _closing_scores(problem, grasps, shift, turn)
    out: dict[str, list[RobustQuality]] = {t.name: [] for t in problem.tasks}
    counts = counts if counts is not None else CollisionCounts()
    groups: dict[tuple[str, ...], list[int]] = {}
    for k, q in enumerate(grasps):  # grasps with and without a palm contact apart
        groups.setdefault(q.bodies, []).append(k)
    found: dict[int, dict[str, RobustQuality]] = {}
    for bodies, members in groups.items():
        chosen = [grasps[k] for k in members]
        scores = _scores(problem, reclose(problem, chosen, shift, turn, counts), bodies, s)
        for j, k in enumerate(members):
            found[k] = {name: per[j] for name, per in scores.items()}
    for k in range(len(grasps)):
        for name in out:
            out[name].append(found[k][name])
    return out


@dataclass
class RobustSelection:
    """One task's robust qualities and its robust optimum (an index into the grasp list);
    with pruning, the grasps left out have a lower bound (their Q, or its bound)."""

    optimal: int | None = None
    qualities: dict[int, RobustQuality] = field(default_factory=dict)
    lower_bounds: dict[int, float] = field(default_factory=dict)

    @property
    def quality(self) -> float | None:
        return None if self.optimal is None else self.qualities[self.optimal].quality


def _unit(
    work: tuple[Problem, Sequence[Grasp], Perturbations], bounds: tuple[int, int]
) -> dict[str, list[RobustQuality]]:
    problem, grasps, perturbations = work
    return robust_qualities(problem, grasps[bounds[0] : bounds[1]], perturbations)


def _evaluate(
    problem: Problem,
    grasps: Sequence[Grasp],
    chosen: list[int],
    workers: int,
    advance: Callable[[int], None],
) -> dict[str, dict[int, RobustQuality]]:
    """Robust qualities of grasps ``chosen`` (indices), over ``workers`` processes; units of
    grasps are fixed, so the values do not depend on ``workers``."""
    assert problem.robustness is not None
    picked = [grasps[i] for i in chosen]
    units = spans(len(picked), sizes.ROBUST_UNIT)
    out: dict[str, dict[int, RobustQuality]] = {t.name: {} for t in problem.tasks}
    work = (problem, picked, problem.robustness)
    for (start, stop), found in zip(units, ordered_map(_unit, work, units, workers), strict=True):
        for name, values in found.items():
            out[name].update(zip(chosen[start:stop], values, strict=True))
        advance(stop - start)
    return out


def robust_all(
    problem: Problem, grasps: Sequence[Grasp], workers: int, advance: Callable[[int], None]
) -> dict[str, RobustSelection]:
    """Every grasp's robust quality for every task, and each task's robust optimum."""
    found = _evaluate(problem, grasps, list(range(len(grasps))), workers, advance)
    out = {}
    for name, values in found.items():
        out[name] = RobustSelection(best_of({i: v.quality for i, v in values.items()}), values)
    return out


def robust_pruned(
    problem: Problem,
    grasps: Sequence[Grasp],
    selections: dict[str, Selection],
    workers: int,
    advance: Callable[[int], None],
) -> dict[str, RobustSelection]:
    """Each task's robust optimum, equal to that of :func:`robust_all`: the planned pose is
    one of the samples, so a grasp's robust quality is at least its Q (and at least Q's lower
    bound); grasps are taken in order of that bound, and those whose bound exceeds the best
    robust quality found are left out with it."""
    bound: dict[str, FloatArray] = {}
    for name, sel in selections.items():
        b = np.full(len(grasps), np.nan)
        for i, q in sel.qualities.items():
            b[i] = q.quality
        for i, lb in sel.lower_bounds.items():
            b[i] = lb
        bound[name] = b
    done: dict[str, dict[int, RobustQuality]] = {name: {} for name in selections}
    size = sizes.ROBUST_PRUNE_ROUND
    while True:
        need: set[int] = set()
        for name, b in bound.items():
            found = done[name]
            best = min((q.quality for q in found.values() if q.balanced), default=np.inf)
            open_ = [i for i in np.argsort(b, kind="stable").tolist()
                     if i not in found and b[i] >= 0 and b[i] <= best]  # fmt: skip
            need.update(open_[:size])
        if not need:
            break
        size *= 2
        for name, values in _evaluate(problem, grasps, sorted(need), workers, advance).items():
            done[name].update(values)
    out = {}
    for name, b in bound.items():
        values = done[name]
        top = best_of({i: v.quality for i, v in values.items()})
        left = {i: float(b[i]) for i in range(len(grasps)) if i not in values and b[i] >= 0}
        for i in range(len(grasps)):  # a plan that fails its task fails it robustly too
            if i not in values and not b[i] >= 0:
                values[i] = RobustQuality(float(b[i]), 0, "the planned pose does not balance it")
        out[name] = RobustSelection(top, values, left)
    return out


def _scores(
    problem: Problem, again: Reclosed, bodies: tuple[str, ...], samples: int
) -> dict[str, list[RobustQuality]]:
    """The robust quality of each grasp of ``again`` (``samples`` rows each) for every task."""
    friction = problem.friction.of(bodies)
    rows = np.flatnonzero(again.formed)
    programs = programs_for(
        [(again.points[r], again.normals[r], again.tangents[r], friction) for r in rows],
        [again.patches[r] for r in rows] if again.patches else None,
    )
    grasps = len(again.formed) // samples
    out: dict[str, list[RobustQuality]] = {}
    for task in problem.tasks:
        q = np.full(len(again.formed), INFEASIBLE)
        why: list[str | None] = list(again.failure)
        for r, result in zip(rows, task_qualities(programs, task.wrenches), strict=True):
            q[r] = result.quality
            if not result.balanced:
                why[r] = result.reason or "the task cannot be balanced"
        out[task.name] = [
            _worst(q[k * samples : (k + 1) * samples], why[k * samples : (k + 1) * samples])
            for k in range(grasps)
        ]
    return out


def _closing_scores(
    problem: Problem, grasps: Sequence[Grasp], shift: FloatArray, turn: FloatArray
) -> dict[str, list[RobustQuality]]:
    """Robust qualities where links touch: at every perturbed pose the hand closes again as the
    search closes it (:func:`grasp_cli.search.feasible.close_hand`: the palm seats again where
    it touched, every finger closes from its open bound and its links stop where they touch), so
    the contacts there may be others, on other links, or fewer; they are scored like any grasp's.
    At the planned pose (no shift, no turn) the grasp stays as planned."""
    from grasp_cli.search.borderline import Borderline
    from grasp_cli.search.feasible import SearchStats, _Tally, close_hand, hand_contacts

    s, g = len(shift), len(grasps)
    rot, pos = perturbed_poses(*planned_poses(problem, grasps), shift, turn)
    palm = np.repeat(["palm" in q.bodies for q in grasps], s)
    truth = problem.truth
    tally = _Tally(len(pos), truth is not None and truth.any(), problem.scene.any())
    done = close_hand(problem.object, problem.hand, rot, pos, palm, problem.joint_samples, truth,
                      problem.scene, (SearchStats(), tally, Borderline()))  # fmt: skip
    still = np.all(shift == 0.0, axis=1) & np.all(turn == np.eye(3), axis=(1, 2))
    failure = list(done.failure)
    contacts: dict[int, Contacts] = {}
    for k, grasp in enumerate(grasps):
        for j in range(s):
            r = k * s + j
            if still[j]:
                failure[r] = None
                found = (grasp.points, grasp.normals, grasp.tangents, grasp.bodies, grasp.links)
            elif failure[r] is None:
                made, tangents = hand_contacts(problem.object, problem.hand, done, r, rot[r])
                found = (made.points, made.normals, tangents, made.bodies, made.links)
            else:
                continue
            points, normals, tangents, bodies, links = found
            contacts[r] = (points, normals, tangents, problem.friction.of(bodies, links))
    rows = sorted(contacts)
    programs = programs_for([contacts[r] for r in rows])
    out: dict[str, list[RobustQuality]] = {}
    for task in problem.tasks:
        q = np.full(g * s, INFEASIBLE)
        why: list[str | None] = list(failure)
        for r, result in zip(rows, task_qualities(programs, task.wrenches), strict=True):
            q[r] = result.quality
            if not result.balanced:
                why[r] = result.reason or "the task cannot be balanced"
        out[task.name] = [_worst(q[k * s : (k + 1) * s], why[k * s : (k + 1) * s])
                          for k in range(g)]  # fmt: skip
    return out


def _worst(q: FloatArray, why: list[str | None]) -> RobustQuality:
    """The robust quality of one grasp from its samples' qualities (sample 0 is the plan)."""
    failed = np.flatnonzero(~(q >= 0))  # −1, or NaN where the solver failed
    share = 1.0 - len(failed) / len(q)
    if len(failed):
        k = int(failed[0])
        value = float(q[k]) if np.isnan(q[k]) else INFEASIBLE
        return RobustQuality(value, k, f"perturbation #{k}: {why[k]}", share)
    k = int(np.argmax(q))
    return RobustQuality(float(q[k]), k, None, share)
