"""The ``grasp`` command line: the commands and their options (the options' types and help in
:mod:`grasp_cli.options`); each command's work is in :mod:`grasp_cli.commands`."""

from __future__ import annotations

import typer

from grasp_cli import help_text
from grasp_cli import options as o
from grasp_cli.commands import session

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


@app.callback()
def _root(version: o.Version = False) -> None:
    """The options before a command."""


@app.command("plan")
def plan(
    scenario: o.Scenario,
    output: o.PlanOutput = None,
    best_only: o.BestOnly = False,
    coupling_tolerance: o.CouplingTolerance = None,
    plot: o.PlanPlot = False,
    robust: o.Robust = False,
    verify: o.Verify = False,
    view: o.PlanView = False,
    yes: o.Yes = False,
    metric: o.Metric = None,
    torque_length: o.TorqueLength = None,
    quiet: o.Quiet = False,
    debug: o.Debug = False,
) -> None:
    """Find every feasible grasp, score it for each task, pick each task's optimum.

    Writes [bold]plan.json[/] (every grasp: placement, joints, the hand's
    pose and every joint's value, contacts, quality per task; each task's
    optimum) and [bold]grasps.csv[/] (one row per grasp) into the output folder.
    Grasps where a link of the hand would pass through the object (or
    through another finger) are ruled out and counted.

    Example: [cyan]grasp plan scenarios/bulb.yaml -o out/bulb[/]
    """
    from grasp_cli.commands import plan as command

    command.run(
        scenario, output, best_only=best_only, coupling_tolerance=coupling_tolerance, plot=plot,
        robust=robust, verify=verify, view=view, yes=yes, metrics=tuple(metric or ()),
        torque_length=torque_length, quiet=quiet, debug=debug,
    )  # fmt: skip


@app.command("score")
def score(
    grasps: o.SavedGrasps,
    scenario: o.ScenarioOption,
    task: o.Tasks = None,
    grasp: o.Grasps = None,
    optimal: o.Optimal = False,
    detail: o.Detail = False,
    force: o.Force = False,
    output: o.ScoreOutput = None,
    metric: o.Metric = None,
    torque_length: o.TorqueLength = None,
    quiet: o.QuietTable = False,
    debug: o.Debug = False,
) -> None:
    """Score saved grasps for a scenario's tasks: a quality per grasp and task.

    The cross comparison of a plan's optima (each optimum under every task):
    [cyan]grasp score grasp-out/bulb/plan.json -s scenarios/bulb.yaml --optimal[/]
    """
    from grasp_cli.commands import score as command

    command.run(
        str(grasps), str(scenario), tasks=task or [], grasp_ids=grasp or [], optimal=optimal,
        detail=detail, force=force, output=None if output is None else str(output),
        metrics=tuple(metric or ()), torque_length=torque_length, quiet=quiet, debug=debug,
    )  # fmt: skip


@app.command("verify", help=o.VERIFY_HELP)
def verify(
    grasps: o.Planned,
    scenario: o.ScenarioOption,
    task: o.Tasks = None,
    grasp: o.Grasps = None,
    optimal: o.Optimal = False,
    force: o.Force = False,
    output: o.VerifyOutput = None,
    plot: o.TrialPlot = False,
    protocol: o.ProtocolOption = o.Protocol.tasks,
    top: o.Top = None,
    by: o.By = o.Rank.quality,
    quiet: o.Quiet = False,
    debug: o.Debug = False,
) -> None:
    from grasp_cli.commands import verify as command

    command.run(
        str(grasps), str(scenario), tasks=task or [], grasp_ids=grasp or [], optimal=optimal,
        force=force, output=None if output is None else str(output), plot=plot,
        protocol=protocol.value, top=top, rank=by.value, quiet=quiet, debug=debug,
    )  # fmt: skip


@app.command("export", help=o.EXPORT_HELP)
def export(
    plan: o.Planned,
    scenario: o.ScenarioOption,
    fmt: o.Format,
    task: o.ExportTask = None,
    top: o.ExportTop = None,
    output: o.ExportOutput = None,
    force: o.Force = False,
    quiet: o.Quiet = False,
    debug: o.Debug = False,
) -> None:
    from grasp_cli.commands import export as command

    command.run(
        str(plan), str(scenario), fmt.value, task=task, top=top,
        output=None if output is None else str(output), force=force, quiet=quiet, debug=debug,
    )  # fmt: skip


@app.command("batch")
def batch(
    batch: o.Batch,
    output: o.BatchOutput = None,
    workers: o.Workers = None,
    scheduler: o.Scheduler = None,
    force: o.Again = False,
    best_only: o.BatchBestOnly = False,
    yes: o.BatchYes = False,
    quiet: o.Quiet = False,
    debug: o.Debug = False,
) -> None:
    """Plan one hand and task set on every mesh of a folder: the template scenario with its
    object replaced by each mesh in turn.

    Writes [bold]OUT/OBJECT/[/] (plan.json and grasps.csv as grasp plan writes them, the
    object's scenario.yaml, its record object.json) and [bold]summary.csv[/] and
    [bold]summary.json[/] (one row per object: status, feasible grasps, each task's optimum,
    times). Run it again to resume: objects done with the same template, settings and mesh
    content are skipped. A mesh that fails is recorded and the rest go on. Exit status 0 when
    every object planned, 1 when some found no grasp or failed, 2 for a bad batch file.

    Example: [cyan]grasp batch parts.yaml -o out/parts[/]; on a cluster:
    [cyan]grasp batch parts.yaml -o out/parts --scheduler tcp://head:8786[/]
    """
    from grasp_cli.commands import batch as command

    command.run(
        batch, output, workers=workers, scheduler=scheduler, force=force, best_only=best_only,
        yes=yes, quiet=quiet, debug=debug,
    )  # fmt: skip


@app.command("show")
def show(
    grasps: o.ShowGrasps,
    scenario: o.ShowScenario,
    output: o.Picture,
    grasp: o.ShowGrasp = None,
    task: o.ShowTask = None,
    force: o.Force = False,
    debug: o.Tracebacks = False,
) -> None:
    """Draw a grasp beside σ over a task (PNG), and write a 3D scene of it (GLB).

    The picture shows the object, the fingertips, the hand's link bodies at
    the planned pose, the palm and fingers, the contact normals and the
    contact forces where σ peaks; any glTF viewer opens the scene.

    Example: [cyan]grasp show grasp-out/bulb/plan.json -s scenarios/bulb.yaml -t b -o b.png[/]
    """
    from grasp_cli.commands import show as command

    command.run(
        str(grasps), str(scenario), str(output), grasp=grasp, task=task, force=force, debug=debug
    )


@app.command("view")
def view(
    grasps: o.SavedGrasps,
    scenario: o.ShowScenario,
    output: o.Page = None,
    task: o.ViewTask = None,
    top: o.ViewTop = None,
    force: o.Force = False,
    quiet: o.Quiet = False,
    debug: o.Debug = False,
) -> None:
    """Write one HTML page of a plan that opens from disk in any browser, with no network:
    each grasp in 3D (object, hand, contacts, forces where σ peaks), the table of all grasps
    (sortable by task, filterable, ↑ ↓ to step), σ over the task; orbit, zoom, screenshot.

    Example: [cyan]grasp view grasp-out/mug/plan.json -s scenarios/mug.yaml[/]
    """
    from grasp_cli.commands import view as command

    out = None if output is None else str(output)
    command.run(
        str(grasps), str(scenario), out, task=task, top=top, force=force, quiet=quiet, debug=debug
    )


@app.command("hand")
def hand(urdf: o.Urdf, root: o.Root = None, debug: o.Tracebacks = False) -> None:
    """Print what the tool finds in a URDF hand: its links, each finger and what its joints do.

    A fingertip is a link with collision geometry and nothing solid below it; a finger is the
    chain of joints from the root to it. Its closing joints bend it toward the palm's normal, the
    others are held; mimic joints follow the URDF. The palm's normal and a hand frame are found
    from the geometry. [cyan]grasp init[/] writes all of it as a scenario.

    Example: [cyan]grasp hand scenarios/hands/allegro/allegro_hand_right.urdf[/]
    """
    from grasp_cli.commands import hand as command

    command.run(urdf, root, debug)


@app.command("init")
def init(
    scenario: o.NewScenario,
    hand: o.HandFile,
    mesh: o.ObjectMesh,
    root: o.Root = None,
    force: o.Replace = False,
    mass: o.ObjectMass = None,
    debug: o.Tracebacks = False,
) -> None:
    """Write a complete, commented scenario for a URDF hand and an object mesh, ready to plan.

    The hand section is what [cyan]grasp hand[/] prints; the object is the mesh split into convex
    pieces, its units guessed from its size; placements go by the object's outward normal and
    over its largest flat faces, at standoffs sized to the fingers' reach; a gripper whose jaws
    close together centres the object, and presses with its joints' effort; one task holds the
    object against its weight, the search refined around its best grasps. Every guess is marked
    GUESS. The file is checked, then the search timed here (the grid, and refining at most).

    Example: [cyan]grasp init can.yaml --hand hands/allegro/allegro_hand_right.urdf --object
    meshes/can.obj[/], then [cyan]grasp plan can.yaml[/]
    """
    from grasp_cli.commands import init as command

    command.run(scenario, hand, mesh, root, force, debug, mass)


@app.command("schema")
def schema(output: o.SchemaFolder = o.SCHEMAS) -> None:
    """Write the JSON Schemas of scenario and grasps files (for editors and validators).

    Shipped scenarios start with this line, so YAML editors validate and complete them:

    [cyan]# yaml-language-server: $schema=../schemas/scenario.schema.json[/]
    """
    from grasp_cli.commands import schema as command

    command.run(output)


@app.command("validate")
def validate(scenario: o.Scenario, debug: o.Tracebacks = False) -> None:
    """Check a scenario and print what it describes, without planning."""
    from grasp_cli.commands import validate as command

    command.run(scenario, debug)


help_text.reflow_commands(app)
help_text.show_flags_as_flags()


def main() -> None:
    """Console-script entry point."""
    session.install_handlers()
    try:
        with session.collection_after_start():
            app()
    except KeyboardInterrupt:
        session.err_console().print(session.INTERRUPTED, style="yellow")
        raise SystemExit(130) from None
