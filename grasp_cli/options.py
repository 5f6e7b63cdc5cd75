"""The command line's options: each with its type, bounds and help, shared by the commands that
take it (:mod:`grasp_cli.cli` declares the commands)."""

from __future__ import annotations

import enum
from pathlib import Path
from typing import Annotated, Any

import typer

from grasp_cli import __version__


def _print_version(value: bool) -> None:
    """--version: acts while the options are parsed, so no command is needed."""
    if value:
        typer.echo(f"grasp {__version__}")
        raise typer.Exit()


Version = Annotated[
    bool,
    typer.Option(
        "--version", help="Print the version and exit.", is_eager=True, callback=_print_version
    ),
]


def _output(what: str) -> Any:
    return typer.Option("-o", "--output", help=f"Folder for {what} (default: grasp-out/NAME).")


class Protocol(enum.StrEnum):
    """How grasp verify tests a grasp."""

    tasks = "tasks"
    pulls = "pulls"
    lift = "lift"


class Rank(enum.StrEnum):
    """What grasp verify --top ranks by."""

    quality = "quality"
    robust = "robust"


# shared by several commands
Scenario = Annotated[Path, typer.Argument(help="The scenario file (YAML).", show_default=False)]
ScenarioOption = Annotated[
    Path, typer.Option("--scenario", "-s", help="The scenario whose tasks and friction apply.")
]
SavedGrasps = Annotated[
    Path,
    typer.Argument(
        help="A plan.json, or a grasps file (YAML/JSON) of contacts.", show_default=False
    ),
]
Quiet = Annotated[bool, typer.Option("-q", "--quiet", help="No progress, no table.")]
Debug = Annotated[bool, typer.Option("--debug", help="Show tracebacks and debug logs.")]
Tasks = Annotated[
    list[str] | None, typer.Option("--task", "-t", help="Only this task (repeatable).")
]
Grasps = Annotated[
    list[str] | None, typer.Option("--grasp", "-g", help="Only this grasp id (repeatable).")
]
Optimal = Annotated[
    bool, typer.Option("--optimal", help="Only the grasps a plan.json names as a task's optimum.")
]
Force = Annotated[
    bool, typer.Option("--force", help="Go on even if the grasps came from another scenario.")
]
BestOnly = Annotated[
    bool,
    typer.Option(
        "--best-only",
        help="Only find each task's optimum: grasps that provably cannot beat it are reported "
        "with a lower bound instead of their full quality (faster on large grids).",
    ),
]
Metric = Annotated[
    list[str] | None,
    typer.Option(
        "--metric",
        "-m",
        help="Also compute this classic metric for every grasp (repeatable): epsilon_l1, "
        "epsilon_linf (Ferrari–Canny ε: the largest ball about the origin in the wrench space of "
        "unit contact forces, summed or each at most 1; epsilon_linf takes about a second a "
        "grasp), volume (of the L1 wrench space), min_singular (of the grasp matrix). In "
        "plan.json / score.json under metrics, and as metric_NAME columns.",
    ),
]
TorqueLength = Annotated[
    float | None,
    typer.Option(
        "--torque-length",
        min=0.0,
        help="The metrics' torque scale, a length: moments are divided by it (default: the "
        "largest distance from the object frame's origin to the object; stated in the report).",
    ),
]
Root = Annotated[
    str | None,
    typer.Option("--root", help="The hand's palm link (default: the link above every fingertip)."),
]
Urdf = Annotated[Path, typer.Argument(help="The hand's URDF file.", show_default=False)]

# grasp plan
PlanOutput = Annotated[Path | None, _output("the reports")]
CouplingTolerance = Annotated[
    float | None,
    typer.Option(
        "--coupling-tolerance",
        min=0.0,
        help="Override the scenario's coupling tolerance (how far the fingers' β may be from "
        "the coupling equalities).",
    ),
]
PlanPlot = Annotated[
    bool, typer.Option("--plot", help="Also draw each task's optimum (optimal-TASK.png).")
]
Robust = Annotated[
    bool,
    typer.Option(
        "--robust",
        help="Also score every grasp at perturbed hand poses (fingers closed again at each) and "
        "report its robust quality, the worst Q over them, and each task's robust optimum. The "
        "scenario's robustness section sets the perturbations (and asks for this by itself); "
        "without it: 1 % of the object's size, 0.02 rad, 24 samples.",
    ),
]
Verify = Annotated[
    bool,
    typer.Option(
        "--verify",
        help="Then test each task's optimum under its task in the MuJoCo simulator "
        "(verify.json, verify.csv; see grasp verify).",
    ),
]
Yes = Annotated[
    bool,
    typer.Option(
        "--yes",
        "-y",
        help="Plan even when the estimate says it will take long (over 10 min) or need much "
        "memory (over 8 GiB).",
    ),
]

# grasp score
Detail = Annotated[
    bool,
    typer.Option(
        "--detail",
        help="Add where σ peaks, the contact forces there and which contacts limit the grasp.",
    ),
]
ScoreOutput = Annotated[Path | None, _output("score.json and score.csv")]
QuietTable = Annotated[bool, typer.Option("-q", "--quiet", help="No table.")]

# grasp verify
VERIFY_HELP = """Test planned grasps in the MuJoCo physics simulator under their tasks.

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

Lifted off the table (a plan made in a scene with a table):
[cyan]grasp verify plan.json -s mug.yaml --protocol lift --task lift --top 10[/]
"""
Planned = Annotated[
    Path, typer.Argument(help="A plan.json (grasps with their hand poses).", show_default=False)
]
VerifyOutput = Annotated[Path | None, _output("verify.json and verify.csv")]
TrialPlot = Annotated[
    bool,
    typer.Option(
        "--plot",
        help="Also draw each trial: the object's motion at each sample beside the planned σ "
        "(verify-GRASP-TASK.png).",
    ),
]
ProtocolOption = Annotated[
    Protocol,
    typer.Option(
        "--protocol",
        help="tasks: under the scenario's tasks (below). pulls: DexGraspBench's force-closure "
        "test, to compare with a peer: no gravity, every joint on a position servo squeezing the "
        "grasp's own grip, then six pulls of 10 × the mass (0.1 kg) along ±x, ±y, ±z; held when "
        "the object moves < 5 cm and turns < 15° (the scenario's simulation.pulls sets all of "
        "it). lift: DexGraspBench's tabletop test, for a plan in a scene: the object on the "
        "table under gravity, the hand replaying the plan's pre-grasp, grasp, squeeze and lift; "
        "held when the object ends < 5 cm and < 15° from where the lift takes it "
        "(simulation.lift).",
    ),
]
Top = Annotated[
    int | None,
    typer.Option(
        "--top",
        min=1,
        help="Only each task's N best grasps that balance it (with --task: that task's).",
    ),
]
By = Annotated[
    Rank, typer.Option("--by", help="What --top ranks by: the plan's Q or its robust quality.")
]

# grasp batch
Batch = Annotated[
    Path,
    typer.Argument(
        help="The batch file (YAML): a template scenario and the mesh files.", show_default=False
    ),
]
BatchOutput = Annotated[Path | None, _output("the results")]
Workers = Annotated[
    int | None,
    typer.Option(
        "--workers", "-w", min=1, help="Worker processes on this machine (default: one per core)."
    ),
]
Scheduler = Annotated[
    str | None,
    typer.Option(
        "--scheduler",
        help="Plan on a Dask cluster instead: its scheduler's address (tcp://HOST:8786) or "
        "scheduler file. Workers need grasp installed and the meshes at the same paths; results "
        "come back here.",
    ),
]
Again = Annotated[
    bool, typer.Option("--force", help="Plan every object again, even those already done.")
]
BatchBestOnly = Annotated[
    bool,
    typer.Option("--best-only", help="Only find each task's optimum (as grasp plan --best-only)."),
]
BatchYes = Annotated[
    bool, typer.Option("--yes", "-y", help="Plan objects whose estimate says they are large.")
]

# grasp show
ShowGrasps = Annotated[
    Path, typer.Argument(help="A plan.json or a grasps file.", show_default=False)
]
ShowScenario = Annotated[Path, typer.Option("--scenario", "-s", help="The scenario.")]
Picture = Annotated[
    Path, typer.Option("-o", "--output", help="The PNG to write (a .glb is written beside it).")
]
ShowGrasp = Annotated[
    str | None,
    typer.Option(
        "--grasp",
        "-g",
        help="Grasp id (default: the task's optimum in a plan, else the first grasp).",
    ),
]
ShowTask = Annotated[str | None, typer.Option("--task", "-t", help="Task (default: the first).")]
Tracebacks = Annotated[bool, typer.Option("--debug", help="Show tracebacks.")]


# grasp export
EXPORT_HELP = """Write a plan's grasps for a robot stack or a peer's benchmark.

The plan must come from a scenario with a [cyan]scene[/] section, whose grasps carry the
pre-grasp, squeeze and lift postures both formats need. Lengths in metres, angles in radians;
the world of DexGraspBench's files puts the plan's table at z = 0.

The ten best grasps for task lift, as MoveIt messages:
[cyan]grasp export plan.json -s mug.yaml -f moveit --task lift --top 10[/]

Every grasp, as DexGraspBench's files:
[cyan]grasp export plan.json -s mug.yaml -f dexgraspbench -o out/dgb[/]
"""


class ExportFormat(enum.StrEnum):
    """What grasp export writes."""

    dexgraspbench = "dexgraspbench"
    moveit = "moveit"


Format = Annotated[
    ExportFormat,
    typer.Option(
        "--format",
        "-f",
        help="dexgraspbench: one .npy per grasp (the dict that benchmark loads: obj_path, "
        "obj_scale, obj_pose, pregrasp/grasp/squeeze_qpos as the wrist's 7 values and the "
        "joints) and joints.json naming the joints. moveit: grasps.yaml, a list of "
        "moveit_msgs/msg/Grasp (ROS 2) field by field.",
        show_default=False,
    ),
]
ExportTask = Annotated[
    str | None,
    typer.Option("--task", "-t", help="The task whose Q ranks (--top) and scores the grasps."),
]
ExportTop = Annotated[
    int | None,
    typer.Option("--top", min=1, help="Only the N best grasps (of --task, or of each task)."),
]
ExportOutput = Annotated[Path | None, _output("the exported files")]

# grasp init, grasp schema
NewScenario = Annotated[
    Path, typer.Argument(help="The scenario file to write (.yaml).", show_default=False)
]
HandFile = Annotated[Path, typer.Option("--hand", help="The hand's URDF file.", show_default=False)]
ObjectMesh = Annotated[
    Path,
    typer.Option(
        "--object", help="The object's mesh file (STL, OBJ, PLY, GLB).", show_default=False
    ),
]
Replace = Annotated[bool, typer.Option("--force", help="Replace the file if it exists.")]
ObjectMass = Annotated[
    float | None,
    typer.Option(
        "--mass",
        help="The object's mass in kg, for the task that holds it against its weight (default: "
        "its volume at 500 kg/m³, marked GUESS).",
        show_default=False,
    ),
]
SchemaFolder = Annotated[Path, typer.Option("-o", "--output", help="Folder for the schema files.")]
#: where grasp schema writes by default
SCHEMAS = Path("schemas")

# grasp view
Page = Annotated[
    Path | None,
    typer.Option("-o", "--output", help="The page to write (default: view.html beside the plan)."),
]
ViewTask = Annotated[
    str | None, typer.Option("--task", "-t", help="Sort by this task first (default: the first).")
]
ViewTop = Annotated[
    int | None,
    typer.Option("--top", min=1, help="Keep only each task's N best grasps (by the plan's Q)."),
]
PlanView = Annotated[
    bool,
    typer.Option(
        "--view", help="Also write view.html: every grasp in 3D in the browser (see grasp view)."
    ),
]
