"""Meshes as users have them: generated large meshes (no downloads), bounded hulls that contain
the exact one, bounded memory, and a decomposition that stops when asked."""

from __future__ import annotations

import signal
import time
from pathlib import Path

import numpy as np
import pytest
import trimesh
from mesh_runs import mesh_scenario, plan_with_peak
from processes import start

from grasp_cli.geometry.mesh import convex_pieces, reduced_hull
from grasp_cli.geometry.parts import Polytope
from grasp_cli.geometry.support_distance import fibonacci_directions

pytestmark = pytest.mark.slow  # meshes of 100k faces and more, CoACD runs

ROOT = Path(__file__).resolve().parent.parent


def _blob(subdivisions: int, noise: float, seed: int = 0) -> trimesh.Trimesh:
    """A closed sphere of radius 20 with smooth radial bumps of relative height ``noise``."""
    mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
    rng = np.random.default_rng(seed)
    lobes = rng.normal(size=(6, 3))
    bumps = np.sin(mesh.vertices @ lobes.T * 3.0).sum(axis=1) / 6.0
    mesh.vertices = mesh.vertices * (20.0 * (1.0 + noise * bumps))[:, None]
    return mesh


@pytest.mark.parametrize(("subdivisions", "noise"), [(5, 0.0), (5, 0.15), (6, 0.05)])
def test_a_reduced_hull_contains_the_mesh_and_its_rounding_bounds_the_distance(
    subdivisions: int, noise: float
) -> None:
    """10k–40k hull vertices down to 128, rounded by e: every mesh vertex is inside the rounded
    hull (signed distance ≤ 0); e is the exact hull's farthest vertex from the reduced one, found
    again by an independent route: for convex sets that excess is the largest gap between their
    support functions, max_z h_exact(z) − h_core(z), sampled over 20,000 directions (never above
    e) and maximised from the best samples (Nelder–Mead, within 0.1 % of e); the Hausdorff
    distance, seen through the support functions, is at most e."""
    mesh = _blob(subdivisions, noise)
    vertices, count, e, _ = reduced_hull(np.asarray(mesh.vertices), 128)
    assert len(vertices) <= 128 < count
    part = Polytope(vertices=vertices, extension=e)
    sd, _ = part.signed_distance(np.asarray(mesh.vertices))
    assert sd.max() <= 1e-9
    z = fibonacci_directions(20000)
    exact = np.concatenate([np.max(b @ mesh.vertices.T, axis=1) for b in np.split(z, 40)])
    core = np.max(z @ vertices.T, axis=1)
    gap = exact - core  # how far the exact hull sticks out of the reduced core, per direction
    assert gap.max() <= e + 1e-9

    def excess(x: np.ndarray) -> float:
        u = x / np.linalg.norm(x)
        return float(np.max(mesh.vertices @ u) - np.max(vertices @ u))

    from scipy.optimize import minimize

    best = max(
        -minimize(
            lambda x: -excess(x),
            z[i],
            method="Nelder-Mead",
            options={"xatol": 1e-10, "fatol": 1e-12},
        ).fun
        for i in np.argsort(-gap)[:10]
    )
    assert best == pytest.approx(e, rel=1e-3)
    rounded = part.support(z)
    assert np.all(rounded >= exact - 1e-9)  # contains
    assert np.all(rounded - exact <= e + 1e-9)  # Hausdorff ≤ e
    assert e < 0.05 * 20.0  # 128 vertices: within 5 % of the radius


def test_a_small_hull_is_used_as_it_is() -> None:
    box = trimesh.creation.box(extents=[40, 30, 20])
    box = box.subdivide().subdivide().subdivide()  # 1,536 faces, still 8 hull vertices
    vertices, count, e, _ = reduced_hull(np.asarray(box.vertices), 128)
    assert count == 8 and e == 0.0
    assert len(vertices) == len(box.vertices)  # the points as given


def test_a_flat_face_keeps_its_corners() -> None:
    """A finely meshed cylinder: the reduced hull keeps the rims' extremes, so its flat ends
    stay flat (the support in ±z is exact)."""
    cylinder = trimesh.creation.cylinder(radius=10.0, height=30.0, sections=2000)
    vertices, count, e, _ = reduced_hull(np.asarray(cylinder.vertices), 64)
    assert count == 4000
    assert np.max(vertices[:, 2]) == pytest.approx(15.0) and np.min(vertices[:, 2]) == -15.0
    assert e < 0.02 * 10.0


def test_a_large_mesh_plans_in_bounded_memory(tmp_path: Path) -> None:
    """327,680 faces with convex: hull (the input of the MemoryError that asked for 26 GiB): the
    whole plan, in a child process, peaks under 1 GiB (its own VmHWM, read as it ends), and the
    plan records the reduction."""
    if not Path("/proc/self/status").exists():
        pytest.skip("reads the peak memory from /proc")
    mesh = _blob(7, 0.0)
    mesh.export(tmp_path / "ball.stl")
    scenario = mesh_scenario(tmp_path / "ball.stl", "convex: hull", "ball")
    stderr, _, peak_mib = plan_with_peak(scenario, tmp_path, timeout=300)
    assert "Traceback" not in stderr, stderr[-2000:]
    assert peak_mib < 1024
    import json

    meshes = json.loads((tmp_path / "plan.json").read_text())["settings"]["meshes"]
    assert meshes["mug"]["file"] == "ball.stl"  # as the scenario names it: same bytes anywhere
    assert meshes["mug"]["faces"] == 327680
    # reduced to the fewest vertices (64, 128, ...) whose rounding is within the fidelity
    fidelity = meshes["mug"]["fidelity"]
    # 0.5 % of the diameter of the ball around its bounding box (a cube 40 across)
    assert fidelity == pytest.approx(0.005 * 40.0 * 3**0.5, rel=0.01)
    assert meshes["mug"]["vertices"] <= 4096 < meshes["mug"]["hull_vertices"]
    assert 0 < meshes["mug"]["reduction_error"] <= fidelity
    assert meshes["mug"]["surface_error"]["outside"] <= 1e-9  # the rounded hull contains it


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_running_decomposition_stops_when_asked(tmp_path: Path, sig: signal.Signals) -> None:
    """CoACD on 20k faces takes about 20 s; the signal, sent while it runs, stops the command
    within a few seconds, with exit code 130, nothing in the cache and no temporary file."""
    _blob(5, 0.1).export(tmp_path / "blob.stl")
    part = "convex: decompose, decomposition: {max_faces: 0}"
    scenario = mesh_scenario(tmp_path / "blob.stl", part, "blob")
    process = start(
        "plan", str(scenario), "-o", str(tmp_path / "out"),
        env={"GRASP_CACHE": str(tmp_path / "user-cache")},
    )  # fmt: skip
    assert process.stderr is not None
    line = process.stderr.readline()  # the progress line: CoACD has started
    assert "decomposing blob.stl (20480 faces) with CoACD" in line, line
    time.sleep(1.0)
    assert process.poll() is None
    sent = time.monotonic()
    process.send_signal(sig)
    _, rest = process.communicate(timeout=30)
    assert time.monotonic() - sent < 3.0
    assert process.returncode == 130, rest[-2000:]
    assert "Traceback" not in rest
    caches = [tmp_path / ".grasp-cache", tmp_path / "user-cache"]
    assert not [p for c in caches if c.exists() for p in c.rglob("*")]
    assert not (tmp_path / "out").exists()


def test_large_meshes_are_simplified_before_decomposing(tmp_path: Path) -> None:
    """82k faces with max_faces 2,000: CoACD sees 2,000 faces, and the report says so. The
    simplified surface stays on the original: each of its vertices within 0.5 % of the radius of
    the original surface (trimesh's closest points), and the original's vertices within 1 % of
    it."""
    from grasp_cli.geometry.mesh import simplified as _simplified

    mesh = _blob(6, 0.1)
    path = tmp_path / "blob.stl"
    mesh.export(path)
    settings = {
        "threshold": 0.1,
        "max_hulls": 4,
        "resolution": 30,
        "max_vertices": 32,
        "iterations": 20,
        "seed": 0,
        "max_faces": 2000,
    }
    pieces, report = convex_pieces(path, 1.0, True, settings)
    assert report.faces == 81920 and report.simplified_faces == 2000
    assert 1 <= len(pieces) <= 4
    vertices, faces = _simplified(np.asarray(mesh.vertices), np.asarray(mesh.faces), 2000)
    assert len(faces) == 2000
    small = trimesh.Trimesh(vertices, faces)
    _, there, _ = trimesh.proximity.closest_point(mesh, vertices)
    _, back, _ = trimesh.proximity.closest_point(small, np.asarray(mesh.vertices)[::10])
    assert there.max() < 0.005 * 20.0
    assert back.max() < 0.01 * 20.0
