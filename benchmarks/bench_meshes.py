"""Large meshes: hulls, decompositions and CoACD's own time."""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import (  # noqa: E402
    ROOT,
    _sphere_mesh,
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
