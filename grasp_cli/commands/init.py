"""``grasp init``: a complete, commented scenario from a URDF hand and an object mesh.

The hand section is the hand's anatomy (:mod:`grasp_cli.hand.anatomy`) written out; the object is
the mesh split into convex pieces, its units guessed from its size; the placements go by the
object's outward normal and over its largest flat faces, at standoffs sized to the fingers'
reach, as many as plan in about a minute on two cores; a gripper whose jaws close together (a
<mimic>) re-centres the object and presses with its prismatic joints' effort; the one task holds
the object against its weight (its mass as given, else as a URDF beside the mesh says, else from
its volume at a stated density), with a small load in every direction; a table is offered as a
comment. Every guess is a comment that says how it was made, so the user can correct it. The
file is checked by loading it before it replaces anything.
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from grasp_cli import sizes
from grasp_cli.arrays import FloatArray
from grasp_cli.errors import InputError
from grasp_cli.hand.anatomy import FingerAnatomy, HandAnatomy, JointRole, analyse
from grasp_cli.planning.budget import SearchTime

if TYPE_CHECKING:
    from grasp_cli.planning.problem import Problem

#: the object's density for its weight (kg/m³): packaged goods and household objects are mostly
#: 200-1000; water is 1000
DENSITY = 500.0
#: standard gravity (m/s²)
GRAVITY = 9.81
#: the small load in every direction, as a share of the weight (forces) and of the weight times
#: the object's bounding radius (moments)
SWAY = 0.2
#: friction and force limit written for every contact (rubber on household surfaces; a small
#: hand's fingertip force)
MU, FORCE_LIMIT, EDGES = 0.5, 10.0, 8
#: at most this many convex pieces of the object
MAX_PIECES = 16
#: a two-fingered hand's pads touch over a patch of this radius, as a share of the tip's size
PAD_SHARE = 0.1
#: rotations about the normal per direction and standoffs per direction
ROTATIONS, STANDOFFS = 6, 4
#: the placements also go over the middle of this many of the object's largest flat faces, the
#: hand's x (the fingers' direction, a gripper's jaws) lined up with their sides
FACES = 6
#: the standoffs span this share of the fingers' reach in front of the palm
STANDOFF_SHARE = (0.1, 0.55)
#: the search time the placements are sized to (s, on two cores), and the cost model it uses
#: (the file's bytes must not depend on the machine): per placement, for each finger and each
#: convex piece of the object, a fixed part and a part per vertex of the fingertip's hull
#: (fitted to plans on two cores, docs/performance.md). The time it will take here is measured
#: and said (planning/budget.py), not written.
BUDGET = 60.0
COST_PER_PIECE = 2.5e-5
COST_PER_TIP_VERTEX = 2.0e-7
#: where links touch, per element that may touch (fitted to whole plans of the Shadow and
#: Inspire hands on YCB scans of 3 to 16 pieces, two cores): a fixed part and a part per piece
COST_PER_TOUCHER = 1.5e-3
COST_PER_TOUCHER_PIECE = 2.5e-4
#: at least and at most this many placement directions
DIRECTIONS = (12, 400)


@dataclass(frozen=True)
class ObjectGuess:
    """What ``grasp init`` reads from the object's mesh."""

    path: Path
    scale: float  # file units to metres
    unit: str  # what the file's unit was read as
    extent: FloatArray  # (3,) bounding box in the file's units
    volume: float  # m³
    centre: FloatArray  # (3,) centre of mass, m, in the object frame
    radius: float  # m, bounding radius about the centre
    closed: bool
    mass: float | None = None  # kg, when known (else from the volume at DENSITY)
    mass_from: str = ""  # where the mass was read ("" when the user gave it)

    @property
    def weight_mass(self) -> float:
        """kg: the mass the task holds (the one given, else the volume's at DENSITY)."""
        return DENSITY * self.volume if self.mass is None else self.mass


def run(
    scenario: Path,
    hand: Path,
    mesh: Path,
    root: str | None = None,
    force: bool = False,
    debug: bool = False,
    mass: float | None = None,
) -> None:
    """The whole of ``grasp init``: the scenario written and checked, and what to do next."""
    import typer

    from grasp_cli.commands.session import configure_logging, guard, inputs_loaded

    configure_logging(debug)
    with guard(debug):
        inputs_loaded()  # the mesh's decomposition and the probe are long: collect throughout
        init_scenario(scenario, hand, mesh, root, force, mass)
        measured, placements = search_time(scenario)
    typer.echo(f"wrote {scenario}: check the lines marked GUESS, then: grasp plan {scenario}")
    typer.echo(time_message(measured, placements))


def time_message(measured: SearchTime, placements: int) -> str:
    """What init says of the search's time on this machine."""
    grid = (
        f"its search of {placements:,} placements will take about {measured.grid:.0f} s here "
        f"(timed on {measured.probed} of them); near_uniform.count sets how many there are"
    )
    if not measured.refine:
        return grid
    return (
        f"{grid}; refining around its best grasps adds up to {measured.refine:.0f} s more "
        f"(timed on the {measured.touching} of them with a grasp; none where no grasp comes "
        "near the task), and search.refine.placements bounds it"
    )


def search_time(scenario: Path) -> tuple[SearchTime, int]:
    """How long the search of a scenario takes on this machine, timed on a sample of its
    placements (:func:`grasp_cli.planning.budget.measured_search_time`), and its placements."""
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.budget import measured_search_time
    from grasp_cli.planning.problem import build_problem

    problem = build_problem(load_scenario(scenario))
    return measured_search_time(problem), sum(len(f) for f in problem.families)


def init_scenario(
    output: Path,
    hand: Path,
    mesh: Path,
    root: str | None = None,
    force: bool = False,
    mass: float | None = None,
) -> HandAnatomy:
    """Write the scenario ``output`` for the URDF ``hand`` and the object ``mesh`` (``mass`` in
    kg when known, else guessed from the volume); it is loaded (validated) before it replaces
    anything. Returns the anatomy it was made from."""
    from grasp_cli.files import write_atomic
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem

    if output.exists() and not force:
        raise InputError(f"{output} exists: give --force to replace it, or another file name")
    if output.suffix.lower() not in (".yaml", ".yml"):
        raise InputError(f"{output}: a scenario file ends in .yaml or .yml")
    if mass is not None and not (math.isfinite(mass) and mass > 0.0):
        raise InputError(f"--mass {mass:g}: the object's mass is a positive number of kg")
    anatomy = analyse(hand, root)
    obj = read_object(mesh)
    known = (mass, "") if mass is not None else urdf_mass(mesh)
    if known is not None:
        obj = replace(obj, mass=known[0], mass_from=known[1])
    trial = output.with_name(f".{output.name}.init.yaml")
    try:
        # a first draft builds the planning model (the mesh's pieces, cached for the plan), whose
        # size the number of placements follows
        write_atomic(trial, scenario_text(output, anatomy, obj, DIRECTIONS[0]))
        draft = build_problem(load_scenario(trial))
        cost = placement_cost(draft)
        count = int(np.clip(BUDGET / (ROTATIONS * STANDOFFS * cost) - FACES, *DIRECTIONS))
        text = scenario_text(output, anatomy, obj, count, cost, half_turn(draft))
        write_atomic(trial, text)
        load_scenario(trial)
    finally:
        trial.unlink(missing_ok=True)
    write_atomic(output, text)
    return anatomy


def placement_cost(problem: Problem) -> float:
    """The search's estimated time per placement (s, two cores): per finger and piece of the
    object, COST_PER_PIECE plus COST_PER_TIP_VERTEX per vertex of the fingertip's hull; where
    links touch, per element that may touch (each of every link a finger moves, and the
    palm's), COST_PER_TOUCHER plus COST_PER_TOUCHER_PIECE per piece."""
    from grasp_cli.geometry.parts import Polytope
    from grasp_cli.search.staged import palm_touchers, touchers

    hand = problem.hand
    pieces = len(problem.object.parts)
    if hand.touch.links:
        count = sum(len(touchers(hand, k)) for k in range(len(hand.fingers)))
        count += len(palm_touchers(hand)) if hand.palm_seats else 0
        return count * (COST_PER_TOUCHER + COST_PER_TOUCHER_PIECE * pieces)
    cost = 0.0
    for finger in hand.fingers:
        tip = finger.tip_shape
        vertices = len(tip.hull_vertices) if isinstance(tip, Polytope) else 1
        cost += pieces * (COST_PER_PIECE + COST_PER_TIP_VERTEX * vertices)
    return cost


def read_object(path: Path) -> ObjectGuess:
    """The mesh's size, units, volume and centre of mass (InputError when it is not a solid)."""
    import trimesh

    from grasp_cli.geometry.mesh import load_vertices_faces

    vertices, faces = load_vertices_faces(path, 1.0)
    mesh = trimesh.Trimesh(vertices, faces, process=True)  # merges seam duplicates
    extent = np.ptp(vertices, axis=0)
    diagonal = float(np.linalg.norm(extent))
    scale, unit = _units(diagonal)
    with warnings.catch_warnings(), np.errstate(all="ignore"):  # a flat hull: volume 0
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            hull = mesh.convex_hull
            hull_volume = float(hull.volume)
        except Exception:  # Qhull fails on flat or degenerate point sets
            hull_volume = 0.0
    if not hull_volume > 1e-9 * diagonal**3:
        raise InputError(
            f"{path}: not a solid: its vertices lie in a plane or on a line (its hull has no "
            "volume); give the mesh of a solid object"
        )
    closed = bool(mesh.is_watertight and mesh.volume > 0)
    source = mesh if closed else hull
    centre = np.asarray(source.center_mass, dtype=np.float64) * scale
    radius = float(np.max(np.linalg.norm(vertices * scale - centre, axis=1)))
    return ObjectGuess(
        path=path, scale=scale, unit=unit, extent=extent,
        volume=float(source.volume) * scale**3, centre=centre, radius=radius, closed=closed,
    )  # fmt: skip


def urdf_mass(mesh: Path) -> tuple[float, str] | None:
    """The object's mass from a URDF beside its mesh, as simulation asset packs ship them (YCB's
    for PyBullet, say): the inertial mass of the link whose visual or collision mesh is this
    file (its name resolved as a hand's URDF resolves them: relative, ``file://`` or
    ``package://``). -> (kg, the URDF's file name), or None when no URDF there names it with a
    mass."""
    import xml.etree.ElementTree as ET

    from grasp_cli.hand.urdf import mesh_resolver

    target = mesh.resolve()
    for urdf in sorted(mesh.parent.glob("*.urdf")):
        try:
            robot = ET.parse(urdf).getroot()
        except (ET.ParseError, OSError):
            continue
        resolve = mesh_resolver(urdf, {})  # as a hand's URDF resolves its meshes
        for link in robot.iter("link"):
            files = [m.get("filename", "") for m in link.iterfind("./*/geometry/mesh")]
            if not any(Path(resolve(f)).resolve() == target for f in files if f):
                continue
            element = link.find("./inertial/mass")
            try:
                value = float(element.get("value", "")) if element is not None else math.nan
            except ValueError:
                continue
            if math.isfinite(value) and value > 0.0:
                return value, urdf.name
    return None


def _units(diagonal: float) -> tuple[float, str]:
    """Metres per file unit, read from the bounding box's diagonal: a hand-sized object is a few
    centimetres to half a metre across."""
    if diagonal > 20.0:
        return 0.001, "mm"
    if diagonal > 2.0:
        return 0.01, "cm"
    return 1.0, "m"


def scenario_text(
    output: Path,
    hand: HandAnatomy,
    obj: ObjectGuess,
    directions: int,
    cost: float = 0.0,
    half: bool = False,
) -> str:
    """The scenario file, every guess commented (``half``: the hand is its own image turned
    half a turn about its z, :func:`half_turn`)."""
    from grasp_cli import __version__

    here = output.parent
    lines = [
        f"# Written by `grasp init` (grasp {__version__}) from the hand {_rel(hand.path, here)}",
        f"# and the object {_rel(obj.path, here)}.",
        "# Lines marked GUESS are the tool's reading of those files: check them (`grasp hand`",
        "# prints how the hand was read, `grasp validate` what this file describes) and change",
        "# what differs. Units: m, N, N·m, rad.",
    ]
    name = output.stem
    lines += [
        f"name: {_yaml_str(name)}",
        "description: >-",
        f"  {len(hand.fingers)}-fingered hand {hand.path.stem} on {obj.path.stem}, placed by the",
        "  object's outward normal; task: hold it against its weight with a small load in every",
        "  direction.",
        "units: {length: m, force: N, moment: N*m, angle: rad}",
        "",
    ]
    lines += _object_lines(obj, here)
    lines += _hand_lines(hand, here)
    lines += _friction_lines(hand)
    lines += _placement_lines(hand, directions, half)
    lines += _search_lines(hand, directions)
    lines += SCENE_LINES
    lines += _task_lines(obj)
    return "\n".join(lines) + "\n"


def _object_lines(obj: ObjectGuess, here: Path) -> list[str]:
    x, y, z = (f"{v:.4g}" for v in obj.extent)
    how = "its volume" if obj.closed else "its convex hull's volume (the mesh is not closed)"
    if obj.mass is None:
        weight = (
            f"  density: {DENSITY:g}    # GUESS: kg/m³, for its weight ({_g(obj.weight_mass)} kg "
            f"from {how}; --mass gives it)"
        )
    elif not obj.mass_from:
        weight = f"  mass: {_g(obj.mass)}    # kg (--mass), spread over the parts by volume"
    else:
        weight = (
            f"  mass: {_g(obj.mass)}    # GUESS: kg, the inertial mass of {obj.mass_from} beside "
            "the mesh (--mass gives it)"
        )
    return [
        "object:",
        weight,
        "  parts:",
        f"    - name: {_yaml_str(obj.path.stem)}",
        "      kind: mesh",
        f"      file: {_yaml_str(_rel(obj.path, here))}",
        f"      scale: {obj.scale:g}    # GUESS: the file is {x} x {y} x {z} units across: read as "
        f"{obj.unit}",
        "      convex: decompose   # split into convex pieces by CoACD (cached beside the mesh)",
        f"      decomposition: {{max_hulls: {MAX_PIECES}}}   # GUESS: more pieces follow the "
        "surface closer, and the search",
        "                                   # time grows with them",
        "",
    ]


def _hand_lines(hand: HandAnatomy, here: Path) -> list[str]:
    rpy = hand.rpy
    position = hand.T_root_H[:3, 3]
    thumb = next((f for f in hand.fingers if f.opposes), None)
    lines = [
        "hand:",
        "  urdf:",
        f"    file: {_yaml_str(_rel(hand.path, here))}",
        f"    root: {_yaml_str(hand.root)}    # the link above every fingertip",
        "  # GUESS: the hand frame H in the root link. z is the palm's normal: the way a ball set",
        "  # against the palm is touched soonest by the most fingertips as they close, turned to",
        "  # the palm face that looks that way; x is the fingers' direction; the origin is the",
        "  # palm's centre.",
        f"  frame: {{position: {_vector(position)}, rpy: [{', '.join(map(_angle, rpy))}]}}",
        *_palm_lines(hand),
        "  fingers:   # q = gain · β + offset for each joint named; the rest follow their <mimic>",
    ]
    written: dict[str, str] = {}  # a joint several fingers share is written once
    for finger in hand.fingers:
        lines += _finger_lines(finger, finger is thumb, written, _wraps(hand))
    lines += _coupling_lines(hand)
    lines += _touch_lines(hand, thumb)
    lines.append("")
    return lines


#: a hand with at least this many fingers grasps with some of them and with any link
#: (``hand.touch``), and its palm touches too
SOME_FINGERS = 3


def _wraps(hand: HandAnatomy) -> bool:
    """Whether the hand grasps the way a dexterous hand does: some fingers, any of their links
    and the palm (a gripper closes every finger's tip on the object)."""
    return len(hand.fingers) >= SOME_FINGERS


def _palm_lines(hand: HandAnatomy) -> list[str]:
    face = f"{hand.palm_offset * 1000:.3g} mm along z"
    if not _wraps(hand):
        return [
            f"  palm: {{offset: {_g(hand.palm_offset)}, contact: false}}   # GUESS: the palm "
            f"face, {face}; a body, never a contact",
        ]
    return [
        f"  # GUESS: the palm face, {face}. The palm touches: where a placement sets the face on",
        "  # the object (standoff 0) the hand slides along z until the palm's own geometry",
        "  # meets it, and that is a contact",
        f"  palm: {{offset: {_g(hand.palm_offset)}, contact: true}}",
    ]


def _touch_lines(hand: HandAnatomy, thumb: FingerAnatomy | None) -> list[str]:
    """Which fingers a grasp needs: a hand of three fingers or more pinches with some of them
    (three, or two of three) and lets the rest close past the object; a gripper closes every
    finger on it."""
    count = len(hand.fingers)
    if not _wraps(hand):
        return []
    at_least = min(SOME_FINGERS, count - 1)
    required = f", fingers: [{_yaml_str(thumb.name)}]" if thumb is not None else ""
    who = "the thumb and any" if thumb is not None else "any"
    return [
        f"  # GUESS: a grasp needs {at_least} contacts, {who} of the fingers' links and the palm;",
        "  # each finger closes until its links meet the object, each link that touches stops",
        "  # the joints before it and the rest close on (links: true); a finger that touches",
        "  # nothing closes to its bound clear of the object (idle: open holds it open instead)",
        f"  touch: {{at_least: {at_least}{required}, idle: closed, links: true}}",
    ]


def _finger_lines(
    finger: FingerAnatomy, thumb: bool, written: dict[str, str], links: bool
) -> list[str]:
    unit = "rad" if all(j.kind != "prismatic" for j in finger.closing) else "m"
    role = " (GUESS: the thumb, it opposes the other fingers)" if thumb else ""
    lines = [
        f"    - name: {_yaml_str(finger.name)}{'   #' + role if role else ''}",
        f"      tip_link: {_yaml_str(finger.tip_link)}   # the distal link with collision geometry",
        *(
            [
                f"      # its {finger.tip_elements} collision elements touch one by one, as every "
                "link's do (touch.links)"
            ]
            if finger.tip_elements > 1 and links
            else [
                f"      # GUESS: its {finger.tip_elements} collision elements touch as their "
                "convex hull, which bridges the gaps",
                "      # between them: give `tip:` (one shape in the link's frame) if the hull is "
                "not the fingertip",
            ]
            if finger.tip_elements > 1
            else []
        ),
        "      joints:",
    ]
    for joint in finger.joints:
        if joint.name in written:
            lines.append(f"        # {joint.name}: shared with {written[joint.name]}, held there")
            continue
        written[joint.name] = finger.name
        if joint.role == "mimics":
            lines.append(
                f"        # {joint.name} follows {joint.leader} × {joint.multiplier:g} "
                "(its <mimic>)"
            )
            continue
        lines.append(f"        {_yaml_str(joint.name)}: {_drive(joint)}   # {_why(joint, thumb)}")
    lines.append(
        f"      beta: {{lo: 0, hi: {_exact(finger.beta_hi)}}}   # {unit}: from open to where the "
        "closing joints meet their limits"
    )
    return lines


def _drive(joint: JointRole) -> str:
    if joint.role in ("closes", "turns"):
        offset = f", offset: {_exact(joint.value)}" if joint.value != 0 else ""
        return f"{{gain: {_exact(joint.gain)}{offset}}}"
    return f"{{gain: 0, offset: {_exact(joint.value)}}}"


def _why(joint: JointRole, thumb: bool) -> str:
    if joint.role == "closes":
        return "GUESS: closes the finger (bends it toward the palm's normal)"
    if joint.role == "turns":
        return (
            "GUESS: turns the thumb from beside the palm into opposition as it closes (held "
            "there, its open tip would stand over the palm)"
        )
    if thumb:
        return "GUESS: held where the thumb's tip passes nearest the other fingertips"
    if joint.role == "shared":
        return "GUESS: moves several fingers (a spread); held at rest"
    return "GUESS: held at rest (it spreads or turns the finger)"


def _coupling_lines(hand: HandAnatomy) -> list[str]:
    """Fingers whose closing joint mimics another finger's: their β are coupled (the mimic is
    written as the drive of both, so the planner checks it)."""
    rows = []
    names = {j.name: f for f in hand.fingers for j in f.closing}
    for finger in hand.fingers:
        for joint in finger.closing:
            if joint.leader is None:
                continue
            leader = names[joint.leader]
            lead = next(j for j in leader.closing if j.name == joint.leader)
            rows.append((finger, joint, leader, lead))
    if not rows:
        return []
    lines = []
    if all(_same_stroke(j, lead) for _, j, _, lead in rows) and len(rows) == 1:
        finger, _, leader, _ = rows[0]
        stroke = min(finger.beta_hi, leader.beta_hi)
        lines += [
            f"  coupling: {{equal: [{_yaml_str(leader.name)}, {_yaml_str(finger.name)}], "
            f"tolerance: {_g(0.02 * stroke)}}}   # the URDF's <mimic>: they close together",
        ]
        return lines
    lines.append("  coupling:   # the URDF's <mimic> joints between fingers")
    lines.append("    linear:")
    tolerance = min(0.02 * min(f.beta_hi, le.beta_hi) for f, _, le, _ in rows)
    for finger, joint, leader, lead in rows:
        # q = value + gain β on both sides, and q_f = m q_l + o
        coefficient = -joint.multiplier * lead.gain
        value = joint.multiplier * lead.value + joint.mimic_offset - joint.value
        lines.append(
            f"      - {{coefficients: {{{_yaml_str(finger.name)}: {_g(joint.gain)}, "
            f"{_yaml_str(leader.name)}: {_g(coefficient)}}}, value: {_g(value)}}}"
        )
    lines.append(f"    tolerance: {_g(tolerance)}")
    return lines


def _same_stroke(joint: JointRole, lead: JointRole) -> bool:
    return (
        joint.mimic_offset == 0
        and math.isclose(joint.gain, joint.multiplier * lead.gain)
        and math.isclose(joint.value, joint.multiplier * lead.value + joint.mimic_offset)
    )


def force_limit(hand: HandAnatomy) -> tuple[float, str]:
    """The force limit per contact, and where it comes from: where every finger closes by
    prismatic joints whose URDF gives their effort (N), the least of those (a jaw presses no
    harder than its joint pushes); else FORCE_LIMIT, a small hand's fingertip force ("")."""
    closing = [j for f in hand.fingers for j in f.closing]
    if not closing or any(j.kind != "prismatic" or j.effort is None for j in closing):
        return FORCE_LIMIT, ""
    least = min(closing, key=lambda j: j.effort or 0.0)
    return float(least.effort or FORCE_LIMIT), least.name


def _friction_lines(hand: HandAnatomy) -> list[str]:
    """Point contacts; a two-fingered hand's pads are soft (two points alone cannot resist a
    twist about the line between them). The force limit is :func:`force_limit`'s."""
    limit, joint = force_limit(hand)
    why = (
        f"{limit:g} N at most per contact: the effort limit of {joint}, the weakest closing "
        "joint (a prismatic jaw presses no harder than its joint pushes)"
        if joint
        else f"{limit:g} N at most per contact"
    )
    lines = [f"friction:   # GUESS: rubber fingertips (μ {MU:g}), {why}"]
    if len(hand.fingers) != 2:
        return [
            *lines,
            f"  default: {{mu: {MU:g}, force_limit: {limit:g}, edges: {EDGES}}}",
            "",
        ]
    torsion = 2.0 / 3.0 * MU * PAD_SHARE * min(f.tip_size for f in hand.fingers)
    boxes = [f.tip_box for f in hand.fingers]
    give = ""
    if all(box is not None for box in boxes):  # flat pads: rubber that gives
        from grasp_cli.hand.pad import SHORE_A, pad_compliance

        depth = min(pad_compliance(np.array(box), limit) for box in boxes if box)
        lines.append(
            f"  # GUESS: flat pads of {SHORE_A:g} Shore A silicone rubber, bonded: pressed flat "
            f"by {limit:g} N they give {depth * 1e3:.2g} mm (compliance)"
        )
        give = f", compliance: {depth:.2g}"
    return [
        *lines,
        f"  # two fingers: soft pads, resisting a twist up to torsion · f_n (2/3 μ × a patch "
        f"radius of {PAD_SHARE:.0%} of the tip's size)",
        f"  default: {{mu: {MU:g}, force_limit: {limit:g}, edges: {EDGES}, model: soft, "
        f"torsion: {_g(torsion)}{give}}}",
        "",
    ]


def _gripper(hand: HandAnatomy) -> bool:
    """Whether the hand is a gripper whose fingers close together by a <mimic> (a parallel
    jaw): it centres what it closes on."""
    return not _wraps(hand) and any(j.leader is not None for f in hand.fingers for j in f.closing)


#: a half-turn about the hand frame's z: x and y change sign
HALF_TURN = np.diag([-1.0, -1.0, 1.0])


def half_turn(problem: Problem) -> bool:
    """Whether a two-fingered hand is its own image turned half a turn about an axis along its
    z (a parallel jaw's fingers change places): then the turn θ + π makes θ's grasps with the
    fingers swapped. The axis passes through the middle of the fingertips' centres; each
    fingertip, placed over its stroke (5 β), is compared with the other's turned by their
    support functions in 64 directions: within 1 % of the tip's size."""
    from grasp_cli.geometry.support_distance import fibonacci_directions

    fingers = problem.hand.fingers
    if len(fingers) != 2 or not (
        math.isclose(fingers[0].beta_lo, fingers[1].beta_lo)
        and math.isclose(fingers[0].beta_hi, fingers[1].beta_hi)
    ):
        return False
    d = fibonacci_directions(64)
    beta = np.linspace(fingers[0].beta_lo, fingers[0].beta_hi, 5)
    poses = [f.link_poses(beta) for f in fingers]
    centres = [pos + rot @ f.tip_center for f, (rot, pos) in zip(fingers, poses, strict=True)]
    shift = (np.eye(3) - HALF_TURN) @ np.mean(centres, axis=(0, 1))  # about the axis there

    def support(k: int, turn: FloatArray, offset: FloatArray) -> FloatArray:
        """(β, directions) finger k's tip's support function in H, placed turned by ``turn``
        and moved by ``offset`` after it"""
        tip, (rot, pos) = fingers[k].tip_shape, poses[k]
        return np.stack([d @ (turn @ p + offset) + tip.support(d @ turn @ r)
                         for r, p in zip(rot, pos, strict=True)])  # fmt: skip

    gap = support(0, np.eye(3), np.zeros(3)) - support(1, HALF_TURN, shift)
    lo, hi = fingers[0].tip_shape.bounding_box()
    return bool(np.max(np.abs(gap)) <= 0.01 * float(np.linalg.norm(hi - lo)))


def _placement_lines(hand: HandAnatomy, directions: int, half: bool = False) -> list[str]:
    reach = float(np.median([f.reach for f in hand.fingers]))
    lo, hi = (_round_length(s * reach) for s in STANDOFF_SHARE)
    step = _round_length((hi - lo) / (STANDOFFS - 1)) if hi > lo else 0.0
    if _wraps(hand):  # the nearest standoff sets the palm on the object
        lo = 0.0
    hi = lo + step * (STANDOFFS - 1)
    placements = (directions + FACES) * ROTATIONS * STANDOFFS
    standoff = (
        f"{{name: depth, from: {_g(lo)}, to: {_g(hi)}, step: {_g(step)}}}"
        if step > 0
        else f"{{name: depth, from: {_g(lo)}, to: {_g(lo)}, step: 1}}"
    )
    turns = (
        [
            "    # GUESS: the fingers are each other's image turned half a turn about z, so θ + π",
            "    # would close the jaws as θ does: the turns span half a circle, twice as fine",
            "    rotation: {name: theta, from: 0, to: pi, "
            f"step: pi/{ROTATIONS}, endpoint: false}}",
        ]
        if half
        else [
            "    rotation: {name: theta, from: 0, to: 2*pi, "
            f"step: pi/{ROTATIONS // 2}, endpoint: false}}",
        ]
    )
    return [
        f"placements:   # GUESS: {placements} placements, sized by the cost model of",
        "  # docs/performance.md to about a minute of search on two cores (grasp init times the",
        "  # search on this machine and says how long it takes)",
        "  - kind: outward_normal",
        f"    near_uniform: {{count: {directions}}}",
        f"    faces: {FACES}   # also over the middle of its {FACES} largest flat faces, the "
        "hand's x lined up with their sides",
        "    names: [lat, lon]",
        *turns,
        f"    standoff: {standoff}   # m from the palm face: the fingertips reach "
        f"{reach * 1000:.3g} mm past it{'; at 0 the palm touches' if _wraps(hand) else ''}",
        "",
    ]


#: search.refine as init writes it: around grasps within this many times the force limits for
#: the hold task (the failing pairs' best grasps on the grid were 1.2-2.3 before refinement
#: brought them under 1), at most a REFINE_SHARE of the grid's placements a round
REFINE_QUALITY = 4
REFINE_SHARE = 8


def _refine_text(directions: int) -> tuple[list[str], str]:
    """The comment and the ``refine`` mapping of search.refine for ``directions`` placement
    directions (the grid's placements: the directions and the faces, each at every turn and
    standoff)."""
    grid = (directions + FACES) * ROTATIONS * STANDOFFS
    cap = max(2 * sizes.REFINE_CHUNK_MIN, -(-grid // REFINE_SHARE))
    comment = [
        "# After the grid, search again around its best grasps for hold (those within "
        f"{REFINE_QUALITY}x the",
        "# force limits) at finer angles: two rounds of at most `placements` new ones each",
        "# (docs/scenario.md, search.refine; without `refine` the grid alone)",
    ]
    return comment, f"refine: {{tasks: [hold], quality: {REFINE_QUALITY}, placements: {cap}}}"


def _search_lines(hand: HandAnatomy, directions: int) -> list[str]:
    """Joint samples and the refinement; a gripper whose jaws close together centres the object
    it closes on."""
    comment, refine = _refine_text(directions)
    if not _gripper(hand):
        return [*comment, f"search: {{joint_samples: 64, {refine}}}", ""]
    return [
        "# GUESS: the jaws close together (their <mimic>), so jaws that meet the object off its",
        "# middle push it there: each such grasp is closed again with the hand shifted along the",
        "# jaws until both touch (plan.json gives the shift)",
        *comment,
        f"search: {{joint_samples: 64, recentre: true, {refine}}}",
        "",
    ]


#: the scene, offered as a comment: the object floats unless the user puts the table back
SCENE_LINES = [
    "# The object floats: grasps from below count too. Where it stands on a table (+z up, as the",
    "# task's weight assumes), uncomment this to plan only grasps a robot can make there: the hand",
    "# clear of the table, the open hand's way in along its z and the lift (docs/scenario.md,",
    "# Scene); `stable_pose: 0` sets it down on its most likely face instead.",
    "# scene:",
    "#   table: {normal: [0, 0, 1], rests: true}   # under the object's lowest point",
    "",
]


def _task_lines(obj: ObjectGuess) -> list[str]:
    """The weight at the centre of mass c, and a push of up to ±SWAY of it along each axis
    through c: forces in a box, moments c × f over that box."""
    weight = obj.weight_mass * GRAVITY
    force = np.array([0.0, 0.0, -weight])
    cross = np.array([[0.0, -obj.centre[2], obj.centre[1]],
                      [obj.centre[2], 0.0, -obj.centre[0]],
                      [-obj.centre[1], obj.centre[0], 0.0]])  # fmt: skip
    push = np.full(3, SWAY * weight)
    centre = np.concatenate([force, cross @ force])
    half = np.concatenate([push, np.abs(cross) @ push])
    lower, upper = centre - half, centre + half
    x, y, z = (f"{v * 1000:.3g}" for v in obj.centre)
    return [
        "tasks:",
        "  - name: hold",
        "    kind: box   # GUESS: the weight (-z: the mesh's +z is up), "
        f"{_g(weight)} N at the centre of mass",
        f"                # ({x}, {y}, {z}) mm, and a push of up to ±{SWAY:.0%} of it along "
        "each axis there",
        f"    lower: {_vector(lower)}",
        f"    upper: {_vector(upper)}",
        f"    gravity: [0, 0, {-GRAVITY:g}]   # grasp verify turns gravity on and applies the rest",
    ]


def _round_length(value: float) -> float:
    """A length rounded to 0.1 mm (at least 0.1 mm)."""
    return max(round(value, 4), 1e-4)


def _g(value: float) -> str:
    """A number as the file writes it: six significant digits, no trailing zeros."""
    text = f"{value:.6g}"
    return "0" if text == "-0" else text


def _angle(value: float) -> str:
    """An angle as the file writes it: a multiple of π/4 as an expression (``-pi/2``), else
    nine significant digits."""
    quarters = round(float(value) / (math.pi / 4))
    if abs(float(value) - quarters * math.pi / 4) > 1e-9:
        return f"{float(value):.9g}"
    sign, k = ("-" if quarters < 0 else ""), abs(quarters)
    num, den = (k // math.gcd(k, 4), 4 // math.gcd(k, 4)) if k else (0, 1)
    if num == 0:
        return "0"
    text = "pi" if num == 1 else f"{num}*pi"
    return sign + (text if den == 1 else f"{text}/{den}")


def _exact(value: float) -> str:
    """A joint value, gain or bound in full (a rounded one could pass a joint's limit)."""
    return repr(float(value)) if value != 0 else "0"


def _vector(values: FloatArray) -> str:
    return "[" + ", ".join(_g(float(v)) for v in values) + "]"


def _rel(path: Path, here: Path) -> str:
    return Path(os.path.relpath(path.resolve(), here.resolve())).as_posix()


def _yaml_str(text: str) -> str:
    """A plain YAML scalar when safe, else double-quoted."""
    import json

    safe = text and all(c.isalnum() or c in "._-/" for c in text) and not text[0].isdigit()
    return (
        text
        if safe and text.lower() not in ("true", "false", "null", "yes", "no")
        else json.dumps(text)
    )
