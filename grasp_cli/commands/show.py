"""``grasp show``: one grasp drawn beside σ over a task (PNG), and its 3D scene (GLB)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import typer

from grasp_cli.commands.session import configure_logging, guard, load_saved
from grasp_cli.errors import InputError


def run(
    grasps: str,
    scenario: str,
    output: str,
    *,
    grasp: str | None = None,
    task: str | None = None,
    force: bool = False,
    debug: bool = False,
) -> None:
    """The whole of ``grasp show``."""
    configure_logging(debug)
    with guard(debug):
        paths = show_file(grasps, scenario, grasp, task, output, force)
    typer.echo("wrote " + "  ".join(str(p) for p in paths))


def show_file(
    grasps_path: str,
    scenario_path: str,
    grasp_id: str | None,
    task_name: str | None,
    output: str,
    force: bool,
) -> list[Path]:
    """Pick the grasp and task, draw the PNG and the GLB."""
    from grasp_cli.picture import draw_grasp, hand_pose
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.quality.contacts import contact_sets

    png = Path(output)
    if png.suffix.lower() != ".png":
        raise InputError(f"-o must name a .png file, got {output!r}")
    saved = load_saved(grasps_path, scenario_path, force)
    scn, doc = saved.scenario, saved.document
    problem = build_problem(scn)
    names = [t.name for t in problem.tasks]
    if task_name is not None and task_name not in names:
        raise InputError(f"no task {task_name!r} in {scenario_path}; its tasks are {names}")
    task = problem.tasks[names.index(task_name)] if task_name else problem.tasks[0]
    if grasp_id is None:
        optimal = doc.tasks.get(task.name, {}).get("optimal")
        grasp_id = str(optimal) if optimal is not None else str(doc.grasps[0].id)
    records = [r for r in doc.grasps if str(r.id) == grasp_id]
    if not records:
        raise InputError(f"no grasp with id {grasp_id} in {grasps_path}")
    record = records[0]
    (cs,) = contact_sets([record], scn, grasps_path)
    shift = None if record.shift is None else np.array(record.shift)
    holds: tuple[np.ndarray, ...] = ()
    if problem.hand.touch.links and record.joint_positions:  # links held some joints
        beta = np.array([record.joints.get(n, 0.0) for n in problem.hand.finger_names])
        holds = problem.hand.holds_from(beta, record.joint_positions)
    pose = hand_pose(problem, record.placement, record.joints, shift, holds)
    return draw_grasp(problem, cs, pose, task, png, png.with_suffix(".glb"))
