"""The files of ``grasp export`` (and :func:`grasp_cli.api.export`): the plan's chosen grasps in
the format asked for."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from grasp_cli.model.grasps_file import GraspsDocument
from grasp_cli.model.scenario import Scenario


def export_files(
    scn: Scenario, doc: GraspsDocument, source: str, fmt: str, task: str | None, top: int | None
) -> dict[str, bytes]:
    """The export's files (name -> bytes)."""
    from grasp_cli.errors import InputError
    from grasp_cli.export.chosen import chosen_grasps
    from grasp_cli.model.units import unit_scale
    from grasp_cli.planning.problem import build_problem

    if fmt not in ("dexgraspbench", "moveit"):
        raise InputError(f"no export format {fmt!r}: choose dexgraspbench or moveit")
    grasps, named = chosen_grasps(doc, source, fmt, task, top)
    problem = build_problem(scn)
    prismatic = set(problem.hand.prismatic_joints)
    metres = unit_scale(scn, "length", f"the {fmt} export")[0]
    if fmt == "dexgraspbench":
        from grasp_cli.export.dexgraspbench import grasp_files

        return grasp_files(scn, grasps, doc.settings, metres, prismatic)
    from grasp_cli.export.moveit import grasp_messages
    from grasp_cli.quality.contacts import contact_sets

    newtons = unit_scale(scn, "force", "the moveit export's max_contact_force")[0]
    chosen = {str(r.id): r for r in doc.grasps}
    records = [chosen[g.id] for g in grasps]
    limits = {
        str(r.id): float(np.max(c.friction.force_limit)) * newtons
        for r, c in zip(records, contact_sets(records, scn, source), strict=True)
    }
    parts = scn.object.parts
    frames = (parts[0].name if len(parts) == 1 else scn.name, _root_link(scn))
    text = grasp_messages(grasps, frames, metres, prismatic, limits)
    header = (f"# moveit_msgs/msg/Grasp from {Path(source).name}"
              f"{f', Q of task {named}' if named else ''}\n")  # fmt: skip
    return {"grasps.yaml": (header + text).encode()}


def _root_link(scn: Scenario) -> str:
    """The hand's root link: the URDF's ``root``, or "hand" for a hand written as chains."""
    urdf = getattr(scn.hand, "urdf", None)
    return str(urdf.root) if urdf is not None else "hand"
