"""A planned grasp as a MuJoCo model: the object free, the hand fixed at its pose, the fingers
and the palm pressing on servos whose force is capped at what the contact's force limit allows.

Frames: the world is the object frame O (the object starts at the identity). Lengths are converted
to metres (``SimSettings.length_scale``) and forces to newtons, so MuJoCo's own scales (contact
softness widths, tolerances) mean what they were made for.

Each finger is one degree of freedom, as in the planner: its driving joint (the first moving joint
of the tip's chain) carries a position actuator with gear ``1/(dq/dβ)``, so the actuator's length
is β (up to a constant) and its force the generalised force along β; every other moving joint of
the finger follows through a joint equality ``q = offset + gain · β``. By virtual work a stalled
finger satisfies ``F = f · ∂p/∂β`` (p the contact point on the tip), so the cap
``F = f_max (v_n − μ |v_t|)`` keeps the contact's normal force at most ``f_max`` whichever way
friction acts. The servo's stiffness makes the force reach the cap ``closing`` × the object's size
past the contact; its target lies ``preload`` of that distance past the contact, so at
``preload: 1`` a stalled finger presses with its limit, and less only when the object gives way
towards it. A finger whose pad gives is pressed by force instead: its target is its bound, its
cap ``preload`` × the limit's, so it presses with that wherever its pad stalls. The palm is a pad
on a servo of its own along its normal, capped the same way.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import InputError
from grasp_cli.geometry.parts import ConvexPart
from grasp_cli.geometry.transforms import quaternion_from_matrix, tangent_basis
from grasp_cli.hand.chains import Finger, Hand, Joint
from grasp_cli.planning.problem import Problem
from grasp_cli.quality.contacts import ContactSet
from grasp_cli.quality.grip import grip_forces
from grasp_cli.search.patches import pressed_sink
from grasp_cli.search.settle import ModelQuery, march
from grasp_cli.sim.compliance import Pad, soften, tiles
from grasp_cli.sim.geoms import GeomShape, geom_shape
from grasp_cli.sim.settings import PullSettings, SimSettings

#: a finger whose friction could jam it (v_n ≤ μ |v_t|) still pushes with this share of f_max v_n
MIN_LEVER = 0.1

#: the least thickness of a hand geom, relative to the object's size: thinner ones (a flat pad)
#: let the object's soft contacts pass through them
MIN_WIDTH = 1e-3

#: collision groups: hand geoms collide with the object's and with nothing else
HAND_TYPE, OBJECT_TYPE = 2, 1


@dataclass(frozen=True)
class Drive:
    """The servo of one finger (or of the palm, or of one joint under the pulls protocol): its
    actuator, and the control that sets its target past the contact (the cap lives in the
    actuator's force range); ``start`` is the planned one, where a squeeze starts from."""

    name: str
    actuator: int
    target: float
    start: float | None = None


@dataclass(frozen=True)
class Scene:
    """The compiled model and where its parts are."""

    model: Any  # mujoco.MjModel
    object_body: int
    qpos0: FloatArray  # (nq,) the planned configuration
    drives: tuple[Drive, ...]
    size: float  # m: diameter of the object's bounding ball
    mass: float  # kg
    #: the pulls protocol's grip: the least contact's normal force relative to its limit
    grip: float | None = None


def hand_frame(hand: Hand, hand_pose: FloatArray) -> FloatArray:
    """The hand frame H in O (``T_O_H``), from the root link's pose in O (``hand_pose``,
    ``T_O_root``, as plan.json gives it). (4, 4) -> (4, 4)"""
    return hand.hand_in_object(hand_pose)


@dataclass(frozen=True)
class _Surface:
    """Friction of one body's geoms: μ, torsion (a length, 0 for none), and MuJoCo's condim;
    for a finger's pad that gives, how far (m) under which force (N)."""

    mu: float
    torsion: float
    compliance: float = 0.0
    limit: float = 0.0

    @property
    def condim(self) -> int:
        if self.mu == 0.0:
            return 1
        return 4 if self.torsion > 0.0 else 3


def build_scene(
    problem: Problem,
    grasp: ContactSet,
    pose: FloatArray,
    beta: FloatArray,
    settings: SimSettings,
    pulls: PullSettings | None = None,
    joint_positions: dict[str, float] | None = None,
    tabletop: bool = False,
) -> Scene:
    """The MuJoCo model of ``grasp`` with the hand frame at ``pose`` (H in O, (4, 4)) and the
    fingers at ``beta`` (m,). With ``pulls``, the model of the pulls protocol instead: every
    moving joint on its own position servo (stiffness ``kp_*``), its target the joint's value
    ``squeeze`` past the contact; the palm rigid with the hand; the protocol's friction, contact
    softness, solver and object mass. Where links touch (``hand.touch.links``, pulls only),
    every joint starts at the grasp's ``joint_positions`` (links held some of them) and every
    link of a finger, its tip link's elements among them, is a body of its own. ``tabletop``
    (the lift protocol, with ``pulls``): the scenario's scene stands around the object (its
    table a plane, its bodies fixed), gravity pulls down the table's normal, and the hand moves
    (:func:`_moved_hand`)."""
    import mujoco

    s = settings.length_scale
    size = 2.0 * problem.object.bounding_radius * s
    held = problem.hand.touch.links
    if held and (pulls is None or joint_positions is None):
        raise InputError(
            "grasps whose links touch are simulated under the pulls protocol only, from their "
            "joint_positions: run grasp verify --protocol pulls"
        )
    if not held:
        beta = touching(problem, pose, beta, grasp.bodies)
    spec = mujoco.MjSpec()
    spec.modelname = problem.name
    _options(spec, settings)
    if pulls is not None:
        _pull_options(spec, pulls)
    _add_object(spec, problem, settings, pulls, tabletop)
    if tabletop:
        _add_surroundings(spec, problem, settings)
    hand_body = spec.worldbody.add_body(
        name="hand", pos=pose[:3, 3] * s, quat=quaternion_from_matrix(pose[:3, :3])
    )
    if tabletop:
        _moved_hand(spec, hand_body, pose, s)
    surfaces = _surfaces(problem, grasp, settings, pulls)
    built = _Built(spec, problem, grasp, settings, pulls, surfaces, size)
    built.palm_and_links(hand_body)
    for i in range(len(problem.hand.fingers)):
        built.finger(hand_body, i, pose, float(beta[i]), joint_positions if held else None)
    if tabletop:  # the arm carries the hand's weight
        for body in [hand_body, *hand_body.find_all(mujoco.mjtObj.mjOBJ_BODY)]:
            body.gravcomp = 1.0
    model = _compile(spec, problem.name)
    obj = model.body("object").id
    soften(model, built.pads, obj)  # compliant pads: their springs
    qpos0 = model.qpos0.copy()
    for name, value in built.joints.items():
        qpos0[model.jnt_qposadr[model.joint(name).id]] = value
    drives, grip = built.drives, None
    if pulls is not None:
        forces, grip = grip_forces(grasp, pulls.mu, pulls.grip)
        drives = _gripping(model, qpos0, drives, problem, grasp, forces, settings,
                           None if held else (pose, beta))  # fmt: skip
    return Scene(
        model=model,
        object_body=obj,
        qpos0=qpos0,
        drives=tuple(drives),
        size=size,
        mass=float(model.body_mass[obj]),
        grip=grip,
    )


def _moved_hand(spec: Any, hand_body: Any, pose: FloatArray, s: float) -> None:
    """A hand the lift protocol moves: free, welded to a mocap target (``hand.target``) that the
    protocol sets, so its motion has a velocity that friction sees (a mocap hand itself would
    jump from pose to pose); its bodies' weight compensated, as a robot's arm carries it."""
    import mujoco

    hand_body.add_freejoint(name="hand")
    spec.worldbody.add_body(
        name="hand.target", pos=pose[:3, 3] * s, quat=quaternion_from_matrix(pose[:3, :3]),
        mocap=True,
    )  # fmt: skip
    weld = spec.add_equality(
        name="hand.weld", type=mujoco.mjtEq.mjEQ_WELD, objtype=mujoco.mjtObj.mjOBJ_BODY,
        name1="hand", name2="hand.target",
    )  # fmt: skip
    weld.solref = [2.0 * spec.option.timestep, 1.0]  # as stiff as the time step allows
    weld.solimp = [0.99, 0.999, 0.001, 0.5, 2.0]


def _add_surroundings(spec: Any, problem: Problem, settings: SimSettings) -> None:
    """The scene's table (a plane) and bodies (fixed geoms), which both the object and the hand
    collide with; gravity down the table's normal."""
    import mujoco

    s, scene = settings.length_scale, problem.scene
    assert settings.lift is not None
    spec.option.gravity = list(-settings.lift.gravity * scene.up)
    both = OBJECT_TYPE | HAND_TYPE
    if scene.table is not None:
        normal = scene.table.normal
        side, _ = tangent_basis(normal[None])
        frame = np.column_stack([side[0], np.cross(normal, side[0]), normal])
        plane = spec.worldbody.add_geom(
            name="table", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 1.0],
            pos=normal * scene.table.height * s, quat=quaternion_from_matrix(frame),
        )  # fmt: skip
        plane.contype, plane.conaffinity = OBJECT_TYPE, both
    if scene.bodies is not None:
        for k, part in enumerate(scene.bodies.parts):
            shape = geom_shape(part, f"scene.{part.name or k + 1}", s)
            _add_geom(spec, spec.worldbody, shape, OBJECT_TYPE, 0.0, None)
            spec.geom(shape.name).conaffinity = both


def _add_object(
    spec: Any,
    problem: Problem,
    settings: SimSettings,
    pulls: PullSettings | None,
    tabletop: bool = False,
) -> None:
    """The free object: its convex parts, with the mass asked for (the protocol's, or the
    scenario's mass or density)."""
    s = settings.length_scale
    shapes = [
        geom_shape(part, f"object.{part.name or k + 1}", s)
        for k, part in enumerate(problem.object.parts)
    ]
    volume = sum(g.volume for g in shapes)
    asked = None if pulls is None else pulls.object_mass
    if tabletop:
        assert settings.lift is not None
        asked = settings.lift.object_mass
    mass = settings.mass if asked is None else asked
    density = settings.density if mass is None else mass / volume
    body = spec.worldbody.add_body(name="object")
    body.add_freejoint(name="object")
    for shape in shapes:
        _add_geom(spec, body, shape, OBJECT_TYPE, float(density or 0.0), None)


@dataclass
class _Built:
    """The hand as it is added to a model: its drives and the joints' starting values so far."""

    spec: Any
    problem: Problem
    grasp: ContactSet
    settings: SimSettings
    pulls: PullSettings | None
    surfaces: dict[str, _Surface]
    size: float
    drives: list[Drive] = field(default_factory=list)
    joints: dict[str, float] = field(default_factory=dict)
    pads: list[Pad] = field(default_factory=list)  # compliant pads, to be calibrated

    def palm_and_links(self, hand_body: Any) -> None:
        """The palm (on a capped pad, as a finger, when it touches at a placement's point and
        the tasks are tried) and the links rigid with it, each where its chain from H puts it."""
        hand, settings, s = self.problem.hand, self.settings, self.settings.length_scale
        carrier = hand_body
        # a palm that touches with its own geometry has it below; the pad stands for a palm
        # plane that touches at a placement's point
        if hand.palm_contact and not hand.palm_seats:
            task_trial = self.pulls is None
            pad, disc = _add_palm(
                hand_body, hand, self.problem.object.bounding_radius, s, task_trial
            )
            _add_geom(
                self.spec,
                pad,
                disc,
                HAND_TYPE,
                settings.hand_density,
                self.surfaces["palm"],
                self.size,
            )
            if task_trial:
                servo = _palm_servo(self.problem, self.grasp, settings, self.size)
                self.drives.append(
                    _add_actuator(
                        self.spec, "palm", "palm", 1.0, 0.0, servo, settings, len(self.drives)
                    )
                )
                self.joints["palm"] = 0.0
                carrier = pad
        for b in hand.bodies:
            if b.finger is not None:
                continue
            link = carrier
            if b.joints:
                rot, pos = b.poses(np.zeros(1))
                link = carrier.add_body(
                    name=f"{b.name}.link", pos=pos[0] * s, quat=quaternion_from_matrix(rot[0])
                )
            for k, part in enumerate(b.shapes):
                geom = geom_shape(part, f"{b.name}.{k + 1}", s)
                _add_geom(
                    self.spec,
                    link,
                    geom,
                    HAND_TYPE,
                    settings.hand_density,
                    self.surfaces["palm"],
                    self.size,
                )

    def finger(
        self,
        hand_body: Any,
        i: int,
        pose: FloatArray,
        beta: float,
        joint_positions: dict[str, float] | None = None,
    ) -> None:
        """Finger ``i``'s links at ``beta`` (or, where links held its joints, at
        ``joint_positions``), with its servo: one capped drive for the tasks, a position servo
        per moving joint for the pulls."""
        finger, settings = self.problem.hand.fingers[i], self.settings
        s, surface = settings.length_scale, self.surfaces[finger.name]
        tree = _FingerTree(
            self.spec, hand_body, finger, s, self.size, every_joint=self.pulls is not None
        )
        held = joint_positions is not None
        for b in self.problem.hand.bodies:
            # the tip stands for its link, except where every link touches with its own elements
            if b.finger == i and (held or b.name != finger.tip_body):
                pad = b.name == finger.tip_body
                tree.attach(b.joints, b.shapes, b.name, settings, surface, pad)
        if not held or finger.tip_body is None:
            tree.attach(finger.joints, (finger.tip_shape,), f"{finger.name}.tip", settings,
                        surface, True)  # fmt: skip
        self.pads += tree.pads
        if self.pulls is not None:
            start = tree.values(beta) if joint_positions is None else tree.at(joint_positions)
            self.drives += tree.joint_servos(start, self.pulls, len(self.drives))
            self.joints.update(start)
            return
        tree.couple()
        servo = _finger_servo(self.problem, self.grasp, pose, finger, beta, settings, self.size)
        g_d, o_d, _ = tree.moving[tree.driving]
        self.drives.append(
            _add_actuator(
                self.spec, finger.name, tree.driving, tree.gear(), o_d / g_d, servo, settings,
                len(self.drives),
            )
        )  # fmt: skip
        self.joints.update(tree.values(beta))


def touching(
    problem: Problem, pose: FloatArray, beta: FloatArray, bodies: tuple[str, ...] | None = None
) -> FloatArray:
    """Each finger's β where its tip touches the simulated object. On a mesh the planned
    contacts lie on its own triangles, up to the model's error inside the convex pieces the
    simulator collides with (which hold the triangles); started there, a tip would sink into
    them and kick the object away. So each finger opens (or closes) from its planned β until
    it touches the pieces (:func:`grasp_cli.search.settle.march`); one that cannot keeps its β,
    and so does one that makes no contact (not among ``bodies``, when given).
    pose (4, 4) H in O; beta (m,) -> (m,)"""
    truth = problem.truth
    if truth is None or not truth.any():
        return beta
    rotation, position = pose[None, :3, :3], pose[None, :3, 3]
    out = np.array(beta, dtype=np.float64)
    reach = float(np.max(truth.reach))
    for i, finger in enumerate(problem.hand.fingers):
        if bodies is not None and finger.name not in bodies:
            continue
        query = ModelQuery(problem.object, finger.tip_shape)
        found, _, _, ok, _ = march(query, finger, rotation, position, out[i : i + 1], reach)
        if ok[0]:
            out[i] = found[0]
    return out


def _options(spec: Any, settings: SimSettings) -> None:
    """Fixed solver settings (determinism), exact friction cones, no gravity (a task that
    includes the weight turns it on)."""
    import mujoco

    opt = spec.option
    opt.timestep = settings.timestep
    opt.gravity = [0.0, 0.0, 0.0]
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.solver = mujoco.mjtSolver.mjSOL_NEWTON
    opt.iterations = 100
    opt.tolerance = 1e-10
    opt.noslip_iterations = 20
    opt.impratio = 10.0
    # stiff contacts: MuJoCo's softness is relative to the bodies' masses, and a task may load a
    # light object with many times its weight; the stiffest the time step allows
    spec.default.geom.solref = [2.0 * settings.timestep, 1.0]
    spec.default.geom.solimp = [0.99, 0.999, 0.001, 0.5, 2.0]
    # bodies without geometry (intermediate joints of a chain) get a token mass
    spec.compiler.boundmass = 1e-6
    spec.compiler.boundinertia = 1e-12


def _pull_options(spec: Any, pulls: PullSettings) -> None:
    """The pulls protocol's solver settings and the hand's contact softness."""
    import mujoco

    opt = spec.option
    opt.timestep = pulls.timestep
    opt.noslip_iterations = pulls.noslip_iterations
    opt.impratio = pulls.impratio
    # the benchmark asks for MuJoCo's native convex collision, the default of this version
    opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_NATIVECCD)
    spec.default.geom.solref = list(pulls.solref)
    spec.default.geom.solimp = [*pulls.solimp, 0.5, 2.0]


def _surfaces(
    problem: Problem, grasp: ContactSet, settings: SimSettings, pulls: PullSettings | None = None
) -> dict[str, _Surface]:
    """Friction per finger and for the palm (torsion in metres): the grasp's contact entry when
    it has one (a grasps file may override the scenario's), else the scenario's; the pulls
    protocol's, where it sets them; where a finger's pad gives, how far (m) under its force
    limit (N)."""
    scale, force, pads = settings.length_scale, settings.force_scale, settings.pads
    f = problem.friction
    out = {
        b: _Surface(float(m), float(t) * scale)
        for b, m, t in zip(f.bodies, f.mu, f.torsions, strict=True)
    }
    g = grasp.friction
    for b, m, t in zip(grasp.bodies, g.mu, g.torsions, strict=True):
        out[b] = _Surface(float(m), float(t) * scale)
    if pulls is not None:
        out = {
            b: _Surface(
                v.mu if pulls.mu is None else pulls.mu,
                v.torsion if pulls.torsion is None else pulls.torsion,
            )
            for b, v in out.items()
        }
    for k, finger in enumerate(problem.hand.fingers):
        if finger.name in pads:
            limit = float(f.force_limit[k]) * force
            out[finger.name] = replace(out[finger.name], compliance=pads[finger.name], limit=limit)
    return out


def _add_geom(
    spec: Any,
    body: Any,
    shape: GeomShape,
    group: int,
    density: float,
    surface: _Surface | None,
    size: float | None = None,
) -> None:
    """One geom on ``body``; a hand geom (``group`` HAND_TYPE) takes ``surface``'s friction and
    must be at least ``MIN_WIDTH`` × ``size`` (the object's, m) thick."""
    import mujoco

    kinds = {
        "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
        "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
        "ellipsoid": mujoco.mjtGeom.mjGEOM_ELLIPSOID,
        "box": mujoco.mjtGeom.mjGEOM_BOX,
        "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
        "mesh": mujoco.mjtGeom.mjGEOM_MESH,
    }
    geom = body.add_geom(
        name=shape.name,
        type=kinds[shape.kind],
        pos=shape.position,
        quat=shape.quaternion,
        size=shape.size,
        density=density,
    )
    if shape.vertices is not None:
        spec.add_mesh(name=shape.name, uservert=shape.vertices.ravel().tolist())
        geom.meshname = shape.name
    if group == OBJECT_TYPE:
        geom.contype, geom.conaffinity, geom.priority = OBJECT_TYPE, HAND_TYPE, 0
        return
    geom.contype, geom.conaffinity, geom.priority = HAND_TYPE, OBJECT_TYPE, 1
    assert surface is not None and size is not None
    if shape.width < MIN_WIDTH * size:
        raise InputError(
            f"the hand's shape {shape.name!r} is {shape.width:.3g} m thick, too thin for the "
            f"simulator to collide it with the object (at least {MIN_WIDTH * size:.3g} m, "
            f"{MIN_WIDTH:g} of the object's size): give it thickness or a rounding (extension)"
        )
    # the hand's geom has priority: the contact takes its friction and its condim
    geom.friction = [surface.mu, surface.torsion, 0.0]
    geom.condim = surface.condim


def _add_palm(
    hand_body: Any, hand: Hand, object_radius: float, scale: float, sliding: bool = True
) -> tuple[Any, GeomShape]:
    """The palm pad: a body that slides along H's z axis (joint ``palm``; rigid with the hand
    unless ``sliding``) carrying a disc whose face is the palm plane (z = offset), as wide as
    the ring of the fingers' first joints (a quarter of the object's bounding radius without
    one). returns the pad's body and disc"""
    import mujoco

    chains = [f.chain_points(0.5 * (f.beta_lo + f.beta_hi)) for f in hand.fingers]
    bases = [float(np.hypot(*c[0, :2])) for c in chains if len(c) > 1]  # first moving joint
    radius = max(bases, default=0.0) or 0.25 * object_radius
    thickness = 0.5 * radius
    centre = np.array([0.0, 0.0, hand.palm_offset - 0.5 * thickness]) * scale
    size = np.array([radius, 0.5 * thickness, 0.0]) * scale
    volume = float(np.pi * size[0] ** 2 * 2.0 * size[1])
    pad = hand_body.add_body(name="palm")
    if sliding:
        pad.add_joint(name="palm", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0.0, 0.0, 1.0])
    quat = np.array([1.0, 0.0, 0.0, 0.0])
    disc = GeomShape("palm", "cylinder", centre, quat, size, None, volume, 2.0 * size[1])
    return pad, disc


@dataclass(frozen=True)
class _Servo:
    """A servo in its own length (β, or the palm's travel) and force: the target, how far past
    the contact the force would reach the cap, and the cap."""

    target: float
    delta: float
    cap: float

    @property
    def kp(self) -> float:
        """The stiffness that reaches the cap ``delta`` short of the target's full travel."""
        return self.cap / self.delta


def _limit(problem: Problem, grasp: ContactSet, body: str) -> tuple[int | None, float]:
    """The row of ``body``'s contact in the grasp (None when it touches nothing) and its force
    limit."""
    rows = [k for k, b in enumerate(grasp.bodies) if b == body]
    if rows:
        return rows[0], float(grasp.friction.force_limit[rows[0]])
    return None, float(problem.friction.force_limit[problem.friction.bodies.index(body)])


def _palm_servo(problem: Problem, grasp: ContactSet, settings: SimSettings, size: float) -> _Servo:
    """The palm pad pushes along its own normal: its travel is the normal displacement."""
    _, limit = _limit(problem, grasp, "palm")
    delta = settings.closing * size
    return _Servo(delta * settings.preload, delta, limit * settings.force_scale)


def _gripping(
    model: Any,
    qpos0: FloatArray,
    drives: list[Drive],
    problem: Problem,
    grasp: ContactSet,
    forces: FloatArray,
    settings: SimSettings,
    at: tuple[FloatArray, FloatArray] | None = None,
) -> list[Drive]:
    """The joint servos' squeeze targets: the grasp's grip ``forces`` (c, 3) on the object
    (:func:`grip_forces`) as joint torques τ = Jᵀ f at the plan (J the Jacobian of each
    finger's contact point on its tip's body, by MuJoCo), each servo's target past its planned
    value by τ / kp, and, where a pad gives, by the travel that sinks it until it carries its
    normal force (:func:`pressed_sink` at the grasp, H in O and the fingers' β ``at``; without
    them, its compliance times the normal force over its limit, as on a flat face)."""
    import mujoco

    scale, force_scale, pads = settings.length_scale, settings.force_scale, settings.pads
    limits = grasp.friction.force_limit

    data = mujoco.MjData(model)
    data.qpos[:] = qpos0
    mujoco.mj_forward(model, data)
    torque = np.zeros(model.nv)
    jacp = np.zeros((3, model.nv))
    sink = np.zeros(model.nv)  # the joints' travel as compliant pads sink in
    for k, body in enumerate(grasp.bodies):
        if body not in problem.hand.finger_names:
            continue  # the palm is rigid with the hand
        link = _geom_body(model, _contact_geom(problem, grasp, k))
        mujoco.mj_jac(model, data, jacp, None, grasp.points[k] * scale, link)
        torque += jacp.T @ (forces[k] * force_scale)
        if body in pads:  # its share of the force limit, sunk in along the inward normal
            inward = jacp.T @ -grasp.normals[k]
            depth = pads[body] * float(forces[k] @ -grasp.normals[k]) / float(limits[k])
            if at is not None:  # on the face it touches (scenario lengths there)
                f = problem.hand.finger_names.index(body)
                pose, beta = at[0], float(at[1][f])
                depth = scale * pressed_sink(
                    problem.object, problem.hand.fingers[f], pose[:3, :3], pose[:3, 3], beta,
                    grasp.points[k], -grasp.normals[k], depth / scale,
                )  # fmt: skip
            if float(inward @ inward) > 0.0:
                sink += inward * depth / float(inward @ inward)
    out = []
    for drive in drives:
        joint = model.actuator_trnid[drive.actuator, 0]
        kp = float(model.actuator_gainprm[drive.actuator, 0])
        assert drive.start is not None
        dof = model.jnt_dofadr[joint]
        target = drive.start + torque[dof] / kp + sink[dof]
        out.append(Drive(drive.name, drive.actuator, target, drive.start))
    return out


def _geom_body(model: Any, name: str) -> int:
    """The body of the geom ``name``, or of its first tile where a compliant pad was cut into
    tiles (:func:`grasp_cli.sim.compliance.tiles`)."""
    try:
        return int(model.geom_bodyid[model.geom(name).id])
    except KeyError:
        return int(model.geom_bodyid[model.geom(f"{name}.1").id])


def _contact_geom(problem: Problem, grasp: ContactSet, k: int) -> str:
    """The name of a geom on the body that contact ``k`` is on: its finger's tip, or where
    links touch, the first element of the link it names (the tip shape for a tip the scenario
    gives, which is on that finger's last link)."""
    body = grasp.bodies[k]
    link = grasp.links[k] if grasp.links else ""
    if not problem.hand.touch.links or not link:
        return f"{body}.tip"
    for b in problem.hand.bodies:
        if b.name == link:
            return link if len(b.shapes) == 1 else f"{link}.1"
    return f"{body}.tip"


def _finger_servo(
    problem: Problem,
    grasp: ContactSet,
    pose: FloatArray,
    finger: Finger,
    beta: float,
    settings: SimSettings,
    size: float,
) -> _Servo:
    """Target and force cap of ``finger``'s servo, from how its contact point moves with β."""
    s = settings.length_scale
    rotation, origin = pose[:3, :3], pose[:3, 3]
    k, limit = _limit(problem, grasp, finger.name)
    if k is not None:
        point, normal, mu = grasp.points[k], grasp.normals[k], float(grasp.friction.mu[k])
    else:  # a finger that touches nothing: it pushes along its motion
        centre, _ = finger.tip(np.array([beta]))
        point, normal, mu = origin + rotation @ centre[0], None, 0.0
    local = rotation.T @ (point - origin)
    velocity = rotation @ finger.closing_velocity(np.array([beta]), local[None])[0]
    speed = float(np.linalg.norm(velocity))
    along = speed if normal is None else float(normal @ velocity)
    reach = max(abs(along), 1e-9 * max(speed, 1e-300)) * s  # m per β, into the object
    # f · v = F at a stalled finger: f_n v_n + f_t · v_t = F with |f_t| ≤ μ f_n, so a cap of
    # f_max (v_n − μ |v_t|) keeps f_n ≤ f_max whichever way friction acts
    slide = float(np.sqrt(max(speed**2 - along**2, 0.0))) * s
    lever = max(reach - mu * slide, MIN_LEVER * reach)
    delta = settings.closing * size / reach
    sign = 1.0 if along >= 0.0 else -1.0
    cap = limit * settings.force_scale * lever
    if settings.pads.get(finger.name, 0.0) > 0.0:
        # a pad that gives is pressed by force: its servo aims at the finger's bound and presses
        # with its share of the cap wherever the pad stalls (on a scan's bulged face the tiles
        # sink further than the planner's springs before they carry it)
        span = finger.beta_hi - beta if sign > 0 else beta - finger.beta_lo
        return _Servo(beta + sign * (delta + max(span, 0.0)), delta, cap * settings.preload)
    target = beta + sign * delta * settings.preload
    return _Servo(target, delta, cap)


class _FingerTree:
    """One finger's bodies: every chain of the finger (its tip's and its links') merged into a
    tree of MuJoCo bodies, one per joint, below the hand's body. Joints that do not move with β
    are welded at their value, unless ``every_joint`` (each then gets a servo of its own)."""

    def __init__(
        self,
        spec: Any,
        root: Any,
        finger: Finger,
        scale: float,
        size: float,
        every_joint: bool = False,
    ) -> None:
        self.spec, self.finger, self.scale, self.size = spec, finger, scale, size
        self.every_joint = every_joint
        self.nodes: dict[tuple[str, ...], Any] = {(): root}
        self.pads: list[Pad] = []  # the tip's geoms, where its pad gives
        self.moving: dict[str, tuple[float, float, float]] = {}  # name -> gain, offset, unit
        self.revolute: dict[str, bool] = {}  # moving joint -> whether it turns (else slides)
        driving = [j for j in finger.joints if j.kind != "fixed" and j.gain != 0.0]
        if not driving:
            raise InputError(
                f"finger {finger.name!r} has no joint that moves with β: the simulator cannot "
                "close it"
            )
        self.driving = self._name(driving[0])

    def _name(self, joint: Joint) -> str:
        return f"{self.finger.name}.{joint.name}"

    def attach(
        self,
        joints: tuple[Joint, ...],
        parts: tuple[ConvexPart, ...],
        name: str,
        settings: SimSettings,
        surface: _Surface,
        pad: bool = False,
    ) -> None:
        """Add the chain ``joints`` (sharing bodies with chains already added) and put ``parts``
        (in the chain's last frame) on its last body; a ``pad`` (the tip's) that gives is cut
        into tiles, each a spring (:mod:`grasp_cli.sim.compliance`)."""
        import mujoco

        path: tuple[str, ...] = ()
        for joint in joints:
            parent = self.nodes[path]
            path = (*path, joint.name)
            if path in self.nodes:
                continue
            rotation, position = joint.origin_rotation, joint.origin_position * self.scale
            still = joint.kind == "fixed" or (joint.gain == 0.0 and not self.every_joint)
            if still and joint.kind == "revolute":
                rotation = rotation @ _axis_angle(joint.axis, joint.offset)
            elif still and joint.kind == "prismatic":
                position = position + rotation @ joint.axis * joint.offset * self.scale
            body = parent.add_body(
                name=f"{self.finger.name}.{'.'.join(path)}",
                pos=position,
                quat=quaternion_from_matrix(rotation),
            )
            if not still:
                revolute = joint.kind == "revolute"
                unit = 1.0 if revolute else self.scale
                kind = mujoco.mjtJoint.mjJNT_HINGE if revolute else mujoco.mjtJoint.mjJNT_SLIDE
                body.add_joint(name=self._name(joint), type=kind, axis=joint.axis)
                self.moving[self._name(joint)] = (joint.gain, joint.offset, unit)
                self.revolute[self._name(joint)] = revolute
            self.nodes[path] = body
        soft = pad and surface.compliance > 0.0
        for k, part in enumerate(parts):
            label = name if len(parts) == 1 else f"{name}.{k + 1}"
            geom = geom_shape(part, label, self.scale)
            density = settings.hand_density
            pieces = tiles(geom) if soft else [geom]
            # a tiled pad twists through its tiles' lever arms, as a planned patch does: no
            # torsional friction of their own
            own = replace(surface, torsion=0.0) if len(pieces) > 1 else surface
            for piece in pieces:
                _add_geom(self.spec, self.nodes[path], piece, HAND_TYPE, density, own, self.size)
            if soft:
                names = tuple(p.name for p in pieces)
                self.pads.append(Pad(names, surface.compliance, surface.limit))

    def gear(self) -> float:
        """d q_driving / d β (SI)."""
        gain, _, unit = self.moving[self.driving]
        return gain * unit

    def couple(self) -> None:
        """Every moving joint other than the driving one follows it: ``q = a0 + a1 q_d``."""
        import mujoco

        g_d, o_d, u_d = self.moving[self.driving]
        for name, (gain, offset, unit) in self.moving.items():
            if name == self.driving:
                continue
            a1 = unit * gain / (u_d * g_d)
            a0 = unit * (offset - gain * o_d / g_d)
            equality = self.spec.add_equality(
                name=f"{name}.follows",
                type=mujoco.mjtEq.mjEQ_JOINT,
                objtype=mujoco.mjtObj.mjOBJ_JOINT,
                name1=name,
                name2=self.driving,
            )
            data = np.zeros(len(equality.data))  # the polynomial's coefficients come first
            data[:2] = a0, a1
            equality.data = data

    def values(self, beta: float) -> dict[str, float]:
        """Each moving joint's value (SI) at ``beta``."""
        return {n: u * (g * beta + o) for n, (g, o, u) in self.moving.items()}

    def at(self, joint_positions: dict[str, float]) -> dict[str, float]:
        """Each moving joint's value (SI) from a grasp's joint positions (by joint name)."""
        prefix = f"{self.finger.name}."
        return {n: u * joint_positions[n.removeprefix(prefix)]
                for n, (_, _, u) in self.moving.items()}  # fmt: skip

    def joint_servos(self, start: dict[str, float], pulls: PullSettings, first: int) -> list[Drive]:
        """A position servo on every moving joint, its target the joint's value ``start``
        for now (the squeeze is set once the model is built: :func:`_gripping`), stiffness by
        the joint's kind, damping by ``dampratio``, with the armature that keeps its natural
        frequency at most ``servo_frequency``."""
        import mujoco

        omega = 2.0 * np.pi * pulls.servo_frequency
        drives = []
        for k, name in enumerate(self.moving):
            actuator = self.spec.add_actuator(
                name=f"{name}.servo", trntype=mujoco.mjtTrn.mjTRN_JOINT, target=name
            )
            kp = pulls.kp_revolute if self.revolute[name] else pulls.kp_prismatic
            self.spec.joint(name).armature = kp / omega**2
            actuator.set_to_position(kp=kp, dampratio=pulls.dampratio)
            drives.append(Drive(name, first + k, start[name], start[name]))
        return drives


def _axis_angle(axis: FloatArray, angle: float) -> FloatArray:
    from grasp_cli.geometry.transforms import matrices_from_axis_angles

    return np.asarray(matrices_from_axis_angles(axis, np.array([angle]))[0])


def _add_actuator(
    spec: Any,
    name: str,
    joint_name: str,
    gear: float,
    shift: float,
    servo: _Servo,
    settings: SimSettings,
    index: int,
) -> Drive:
    """A position servo on ``joint_name`` whose length is the servo's own variable plus
    ``shift`` (gear ``1/gear``, ``gear`` = d q / d variable), with the inertia and damping on
    that joint that make it a critically damped oscillator at ``finger_frequency``."""
    import mujoco

    omega = 2.0 * np.pi * settings.finger_frequency
    joint = spec.joint(joint_name)
    joint.armature = servo.kp / (omega**2 * gear**2)
    joint.damping = [2.0 * servo.kp / (omega * gear**2), 0.0, 0.0]  # the linear term only
    actuator = spec.add_actuator(
        name=f"{name}.servo",
        trntype=mujoco.mjtTrn.mjTRN_JOINT,
        target=joint_name,
        gear=[1.0 / gear, 0, 0, 0, 0, 0],
    )
    actuator.set_to_position(kp=servo.kp)
    actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    actuator.forcerange = [-servo.cap, servo.cap]
    return Drive(name, index, servo.target + shift)


def _compile(spec: Any, name: str) -> Any:
    try:
        return spec.compile()
    except Exception as exc:  # MuJoCo reports a model it cannot build as a plain exception
        raise InputError(f"the simulator cannot build a model of {name!r}: {exc}") from None
