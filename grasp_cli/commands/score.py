"""``grasp score``: saved grasps (a plan.json or a grasps file) scored for a scenario's tasks."""

from __future__ import annotations

from pathlib import Path

from rich.console import Console

from grasp_cli.commands.session import (
    ReportRun,
    SavedGrasps,
    configure_logging,
    guard,
    load_saved,
    output_folder,
    shown,
    warn,
)


def run(
    grasps: str,
    scenario: str,
    *,
    tasks: list[str],
    grasp_ids: list[str],
    optimal: bool = False,
    detail: bool = False,
    force: bool = False,
    output: str | None = None,
    metrics: tuple[str, ...] = (),
    torque_length: float | None = None,
    quiet: bool = False,
    debug: bool = False,
) -> None:
    """The whole of ``grasp score``: read, score, write, print the table."""
    from grasp_cli.terminal import score_summary

    configure_logging(debug)
    with guard(debug):
        found = score_file(
            load_saved(grasps, scenario, force),
            tasks,
            grasp_ids,
            optimal,
            detail,
            output,
            metrics,
            torque_length,
        )
    warn(found.warnings)
    if not quiet:
        for item in score_summary(found.document, found.paths):
            Console().print(item)


def score_file(
    saved: SavedGrasps,
    tasks: list[str],
    grasp_ids: list[str],
    optimal_only: bool,
    detail: bool,
    output: str | None,
    metrics: tuple[str, ...] = (),
    torque_length: float | None = None,
) -> ReportRun:
    """Score the saved grasps and write score.json and score.csv."""
    from grasp_cli.model.grasps_file import select_grasps
    from grasp_cli.planning.problem import (
        build_object,
        select_tasks,
        task_samples,
        tasks_need_object,
    )
    from grasp_cli.quality.contacts import contact_sets
    from grasp_cli.quality.scoring import score
    from grasp_cli.report import score_document, write_score

    scn, grasps_path = saved.scenario, saved.source
    # the object is built once, if the tasks or the metrics' torque scale need it
    needed = tasks_need_object(scn) or (bool(metrics) and torque_length is None)
    obj = build_object(scn)[0] if needed else None
    chosen_tasks = select_tasks(task_samples(scn, obj), tasks, scn.source)
    records = select_grasps(saved.document, grasps_path, optimal_only, grasp_ids)
    sets = contact_sets(records, scn, grasps_path)
    scored = score(sets, chosen_tasks, detail)
    if metrics:
        from grasp_cli.quality import metrics as classic

        if torque_length is None:  # obj is built: the or only satisfies the types
            torque_length = classic.torque_length(obj or build_object(scn)[0])
        values = classic.metrics_of(
            [(s.points, s.normals, s.tangents, s.friction) for s in sets], metrics, torque_length
        )
        for result, found in zip(scored, values, strict=True):
            result.metrics = found
    document = score_document(
        scored,
        chosen_tasks,
        {"name": scn.name, "fingerprint": scn.fingerprint()},
        Path(grasps_path).name,
        {s.id: s.bodies for s in sets},
        torque_length if metrics else None,
    )
    paths = write_score(document, output_folder(output, scn.name))
    return ReportRun(document, shown(paths), saved.warnings)
