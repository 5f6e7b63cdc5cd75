"""Benchmarks: each measured against a plain baseline in the same run, quoted as medians.

    python benchmarks/run.py            # everything (a few minutes on 2 cores)
    python benchmarks/run.py --quick    # skips the largest grid and K = 10,000

Prints ratios (these machines are noisy; absolute times drift, ratios much less). Each family of
cases has its module: bench_quality, bench_search, bench_plans, bench_hands, bench_meshes,
bench_scene, bench_sim (shared helpers in common).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_hands import (  # noqa: E402
    bench_hands,
    bench_links,
    bench_many_fingers,
    bench_throughput,
    bench_touch,
)
from bench_meshes import bench_meshes  # noqa: E402
from bench_plans import (  # noqa: E402
    bench_mesh_plans,
    bench_plans,
    bench_robust,
    bench_scaling,
    bench_startup,
)
from bench_quality import bench_batched_quality, bench_exact, bench_quality  # noqa: E402
from bench_scene import bench_scene  # noqa: E402
from bench_search import bench_general, bench_grid, bench_pairs, bench_search  # noqa: E402
from bench_sim import bench_verify  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    print(f"machine: {os.cpu_count()} cores, Python {sys.version.split()[0]}")
    bench_startup(args.quick)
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
    bench_throughput()
    bench_touch()
    bench_links()
    bench_scene()
    bench_mesh_plans()
    bench_verify()
    bench_robust()
    bench_meshes(args.quick)
    bench_scaling(args.quick)


if __name__ == "__main__":
    main()
