"""grasp batch over a generated set of objects, with the shipped hands: throughput with one and
two workers, where the time goes, peak memory per worker, a resumed run.

    python benchmarks/batch.py                 # 200 objects, both hands (about an hour on 2 cores)
    python benchmarks/batch.py --count 30      # a quick look
    python benchmarks/batch.py --keep DIR      # keep the objects and every run's summary.json

For each hand: a first run with an empty decomposition cache (two workers), then with the cache
warm one worker (the baseline) and two workers (--force), then the same command again (a resume:
every object skipped). Prints one table per hand, in Markdown.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from objects import make_objects  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
#: the shipped hands: their scenarios as templates, and the size each object is scaled to
HANDS = {
    "parallel-jaw gripper (gripper.yaml)": ("gripper.yaml", 0.06),
    "three-fingered hand (mug.yaml)": ("mug.yaml", 40.0),
}
DECOMPOSITION = "{threshold: 0.08, max_hulls: 16, max_vertices: 32}"


def batch_file(folder: Path, objects: Path, template: str, size: float) -> Path:
    path = folder / f"{Path(template).stem}-batch.yaml"
    path.write_text(
        f"template: {ROOT / 'scenarios' / template}\n"
        f"objects:\n  files: '{objects}/**/*.stl'\n  scale: {{fit: {size}}}\n"
        f"  origin: center\n  convex: decompose\n  decomposition: {DECOMPOSITION}\n"
    )
    return path


def run(batch: Path, out: Path, workers: int, *extra: str) -> tuple[float, dict[str, object]]:
    command = [sys.executable, "-c", "from grasp_cli.cli import main; main()", "batch"]
    started = time.perf_counter()
    done = subprocess.run(
        [*command, str(batch), "-o", str(out), "-w", str(workers), "-q", *extra],
        capture_output=True,
        text=True,
    )
    wall = time.perf_counter() - started
    if done.returncode not in (0, 1):
        raise SystemExit(f"grasp batch failed ({done.returncode}):\n{done.stderr[-3000:]}")
    return wall, json.loads((out / "summary.json").read_text())


def phases(summary: dict[str, object]) -> dict[str, float]:
    seconds = summary["seconds"]
    assert isinstance(seconds, dict)
    return {p: float(seconds[p]) for p in ("decomposition", "search", "quality")}


def peaks(summary: dict[str, object], share: float = 0.1) -> tuple[float, float]:
    """The largest worker peak memory among the first and among the last ``share`` of objects
    (in the batch's order, which is about the order they ran; each value is the high-water mark
    of the worker that planned the object, when it finished)."""
    rows = [r for r in summary["rows"] if r.get("worker_peak_mib")]  # type: ignore[union-attr]
    k = max(1, int(len(rows) * share))
    values = [r["worker_peak_mib"] for r in rows]
    return max(values[:k]), max(values[-k:])


def keep(out: Path, name: str) -> None:
    """Keep a run's summary beside the others (the next run replaces summary.json)."""
    (out / f"summary-{name}.json").write_bytes((out / "summary.json").read_bytes())


def families(summary: dict[str, object]) -> dict[str, list[dict[str, object]]]:
    """The planned rows by object family (the folder below the objects' root)."""
    out: dict[str, list[dict[str, object]]] = {}
    for row in summary["rows"]:  # type: ignore[union-attr]
        if row.get("seconds"):
            out.setdefault(row["object"].split("__")[0], []).append(row)
    return dict(sorted(out.items()))


def memory_run(folder: Path, objects: Path, first: int = 20, rounds: int = 10) -> None:
    """The worker's peak memory as the same objects come round again and again: it must stop
    growing once every kind of object has been planned (no leak from one object to the next)."""
    repeated = folder / "repeated"
    sources = sorted(objects.glob("*/*.stl"))[:first]
    for r in range(rounds):
        for path in sources:
            target = repeated / f"round{r:02d}" / path.name
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(path.read_bytes())
    template, size = HANDS["three-fingered hand (mug.yaml)"]
    batch = batch_file(folder, repeated, template, size)
    wall, summary = run(batch, folder / "memory", 1)
    peaks = [r["worker_peak_mib"] for r in summary["rows"]]  # type: ignore[union-attr]
    marks = ", ".join(
        f"after {k}: {peaks[k - 1]:.0f} MiB" for k in (first, 2 * first, 5 * first, len(peaks))
    )
    print(
        f"memory run: {len(peaks)} objects ({first} objects × {rounds}), one worker, {wall:.0f} s"
    )
    print(f"worker peak memory {marks}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=200)
    parser.add_argument("--hand", choices=["gripper", "mug"], action="append")
    parser.add_argument("--keep", type=Path, help="work here and keep everything")
    parser.add_argument(
        "--memory",
        action="store_true",
        help="only the memory run: the first 20 objects 10 times over, one worker, mug.yaml",
    )
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.keep or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        objects = folder / "objects"
        make_objects(objects, args.count)
        if args.memory:
            memory_run(folder, objects)
            return
        for label, (template, size) in HANDS.items():
            if args.hand and Path(template).stem not in args.hand:
                continue
            batch = batch_file(folder, objects, template, size)
            out = folder / Path(template).stem
            cold, first = run(batch, out, 2)
            keep(out, "cold")
            one, single = run(batch, out, 1, "--force")
            keep(out, "one")
            two, double = run(batch, out, 2, "--force")
            keep(out, "two")
            resumed, again = run(batch, out, 2)
            n = args.count
            cold_phases, warm = phases(first), phases(single)
            print(f"\n### {label}: {n} objects, fit {size}, convex pieces by CoACD\n")
            print("| run | wall (s) | objects per hour | vs 1 worker |")
            print("|---|---|---|---|")
            for name, wall in (
                ("2 workers, empty cache", cold),
                ("1 worker, cache warm (baseline)", one),
                ("2 workers, cache warm", two),
                ("resume: the same command again", resumed),
            ):
                print(f"| {name} | {wall:.1f} | {n / wall * 3600:,.0f} | {one / wall:.2f}× |")
            total = sum(cold_phases.values())
            print("\nTime per phase, summed over objects (s, share):\n")
            print("| phase | empty cache | warm cache |")
            print("|---|---|---|")
            for p in cold_phases:
                print(
                    f"| {p} | {cold_phases[p]:.1f} ({cold_phases[p] / total:.0%}) | "
                    f"{warm[p]:.1f} ({warm[p] / sum(warm.values()):.0%}) |"
                )
            low, high = peaks(double)
            print(
                f"\nWorker peak memory (2 workers, warm): {low:.0f} MiB over the first 10 % of "
                f"objects, {high:.0f} MiB over the last 10 %."
            )
            print("\nDecomposition with an empty cache, by family (median and largest, s):\n")
            print("| family | objects | median | largest | pieces (median) |")
            print("|---|---|---|---|---|")
            for family, rows in families(first).items():
                times = [r["seconds"]["decomposition"] for r in rows]
                pieces = [r["pieces"] for r in rows]
                print(
                    f"| {family} | {len(rows)} | {statistics.median(times):.2f} | "
                    f"{max(times):.2f} | {statistics.median(pieces):.0f} |"
                )
            counts = double["counts"]
            print(f"Outcome: {counts}; resumed run skipped {again['resumed']} of {n}.")
            failed = [r for r in double["rows"] if r["status"] == "error"]  # type: ignore[union-attr]
            for r in failed:
                print(f"- failed {r['object']}: {r['message']}")


if __name__ == "__main__":
    main()
