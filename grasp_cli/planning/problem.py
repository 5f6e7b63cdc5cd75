"""From a validated scenario to the plain arrays and dataclasses the planner works on."""

from __future__ import annotations

import itertools
import logging
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray
from grasp_cli.errors import InputError
from grasp_cli.geometry.hull_faces import largest_faces
from grasp_cli.geometry.mesh import MeshReport, mesh_model
from grasp_cli.geometry.parts import (
    ConvexPart,
    EllipsoidPatch,
    Frustum,
    Polytope,
    Segment,
    Sphere,
)
from grasp_cli.geometry.patch import PatchTolerance
from grasp_cli.geometry.support_distance import fibonacci_directions
from grasp_cli.geometry.transforms import matrix_from_rpy, unit
from grasp_cli.geometry.true_surface import TrueSurface
from grasp_cli.geometry.union import UnionObject
from grasp_cli.hand.chains import Body, Coupling, Finger, Hand, Joint, JointDrive, TouchRule
from grasp_cli.model import expr
from grasp_cli.model.hand_model import BallTip, ChainHandModel, JointModel, UrdfHandModel
from grasp_cli.model.object_model import (
    BoxShape,
    CapsuleShape,
    EllipsoidPatchShape,
    FrustumShape,
    MeshPart,
    Shape,
    SphereShape,
)
from grasp_cli.model.placement_model import Axis, NormalPlacement, SpherePlacement
from grasp_cli.model.placement_model import Placement as PlacementModel
from grasp_cli.model.scenario import Scenario
from grasp_cli.model.settings_model import RobustnessModel
from grasp_cli.model.task_model import BoxTask, MotionTask
from grasp_cli.model.touch import TouchModel
from grasp_cli.model.units import unit_scale
from grasp_cli.planning.perturbations import DEFAULT_TRANSLATION, Perturbations
from grasp_cli.planning.postures import Units
from grasp_cli.quality.friction import Friction, hand_friction, pad_compliance, patch_rules
from grasp_cli.quality.task import TaskSamples
from grasp_cli.search.placement import (
    Placements,
    face_placements,
    joined,
    near_uniform_directions,
    outward_normal,
    plane_polar,
    sphere_latlong,
    with_standoff,
)
from grasp_cli.search.refine import Refine
from grasp_cli.search.scene import Scene, Table, may_clear_table, overlap
from grasp_cli.search.settle import TrueObject
from grasp_cli.search.staged import palm_thickness, palm_touchers

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Problem:
    """Everything the planner needs, as arrays."""

    name: str
    fingerprint: str
    object: UnionObject
    hand: Hand
    families: list[Placements]
    friction: Friction  # per body: the fingers in order, then the palm
    tasks: list[TaskSamples]
    joint_samples: int
    meshes: dict[str, MeshReport] = field(default_factory=dict)  # mesh part -> what was done
    #: mesh part -> its own triangles, the surface its convex parts stand for
    surfaces: dict[str, TrueSurface] = field(default_factory=dict)
    owners: tuple[str, ...] = ()  # convex part -> the scenario part it is of
    robustness: Perturbations | None = None  # robust qualities asked for
    #: per finger, how its flat tip face makes a contact patch (None: it makes none)
    patch_rules: tuple[PatchTolerance | None, ...] | None = None
    #: re-centre the search's near misses of coupled fingers (search.recentre)
    recentre: bool = False
    #: what stands around the object and the open hand's way in (scene)
    scene: Scene = field(default_factory=Scene)
    #: what the squeeze posture needs of the scenario (with a scene; planning/postures.py)
    units: Units | None = None
    #: placements refined around the grasps that carry a task (search.refine; None: the grid)
    refine: Refine | None = None

    @property
    def truth(self) -> TrueObject | None:
        """The mesh parts' own triangles, where contacts settle (None: the parts are exact)."""
        if not self.surfaces:
            return None
        names = list(self.surfaces)
        index = np.array([names.index(o) if o in self.surfaces else -1 for o in self.owners])
        reach, out = [], []
        for name in names:  # a true contact lies within the model's error past it (sampled)
            m = self.meshes[name]
            err = m.surface_error.inside if m.surface_error is not None else 0.0
            reach.append(2.0 * err + (m.fidelity or 0.0))
            out.append(err)
        surfaces = tuple(self.surfaces[n] for n in names)
        return TrueObject(surfaces, index, np.array(reach), np.array(out))


def axis_values(axis: Axis) -> FloatArray:
    """The grid points of an axis. Rounding noise in (to − from)/step does not drop the end."""
    count = int(np.floor((axis.stop - axis.start) / axis.step + 1e-9)) + 1
    values: FloatArray = axis.start + axis.step * np.arange(count, dtype=np.float64)
    if not axis.endpoint and abs(values[-1] - axis.stop) <= 1e-9 * max(1.0, abs(axis.stop)):
        values = values[:-1]
    return values


def shape_part(model: Shape | BallTip, name: str) -> ConvexPart:
    """The convex part of one shape model (an object part or a fingertip)."""
    if isinstance(model, BallTip):
        return Sphere(name=name, radius=model.radius, position=np.array(model.center))
    position = np.array(model.pose.position)
    rotation = matrix_from_rpy(np.array(model.pose.rpy))
    if isinstance(model, CapsuleShape):
        ends = np.array(model.ends)
        return Segment(
            name=name, ends=ends, extension=model.radius, position=position, rotation=rotation
        )
    placed = {"name": name, "position": position, "rotation": rotation}
    extension = model.extension
    if isinstance(model, SphereShape):
        return Sphere(radius=model.radius, extension=extension, **placed)  # type: ignore[arg-type]
    if isinstance(model, FrustumShape):
        a, b = model.circles
        return Frustum(
            heights=(a.z, b.z),
            radii=(a.radius, b.radius),
            extension=extension,
            **placed,  # type: ignore[arg-type]
        )
    if isinstance(model, EllipsoidPatchShape):
        lat = (model.latitude.lo, model.latitude.hi)
        return EllipsoidPatch(
            a=model.a,
            b=model.b,
            a_y=model.a_y,
            latitudes=lat,
            extension=extension,
            **placed,  # type: ignore[arg-type]
        )
    if isinstance(model, BoxShape):
        half = 0.5 * np.array(model.size)
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        return Polytope(vertices=corners * half, extension=extension, **placed)  # type: ignore[arg-type]
    return Polytope(vertices=np.array(model.vertices), extension=extension, **placed)  # type: ignore[arg-type]


def _mesh_parts(
    model: MeshPart, base_dir: Path, fidelity: float | None
) -> tuple[list[ConvexPart], MeshReport, TrueSurface]:
    """The convex parts of a mesh part posed in O, what became of it (with how far the parts
    lie from its own triangles), and those triangles posed in O."""
    rotation = matrix_from_rpy(np.array(model.pose.rpy))
    position = np.array(model.pose.position)
    made = mesh_model(
        base_dir / model.file,
        model.scale,
        model.convex == "decompose",
        model.decomposition.model_dump(),
        model.max_vertices,
        fidelity,
        model.extension,
    )
    name = model.name
    count = len(made.pieces)
    names = [name] if count == 1 else [f"{name}.{k + 1}" for k in range(count)]
    # a reduced hull carries the rounding that makes it contain the exact one
    parts: list[ConvexPart] = [
        Polytope(
            name=n, vertices=v, hull=hull, position=position, rotation=rotation,
            extension=model.extension + grow,
        )
        for n, (v, grow, hull) in zip(names, made.pieces, strict=True)
    ]  # fmt: skip
    surface = made.surface.placed(rotation, position)
    if not made.report.closed:
        log.warning(
            "%s: the mesh's triangles do not close a solid; its inside is taken as its convex "
            "hull's",
            model.name,
        )
    # as the scenario names it, not where it is
    return parts, replace(made.report, file=model.file), surface


def _chain_joint(j: JointModel) -> Joint:
    return Joint(
        name=j.name,
        kind=j.type,
        origin_position=np.array(j.origin.position),
        origin_rotation=matrix_from_rpy(np.array(j.origin.rpy)),
        axis=unit(np.array(j.axis)),
        gain=j.gain,
        offset=j.offset,
    )


def _chain_hand(hand: ChainHandModel) -> tuple[list[Finger], list[Body], list[JointDrive]]:
    """Fingers, link bodies and joint drives of a hand written as chains."""
    fingers, bodies, drives = [], [], []
    for index, f in enumerate(hand.fingers):
        joints = tuple(_chain_joint(j) for j in f.joints)
        fingers.append(
            Finger(
                name=f.name,
                joints=joints,
                tip_shape=shape_part(f.tip, f"{f.name} tip"),
                approach=None if f.approach is None else unit(np.array(f.approach)),
                beta_lo=f.beta.lo,
                beta_hi=f.beta.hi,
                link=f"{f.name}.link{len(f.joints)}",
            )
        )
        depth = 0
        for k, j in enumerate(f.joints):
            if j.type != "fixed":
                drives.append(JointDrive(j.name, index, j.gain, j.offset, depth))
                depth += 1
            if j.link:
                name = f"{f.name}.link{k + 1}"
                shapes = tuple(shape_part(m, f"{name}.{i + 1}") for i, m in enumerate(j.link))
                bodies.append(Body(name, index, joints[: k + 1], shapes))
    return fingers, bodies, drives


def palm_body(shapes: list[Shape], extra: tuple[ConvexPart, ...] = ()) -> list[Body]:
    """The palm's collision body (shapes in H), if it has any."""
    parts = extra + tuple(shape_part(m, f"palm.{i + 1}") for i, m in enumerate(shapes))
    return [Body("palm", None, (), parts)] if parts else []


def _coupling(scn: Scenario, names: list[str], coupling_tolerance: float | None) -> Coupling:
    c = scn.hand.coupling
    tolerance = c.tolerance if coupling_tolerance is None else coupling_tolerance
    equal = Coupling.all_equal(len(names), [names.index(n) for n in c.equal], tolerance)
    rows = [np.array([r.coefficients.get(n, 0.0) for n in names]) for r in c.linear]
    matrix = np.vstack([equal.matrix, *rows]) if rows else equal.matrix
    rhs = np.r_[equal.rhs, [r.value for r in c.linear]]
    return Coupling(matrix=matrix.reshape(len(rhs), len(names)), rhs=rhs, tolerance=tolerance)


def _hand(scn: Scenario, obj: UnionObject, coupling_tolerance: float | None) -> Hand:
    model = scn.hand
    T_H_root = np.eye(4)
    if isinstance(model, UrdfHandModel):
        from grasp_cli.hand.urdf import urdf_hand

        tips = {f.name: shape_part(f.tip, f"{f.name} tip") for f in model.fingers if f.tip}
        loaded = urdf_hand(model, scn.base_dir, scn.where, tips)
        fingers, bodies, drives = loaded.fingers, loaded.bodies, loaded.drives
        T_H_root = loaded.T_H_root
    else:
        fingers, bodies, drives = _chain_hand(model)
    bodies = bodies + palm_body(model.palm.shapes)
    names = [f.name for f in fingers]
    tolerance = model.collision.tolerance
    if tolerance is None:
        tolerance = DEFAULT_COLLISION_TOLERANCE * 2.0 * obj.bounding_radius
    return Hand(
        tuple(fingers),
        model.palm.offset,
        model.palm.contact,
        _coupling(scn, names, coupling_tolerance),
        bodies=tuple(bodies),
        T_H_root=T_H_root,
        drives=tuple(drives),
        collision_tolerance=float(tolerance),
        check_fingers=model.collision.fingers,
        touch=_touch_rule(model.touch, names),
        palm_link=model.urdf.root if isinstance(model, UrdfHandModel) else "palm",
    )


def _check_link_friction(scn: Scenario, hand: Hand) -> None:
    """Each ``friction.contacts`` key that is neither a finger nor the palm names a link that
    can touch (links touch only under ``hand.touch.links``)."""
    links = {b.name for b in hand.bodies if b.finger is not None} | {f.link for f in hand.fingers}
    for key in scn.friction.contacts:
        if key not in hand.finger_names and key != "palm" and key not in links:
            raise InputError(
                f"{scn.where('friction', 'contacts', key)}friction.contacts has {key!r}, which "
                f"is neither a finger, 'palm' nor a finger's link (the links: "
                f"{', '.join(sorted(links))})"
            )


def _touch_rule(touch: TouchModel | None, names: list[str]) -> TouchRule:
    if touch is None:
        return TouchRule()
    required = tuple(names.index(n) for n in touch.fingers)
    return TouchRule(at_least=touch.at_least, required=required, idle=touch.idle, links=touch.links)


#: the default collision tolerance, relative to the diameter of the object's bounding ball
DEFAULT_COLLISION_TOLERANCE = 1e-3


def _names(axes: tuple[Axis, Axis, Axis]) -> tuple[str, str, str]:
    return (axes[0].name, axes[1].name, axes[2].name)


#: a family's placements -> which of them may give a grasp (:func:`_reach`)
Reach = Callable[[Placements], BoolArray]


#: the most placements one family may ask for: beyond, the arrays that describe them would not
#: fit in memory (a plan of so many takes days; ``grasp plan`` says how long below this)
MAX_PLACEMENTS = 10_000_000


def _axis_count(axis: Axis | None) -> int:
    """How many values an axis has (at most one more than :func:`axis_values` gives), without
    making them."""
    return 1 if axis is None else int(np.floor((axis.stop - axis.start) / axis.step + 1e-9)) + 1


def _check_counts(scn: Scenario) -> None:
    """Refuse a placement family too large to build (:data:`MAX_PLACEMENTS`).

    Raises:
        InputError: naming the family, with its count.
    """
    for i, p in enumerate(scn.placements):
        if isinstance(p, NormalPlacement):
            if p.near_uniform is not None:  # a table may thin a sphere of up to 16 × count
                thinned = p.near_uniform.reachable and scn.scene is not None
                directions = p.near_uniform.count * (MAX_THINNING if thinned else 1)
            else:
                directions = _axis_count(p.latitude) * _axis_count(p.longitude)
            grid = directions * _axis_count(p.rotation)
        elif isinstance(p, SpherePlacement):
            grid = _axis_count(p.latitude) * _axis_count(p.longitude) * _axis_count(p.rotation)
        else:
            grid = _axis_count(p.radius) * _axis_count(p.angle) * _axis_count(p.rotation)
        count = grid * _axis_count(p.standoff)
        if count > MAX_PLACEMENTS:
            raise InputError(
                f"{scn.where('placements', i)}this family asks for {count:.3g} placements (its "
                f"axes' values multiplied), more than the {MAX_PLACEMENTS:,} that can be built: "
                "make its steps larger or near_uniform.count smaller"
            )


def _placements(
    scn: Scenario, obj: UnionObject, groups: dict[str, list[int]], reach: Reach | None = None
) -> list[Placements]:
    _check_counts(scn)
    families = _surface_placements(scn, obj, groups, reach)
    return [_standing_off(p, f) for p, f in zip(scn.placements, families, strict=True)]


def _standing_off(p: PlacementModel, f: Placements) -> Placements:
    return f if p.standoff is None else with_standoff(f, axis_values(p.standoff), p.standoff.name)


def _surface_placements(
    scn: Scenario, obj: UnionObject, groups: dict[str, list[int]], reach: Reach | None
) -> list[Placements]:
    out = []
    for p in scn.placements:
        if isinstance(p, NormalPlacement):
            out.append(_normal_placements(p, obj, groups, reach))
            continue
        if isinstance(p, SpherePlacement):
            part = obj.parts[obj.part_index(p.part)]
            assert isinstance(part, Sphere)  # checked by the scenario model
            axes = (p.latitude, p.longitude, p.rotation)
            out.append(
                sphere_latlong(
                    part.position,
                    part.rotation,
                    part.radius + part.extension,
                    axis_values(p.latitude),
                    axis_values(p.longitude),
                    axis_values(p.rotation),
                    names=_names(axes),
                    part=p.part,
                )
            )
        else:
            axes = (p.radius, p.angle, p.rotation)
            out.append(
                plane_polar(
                    np.array(p.origin),
                    np.array(p.outward_normal),
                    np.array(p.x_axis),
                    axis_values(p.radius),
                    axis_values(p.angle),
                    axis_values(p.rotation),
                    names=_names(axes),
                    part=p.part or "",
                )
            )
    return out


def _normal_placements(
    p: NormalPlacement, obj: UnionObject, groups: dict[str, list[int]], reach: Reach | None
) -> Placements:
    indices = groups[p.part] if p.part else None
    names = (p.names[0], p.names[1], p.rotation.name)

    def around_of(lat: FloatArray, lon: FloatArray) -> Placements:
        return outward_normal(lambda z: obj.support_point(z, indices), lat, lon,
                              axis_values(p.rotation), names=names, part=p.part or "")  # fmt: skip

    if p.near_uniform is not None and p.near_uniform.reachable and reach is not None:
        around = _reachable_directions(p, p.near_uniform.count, around_of, reach)
    elif p.near_uniform is not None:
        around = around_of(*near_uniform_directions(p.near_uniform.count))
    else:
        assert p.latitude is not None and p.longitude is not None
        around = around_of(*(
            g.ravel()
            for g in np.meshgrid(axis_values(p.latitude), axis_values(p.longitude), indexing="ij")
        ))  # fmt: skip
    if not p.faces:
        return around
    faces = largest_faces(_hull_points(obj, indices), p.faces)
    return joined(around, face_placements(faces, axis_values(p.rotation), names, p.part or ""))


#: the near-uniform directions thinned by a table are drawn from at most this many times as many
MAX_THINNING = 16


def _reachable_directions(
    p: NormalPlacement,
    count: int,
    around_of: Callable[[FloatArray, FloatArray], Placements],
    reach: Reach,
) -> Placements:
    """At least ``count`` near-uniform directions from which some placement may give a grasp
    (``reach``; with a table: the open hand can clear it), spread over those alone. A Fibonacci
    sphere of m points, m from ``count`` up, grows by the share it keeps until ``count`` of its
    directions are kept (at most :data:`MAX_THINNING` times ``count`` points); every placement of
    a kept direction stays (the search counts what the table rules out among them). The same
    sphere and the same test on every machine, so the same directions."""
    m, per = (
        count,
        len(axis_values(p.rotation)) * (1 if p.standoff is None else len(axis_values(p.standoff))),
    )
    while True:
        lat, lon = near_uniform_directions(m)
        ok = reach(_standing_off(p, around_of(lat, lon))).reshape(m, per).any(axis=1)
        kept = int(ok.sum())
        if kept >= count or m >= MAX_THINNING * count:
            break
        m = min(MAX_THINNING * count, max(m + 1, -(-m * count // max(kept, 1))))
    log.info(
        "placements: %d of %d near-uniform directions leave the open hand a way clear of the "
        "table (%d asked)", kept, m, count,
    )  # fmt: skip
    return replace(around_of(lat[ok], lon[ok]), thinned=(kept, m))


#: support directions that stand for a curved part in the hull whose faces are placed on
HULL_DIRECTIONS = 642


def _hull_points(obj: UnionObject, indices: list[int] | None) -> FloatArray:
    """Points whose hull is the hull of the object's parts (or of ``indices``): a polytope's
    vertices, a curved part's support points in HULL_DIRECTIONS directions. -> (n, 3)"""
    points = []
    for k in range(len(obj.parts)) if indices is None else indices:
        part = obj.parts[k]
        if isinstance(part, Polytope) and part.extension == 0:
            points.append(part.position + part.hull_vertices @ part.rotation.T)
        else:
            points.append(part.support_point(fibonacci_directions(HULL_DIRECTIONS)))
    return np.concatenate(points)


def task_samples(scn: Scenario, obj: UnionObject | None = None) -> list[TaskSamples]:
    """The scenario's tasks as the wrenches to balance (``obj``: the object's parts, when built
    already; a motion task with a density needs them)."""
    out = []
    for i, task in enumerate(scn.tasks):
        if isinstance(task, MotionTask):
            with np.errstate(all="ignore"):  # a value that is not finite is reported here
                motion = _motion_samples(scn, task, obj)
            assert motion.times is not None
            _all_finite(motion.wrenches, motion.times, scn.where("tasks", i) + "the motion's "
                        "wrench", "its position and orientation must be finite, with finite "
                        "derivatives, at every sample")  # fmt: skip
            out.append(motion)
            continue
        gravity = None if task.gravity is None else np.array(task.gravity, dtype=np.float64)
        if isinstance(task, BoxTask):
            corners = {
                tuple(c) for c in itertools.product(*zip(task.lower, task.upper, strict=True))
            }
            out.append(TaskSamples(task.name, "box", np.array(sorted(corners)), None, gravity))
            continue
        times: FloatArray = np.arange(task.samples, dtype=np.float64) * (task.period / task.samples)
        columns = []
        for c, e in enumerate(task.wrench):
            with np.errstate(all="ignore"):  # a value that is not finite is reported below
                values = expr.parse(e, ("t",), scn.constants).evaluate({"t": times})
            column = np.broadcast_to(np.asarray(values, dtype=np.float64), times.shape)
            _all_finite(column, times, f"{scn.where('tasks', i, 'wrench', c)}{e!r}",
                        "every sample of a task's wrench must be a finite number")  # fmt: skip
            columns.append(column)
        out.append(TaskSamples(task.name, "trajectory", np.stack(columns, axis=1), times, gravity))
    return out


def _all_finite(values: FloatArray, times: FloatArray, what: str, rule: str) -> None:
    """Refuse a task whose samples are not all finite, naming the first. values : (K,) or
    (K, 6), times : (K,)

    Raises:
        InputError: ``what`` is … at t = … (sample k, one of n): ``rule``.
    """
    rows = values.reshape(len(times), -1)
    bad = np.flatnonzero(~np.isfinite(rows).all(axis=1))
    if len(bad):
        k = int(bad[0])
        value = f"is {rows[k, 0]}" if rows.shape[1] == 1 else "is not finite"
        raise InputError(f"{what} {value} at t = {times[k]:g} (sample {k}, one of {len(bad)}): "
                         f"{rule}")  # fmt: skip


def tasks_need_object(scn: Scenario) -> bool:
    """Some task's wrenches follow from the object's geometry (a motion task with a density)."""
    return any(isinstance(t, MotionTask) and t.density is not None for t in scn.tasks)


def _motion_samples(scn: Scenario, task: MotionTask, obj: UnionObject | None) -> TaskSamples:
    """A motion task's wrenches (its weight is among them, turning with the object: no separate
    gravity for the simulator)."""
    from grasp_cli.model.motion import motion_wrenches

    who = f"motion task {task.name!r}"
    metres = unit_scale(scn, "length", who)[0]
    newtons = unit_scale(scn, "force", who)[0]
    body = None
    if task.density is not None:  # from the object's geometry
        from grasp_cli.geometry.mass import mass_properties

        body = mass_properties(obj or build_object(scn)[0], task.density, metres)
    times, wrenches = motion_wrenches(task, scn.constants, metres, newtons, body)
    return TaskSamples(task.name, "motion", wrenches, times, None)


def select_tasks(
    tasks: list[TaskSamples], names: list[str], scenario_path: str
) -> list[TaskSamples]:
    """The tasks named (all of them when none is), checking every name exists."""
    known = [t.name for t in tasks]
    for name in names:
        if name not in known:
            raise InputError(f"no task {name!r} in {scenario_path}; its tasks are {known}")
    return [t for t in tasks if not names or t.name in names]


def build_object(
    scn: Scenario,
) -> tuple[UnionObject, dict[str, list[int]], dict[str, MeshReport], dict[str, TrueSurface]]:
    """The object's convex parts; each scenario part's indices among them; what became of each
    mesh part; each mesh part's own triangles (its true surface), posed in O."""
    parts: list[ConvexPart] = []
    groups: dict[str, list[int]] = {}
    meshes: dict[str, MeshReport] = {}
    surfaces: dict[str, TrueSurface] = {}
    for model in scn.object.parts:
        if isinstance(model, MeshPart):
            made, meshes[model.name], surfaces[model.name] = _mesh_parts(
                model, scn.base_dir, scn.object.fidelity
            )
        else:
            made = [shape_part(model, model.name)]
        groups[model.name] = list(range(len(parts), len(parts) + len(made)))
        parts += made
    return UnionObject(tuple(parts)), groups, meshes, surfaces


def build_problem(
    scn: Scenario, coupling_tolerance: float | None = None, robust: bool = False
) -> Problem:
    """Turn a scenario into arrays. ``coupling_tolerance`` overrides the scenario's; ``robust``
    asks for robust qualities (with the scenario's ``robustness`` or its defaults), as the
    section's presence does."""
    obj, groups, meshes, surfaces = build_object(scn)
    hand = _hand(scn, obj, coupling_tolerance)
    _check_link_friction(scn, hand)
    if hand.touch.links and scn.search.recentre:
        raise InputError(
            f"{scn.where('hand', 'touch', 'links')}search.recentre re-closes the fingers on "
            "their tips alone, not yet link by link: plan with links touching without it, or "
            "drop touch.links"
        )
    wants_robust = robust or scn.robustness is not None
    if wants_robust and hand.touch.links and hand.palm_contact and not hand.palm_seats:
        raise InputError(
            f"{scn.where('hand', 'palm', 'contact')}robust quality where links touch re-closes "
            "the hand as the search does, and a palm without collision geometry (palm.shapes, "
            "or the URDF palm's) touches only at a placement's own point: give the palm its "
            "shapes, or set palm.contact: false"
        )
    if hand.touch.links:
        from grasp_cli.search.staged import opening_fingers

        for name in opening_fingers(hand):
            log.warning(
                "%s: finger %s seems to open as its beta grows (its tip leaves the hand's axis "
                "without rising toward the object); links touch as a finger closes from "
                "beta.lo, so it may meet little: if so, drive it the other way (negate its "
                "joints' gains and its beta bounds)",
                scn.name,
                name,
            )
    scene = _scene(scn, obj, hand)
    recentre = scn.search.recentre and len(hand.coupling.rhs) > 0
    return Problem(
        name=scn.name,
        fingerprint=scn.fingerprint(),
        object=obj,
        hand=hand,
        families=_placements(scn, obj, groups, _reach(scene, hand, recentre)),
        friction=hand_friction(scn),
        tasks=task_samples(scn, obj),
        joint_samples=scn.search.joint_samples,
        meshes=meshes,
        surfaces=surfaces,
        owners=part_owners(groups, len(obj.parts)),
        robustness=_robustness(scn, obj) if robust or scn.robustness is not None else None,
        patch_rules=patch_rules(scn, hand.collision_tolerance),
        recentre=recentre,
        scene=scene,
        units=_units(scn) if scn.scene is not None else None,
        refine=_refine(scn),
    )


def _refine(scn: Scenario) -> Refine | None:
    """``search.refine`` as the planner takes it, checked against the tasks and placements."""
    r = scn.search.refine
    if r is None:
        return None
    names = [t.name for t in scn.tasks]
    for i, name in enumerate(r.tasks or []):
        if name not in names:
            raise InputError(
                f"{scn.where('search', 'refine', 'tasks', i)}no task {name!r}: the tasks are "
                f"{names}"
            )
    if not any(isinstance(p, NormalPlacement) for p in scn.placements):
        raise InputError(
            f"{scn.where('search', 'refine')}refines outward_normal placements, and this "
            "scenario has none: add one (kind: outward_normal), or drop search.refine"
        )
    return Refine(r.rounds, r.angle, r.directions, r.quality, tuple(r.tasks or ()), r.placements)


def _reach(scene: Scene, hand: Hand, recentre: bool) -> Reach | None:
    """With a table: which placements leave the open hand a way clear of it
    (:func:`grasp_cli.search.scene.may_clear_table`; a palm that seats slides by up to its
    thickness where the placement sets its face on the object). None without a table, or where
    the search re-centres near misses (a re-centred palm may stand elsewhere)."""
    if scene.table is None or recentre:
        return None
    travel = palm_thickness(palm_touchers(hand)) if hand.palm_seats else 0.0

    def reach(family: Placements) -> BoolArray:
        rotation, position = family.hand_poses(hand.palm_offset)
        slide = np.where(family.distances == 0.0, travel, 0.0)
        return may_clear_table(scene, hand, rotation, position, slide, hand.collision_tolerance)

    return reach


#: the open hand's way in and the lift, when the scene names no length (m, as the peers take it)
APPROACH_METRES = 0.1
LIFT_METRES = 0.1


def _scene(scn: Scenario, obj: UnionObject, hand: Hand) -> Scene:
    """The scene of the scenario: its table as a plane in O (at the object's lowest point along
    the normal for ``rests: true``, the planning model's, whose pieces hold a mesh), its bodies
    as convex parts in O, the approach's and the lift's lengths in the scenario's units, and the
    fingers' pre-shape on the way in. A table the object sinks into, a body that overlaps it,
    or a pre-shape of a finger the hand has not or outside its β bounds, is refused."""
    model = scn.scene
    if model is None:
        return Scene()
    tolerance = hand.collision_tolerance

    def length(value: float | None, default: float, what: str) -> float:
        return float(value) if value is not None else default / unit_scale(scn, "length", what)[0]

    table = None
    if model.table is not None:
        normal = unit(np.array(model.table.normal))
        if model.table.stable_pose is not None:
            normal = _stable_normal(scn, obj, model.table.stable_pose)
        lowest = -max(float(p.support(-normal[None])[0]) for p in obj.parts)
        height = lowest if model.table.height is None else float(model.table.height)
        if lowest < height - tolerance:
            raise InputError(
                f"{scn.where('scene', 'table', 'height')}the object reaches {height - lowest:.6g} "
                f"below the table (its lowest point along the normal is at {lowest:.6g}, the "
                f"table at {height:.6g}): lower the table to {lowest:.6g}, or say rests: true"
            )
        table = Table(normal, height)
    bodies = None
    if model.bodies:
        parts: list[ConvexPart] = []
        for k, body in enumerate(model.bodies):
            made = (
                _mesh_parts(body, scn.base_dir, scn.object.fidelity)[0]
                if isinstance(body, MeshPart)
                else [shape_part(body, body.name)]
            )
            for part in made:
                depth, into = overlap(part, obj)
                if depth > tolerance:
                    raise InputError(
                        f"{scn.where('scene', 'bodies', k)}scene body {body.name!r} overlaps "
                        f"the object's part {into!r} by {depth:.6g}: a scene body stands beside "
                        "the object; move it clear"
                    )
            parts += made
        bodies = UnionObject(tuple(parts))
    approach = length(model.approach, APPROACH_METRES, "the approach's default length")
    lift = length(model.lift, LIFT_METRES, "the lift's default height")
    return Scene(table, approach, bodies, lift, given=True, pregrasp=_pregrasp(scn, hand))


def _pregrasp(scn: Scenario, hand: Hand) -> FloatArray | None:
    """The fingers' β as the open hand comes in (m,), from ``scene.pregrasp`` (None: none)."""
    assert scn.scene is not None
    given = scn.scene.pregrasp
    if not given:
        return None
    names = hand.finger_names
    out = np.array([f.beta_lo for f in hand.fingers])
    for name, value in given.items():
        where = scn.where("scene", "pregrasp", name)
        if name not in names:
            raise InputError(f"{where}the hand has no finger {name!r}: its fingers are "
                             f"{', '.join(names)}")  # fmt: skip
        finger = hand.fingers[names.index(name)]
        if not finger.beta_lo <= float(value) <= finger.beta_hi:
            raise InputError(
                f"{where}finger {name!r} comes in at β {float(value):.6g}, outside its bounds "
                f"[{finger.beta_lo:.6g}, {finger.beta_hi:.6g}]: give a β within them"
            )
        out[names.index(name)] = float(value)
    return out


def _stable_normal(scn: Scenario, obj: UnionObject, rank: int) -> FloatArray:
    """The table's normal (in O) under the object in its stable pose of ``rank``."""
    from grasp_cli.geometry.stable_poses import stable_poses

    normals, shares = stable_poses(obj)
    if rank >= len(normals):
        raise InputError(
            f"{scn.where('scene', 'table', 'stable_pose')}the object has {len(normals)} stable "
            f"poses (0 the most probable, {len(normals) - 1} the least): give stable_pose "
            f"0-{len(normals) - 1}"
        )
    log.info(
        "the table under the object's stable pose %d (of %d, probability %.3g): normal %s",
        rank, len(normals), shares[rank], np.round(normals[rank], 6).tolist(),
    )  # fmt: skip
    return np.asarray(normals[rank], dtype=np.float64)


def _units(scn: Scenario) -> Units:
    """SI per length and force unit, and the pulls protocol's servos, for the squeeze."""
    pulls = scn.simulation.pulls
    return Units(
        unit_scale(scn, "length", "the squeeze posture")[0],
        unit_scale(scn, "force", "the squeeze posture")[0],
        pulls.kp_revolute, pulls.kp_prismatic, pulls.mu, pulls.grip,
        {name: give for name, give in pad_compliance(scn).items() if give > 0.0},
    )  # fmt: skip


def _robustness(scn: Scenario, obj: UnionObject) -> Perturbations:
    """The perturbations of the scenario's ``robustness`` section (or its defaults)."""
    model = scn.robustness or RobustnessModel()
    translation = model.translation
    if translation is None:
        translation = DEFAULT_TRANSLATION * 2.0 * obj.bounding_radius
    return Perturbations(float(translation), float(model.rotation), model.samples, model.seed)


def part_owners(groups: dict[str, list[int]], count: int) -> tuple[str, ...]:
    """The scenario part each convex part belongs to."""
    out = [""] * count
    for name, indices in groups.items():
        for i in indices:
            out[i] = name
    return tuple(out)
