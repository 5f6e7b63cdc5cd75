"""Shared by the benchmark families: paths, timing, whole commands and the scenarios they plan."""

from __future__ import annotations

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
_PATCH = "tip: {kind: ellipsoid_patch, a: 1.5*r, b: r, pose: {position: [0, 0, L]}}"


def linprog_sigma(grasp: object, friction: object, wrenches: np.ndarray) -> np.ndarray:
    """σ of one grasp at every wrench, one fresh ``scipy.optimize.linprog`` (HiGHS) per wrench:
    the plain baseline of the scoring. wrenches (K, 6) -> (K,)"""
    from scipy.optimize import linprog

    from grasp_cli.quality import INFEASIBLE, constraint_matrix
    from grasp_cli.quality.contacts import edge_wrenches

    g = grasp
    edges = edge_wrenches(g.points, g.normals, g.tangents, friction)  # type: ignore[attr-defined]
    a = constraint_matrix(edges)
    cost = np.r_[np.zeros(a.shape[1] - 1), 1.0]
    out = []
    for wk in wrenches:
        r = linprog(cost, A_ub=a[6:], b_ub=np.zeros(a.shape[0] - 6), A_eq=a[:6], b_eq=-wk,
                    bounds=(0, None), method="highs")  # fmt: skip
        out.append(r.fun if r.status == 0 else INFEASIBLE)
    return np.array(out)


def median_time(fn: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def run_plan(
    scenario: Path, extra: tuple[str, ...] = (), keep: Path | None = None
) -> tuple[float, float]:
    """Wall time (s) and peak memory (MiB, the largest process) of a whole `grasp plan` (its
    output kept in ``keep`` when given)."""
    with tempfile.TemporaryDirectory() as scratch:
        out = str(keep) if keep is not None else scratch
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


def _bulb_tips(folder: Path, tip: str) -> Path:
    text = BULB.read_text().replace("tip: {kind: ball, center: [0, 0, L], radius: r}", tip)
    path = folder / f"bulb-{abs(hash(tip))}.yaml"
    path.write_text(text)
    return path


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
