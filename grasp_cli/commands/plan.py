"""``grasp plan``: every feasible grasp of a scenario, scored for each task, each task's optimum;
the reports, the optional pictures and the optional check in the simulator."""

from __future__ import annotations

import time
from pathlib import Path

import typer

from grasp_cli.commands.session import (
    Checked,
    caught_warnings,
    check_interrupt,
    configure_logging,
    err_console,
    guard,
    inputs_loaded,
    output_folder,
    progress_view,
    shown,
)


def run(
    scenario: Path,
    output: Path | None,
    *,
    best_only: bool = False,
    coupling_tolerance: float | None = None,
    plot: bool = False,
    robust: bool = False,
    verify: bool = False,
    view: bool = False,
    yes: bool = False,
    metrics: tuple[str, ...] = (),
    torque_length: float | None = None,
    quiet: bool = False,
    debug: bool = False,
) -> None:
    """The whole of ``grasp plan``; exits 1 when no grasp balances any task.

    With ``verify``, each task's optimum is then tried in the simulator under its task, and with
    ``view`` the page of every grasp is written beside plan.json, both from the plan in memory
    (the problem is not built again).
    """
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning import budget
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.report import write_plan

    configure_logging(debug, quiet)
    started = time.perf_counter()
    with guard(debug), caught_warnings(quiet) as warnings:
        scn = load_scenario(scenario)
        folder = output_folder(output, scn.name)
        inputs_loaded()  # before the problem: a new mesh's decomposition may take minutes
        problem = build_problem(scn, coupling_tolerance, robust=robust)
        budget.check(problem, yes)
        with progress_view(quiet) as progress:
            result = plan(
                problem,
                best_only=best_only,
                progress=Checked(progress),
                metrics=metrics,
                torque_length=torque_length,
            )
        result.warnings = list(warnings)
        check_interrupt()
        paths = write_plan(result, folder)
        if plot:
            from grasp_cli.picture import draw_optima

            for task, png in draw_optima(result, folder).items():
                paths[f"picture {task}"] = png
    if not quiet:
        from rich.console import Console

        from grasp_cli.terminal import summary

        console = Console()
        for item in summary(result, shown(paths), time.perf_counter() - started):
            console.print(item)
    if view and result.grasps:
        from grasp_cli.commands import view as viewing

        viewing.run_plan(result, scn, paths["plan"], quiet=quiet, debug=debug)
    if verify and result.has_optimum:
        from grasp_cli.commands import verify as verifying

        verifying.run_plan(result, scn, paths["plan"], folder, plot=plot, quiet=quiet, debug=debug)
    if not result.has_optimum:
        err_console().print(
            "[yellow]No feasible grasp balances any task[/] (the report says what was tried)."
        )
        raise typer.Exit(1)
