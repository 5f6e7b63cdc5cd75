"""``grasp view``: a plan's grasps in one self-contained HTML page (3D scene, table, σ)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from grasp_cli.commands.session import (
    Checked,
    configure_logging,
    guard,
    load_saved,
    progress_view,
    warn,
)
from grasp_cli.errors import InputError

if TYPE_CHECKING:
    from grasp_cli.model.grasps_file import GraspRecord, GraspsDocument
    from grasp_cli.model.scenario import Scenario
    from grasp_cli.planning.problem import Problem

#: a page over this size is not written unless the user keeps fewer grasps (--top) or says so
MAX_BYTES = 20 * 2**20


def run(
    grasps: str,
    scenario: str,
    output: str | None,
    *,
    task: str | None = None,
    top: int | None = None,
    force: bool = False,
    quiet: bool = False,
    debug: bool = False,
) -> None:
    """The whole of ``grasp view``: read the plan and the scenario, write the page."""
    from grasp_cli.planning.problem import build_problem

    configure_logging(debug, quiet)
    with guard(debug), progress_view(quiet) as progress:
        page = _target(output, grasps)
        saved = load_saved(grasps, scenario, force)
        problem = build_problem(saved.scenario)
        written = write_view(
            saved.scenario, problem, saved.document, grasps, page, task, top, progress
        )
    warn(saved.warnings)
    if not quiet:
        typer.echo(f"wrote {written}")


def run_plan(plan: Any, scn: Scenario, plan_path: Path, quiet: bool, debug: bool) -> None:
    """``grasp plan --view``: view.html beside plan.json, from the plan in memory."""
    from grasp_cli.model.grasps_file import GraspsDocument
    from grasp_cli.report import plan_document

    with guard(debug), progress_view(quiet) as progress:
        document = plan_document(plan)
        doc = GraspsDocument.model_validate(document)
        page = plan_path.with_name("view.html")
        written = write_view(scn, plan.problem, doc, str(plan_path), page, None, None, progress)
    if not quiet:
        typer.echo(f"wrote {written}")


def _target(output: str | None, grasps: str) -> Path:
    """The page's path: ``output``, else view.html beside the grasps file."""
    page = Path(output) if output else Path(grasps).with_name("view.html")
    if page.suffix.lower() not in (".html", ".htm"):
        raise InputError(f"-o must name an .html file, got {str(page)!r}")
    return page


def write_view(
    scn: Scenario,
    problem: Problem,
    doc: GraspsDocument,
    source: str,
    page: Path,
    task: str | None,
    top: int | None,
    progress: Any = None,
) -> Path:
    """Score the grasps kept (every one, or each task's ``top`` best), build the page and write
    it atomically; a page over MAX_BYTES is refused with what to do.

    Raises:
        InputError: for an unknown task, or a page that would be too large.
    """
    from grasp_cli.files import write_atomic
    from grasp_cli.planning.problem import select_tasks
    from grasp_cli.viewer.page import render
    from grasp_cli.viewer.scene import view_document

    tasks = select_tasks(problem.tasks, [task] if task else [], scn.source)
    if task:  # the chosen task first: the page sorts by it
        tasks = tasks + [t for t in problem.tasks if t.name != task]
    records = _kept(doc, [t.name for t in tasks], top, source)
    advance = None
    if progress is not None:
        checked = Checked(progress)
        checked.start("view", len(records))
        advance = checked.advance
    document = view_document(scn, problem, doc, records, source, tasks, advance)
    text = render(document)
    size = len(text.encode("utf-8"))
    if size > MAX_BYTES:
        raise InputError(
            f"the page for {len(records):,} grasps would be {size / 2**20:.1f} MiB (over "
            f"{MAX_BYTES // 2**20} MiB): keep each task's best with --top N"
        )
    write_atomic(page, text)
    return page


def _kept(doc: GraspsDocument, tasks: list[str], top: int | None, source: str) -> list[GraspRecord]:
    """Every grasp, or the union of each task's ``top`` best (by the plan's Q)."""
    from grasp_cli.model.grasps_file import best_records

    records = list(doc.grasps)
    if top is None:
        return records
    if not any(r.quality for r in records):
        raise InputError(f"{source} has no qualities to rank by (--top needs a plan.json)")
    return best_records(records, tasks, top, "quality", source)
