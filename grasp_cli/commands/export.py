"""``grasp export``: a plan's grasps in the formats peers and robot stacks read (DexGraspBench's
grasp files, MoveIt's ``Grasp`` messages), as :func:`grasp_cli.api.export` writes them."""

from __future__ import annotations

from pathlib import Path

from grasp_cli.commands.session import (
    configure_logging,
    err_console,
    guard,
    load_saved,
    output_folder,
    warn,
)


def run(
    plan: str,
    scenario: str,
    fmt: str,
    *,
    task: str | None = None,
    top: int | None = None,
    output: str | None = None,
    force: bool = False,
    quiet: bool = False,
    debug: bool = False,
) -> None:
    """The whole of ``grasp export``: read, convert, write, say where."""
    from grasp_cli.export.files import export_files
    from grasp_cli.files import write_files

    configure_logging(debug, quiet)
    with guard(debug):
        saved = load_saved(plan, scenario, force)
        files = export_files(saved.scenario, saved.document, plan, fmt, task, top)
        folder = output_folder(output, f"{saved.scenario.name}-{fmt}")
        paths = write_files(Path(folder), {n: (n, data) for n, data in files.items()})
    warn(saved.warnings)
    if not quiet:
        grasps = sum(1 for n in paths if n.endswith(".npy")) if fmt == "dexgraspbench" else None
        what = f"{grasps} grasp files and joints.json" if grasps is not None else "grasps.yaml"
        err_console().print(f"wrote {what} into {folder}")
