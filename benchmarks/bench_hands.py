"""URDF hands: whole plans and the link checks, the four-fingered Allegro on a can."""

from __future__ import annotations

import itertools
import shutil
import statistics
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import (  # noqa: E402
    ROOT,
    _can_mesh,
    median_time,
    run_plan,
)


def bench_hands() -> None:
    """The URDF hands: whole plans, and what the link-body checks add to the search."""
    from dataclasses import replace

    from threadpoolctl import threadpool_limits

    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.search.feasible import search

    for name in ("gripper", "mug_two_link"):
        path = ROOT / "scenarios" / f"{name}.yaml"
        problem = build_problem(load_scenario(path))  # decomposition cached
        bare = replace(problem.hand, bodies=())

        def run(hand: object, problem: object = problem) -> object:
            p = problem
            return search(p.object, hand, p.families, p.joint_samples)  # type: ignore[attr-defined,arg-type]

        full = problem.hand
        with threadpool_limits(limits=1, user_api="blas"):  # as in the planner's workers
            with_bodies = median_time(lambda full=full: run(full), 3)  # type: ignore[misc]
            without = median_time(lambda bare=bare: run(bare), 3)  # type: ignore[misc]
        walls = [run_plan(path)[0] for _ in range(3)]
        print(
            f"grasp plan scenarios/{name}.yaml: median {statistics.median(walls):.2f} s wall; "
            f"search {with_bodies:.2f} s with link bodies, {without:.2f} s without "
            f"(collision checks add {with_bodies / without - 1:.0%})"
        )


def bench_many_fingers() -> None:
    """The four-fingered Allegro hand (16 joints, 701-vertex mesh fingertips, 20 box links) on
    the can of `_can_mesh` (decomposed with CoACD's threshold 0.02: 7 pieces): 2,400 placements
    (`grasp init`'s scenario, 100 directions), 64 joint samples, two workers. The search against
    the same search settling every finger's roots on the mesh everywhere (how it ran before
    settling followed the fingers): the same grasps, bit for bit."""
    import re

    from grasp_cli.commands.init import init_scenario
    from grasp_cli.hand.collision import CollisionCounts, collision_free
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.parallel import ordered_map
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.search.feasible import search
    from grasp_cli.search.finger_roots import _Roots, finger_roots
    from grasp_cli.sizes import SEARCH_CHUNK as CHUNK

    folder = Path(tempfile.mkdtemp(prefix="grasp-bench-hand-"))
    can = _can_mesh(folder)
    scenario = folder / "allegro_can.yaml"
    init_scenario(scenario, ROOT / "scenarios/hands/allegro/allegro_hand_right.urdf", can)
    text = re.sub(
        r"near_uniform: \{count: \d+\}", "near_uniform: {count: 100}", scenario.read_text()
    )
    # CoACD's default threshold keeps a can whole; a finer one splits it (7 pieces), as a scan is
    text = text.replace("{max_hulls: 16}", "{max_hulls: 16, threshold: 0.02}")
    scenario.write_text(text)
    problem = build_problem(load_scenario(scenario))
    assert sum(len(f) for f in problem.families) == 2400
    hand, obj, truth = problem.hand, problem.object, problem.truth

    def everywhere(work: object, chunk: tuple[int, int, int]) -> list[tuple[object, ...]]:
        family_index, start, stop = chunk
        family = problem.families[family_index]
        rotation, position = family.hand_poses(hand.palm_offset)
        rot, pos = rotation[start:stop], position[start:stop]
        roots: list[_Roots] = [
            finger_roots(obj, f, rot, pos, problem.joint_samples, truth)[0] for f in hand.fingers
        ]
        out = []
        for p in range(stop - start):
            options = [r.beta[r.placement == p] for r in roots]
            for beta in itertools.product(*options):
                b = np.array(beta)
                if (
                    hand.coupling.satisfied(b[None])[0]
                    and collision_free(obj, hand, b[None], rot[[p]], pos[[p]], CollisionCounts())[0]
                ):
                    out.append((family_index, start + p, beta))
        return out

    chunks = [
        (f, start, min(start + CHUNK, len(family)))
        for f, family in enumerate(problem.families)
        for start in range(0, len(family), CHUNK)
    ]
    found: list[object] = []

    def baseline() -> None:
        found[:] = [g for part in ordered_map(everywhere, None, chunks, 2) for g in part]

    grasps: list[object] = []

    def followed() -> None:
        grasps[:] = search(obj, hand, problem.families, problem.joint_samples, workers=2,
                           truth=truth)[0]  # fmt: skip

    t_base, t_new = median_time(baseline, 1), median_time(followed, 3)
    same = sorted(tuple(g[2]) for g in found) == sorted(tuple(g.beta) for g in grasps)  # type: ignore[attr-defined]
    print(
        f"four-fingered hand on a {can.stem.split('-')[1]}-face can "
        f"({len(problem.object.parts)} pieces), "
        f"2,400 placements, 2 workers: settling everywhere {t_base:.1f} s, following the fingers "
        f"{t_new:.1f} s (median of 3): {t_base / t_new:.1f}x; {len(grasps)} grasps, "
        f"{'the same' if same else 'DIFFERENT'}"
    )


def bench_touch() -> None:
    """A five-fingered hand that may leave fingers off (``hand.touch``, as `grasp init` writes
    it) against the paper's rule (every finger's tip touches) on the same scenario: the shipped
    Ability hand on the shipped mug, 30 directions (720 placements), two workers; and `grasp
    init`'s estimate of the search time (its measured cost per placement) against the search
    measured here."""
    import re

    from grasp_cli.commands.init import init_scenario
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.budget import measured_search_time
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.search.feasible import search

    folder = Path(tempfile.mkdtemp(prefix="grasp-bench-touch-"))
    mug = folder / "mug.stl"
    shutil.copy(ROOT / "scenarios/meshes/mug.stl", mug)
    scenario = folder / "ability_mug.yaml"
    init_scenario(scenario, ROOT / "scenarios/hands/ability/ability_hand_right.urdf", mug)
    text = re.sub(
        r"near_uniform: \{count: \d+\}", "near_uniform: {count: 30}", scenario.read_text()
    )
    scenario.write_text(text)
    every = folder / "ability_mug_every.yaml"
    every.write_text("\n".join(x for x in text.splitlines() if not x.startswith("  touch:")))
    rows = []
    for name, path in (("every finger's tip (paper)", every), ("hand.touch", scenario)):
        problem = build_problem(load_scenario(path))
        estimate = measured_search_time(problem)

        def run(p: object = problem) -> None:
            search(p.object, p.hand, p.families, p.joint_samples, workers=2, truth=p.truth)  # type: ignore[attr-defined]

        seconds = median_time(run, 3)
        result = plan(problem, workers=2)
        hold = result.selections["hold"]
        balanced = sum(1 for q in hold.qualities.values() if q.balanced)
        best = "—" if hold.quality is None else f"{hold.quality:.3f}"
        rows.append((name, seconds, len(result.grasps), balanced, best, estimate))
    base = rows[0][1]
    for name, seconds, grasps, balanced, best, estimate in rows:
        print(
            f"Ability on the mug, 720 placements, {name}: search "
            f"{seconds:.1f} s ({seconds / base:.2f}x the paper's rule), {grasps} grasps, "
            f"{balanced} balance the weight, best Q {best}; grasp init's estimate "
            f"{estimate:.1f} s ({estimate / seconds:.2f}x the measured search)"
        )


def bench_links() -> None:
    """Links that touch (``touch: {links: true}``) against the fingertip rule on the same
    scenario: the shipped two-link URDF hand on the shipped mug (960 placements), one worker;
    and the links search with coal's answers confirmed only along its own normal (the step
    before the candidate optima: the rest handed to the vectorised GJK), measured in the same
    run; and with the touchers bracketed nearest the palm first (the order before the farthest
    went first)."""
    from grasp_cli.geometry import coal_distance
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.search import staged
    from grasp_cli.search.feasible import search

    folder = Path(tempfile.mkdtemp(prefix="grasp-bench-links-"))
    shipped = ROOT / "scenarios"
    try:
        text = (shipped / "mug_two_link.yaml").read_text()
        tips = folder / "tips.yaml"
        tips.write_text(text.replace("file: meshes/", f"file: {shipped}/meshes/")
                        .replace("file: hands/", f"file: {shipped}/hands/"))  # fmt: skip
        links = folder / "links.yaml"
        links.write_text(tips.read_text().replace(
            "  palm: {offset: 0, contact: true}",
            "  palm: {offset: 0, contact: true}\n  touch: {links: true}",
        ))  # fmt: skip
        rows = []
        for name, path, candidates, farthest in (
            ("fingertip rule", tips, True, True),
            ("links touch", links, True, True),
            ("links, own normal only", links, False, True),
            ("links, nearest toucher first", links, True, False),
        ):
            problem = build_problem(load_scenario(path))
            original = coal_distance._candidate_normals
            order = staged.toucher_order
            if not candidates:
                coal_distance._candidate_normals = (  # type: ignore[assignment]
                    lambda part, tip, r, p, rho, normal: (normal, np.zeros(len(rho), dtype=bool))
                )
            if not farthest:
                staged.toucher_order = lambda pieces: sorted(  # type: ignore[assignment]
                    range(len(pieces)), key=lambda i: len(pieces[i].moving)
                )
            found: list[int] = []

            def run(p: object = problem, found: list[int] = found) -> None:
                grasps, _ = search(p.object, p.hand, p.families, p.joint_samples, workers=1,  # type: ignore[attr-defined]
                                   truth=p.truth)  # type: ignore[attr-defined]  # fmt: skip
                found.append(len(grasps))

            try:
                seconds = median_time(run, 3)
            finally:
                coal_distance._candidate_normals = original  # type: ignore[assignment]
                staged.toucher_order = order  # type: ignore[assignment]
            rows.append((name, seconds, found[-1]))
        base = rows[0][1]
        for name, seconds, grasps in rows:
            print(
                f"two-link hand on the mug, 960 placements, {name}: search {seconds:.1f} s "
                f"({seconds / base:.1f}x the fingertip rule), {grasps} grasps"
            )
    finally:
        shutil.rmtree(folder)
