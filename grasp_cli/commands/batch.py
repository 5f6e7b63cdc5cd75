"""``grasp batch``: one template scenario over many meshes, on local cores or a Dask cluster."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console

from grasp_cli.commands.session import (
    configure_logging,
    err_console,
    guard,
    inputs_loaded,
    output_folder,
    shown,
)


def run(
    batch: Path,
    output: Path | None,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    force: bool = False,
    best_only: bool = False,
    yes: bool = False,
    quiet: bool = False,
    debug: bool = False,
) -> None:
    """The whole of ``grasp batch``; exits 130 when interrupted (finished objects stay), 1 when
    some object found no grasp or failed."""
    from grasp_cli.batch.run import run_batch
    from grasp_cli.batch.spec import load_batch
    from grasp_cli.parallel import available_cores
    from grasp_cli.terminal import BatchProgressView, batch_summary

    configure_logging(debug, quiet)
    console = Console()
    with guard(debug):
        loaded = load_batch(batch)
        inputs_loaded()
        bar = not quiet and console.is_terminal  # else a line per object, unless quiet
        with BatchProgressView(console, enabled=bar) as progress:
            done = run_batch(
                loaded,
                output_folder(output, batch.stem),
                workers=workers or available_cores(),
                scheduler=scheduler,
                force=force,
                best_only=best_only,
                go_on=yes,
                progress=progress if bar else None,
            )
    if not quiet:
        paths = shown(done.paths)
        for item in batch_summary(done.records, done.resumed, done.seconds, paths):
            console.print(item)
    if done.interrupted:
        err_console().print(
            "interrupted: finished objects are in place; run the same command again to resume",
            style="yellow",
        )
        raise typer.Exit(130)
    if any(r["status"] != "planned" for r in done.records):
        raise typer.Exit(1)
