"""The object as the simulator collides it: the planner's convex pieces, or finer ones.

The planner plans contacts on a mesh's own triangles and uses its convex pieces only to find and
bound them, so coarse pieces cost it nothing in fidelity; MuJoCo collides the pieces themselves.
A piece that stands millimetres out of the mesh turns each contact's normal toward its own
faces: a pad set on the true surface meets a tilted face and slides. ``simulation.decomposition``
gives the simulator pieces of its own (every mesh part decomposed by CoACD with those settings,
grown to hold the triangles and cached as the planner's are) without planning on them.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from grasp_cli.model.object_model import MeshPart
from grasp_cli.model.scenario import Scenario
from grasp_cli.planning.problem import Problem, build_object, part_owners


def simulated_problem(problem: Problem, scn: Scenario) -> Problem:
    """``problem`` with the object the simulator collides: its own, or with the scenario's
    ``simulation.decomposition`` every mesh part's pieces decomposed so (the triangles, and so
    the planned contacts, are the same)."""
    settings = scn.simulation.decomposition
    if settings is None or not any(isinstance(p, MeshPart) for p in scn.object.parts):
        return problem
    parts = [
        p.model_copy(update={"convex": "decompose", "decomposition": settings})
        if isinstance(p, MeshPart)
        else p
        for p in scn.object.parts
    ]
    finer = scn.model_copy(update={"object": scn.object.model_copy(update={"parts": parts})})
    obj, groups, meshes, surfaces = build_object(finer)
    owners = part_owners(groups, len(obj.parts))
    return replace(problem, object=obj, meshes=meshes, surfaces=surfaces, owners=owners)


def pieces_entry(planned: Problem, simulated: Problem, scn: Scenario) -> dict[str, Any]:
    """verify.json's ``object_pieces`` (none without a mesh part): the decomposition the
    simulator's pieces come from (null: the planner's own) and, per mesh part, how many pieces
    it collides and how far they stand out of the triangles (``surface_error``), beside the
    planner's."""
    if not simulated.meshes:
        return {}
    settings = scn.simulation.decomposition
    parts = {}
    for name, report in simulated.meshes.items():
        entry, plan = report.entry(), planned.meshes[name].entry()
        parts[name] = {
            "pieces": entry["pieces"],
            "surface_error": entry.get("surface_error"),
            "planner_pieces": plan["pieces"],
            "planner_surface_error": plan.get("surface_error"),
        }
    return {
        "object_pieces": {
            "decomposition": None if settings is None else settings.model_dump(),
            "parts": parts,
        }
    }
