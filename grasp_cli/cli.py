"""The ``grasp`` command line: parse options, delegate to the library, render the outcome."""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from grasp_cli import __version__
from grasp_cli.errors import GraspError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    rich_markup_mode="rich",
    help=(
        "Plan task-oriented grasps for a robot hand on an object made of convex parts.\n\n"
        "A scenario file (YAML) describes the object, the hand, friction, where the palm may be "
        "placed and the tasks (wrenches to resist). [bold]grasp plan[/] finds every grasp the hand "
        "can make, scores each for every task (the largest contact force needed, relative to its "
        "limit: smaller is better, above 1 exceeds a limit) and picks the optimum per task."
    ),
)
err = Console(stderr=True)


@app.callback()
def _root(
    version: Annotated[
        bool, typer.Option("--version", help="Print the version and exit.", is_eager=True)
    ] = False,
) -> None:
    if version:
        typer.echo(f"grasp {__version__}")
        raise typer.Exit()


@app.command("plan")
def plan_command(
    scenario: Annotated[Path, typer.Argument(help="The scenario file (YAML).", show_default=False)],
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="Folder for the reports [default: grasp-out/NAME]."),
    ] = None,
    best_only: Annotated[
        bool,
        typer.Option(
            "--best-only",
            help="Only find each task's optimum: grasps that provably cannot beat it are reported "
            "with a lower bound instead of their full quality (faster on large grids).",
        ),
    ] = False,
    coupling_tolerance: Annotated[
        float | None,
        typer.Option(
            "--coupling-tolerance",
            min=0.0,
            help="Override the scenario's coupling tolerance (how far the fingers' β may be from "
            "the coupling equalities).",
        ),
    ] = None,
    quiet: Annotated[bool, typer.Option("-q", "--quiet", help="No progress, no table.")] = False,
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks and debug logs.")] = False,
) -> None:
    """Find every feasible grasp, score it for each task, pick each task's optimum.

    Writes [bold]plan.json[/] (every grasp: placement, joints, contacts, quality per task; each
    task's optimum) and [bold]grasps.csv[/] (one row per grasp) into the output folder.

    Example: [cyan]grasp plan scenarios/bulb.yaml -o out/bulb[/]
    """
    from grasp_cli.planner import plan
    from grasp_cli.problem import build_problem
    from grasp_cli.report import write_plan
    from grasp_cli.scenario import load_scenario
    from grasp_cli.view import ProgressView, summary

    _logging(debug)
    console = Console()
    started = time.perf_counter()
    try:
        scn = load_scenario(scenario)
        problem = build_problem(scn, coupling_tolerance)
        with ProgressView(console, enabled=not quiet and console.is_terminal) as progress:
            result = plan(problem, best_only=best_only, progress=progress)
        folder = output if output is not None else Path("grasp-out") / scn.name
        paths = write_plan(result, folder)
    except GraspError as exc:
        _fail(exc, debug)
    if not quiet:
        for item in summary(
            result, {k: str(v) for k, v in paths.items()}, time.perf_counter() - started
        ):
            console.print(item)
    nothing = not result.grasps or all(s.optimal is None for s in result.selections.values())
    if nothing:
        err.print(
            "[yellow]No feasible grasp balances any task[/] (the report says what was tried)."
        )
        raise typer.Exit(1)


def _logging(debug: bool) -> None:
    logging.basicConfig(
        level=logging.DEBUG if debug else logging.WARNING, format="%(name)s: %(message)s"
    )


def _fail(exc: GraspError, debug: bool) -> None:
    if debug:
        raise exc
    err.print(f"error: {exc}", highlight=False, markup=False, style="red")
    raise typer.Exit(exc.exit_code)


def main() -> None:
    """Console-script entry point."""
    app()
