"""A batch's files: each object's folder with its record, and the summary over all objects.

``OUT/<object>/`` holds ``scenario.yaml``, ``plan.json`` and ``grasps.csv`` (as ``grasp plan``
writes them) and, written last, ``object.json``: the object's status, figures, times and the
fingerprint its outputs were made with. A record with the current fingerprint and its files in
place means the object is done; anything else is planned again. Every file is replaced atomically.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

from grasp_cli import __version__
from grasp_cli.batch.job import ERROR, NO_GRASP, PLANNED, Job, Outcome
from grasp_cli.batch.spec import Batch, BatchObject
from grasp_cli.files import json_text, number, write_atomic

RECORD = "object.json"
OBJECT_FORMAT = "grasp-batch-object/1"
SUMMARY_FORMAT = "grasp-batch/1"
#: an object not finished when the batch stopped (interrupted)
PENDING = "pending"
STATUSES = (PLANNED, NO_GRASP, ERROR, PENDING)
#: the files of a planned object, in the order they are written
OUTPUTS = ("scenario.yaml", "plan.json", "grasps.csv")
PHASES = ("decomposition", "search", "quality")


def finished(folder: Path, fingerprint: str) -> dict[str, Any] | None:
    """The record of an object done with this fingerprint (planned or no grasp, its files in
    place), or None: then it must be planned (again). Failed objects are always tried again."""
    try:
        record = json.loads((folder / RECORD).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(record, dict) or record.get("format") != OBJECT_FORMAT:
        return None
    if record.get("fingerprint") != fingerprint or record.get("status") not in (PLANNED, NO_GRASP):
        return None
    if not all((folder / name).is_file() for name in OUTPUTS):
        return None
    return record


def write_object(folder: Path, job: Job, outcome: Outcome) -> dict[str, Any]:
    """Write an object's files, then its record; return the record. A failed object's folder
    keeps only its record (outputs of an earlier run would not match the summary)."""
    for name in OUTPUTS:
        if name in outcome.files:
            write_atomic(folder / name, outcome.files[name])
        else:
            (folder / name).unlink(missing_ok=True)
    record = {
        "format": OBJECT_FORMAT,
        "generator": f"grasp {__version__}",
        "object": job.name,
        "source": job.source,
        "fingerprint": job.fingerprint,
        "status": outcome.status,
        "feasible_grasps": outcome.feasible,
        "pieces": outcome.pieces,
        "tasks": outcome.optima,
        "seconds": {k: number(v) for k, v in outcome.seconds.items()},
        "worker_peak_mib": outcome.peak_mib,
        "message": outcome.message,
        "warnings": outcome.warnings,
    }
    write_atomic(folder / RECORD, json_text(record))
    return record


def pending(obj: BatchObject) -> dict[str, Any]:
    """The summary row of an object the batch did not finish."""
    return {"object": obj.name, "source": obj.source, "status": PENDING, "tasks": {}}


def counts(records: list[dict[str, Any]]) -> dict[str, int]:
    """How many objects have each status."""
    return {s: sum(1 for r in records if r["status"] == s) for s in STATUSES}


def summary_document(
    batch: Batch, records: list[dict[str, Any]], resumed: int, seconds: float
) -> dict[str, Any]:
    """The content of ``summary.json``: the counts, the total time per phase, one row per object."""
    phases = {p: number(sum(r.get("seconds", {}).get(p, 0.0) for r in records)) for p in PHASES}
    return {
        "format": SUMMARY_FORMAT,
        "generator": f"grasp {__version__}",
        "batch": str(batch.path),
        "template": str(batch.template_path),
        "tasks": batch.task_names,
        "objects": len(records),
        "counts": counts(records),
        "resumed": resumed,
        "seconds": {"wall": number(seconds), **phases},
        "rows": records,
    }


def summary_table(batch: Batch, records: list[dict[str, Any]]) -> str:
    """``summary.csv``: one row per object."""
    head = ["object", "source", "status", "feasible_grasps", "pieces"]
    for task in batch.task_names:
        head += [f"{task}_optimal", f"{task}_quality"]
    head += [f"{p}_s" for p in PHASES] + ["worker_peak_mib", "message"]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(head)
    for r in records:
        row = [r["object"], r["source"], r["status"], r.get("feasible_grasps"), r.get("pieces")]
        for task in batch.task_names:
            best = r["tasks"].get(task, {})
            row += [best.get("optimal"), best.get("quality")]
        times = r.get("seconds", {})
        row += [_seconds(times.get(p)) for p in PHASES]
        peak = r.get("worker_peak_mib")
        row += [None if peak is None else f"{peak:.0f}", r.get("message", "")]
        writer.writerow(["" if v is None else v for v in row])
    return buffer.getvalue()


def _seconds(value: float | None) -> str | None:
    return None if value is None else f"{value:.3f}"


def write_summary(
    batch: Batch, output: Path, records: list[dict[str, Any]], resumed: int, seconds: float
) -> dict[str, Path]:
    """Write ``summary.json`` and ``summary.csv``; return their paths."""
    paths = {"summary": output / "summary.json", "table": output / "summary.csv"}
    document = summary_document(batch, records, resumed, seconds)
    write_atomic(paths["summary"], json_text(document, flat_below=2))
    write_atomic(paths["table"], summary_table(batch, records))
    return paths
