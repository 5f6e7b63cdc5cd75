"""The search: vectorised against per-placement, the coarse-to-fine grid, general tips, polytope
pairs."""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import (  # noqa: E402
    _PATCH,
    BULB,
    _bulb_tips,
    _scaled_bulb,
    median_time,
)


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
    _bench_cylinders(part, rotation[:1000], position[:1000])


def _bench_cylinders(part: Any, rotation: np.ndarray, position: np.ndarray) -> None:
    """A URDF link's cylinder against a polytope, as a search asks: the pairs apart exactly (most
    of a root search's grid), the overlapping ones by their sign; coal (overlaps handed on to the
    curved sets' way) against that way for every pair (surface descent, then GJK/EPA)."""
    from grasp_cli.geometry.pair_distance import _curved, pair_distance
    from grasp_cli.geometry.parts import Frustum

    tip = Frustum(heights=(-0.1, 0.1), radii=(0.03, 0.03))
    far = position * 1.5  # most of them apart, as on a search's grid
    exact = _curved(part, tip, rotation, far, True, np.full(len(far), np.inf), False, None).rho
    out = []
    for name, rows, sign_only in (("apart", exact > 0, False), ("overlapping", exact < 0, True)):
        r, p, n = rotation[rows], far[rows], int(np.count_nonzero(rows))
        cut = np.full(n, np.inf)
        own = median_time(lambda r=r, p=p, c=cut, s=sign_only: _curved(
            part, tip, r, p, not s, c, s, None), 3)  # fmt: skip
        fast = median_time(lambda r=r, p=p, s=sign_only: pair_distance(
            part, tip, r, p, depth=not s, sign_only=s), 3)  # fmt: skip
        got = pair_distance(part, tip, r, p, depth=not sign_only, sign_only=sign_only).rho
        agree = np.max(np.abs(got - exact[rows])) if not sign_only else float(np.all(got < 0))
        out.append(f"{name} {n}: {own / n * 1e6:.0f} -> {fast / n * 1e6:.0f} us/pair "
                   f"({own / fast:.1f}x; {'max difference' if not sign_only else 'signs agree'} "
                   f"{agree:.1e})")  # fmt: skip
    print("cylinder pairs (a cylinder against 32 vertices), descent + own GJK -> coal: "
          + "; ".join(out))  # fmt: skip
