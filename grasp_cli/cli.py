"""The ``grasp`` command line: parse options, delegate to the library, render the outcome."""

from __future__ import annotations

import enum
import logging
import signal
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any, NoReturn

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
err = Console(stderr=True, soft_wrap=True)  # messages name paths: never wrap them


#: the classic metrics (metrics.METRICS), named here so that --help needs no numerical import
METRIC_HELP = (
    "Also compute this classic metric for every grasp (repeatable): epsilon_l1, epsilon_linf "
    "(Ferrari–Canny ε: the largest ball about the origin in the wrench space of unit contact "
    "forces, summed or each at most 1; epsilon_linf takes about a second a grasp), volume (of the "
    "L1 wrench space), min_singular (of the grasp matrix). In plan.json / score.json under "
    "metrics, and as metric_NAME columns."
)
MetricOption = Annotated[list[str] | None, typer.Option("--metric", "-m", help=METRIC_HELP)]
TorqueOption = Annotated[
    float | None,
    typer.Option(
        "--torque-length",
        min=0.0,
        help="The metrics' torque scale, a length: moments are divided by it (default: the "
        "largest distance from the object frame's origin to the object; stated in the report).",
    ),
]


class Protocol(enum.StrEnum):
    """How grasp verify tests a grasp."""

    tasks = "tasks"
    pulls = "pulls"


class Rank(enum.StrEnum):
    """What grasp verify --top ranks by."""

    quality = "quality"
    robust = "robust"


def _print_version(value: bool) -> None:
    """--version: acts while the options are parsed, so no command is needed."""
    if value:
        typer.echo(f"grasp {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option(
            "--version", help="Print the version and exit.", is_eager=True, callback=_print_version
        ),
    ] = False,
) -> None:
    """The options before a command."""


@app.command("plan")
def plan_command(
    scenario: Annotated[Path, typer.Argument(help="The scenario file (YAML).", show_default=False)],
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="Folder for the reports (default: grasp-out/NAME)."),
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
    plot: Annotated[
        bool,
        typer.Option("--plot", help="Also draw each task's optimum (optimal-TASK.png)."),
    ] = False,
    robust: Annotated[
        bool,
        typer.Option(
            "--robust",
            help="Also score every grasp at perturbed hand poses (fingers closed again at "
            "each) and report its robust quality, the worst Q over them, and each task's "
            "robust optimum. The scenario's robustness section sets the perturbations (and "
            "asks for this by itself); without it: 1 % of the object's size, 0.02 rad, 24 "
            "samples.",
        ),
    ] = False,
    verify: Annotated[
        bool,
        typer.Option(
            "--verify",
            help="Then test each task's optimum under its task in the MuJoCo simulator "
            "(verify.json, verify.csv; see grasp verify).",
        ),
    ] = False,
    yes: Annotated[
        bool,
        typer.Option(
            "--yes",
            "-y",
            help="Plan even when the estimate says it will take long "
            "(over 10 min) or need much memory (over 8 GiB).",
        ),
    ] = False,
    metric: MetricOption = None,
    torque_length: TorqueOption = None,
    quiet: Annotated[bool, typer.Option("-q", "--quiet", help="No progress, no table.")] = False,
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks and debug logs.")] = False,
) -> None:
    """Find every feasible grasp, score it for each task, pick each task's optimum.

    Writes [bold]plan.json[/] (every grasp: placement, joints, the hand's
    pose and every joint's value, contacts, quality per task; each task's
    optimum) and [bold]grasps.csv[/] (one row per grasp) into the output folder.
    Grasps where a link of the hand would pass through the object (or
    through another finger) are ruled out and counted.

    Example: [cyan]grasp plan scenarios/bulb.yaml -o out/bulb[/]
    """
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning import budget
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.report import write_plan
    from grasp_cli.terminal import ProgressView, summary

    _logging(debug, quiet)
    console = Console()
    started = time.perf_counter()
    with _guard(debug):
        scn = load_scenario(scenario)
        problem = build_problem(scn, coupling_tolerance, robust=robust)
        budget.check(problem, yes)
        with ProgressView(console, enabled=not quiet and console.is_terminal) as progress:
            result = plan(
                problem,
                best_only=best_only,
                progress=_Checked(progress),
                metrics=tuple(metric or ()),
                torque_length=torque_length,
            )
        folder = output if output is not None else Path("grasp-out") / scn.name
        _check_interrupt()
        paths = write_plan(result, folder)
        if plot:
            from grasp_cli.picture import draw_optima

            for task, png in draw_optima(result, folder).items():
                paths[f"picture {task}"] = png
    if not quiet:
        for item in summary(
            result, {k: str(v) for k, v in paths.items()}, time.perf_counter() - started
        ):
            console.print(item)
    if verify and result.has_optimum:
        _verify(
            str(paths["plan"]),
            str(scenario),
            output=str(folder),
            plot=plot,
            quiet=quiet,
            debug=debug,
            own_task=True,
        )
    if not result.has_optimum:
        err.print(
            "[yellow]No feasible grasp balances any task[/] (the report says what was tried)."
        )
        raise typer.Exit(1)


@app.command("score")
def score_command(
    grasps: Annotated[
        Path,
        typer.Argument(
            help="A plan.json, or a grasps file (YAML/JSON) of contacts.", show_default=False
        ),
    ],
    scenario: Annotated[
        Path, typer.Option("--scenario", "-s", help="The scenario whose tasks and friction apply.")
    ],
    task: Annotated[
        list[str] | None, typer.Option("--task", "-t", help="Score only this task (repeatable).")
    ] = None,
    grasp: Annotated[
        list[str] | None,
        typer.Option("--grasp", "-g", help="Score only this grasp id (repeatable)."),
    ] = None,
    optimal: Annotated[
        bool,
        typer.Option("--optimal", help="Only the grasps a plan.json names as a task's optimum."),
    ] = False,
    detail: Annotated[
        bool,
        typer.Option(
            "--detail",
            help="Add where σ peaks, the contact forces there and which contacts limit the grasp.",
        ),
    ] = False,
    force: Annotated[
        bool, typer.Option("--force", help="Score even if the grasps came from another scenario.")
    ] = False,
    output: Annotated[
        Path | None,
        typer.Option(
            "-o", "--output", help="Folder for score.json and score.csv (default: grasp-out/NAME)."
        ),
    ] = None,
    metric: MetricOption = None,
    torque_length: TorqueOption = None,
    quiet: Annotated[bool, typer.Option("-q", "--quiet", help="No table.")] = False,
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks and debug logs.")] = False,
) -> None:
    """Score saved grasps for a scenario's tasks: a quality per grasp and task.

    The cross comparison of a plan's optima (each optimum under every task):
    [cyan]grasp score grasp-out/bulb/plan.json -s scenarios/bulb.yaml --optimal[/]
    """
    from grasp_cli.commands.score import score_file
    from grasp_cli.terminal import score_summary

    _logging(debug)
    with _guard(debug):
        run = score_file(
            str(grasps),
            str(scenario),
            task or [],
            grasp or [],
            optimal,
            detail,
            force,
            None if output is None else str(output),
            tuple(metric or ()),
            torque_length,
        )
    for warning in run.warnings:
        err.print(f"warning: {warning}", style="yellow", highlight=False, markup=False)
    if not quiet:
        for item in score_summary(run.document, run.paths):
            Console().print(item)


@app.command("verify")
def verify_command(
    grasps: Annotated[
        Path, typer.Argument(help="A plan.json (grasps with their hand poses).", show_default=False)
    ],
    scenario: Annotated[
        Path, typer.Option("--scenario", "-s", help="The scenario the plan was made for.")
    ],
    task: Annotated[
        list[str] | None, typer.Option("--task", "-t", help="Only this task (repeatable).")
    ] = None,
    grasp: Annotated[
        list[str] | None,
        typer.Option("--grasp", "-g", help="Only this grasp id (repeatable)."),
    ] = None,
    optimal: Annotated[
        bool,
        typer.Option("--optimal", help="Only the grasps the plan names as a task's optimum."),
    ] = False,
    force: Annotated[
        bool, typer.Option("--force", help="Verify even if the plan came from another scenario.")
    ] = False,
    output: Annotated[
        Path | None,
        typer.Option(
            "-o",
            "--output",
            help="Folder for verify.json and verify.csv (default: grasp-out/NAME).",
        ),
    ] = None,
    plot: Annotated[
        bool,
        typer.Option(
            "--plot",
            help="Also draw each trial: the object's motion at each sample beside the planned σ "
            "(verify-GRASP-TASK.png).",
        ),
    ] = False,
    protocol: Annotated[
        Protocol,
        typer.Option(
            "--protocol",
            help="tasks: under the scenario's tasks (below). pulls: DexGraspBench's force-"
            "closure test, to compare with a peer: no gravity, every joint on a position servo "
            "squeezing the grasp's own grip, then six pulls of 10 × the mass (0.1 kg) along "
            "±x, ±y, ±z; held when the object moves < 5 cm and turns < 15° (the scenario's "
            "simulation.pulls sets all of it).",
        ),
    ] = Protocol.tasks,
    top: Annotated[
        int | None,
        typer.Option(
            "--top",
            min=1,
            help="Only each task's N best grasps that balance it (with --task: that task's).",
        ),
    ] = None,
    by: Annotated[
        Rank,
        typer.Option("--by", help="What --top ranks by: the plan's Q or its robust quality."),
    ] = Rank.quality,
    quiet: Annotated[bool, typer.Option("-q", "--quiet", help="No progress, no table.")] = False,
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks and debug logs.")] = False,
) -> None:
    """Test planned grasps in the MuJoCo physics simulator under their tasks.

    The object is free, the hand fixed at the planned pose; each finger
    (and the palm) closes on a servo whose force is capped so that no
    contact presses harder than its force limit. After the grip settles,
    the task's wrenches are applied to the object one sample (or box
    vertex) after another, slowly enough to be static. A grasp is [bold]held[/]
    when the object moves less than [cyan]simulation.displacement[/] of its
    size and turns less than [cyan]simulation.rotation[/] (the scenario's
    [cyan]simulation[/] section; object.mass or object.density sets the mass).

    The cross check of a plan's optima (each optimum under every task):
    [cyan]grasp verify grasp-out/bulb/plan.json -s scenarios/bulb.yaml --optimal[/]

    A peer's test of the ten most robust grasps (a plan made with --robust):
    [cyan]grasp verify plan.json -s mug.yaml --protocol pulls --top 10 --by robust[/]
    """
    _logging(debug, quiet)
    _verify(
        str(grasps),
        str(scenario),
        tasks=task or [],
        grasp_ids=grasp or [],
        optimal=optimal,
        force=force,
        output=None if output is None else str(output),
        plot=plot,
        quiet=quiet,
        debug=debug,
        protocol=protocol.value,
        top=top,
        rank=by.value,
    )


def _verify(
    grasps: str,
    scenario: str,
    *,
    tasks: list[str] | None = None,
    grasp_ids: list[str] | None = None,
    optimal: bool = False,
    force: bool = False,
    output: str | None = None,
    plot: bool = False,
    quiet: bool = False,
    debug: bool = False,
    own_task: bool = False,
    protocol: str = "tasks",
    top: int | None = None,
    rank: str = "quality",
) -> None:
    from grasp_cli.sim.verify import verify_file
    from grasp_cli.terminal import ProgressView, verify_summary

    console = Console()
    with (
        _guard(debug),
        ProgressView(console, enabled=not quiet and console.is_terminal) as progress,
    ):
        run = verify_file(
            grasps,
            scenario,
            tasks or [],
            grasp_ids or [],
            optimal,
            force,
            output,
            own_task,
            _Checked(progress),
            plot,
            protocol,
            top,
            rank,
        )
    for warning in run.warnings:
        err.print(f"warning: {warning}", style="yellow", highlight=False, markup=False)
    if not quiet:
        for item in verify_summary(run.document, run.paths):
            console.print(item)


@app.command("batch")
def batch_command(
    batch: Annotated[
        Path,
        typer.Argument(
            help="The batch file (YAML): a template scenario and the mesh files.",
            show_default=False,
        ),
    ],
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="Folder for the results (default: grasp-out/NAME)."),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers",
            "-w",
            min=1,
            help="Worker processes on this machine (default: one per core).",
        ),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            help="Plan on a Dask cluster instead: its scheduler's address (tcp://HOST:8786) or "
            "scheduler file. Workers need grasp installed and the meshes at the same paths; "
            "results come back here.",
        ),
    ] = None,
    force: Annotated[
        bool, typer.Option("--force", help="Plan every object again, even those already done.")
    ] = False,
    best_only: Annotated[
        bool,
        typer.Option(
            "--best-only", help="Only find each task's optimum (as grasp plan --best-only)."
        ),
    ] = False,
    yes: Annotated[
        bool,
        typer.Option("--yes", "-y", help="Plan objects whose estimate says they are large."),
    ] = False,
    quiet: Annotated[bool, typer.Option("-q", "--quiet", help="No progress, no table.")] = False,
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks and debug logs.")] = False,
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
    from grasp_cli.batch.run import run_batch
    from grasp_cli.batch.spec import load_batch
    from grasp_cli.parallel import available_cores
    from grasp_cli.terminal import BatchProgressView, batch_summary

    _logging(debug, quiet)
    console = Console()
    with _guard(debug):
        loaded = load_batch(batch)
        folder = output if output is not None else Path("grasp-out") / batch.stem
        bar = not quiet and console.is_terminal  # else a line per object, unless quiet
        with BatchProgressView(console, enabled=bar) as progress:
            run = run_batch(
                loaded,
                folder,
                workers=workers or available_cores(),
                scheduler=scheduler,
                force=force,
                best_only=best_only,
                go_on=yes,
                progress=progress if bar else None,
            )
    if not quiet:
        paths = {k: str(v) for k, v in run.paths.items()}
        for item in batch_summary(run.records, run.resumed, run.seconds, paths):
            console.print(item)
    if run.interrupted:
        err.print(
            "interrupted: finished objects are in place; run the same command again to resume",
            style="yellow",
        )
        raise typer.Exit(130)
    if any(r["status"] != "planned" for r in run.records):
        raise typer.Exit(1)


@app.command("show")
def show_command(
    grasps: Annotated[
        Path, typer.Argument(help="A plan.json or a grasps file.", show_default=False)
    ],
    scenario: Annotated[Path, typer.Option("--scenario", "-s", help="The scenario.")],
    output: Annotated[
        Path, typer.Option("-o", "--output", help="The PNG to write (a .glb is written beside it).")
    ],
    grasp: Annotated[
        str | None,
        typer.Option(
            "--grasp",
            "-g",
            help="Grasp id (default: the task's optimum in a plan, else the first grasp).",
        ),
    ] = None,
    task: Annotated[
        str | None, typer.Option("--task", "-t", help="Task (default: the first).")
    ] = None,
    force: Annotated[
        bool, typer.Option("--force", help="Draw even if the grasps came from another scenario.")
    ] = False,
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks.")] = False,
) -> None:
    """Draw a grasp beside σ over a task (PNG), and write a 3D scene of it (GLB).

    The picture shows the object, the fingertips, the hand's link bodies at
    the planned pose, the palm and fingers, the contact normals and the
    contact forces where σ peaks; any glTF viewer opens the scene.

    Example: [cyan]grasp show grasp-out/bulb/plan.json -s scenarios/bulb.yaml -t b -o b.png[/]
    """
    from grasp_cli.picture import show_file

    _logging(debug)
    with _guard(debug):
        paths = show_file(str(grasps), str(scenario), grasp, task, str(output), force)
    typer.echo("wrote " + "  ".join(str(p) for p in paths))


#: the hand's palm link in a URDF, for grasp hand and grasp init
RootOption = Annotated[
    str | None,
    typer.Option("--root", help="The hand's palm link (default: the link above every fingertip)."),
]


@app.command("hand")
def hand_command(
    urdf: Annotated[Path, typer.Argument(help="The hand's URDF file.", show_default=False)],
    root: RootOption = None,
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks.")] = False,
) -> None:
    """Print what the tool finds in a URDF hand: its links, each finger and what its joints do.

    A fingertip is a link with collision geometry and nothing solid below it; a finger is the
    chain of joints from the root to it. Its closing joints bend it toward the palm's normal, the
    others are held; mimic joints follow the URDF. The palm's normal and a hand frame are found
    from the geometry. [cyan]grasp init[/] writes all of it as a scenario.

    Example: [cyan]grasp hand scenarios/hands/allegro/allegro_hand_right.urdf[/]
    """
    from grasp_cli.hand.anatomy import analyse
    from grasp_cli.terminal import hand_summary

    _logging(debug)
    with _guard(debug):
        hand = analyse(urdf, root)
    console = Console()
    for item in hand_summary(hand):
        console.print(item)


@app.command("init")
def init_command(
    scenario: Annotated[
        Path, typer.Argument(help="The scenario file to write (.yaml).", show_default=False)
    ],
    hand: Annotated[Path, typer.Option("--hand", help="The hand's URDF file.", show_default=False)],
    mesh: Annotated[
        Path,
        typer.Option(
            "--object", help="The object's mesh file (STL, OBJ, PLY, GLB).", show_default=False
        ),
    ],
    root: RootOption = None,
    force: Annotated[bool, typer.Option("--force", help="Replace the file if it exists.")] = False,
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks.")] = False,
) -> None:
    """Write a complete, commented scenario for a URDF hand and an object mesh, ready to plan.

    The hand section is what [cyan]grasp hand[/] prints; the object is the mesh split into convex
    pieces, its units guessed from its size; placements go by the object's outward normal at
    standoffs sized to the fingers' reach; one task holds the object against its weight. Every
    guess is a comment marked GUESS. The file is checked before it is written.

    Example: [cyan]grasp init can.yaml --hand hands/allegro/allegro_hand_right.urdf --object
    meshes/can.obj[/], then [cyan]grasp plan can.yaml[/]
    """
    from grasp_cli.commands.init import init_scenario

    _logging(debug)
    with _guard(debug):
        init_scenario(scenario, hand, mesh, root, force)
    typer.echo(f"wrote {scenario}: check the lines marked GUESS, then: grasp plan {scenario}")


@app.command("schema")
def schema_command(
    output: Annotated[
        Path, typer.Option("-o", "--output", help="Folder for the schema files.")
    ] = Path("schemas"),
) -> None:
    """Write the JSON Schemas of scenario and grasps files (for editors and validators).

    Shipped scenarios start with the line
    [cyan]# yaml-language-server: $schema=../schemas/scenario.schema.json[/]
    so YAML editors validate and complete them.
    """
    from grasp_cli.commands.schema import write_schemas

    for path in write_schemas(output):
        typer.echo(f"wrote {path}")


@app.command("validate")
def validate_command(
    scenario: Annotated[Path, typer.Argument(help="The scenario file (YAML).", show_default=False)],
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks.")] = False,
) -> None:
    """Check a scenario and print what it describes, without planning."""
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.terminal import describe

    with _guard(debug):
        scn = load_scenario(scenario)
        problem = build_problem(scn)
    for item in describe(scn, problem):
        Console().print(item)


def _logging(debug: bool, quiet: bool = False) -> None:
    """Warnings (or everything, with --debug) to stderr; and, unless quiet, the progress lines
    of long steps that have no bar (a mesh decomposition), terminal or log file alike."""
    logging.basicConfig(
        level=logging.DEBUG if debug else logging.WARNING, format="%(name)s: %(message)s"
    )
    progress = logging.getLogger("grasp.progress")
    progress.propagate = False
    progress.handlers.clear()
    progress.setLevel(logging.WARNING if quiet else logging.INFO)
    if not quiet:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("%(message)s"))
        progress.addHandler(handler)


@contextmanager
def _guard(debug: bool) -> Iterator[None]:
    """Turn every failure inside a command into a message and an exit code."""
    try:
        yield
    except KeyboardInterrupt:
        err.print("interrupted: reports already in place were left as they were", style="yellow")
        raise typer.Exit(130) from None
    except (typer.Exit, typer.Abort):
        raise
    except Exception as exc:
        _fail(exc, debug)


def _fail(exc: Exception, debug: bool) -> NoReturn:
    """Report a failure without a traceback (unless --debug) and exit with its code:
    2 for bad input (or a file that cannot be read or written), 3 for an internal failure."""
    if debug:
        raise exc
    if isinstance(exc, GraspError):
        message, code = str(exc), exc.exit_code
    elif isinstance(exc, OSError):
        where = f" {exc.filename}" if exc.filename else ""
        message, code = f"cannot access{where}: {exc.strerror or exc}", 2
    else:
        message = (
            f"internal error ({type(exc).__name__}: {exc}); this is a bug in grasp: rerun with "
            "--debug for the traceback and report it"
        )
        code = 3
    err.print(f"error: {message}", highlight=False, markup=False, style="red")
    raise typer.Exit(code)


_interrupted = False


def _terminate(signum: int, frame: object) -> None:
    """Ctrl-C and SIGTERM: unwind (so temporary files are removed), and remember it, since a
    KeyboardInterrupt raised while a finaliser runs is printed and dropped by Python; the
    command checks again before it writes anything."""
    global _interrupted
    _interrupted = True
    raise KeyboardInterrupt


def _check_interrupt() -> None:
    """Raise the interruption a finaliser swallowed, if any (before reports are written)."""
    if _interrupted:
        raise KeyboardInterrupt


def _unraisable(info: Any) -> None:
    """An interruption that landed in a finaliser is kept for :func:`_check_interrupt` (not
    printed as an ignored exception); anything else goes to Python's own hook."""
    if isinstance(info.exc_value, KeyboardInterrupt):
        return
    sys.__unraisablehook__(info)


class _Checked:
    """Planner progress that also raises an interruption a finaliser swallowed."""

    def __init__(self, inner: Any) -> None:
        self._inner = inner

    def start(self, phase: str, total: int) -> None:
        _check_interrupt()
        self._inner.start(phase, total)

    def advance(self, amount: int = 1) -> None:
        _check_interrupt()
        self._inner.advance(amount)


def main() -> None:
    """Console-script entry point."""
    sys.unraisablehook = _unraisable
    signal.signal(signal.SIGTERM, _terminate)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _terminate)
    try:
        app()
    except KeyboardInterrupt:
        err.print("interrupted: reports already in place were left as they were", style="yellow")
        raise SystemExit(130) from None
