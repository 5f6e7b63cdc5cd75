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


def _with_search(text: str, mapping: str) -> str:
    """A `grasp init` scenario with its search line set to ``mapping``."""
    import re

    out, count = re.subn(r"(?m)^search: .*$", f"search: {mapping}", text)
    assert count == 1
    return out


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
    written = re.sub(
        r"near_uniform: \{count: \d+\}", "near_uniform: {count: 30}", scenario.read_text()
    )
    text = _with_search(written, "{joint_samples: 64}")  # the grid alone: the rules compared
    scenario.write_text(text)
    refined = folder / "ability_mug_refined.yaml"
    refined.write_text(written)
    every = folder / "ability_mug_every.yaml"
    every.write_text("\n".join(x for x in text.splitlines() if not x.startswith("  touch:")))
    rows = []
    for name, path in (("every finger's tip (paper)", every), ("hand.touch", scenario)):
        problem = build_problem(load_scenario(path))
        estimate = measured_search_time(problem).grid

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
    # the scenario as init writes it, refinement and all: the estimate against the measured
    # search and refinement of one plan
    problem = build_problem(load_scenario(refined))
    measured = measured_search_time(problem)
    result = plan(problem, workers=2)
    seconds = result.timings["search"] + result.timings.get("refine", 0.0)
    added = sum(r.placements for r in result.refined)
    print(
        f"Ability on the mug, 720 placements refined as grasp init writes it ({added} added): "
        f"search and refinement {seconds:.1f} s; grasp init's estimate {measured.grid:.1f} s "
        f"and up to {measured.refine:.1f} s refining, {measured.seconds:.1f} s in all "
        f"({measured.seconds / seconds:.2f}x the measured)"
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


def _kinds(grasps: list[dict[str, object]], angle: float) -> int:
    """How many kinds the grasps are, best first: a grasp is of a kind already counted when its
    palm direction and turn are both within ``angle`` (rad) of that kind's first grasp, at the
    same standoff."""
    kinds: list[tuple[np.ndarray, float, float]] = []
    for g in grasps:
        p = g["placement"]
        assert isinstance(p, dict)
        lat, lon = p["lat"], p["lon"]
        u = np.array([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)])
        theta, depth = p["theta"], p.get("depth", 0.0)
        if not any(
            u @ v >= np.cos(angle) - 1e-12
            and abs(np.angle(np.exp(1j * (theta - t)))) <= angle + 1e-12
            and abs(depth - d) < 1e-9
            for v, t, d in kinds
        ):
            kinds.append((u, theta, depth))
    return len(kinds)


def _holding_rate(scenario: Path, out: Path) -> tuple[float, int, int, int, int]:
    """One whole `grasp plan` of ``scenario`` (wall time, s), its grasps with Q ≤ 1 for the pulls,
    how many of the best twenty hold `grasp verify --protocol pulls`, its placements, and how
    many kinds the grasps with Q ≤ 1 are at 20° (:func:`_kinds`)."""
    import json
    import subprocess

    wall, _ = run_plan(scenario, (), out)
    doc = json.loads((out / "plan.json").read_text())
    good = sorted(
        (g for g in doc["grasps"] if g["quality"]["pulls"] is not None
         and 0 <= g["quality"]["pulls"] <= 1),
        key=lambda g: g["quality"]["pulls"],
    )  # fmt: skip
    carrying = len(good)
    verify = [sys.executable, "-m", "grasp_cli", "verify", str(out / "plan.json"), "--scenario",
              str(scenario), "--protocol", "pulls", "--task", "pulls", "--top", "20", "-q", "-o",
              str(out / "verify")]  # fmt: skip
    subprocess.run(verify, check=True, cwd=ROOT)
    held = json.loads((out / "verify" / "verify.json").read_text())["summary"]["held"]
    return wall, carrying, held, doc["search"]["placements"], _kinds(good, np.radians(20))


def bench_throughput() -> None:
    """Holding grasps a second for a four-fingered hand: the Allegro hand on the generated can
    (`grasp init`'s scenario, CoACD threshold 0.02, 64 joint samples, every core, the six 1 N
    pulls as the task). The grasps with Q ≤ 1 for the pulls, times the share of the best twenty
    that hold `grasp verify --protocol pulls`, over the whole `grasp plan`'s wall time: 100
    directions (2,400 placements, today's default path) against 20 directions refined in three
    rounds (`search.refine: {rounds: 3, tasks: [pulls]}`), in the same run. Refined grasps are
    neighbours of the grid's, so how many kinds they are (20° apart) is printed too."""
    import re

    from grasp_cli.commands.init import init_scenario

    sys.path.insert(0, str(ROOT / "docs"))
    from pulls_study import pulls_task

    folder = Path(tempfile.mkdtemp(prefix="grasp-bench-throughput-"))
    can = _can_mesh(folder)
    written = folder / "written.yaml"
    init_scenario(written, ROOT / "scenarios/hands/allegro/allegro_hand_right.urdf", can)
    text = written.read_text().replace("{max_hulls: 16}", "{max_hulls: 16, threshold: 0.02}")
    text = text.replace("\ntasks:\n", "\ntasks:\n" + pulls_task(can), 1)
    grid, refined = folder / "grid.yaml", folder / "refined.yaml"
    grid.write_text(
        _with_search(
            re.sub(r"near_uniform: \{count: \d+\}", "near_uniform: {count: 100}", text),
            "{joint_samples: 64}",
        )
    )
    refined.write_text(
        _with_search(
            re.sub(r"near_uniform: \{count: \d+\}", "near_uniform: {count: 20}", text),
            "{joint_samples: 64, refine: {rounds: 3, tasks: [pulls]}}",
        )
    )
    rates = []
    for path in (grid, refined):
        wall, carrying, held, placements, kinds = _holding_rate(path, folder / path.stem)
        rates.append(carrying * held / 20 / wall)
        print(
            f"  Allegro on the generated can, {path.stem}: {placements:,} placements, "
            f"{carrying} grasps with Q <= 1 for the pulls ({kinds} kinds 20 deg apart), best 20 "
            f"hold {held}/20, {wall:.1f} s wall: {rates[-1]:.1f} holding grasps/s"
        )
    print(f"holding grasps a second, refined against the grid: {rates[1] / rates[0]:.1f}x")
    shutil.rmtree(folder, ignore_errors=True)
