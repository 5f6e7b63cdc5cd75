"""``grasp verify``: planned grasps tested in the MuJoCo simulator, under their tasks or under the
pulls protocol; and the check of ``grasp plan --verify``, on the plan in memory."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.console import Console

from grasp_cli.commands.session import (
    Checked,
    ReportRun,
    configure_logging,
    guard,
    load_saved,
    output_folder,
    progress_view,
    shown,
    warn,
)
from grasp_cli.errors import InputError

if TYPE_CHECKING:
    from grasp_cli.model.grasps_file import GraspsDocument
    from grasp_cli.model.scenario import Scenario
    from grasp_cli.planning.planner import Plan
    from grasp_cli.planning.problem import Problem


def run(
    grasps: str,
    scenario: str,
    *,
    tasks: list[str],
    grasp_ids: list[str],
    optimal: bool = False,
    force: bool = False,
    output: str | None = None,
    plot: bool = False,
    protocol: str = "tasks",
    top: int | None = None,
    rank: str = "quality",
    quiet: bool = False,
    debug: bool = False,
) -> None:
    """The whole of ``grasp verify``: read, simulate, write, print the table."""
    from grasp_cli.planning.problem import build_problem

    configure_logging(debug, quiet)

    def work(progress: Any) -> ReportRun:
        if plot and protocol != "tasks":
            raise InputError(
                f"--plot draws the task trials; the {protocol} protocol has no pictures"
            )
        saved = load_saved(grasps, scenario, force)
        problem = build_problem(saved.scenario)
        if problem.hand.touch.links and protocol == "tasks":
            raise InputError(
                "the tasks protocol drives each finger by one capped actuator on its closing "
                "variable, which grasps whose links touch (hand.touch.links) no longer follow: "
                "verify them with --protocol pulls (a servo on every joint)"
            )
        found = verify_grasps(
            saved.scenario,
            problem,
            saved.document,
            grasps,
            tasks,
            grasp_ids,
            optimal,
            output,
            False,
            progress,
            plot,
            protocol,
            top,
            rank,
        )
        return ReportRun(found.document, found.paths, saved.warnings)

    _show(work, quiet, debug)


def run_plan(
    plan: Plan,
    scn: Scenario,
    plan_path: Path,
    folder: Path,
    *,
    plot: bool,
    quiet: bool,
    debug: bool,
) -> None:
    """``grasp plan --verify``: each task's optimum under its own task, from the plan and its
    problem in memory (``plan_path`` names the plan.json written from it)."""
    from grasp_cli.model.grasps_file import GraspsDocument
    from grasp_cli.report import plan_document

    def work(progress: Any) -> ReportRun:
        doc = GraspsDocument.model_validate(plan_document(plan))
        return verify_grasps(
            scn, plan.problem, doc, str(plan_path), [], [], True, str(folder), True, progress, plot
        )

    _show(work, quiet, debug)


def _show(work: Any, quiet: bool, debug: bool) -> None:
    """Run ``work`` with a progress bar, then print its warnings and table."""
    from grasp_cli.terminal import verify_summary

    with guard(debug), progress_view(quiet) as progress:
        found = work(Checked(progress))
    warn(found.warnings)
    if not quiet:
        console = Console()
        for item in verify_summary(found.document, found.paths):
            console.print(item)


def verify_grasps(
    scn: Scenario,
    problem: Problem,
    doc: GraspsDocument,
    grasps_path: str,
    tasks: list[str],
    grasp_ids: list[str],
    optimal_only: bool,
    output: str | None,
    own_task: bool = False,
    progress: Any = None,
    plot: bool = False,
    protocol: str = "tasks",
    top: int | None = None,
    rank: str = "quality",
) -> ReportRun:
    """Simulate and write. With ``own_task``, each grasp is tested only under the tasks it is
    the plan's optimum for; with ``plot``, a picture of each trial (``verify-GRASP-TASK.png``);
    ``protocol`` "pulls" runs the pulls protocol (:mod:`grasp_cli.sim.pulls`) instead of the
    tasks; ``top`` keeps each chosen task's ``top`` best grasps by ``rank`` ("quality" or
    "robust")."""
    from grasp_cli.model.grasps_file import best_records, select_grasps
    from grasp_cli.planning.problem import select_tasks
    from grasp_cli.quality.contacts import contact_sets
    from grasp_cli.quality.scoring import score
    from grasp_cli.sim import verify as sim
    from grasp_cli.sim.pieces import pieces_entry, simulated_problem
    from grasp_cli.sim.settings import sim_settings

    settings, units = sim_settings(scn)
    chosen = select_tasks(problem.tasks, tasks, scn.source)
    records = select_grasps(doc, grasps_path, optimal_only or own_task, grasp_ids)
    if top is not None:
        records = best_records(records, [t.name for t in chosen], top, rank, grasps_path)
    contacts = contact_sets(records, scn, grasps_path)
    cases = sim.grasp_cases(problem, records, contacts, grasps_path)
    planned, problem = problem, simulated_problem(problem, scn)

    def annotated(document: dict[str, Any]) -> dict[str, Any]:
        """The document with the simulated object's pieces."""
        document["settings"] |= pieces_entry(planned, problem, scn)
        return document

    stamp = {"name": scn.name, "fingerprint": scn.fingerprint()}
    folder = output_folder(output, scn.name)
    advance = progress.advance if progress is not None else (lambda n: None)
    if protocol == "pulls":
        if progress is not None:
            progress.start("pulls", len(cases))
        found = sim.verify_pulls(problem, cases, settings, advance)
        document = annotated(
            sim.pulls_document(cases, found, settings, stamp, Path(grasps_path).name)
        )
        return ReportRun(document, shown(sim.write_verify(document, folder)), [])
    if protocol == "lift":
        from grasp_cli.sim import lift

        if progress is not None:
            progress.start("lift", len(cases))
        lifted = lift.verify_lift(problem, cases, settings, advance)
        document = annotated(
            lift.lift_document(cases, lifted, settings, stamp, Path(grasps_path).name)
        )
        written = sim.write_verify(document, folder, lift.lift_table(document))
        return ReportRun(document, shown(written), [])
    optimum = {name: str(v.get("optimal")) for name, v in doc.tasks.items()}
    pairs = [
        (i, t)
        for i, case in enumerate(cases)
        for t in chosen
        if not own_task or optimum.get(t.name) == str(case.record.id)
    ]
    scored = score(contacts, chosen, detail=False)
    qualities = {(i, name): q for i, sc in enumerate(scored) for name, q in sc.quality.items()}
    if progress is not None:
        progress.start("verify", len(pairs))
    results, facts = sim.verify(problem, cases, pairs, settings, qualities, advance)
    document = annotated(
        sim.verify_document(results, settings, units, facts, stamp, Path(grasps_path).name)
    )
    paths = sim.write_verify(document, folder)
    if plot:
        from grasp_cli.sim.plot import draw_trial

        rows = {str(case.record.id): i for i, case in enumerate(cases)}
        kinds = {t.name: t.kind for t in chosen}
        for r in results:
            png = folder / f"verify-{sim.safe_name(str(r.grasp))}-{sim.safe_name(r.task)}.png"
            sigma = scored[rows[str(r.grasp)]].sigma[r.task]
            title = f"{scn.name}: grasp {r.grasp}, task {r.task}, Q = {r.quality:.4f}"
            draw_trial(png, title, r.trial, sigma, kinds[r.task])
            paths[f"picture {r.grasp} {r.task}"] = png
    return ReportRun(document, shown(paths), [])
