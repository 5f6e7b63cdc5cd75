"""Run a batch: skip what is done, plan the rest on the cluster, write as results arrive.

The client alone writes: each object's files the moment its outcome arrives (so an interruption,
or a worker that dies, loses only the objects in flight), then the summary over every object.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from grasp_cli.batch.backend import connect, outcomes
from grasp_cli.batch.job import ERROR, Job, Outcome
from grasp_cli.batch.records import finished, pending, write_object, write_summary
from grasp_cli.batch.spec import Batch

log = logging.getLogger(__name__)
progress_log = logging.getLogger("grasp.progress")


class BatchProgress(Protocol):
    def start(self, total: int, done: list[dict[str, Any]]) -> None: ...

    def advance(self, record: dict[str, Any]) -> None: ...


@dataclass
class BatchRun:
    """What a batch run did."""

    batch: Batch
    output: Path
    records: list[dict[str, Any]]  # one per object, in the batch's order
    resumed: int  # objects found done and skipped
    seconds: float
    interrupted: bool = False
    paths: dict[str, Path] = field(default_factory=dict)


def run_batch(
    batch: Batch,
    output: Path,
    *,
    workers: int,
    scheduler: str | None = None,
    force: bool = False,
    best_only: bool = False,
    go_on: bool = False,
    progress: BatchProgress | None = None,
) -> BatchRun:
    """Plan every object of ``batch`` not already done into ``output``; write the summary."""
    started = time.perf_counter()
    records: dict[str, dict[str, Any]] = {}
    jobs = []
    settings = batch.objects_model.model_dump(mode="json")
    for obj in batch.objects:
        fingerprint = batch.fingerprint(obj, best_only)
        done = None if force else finished(output / obj.name, fingerprint)
        if done is not None:
            records[obj.name] = done
            continue
        jobs.append(
            Job(
                name=obj.name,
                path=str(obj.path),
                source=obj.source,
                fingerprint=fingerprint,
                template=batch.template,
                template_marks=batch.template_marks,
                template_path=str(batch.template_path),
                objects=settings,
                best_only=best_only,
                go_on=go_on,
            )
        )
    resumed = len(records)
    if resumed:
        progress_log.info("%d of %d objects already done (resumed)", resumed, len(batch.objects))
    if progress is not None:
        progress.start(len(batch.objects), list(records.values()))
    interrupted = False
    try:
        if jobs:
            with connect(min(workers, len(jobs)), scheduler) as client:
                by_name = {job.name: job for job in jobs}
                for outcome in outcomes(client, jobs):
                    record = write_object(output / outcome.name, by_name[outcome.name], outcome)
                    records[outcome.name] = record
                    _report(outcome, record, len(records), len(batch.objects), progress)
    except KeyboardInterrupt:
        interrupted = True
    rows = [records.get(obj.name) or pending(obj) for obj in batch.objects]
    seconds = time.perf_counter() - started
    paths = write_summary(batch, output, rows, resumed, seconds)
    return BatchRun(batch, output, rows, resumed, seconds, interrupted, paths)


def _report(
    outcome: Outcome,
    record: dict[str, Any],
    done: int,
    total: int,
    progress: BatchProgress | None,
) -> None:
    """A finished object on the progress bar, or as a line when there is no bar (a log file)."""
    for warning in outcome.warnings:
        log.warning("%s: %s", outcome.name, warning)
    if progress is not None:
        progress.advance(record)
        return
    if outcome.status == ERROR:
        progress_log.info("[%d/%d] %s: error: %s", done, total, outcome.name, outcome.message)
    else:
        seconds = sum(outcome.seconds.values())
        progress_log.info(
            "[%d/%d] %s: %s, %s feasible grasps, %.1f s",
            done,
            total,
            outcome.name,
            outcome.status.replace("_", " "),
            outcome.feasible,
            seconds,
        )
