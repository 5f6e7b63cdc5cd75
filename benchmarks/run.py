"""Benchmarks: each measured against a plain baseline in the same run, quoted as medians.

    python benchmarks/run.py            # everything (a few minutes on 2 cores)
    python benchmarks/run.py --quick    # skips the largest grid and K = 10,000

Prints ratios (these machines are noisy; absolute times drift, ratios much less).
"""

from __future__ import annotations

import argparse
import itertools
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
BULB = ROOT / "scenarios" / "bulb.yaml"


def median_time(fn: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def bench_quality() -> None:
    from scipy.optimize import linprog

    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.quality import INFEASIBLE, SigmaProgram, constraint_matrix, task_quality
    from grasp_cli.quality.contacts import edge_wrenches

    problem = build_problem(load_scenario(BULB))
    result = plan(problem, workers=1)
    g = result.grasps[result.selections["a"].optimal]
    w = problem.tasks[0].wrenches
    edges = edge_wrenches(g.points, g.normals, g.tangents, problem.friction)
    a = constraint_matrix(edges)
    cost = np.r_[np.zeros(a.shape[1] - 1), 1.0]

    def baseline() -> np.ndarray:
        out = []
        for wk in w:
            r = linprog(
                cost,
                A_ub=a[6:],
                b_ub=np.zeros(a.shape[0] - 6),
                A_eq=a[:6],
                b_eq=-wk,
                bounds=(0, None),
                method="highs",
            )
            out.append(r.fun if r.status == 0 else INFEASIBLE)
        return np.array(out)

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


def bench_search() -> None:
    from scipy.optimize import brentq

    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.search.feasible import search

    problem = build_problem(load_scenario(BULB))
    obj, hand = problem.object, problem.hand
    (family,) = problem.families

    def baseline() -> int:
        """Per placement and finger: a grid, then brentq on each sign change (no batching)."""
        rotation, position = family.hand_poses(hand.palm_offset)
        roots = 0
        for r, p in zip(rotation, position, strict=True):
            for f in hand.fingers:

                def rho(b: float, f=f, r=r, p=p) -> float:
                    c, _ = f.tip(np.array([b]))
                    return float(obj.signed_distance(p + c @ r.T)[0][0] - (f.ball_radius or 0.0))

                grid = np.linspace(f.beta_lo, f.beta_hi, problem.joint_samples)
                values = [rho(b) for b in grid]
                for k in range(len(grid) - 1):
                    if values[k] * values[k + 1] < 0:
                        brentq(rho, grid[k], grid[k + 1], xtol=1e-13)
                        roots += 1
        return roots

    def vectorised() -> int:
        return search(obj, hand, problem.families, problem.joint_samples)[1].feasible

    t_base, t_vec = median_time(baseline, 1), median_time(vectorised, 5)
    print(
        f"feasibility search, bulb (320 placements): per-placement loop {t_base:.2f} s, "
        f"vectorised {t_vec * 1e3:.0f} ms: {t_base / t_vec:.0f}x faster"
    )


def bench_grid() -> None:
    """The bracketing grid evaluated coarse to fine (where the signs are not known already)
    against evaluating every joint sample, on the bulb at 4,352 placements."""
    from unittest import mock

    import grasp_cli.search.feasible as feasible
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, tip in (
            ("ball", "tip: {kind: ball, center: [0, 0, L], radius: r}"),
            ("ellipsoid patch a = 1.5 r", _PATCH),
        ):
            text = _scaled_bulb(Path(tmp), "pi/32", "pi/16").read_text()
            path = Path(tmp) / f"grid-{name[:4]}.yaml"
            path.write_text(text.replace("tip: {kind: ball, center: [0, 0, L], radius: r}", tip))
            p = build_problem(load_scenario(path))
            args = (p.object, p.hand, p.families, p.joint_samples)
            fast = median_time(lambda args=args: feasible.search(*args), 3)  # type: ignore[misc]
            with mock.patch.object(feasible, "GRID_STRIDES", (1,)):
                full = median_time(lambda args=args: feasible.search(*args), 3)  # type: ignore[misc]
                every = feasible.search(*args)[0]
            same = all(
                a.beta.tobytes() == b.beta.tobytes() and a.points.tobytes() == b.points.tobytes()
                for a, b in zip(feasible.search(*args)[0], every, strict=True)
            )
            rows.append((name, len(every), full, fast, same))
    print("search of the bulb (4,352 placements, 256 joint samples), one process:")
    for name, count, full, fast, same in rows:
        print(
            f"  {name:26s} {count:5d} grasps: every grid sample {full:.2f} s, coarse to fine "
            f"{fast:.2f} s: {full / fast:.1f}x faster; the same grasps bit for bit: {same}"
        )


_PATCH = "tip: {kind: ellipsoid_patch, a: 1.5*r, b: r, pose: {position: [0, 0, L]}}"


def _bulb_tips(folder: Path, tip: str) -> Path:
    text = BULB.read_text().replace("tip: {kind: ball, center: [0, 0, L], radius: r}", tip)
    path = folder / f"bulb-{abs(hash(tip))}.yaml"
    path.write_text(text)
    return path


def bench_general() -> None:
    """The search with non-ball tips (the general contact path) against the ball-tip search on
    the same grid, and against GJK/EPA alone (the descent allowed no steps)."""
    from unittest import mock

    import grasp_cli.geometry.pair_distance as pd
    from grasp_cli.geometry.surface_descent import descend
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.search.feasible import search

    tips = {
        "ball (closed form)": "tip: {kind: ball, center: [0, 0, L], radius: r}",
        "ellipsoid patch a = b = r": (
            "tip: {kind: ellipsoid_patch, a: r, b: r, pose: {position: [0, 0, L]}}"
        ),
        "ellipsoid patch a = 1.5 r, b = r": (
            "tip: {kind: ellipsoid_patch, a: 1.5*r, b: r, pose: {position: [0, 0, L]}}"
        ),
        "capsule 4 mm long, radius r": (
            "tip: {kind: capsule, ends: [[0, -2, L], [0, 2, L]], radius: r}"
        ),
    }
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, tip in tips.items():
            p = build_problem(load_scenario(_bulb_tips(Path(tmp), tip)))
            args = (p.object, p.hand, p.families, p.joint_samples)
            t = median_time(lambda args=args: search(*args), 5)  # type: ignore[misc]
            alone = None
            if "ball" not in name:
                no_steps = lambda *a, **k: descend(*a, **{**k, "steps": 0})  # noqa: E731
                with mock.patch.object(pd, "descend", no_steps):
                    alone = median_time(lambda args=args: search(*args), 1)  # type: ignore[misc]
            rows.append((name, len(search(*args)[0]), t, alone))
    ball = rows[0][2]
    print("search of the bulb (320 placements) by fingertip shape:")
    for name, count, t, alone in rows:
        gjk = "" if alone is None else f"; GJK/EPA alone {alone:.2f} s ({alone / t:.0f}x slower)"
        print(f"  {name:34s} {count:4d} grasps  {t:.3f} s  {t / ball:5.1f}x the ball{gjk}")


def run_plan(scenario: Path, extra: tuple[str, ...] = ()) -> tuple[float, float]:
    """Wall time (s) and peak memory (MiB, the largest process) of a whole `grasp plan`."""
    with tempfile.TemporaryDirectory() as out:
        command = [
            sys.executable,
            "-m",
            "grasp_cli",
            "plan",
            str(scenario),
            "-o",
            out,
            "-q",
            "--yes",
            *extra,
        ]
        # Each run in a fresh child whose own rusage (it waits for its workers) gives the peak.
        probe = (
            "import resource, subprocess, sys, time; t = time.perf_counter(); "
            "subprocess.run(sys.argv[1:], check=False); w = time.perf_counter() - t; "
            "print(w, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)"
        )
        done = subprocess.run(
            [sys.executable, "-c", probe, *command],
            capture_output=True,
            text=True,
            check=True,
            cwd=ROOT,
        )
        wall, peak_kib = done.stdout.split()
    return float(wall), float(peak_kib) / 1024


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


def bench_pairs() -> None:
    """Polytope pairs: coal's GJK/EPA against the own vectorised GJK (with and without EPA)."""
    from grasp_cli.geometry.coal_distance import polytope_distance
    from grasp_cli.geometry.pair_distance import _general
    from grasp_cli.geometry.parts import Polytope
    from grasp_cli.geometry.transforms import matrix_from_rpy

    rng = np.random.default_rng(0)
    part = Polytope(vertices=rng.normal(size=(32, 3)))
    box = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    tip = Polytope(vertices=box * [0.1, 0.02, 0.1])
    n = 5000
    rotation = np.stack([matrix_from_rpy(rng.uniform(-3, 3, 3)) for _ in range(n)])
    direction = rng.normal(size=(n, 3))
    position = direction / np.linalg.norm(direction, axis=1, keepdims=True)
    position *= rng.uniform(0.5, 3.0, (n, 1))
    own = median_time(lambda: _general(part, tip, rotation, position, False, np.inf, False), 3)
    own_epa = median_time(lambda: _general(part, tip, rotation, position, True, np.inf, False), 1)
    fast = median_time(lambda: polytope_distance(part, tip, rotation, position), 3)
    diff = np.max(
        np.abs(
            polytope_distance(part, tip, rotation, position)[0]
            - _general(part, tip, rotation, position, True, np.inf, False).rho
        )
    )
    print(
        f"polytope pairs ({n}, 32 vertices against a box): own GJK {own / n * 1e6:.1f} us/pair, "
        f"own GJK + EPA {own_epa / n * 1e6:.1f}, coal {fast / n * 1e6:.1f} "
        f"({own / fast:.1f}x and {own_epa / fast:.0f}x; max difference {diff:.1e})"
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


def _scaled_bulb(folder: Path, lat: str, lon: str, samples: int = 500, fingers: int = 3) -> Path:
    text = BULB.read_text()
    text = text.replace("step: pi/8}", f"step: {lat}}}")
    text = text.replace("step: pi/4,  endpoint", f"step: {lon},  endpoint")
    text = text.replace("samples: 500", f"samples: {samples}")
    if fingers != 3:
        text = _with_fingers(text, fingers)
    path = folder / f"bulb-{lat.replace('/', '_')}-{samples}-{fingers}.yaml"
    path.write_text(text)
    return path


def _with_fingers(text: str, m: int) -> str:
    start, end = text.index("  fingers:\n"), text.index("  coupling:\n")
    block = ["  fingers:\n"]
    for i in range(m):
        k = f"2*pi*{i}/{m}"
        block.append(
            f"    - name: f{i + 1}\n      joints:\n        - {{name: f{i + 1}_hinge, "
            f"type: revolute, axis: [0, 1, 0],\n           origin: "
            f"{{position: [R*cos({k}), R*sin({k}), 0], "
            f"rpy: [0, 0, {k}]}}}}\n      tip: {{kind: ball, center: [0, 0, L], radius: r}}\n"
            "      approach: [-sin(alpha), 0, cos(alpha)]\n      beta: {lo: 0, hi: pi/2}\n"
        )
    names = ", ".join(f"f{i + 1}" for i in range(m))
    text = text[:start] + "".join(block) + text[end:]
    return text.replace("equal: [f1, f2, f3]", f"equal: [{names}]")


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


def bench_verify() -> None:
    """One grasp under one 500-sample task in MuJoCo: the whole trial (model, settling, the
    replay) against the bare simulator stepping the same model as many times."""
    import mujoco

    from grasp_cli.model.grasps_file import load_grasps
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.quality.contacts import contact_sets
    from grasp_cli.report import write_plan
    from grasp_cli.sim.scene import build_scene
    from grasp_cli.sim.settings import sim_settings
    from grasp_cli.sim.trial import run_trial
    from grasp_cli.sim.verify import grasp_cases

    scn = load_scenario(BULB)
    problem = build_problem(scn)
    settings, _ = sim_settings(scn)
    with tempfile.TemporaryDirectory() as tmp:
        result = plan(problem)
        path = write_plan(result, Path(tmp))["plan"]
        doc = load_grasps(path)
    optimum = doc.tasks["a"]["optimal"]
    records = [r for r in doc.grasps if r.id == optimum]
    (case,) = grasp_cases(problem, records, contact_sets(records, scn), "plan.json")
    task = problem.tasks[0]

    def trial() -> object:
        scene = build_scene(problem, case.contacts, case.pose, case.beta, settings)
        return run_trial(scene, task, settings, None)

    steps = run_trial(
        build_scene(problem, case.contacts, case.pose, case.beta, settings), task, settings, None
    ).steps
    scene = build_scene(problem, case.contacts, case.pose, case.beta, settings)
    build = median_time(
        lambda: build_scene(problem, case.contacts, case.pose, case.beta, settings), 5
    )
    whole = median_time(trial, 5)

    def bare() -> None:
        data = mujoco.MjData(scene.model)
        data.qpos[:] = scene.qpos0
        for _ in range(steps):
            mujoco.mj_step(scene.model, data)

    stepping = median_time(bare, 5)
    print(
        f"verify, bulb optimum under task a (500 samples, {steps} steps): median {whole:.2f} s "
        f"(model {build:.3f} s); bare mj_step x {steps}: {stepping:.2f} s "
        f"(the test costs {whole / stepping:.2f}x the bare simulator)"
    )


def _sphere_mesh(faces: int, folder: Path) -> Path:
    """A closed lat-long sphere (radius 20) of about ``faces`` triangles, bumped a little so it
    is not a perfect ball: what a scan or a CAD export of a round part holds."""
    import trimesh

    n = max(4, int(round((faces / 2) ** 0.5)))  # n segments, n − 1 rings: 2 n (n − 1) faces
    theta = np.linspace(0.0, np.pi, n + 1)[1:-1]
    phi = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    ring = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1)
    points = np.vstack([[0.0, 0.0, 1.0], ring.reshape(-1, 3), [0.0, 0.0, -1.0]])
    points *= 20.0 * (1.0 + 0.05 * np.sin(3 * points[:, :1]) * np.cos(2 * points[:, 1:2]))
    j = np.arange(n)
    k = (j + 1) % n
    south = len(points) - 1
    tris = [np.stack([np.zeros(n, int), 1 + k, 1 + j], axis=1)]  # the north cap
    for r in range(n - 2):
        a, b, c, d = 1 + r * n + j, 1 + (r + 1) * n + j, 1 + r * n + k, 1 + (r + 1) * n + k
        tris += [np.stack([a, c, b], axis=1), np.stack([b, c, d], axis=1)]
    last = 1 + (n - 2) * n
    tris.append(np.stack([np.full(n, south), last + j, last + k], axis=1))
    mesh = trimesh.Trimesh(points, np.vstack(tris)[:, ::-1], process=False)  # outward
    path = folder / f"sphere-{len(mesh.faces)}.stl"
    mesh.export(path)
    return path


def _can_mesh(folder: Path) -> Path:
    """A closed food can, 100 mm across and 140 mm tall (the size of YCB's master chef can), of
    15,616 triangles (a cylinder of 61 sections subdivided three times), with two rolled grooves
    6 mm deep near its ends, so that it is not convex: what a scanned can holds."""
    import trimesh

    mesh = trimesh.creation.cylinder(radius=0.05, height=0.14, sections=61)
    for _ in range(3):
        mesh = mesh.subdivide()
    v = np.array(mesh.vertices)
    radial = np.linalg.norm(v[:, :2], axis=1)
    side = radial > 0.05 * 0.999
    groove = np.exp(-(((np.abs(v[:, 2]) - 0.06) / 0.004) ** 2))
    v[side, :2] *= (1.0 - (0.006 / 0.05) * groove[side])[:, None]
    can = trimesh.Trimesh(v, mesh.faces, process=False)
    path = folder / f"can-{len(can.faces)}.stl"
    can.export(path)
    return path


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
    from grasp_cli.search.feasible import _Roots, finger_roots, search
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


def bench_meshes(quick: bool) -> None:
    """Large meshes: a whole `grasp plan` with `convex: hull` and `decompose` (first run, then
    cached) on 10k, 100k and 1M faces; the hull reduction's rounding; CoACD's time against the
    faces it sees (the simplification's effect)."""
    import json

    sys.path.insert(0, str(ROOT / "tests"))
    from mesh_runs import mesh_scenario, plan_with_peak

    sizes = [10_000, 100_000] + ([] if quick else [1_000_000])
    print("| faces | hull: wall (s) / peak (MiB) / rounding (mm) | decompose first run | cached |")
    print("|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for faces in sizes:
            mesh = _sphere_mesh(faces, folder)
            hull = mesh_scenario(mesh, "convex: hull", f"{mesh.stem}-hull")
            _, h_wall, h_peak = plan_with_peak(hull, folder / "h")
            meshes = json.loads((folder / "h" / "plan.json").read_text())["settings"]["meshes"]
            error = meshes["mug"]["reduction_error"]
            dec = mesh_scenario(mesh, "convex: decompose", f"{mesh.stem}-decompose")
            _, d_wall, d_peak = plan_with_peak(dec, folder / "d")
            _, c_wall, c_peak = plan_with_peak(dec, folder / "d")
            count = meshes["mug"]["faces"]
            print(
                f"| {count:,} | {h_wall:.1f} / {h_peak:.0f} / {error:.3f} | "
                f"{d_wall:.1f} s / {d_peak:.0f} MiB | {c_wall:.1f} s / {c_peak:.0f} MiB |",
                flush=True,
            )
    bench_coacd()


def bench_coacd() -> None:
    """CoACD's own time against the faces it is given (the same bumped sphere)."""
    import coacd
    import trimesh

    coacd.set_log_level("error")
    with tempfile.TemporaryDirectory() as tmp:
        for faces in (2_000, 5_000, 10_000, 20_000):
            mesh = trimesh.load(_sphere_mesh(faces, Path(tmp)))
            started = time.perf_counter()
            coacd.run_coacd(
                coacd.Mesh(mesh.vertices, mesh.faces),
                threshold=0.05,
                max_ch_vertex=32,
                decimate=True,
                seed=0,
            )
            print(f"CoACD on {len(mesh.faces):,} faces: {time.perf_counter() - started:.1f} s")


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    print(f"machine: {os.cpu_count()} cores, Python {sys.version.split()[0]}")
    bench_quality()
    bench_batched_quality()
    bench_exact()
    bench_search()
    bench_grid()
    bench_general()
    bench_plans()
    bench_pairs()
    bench_hands()
    bench_many_fingers()
    bench_mesh_plans()
    bench_verify()
    bench_robust()
    bench_meshes(args.quick)
    bench_scaling(args.quick)


if __name__ == "__main__":
    main()
