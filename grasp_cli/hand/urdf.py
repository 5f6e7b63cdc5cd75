"""Hands from URDF files: finger chains, link bodies and joint drives from a robot description.

The file is parsed by yourdfpy (it knows mimic joints and resolves ``package://`` and relative mesh
paths); a strict XML parse comes first so that syntax errors and unknown names point at a line.
The hand is the ``root`` link and every link below it. For each finger, the chain runs from the
root to its ``tip_link``: fixed joints are folded into the next joint's origin; revolute,
continuous and prismatic joints move. A joint the scenario drives takes ``gain · β + offset``; a
joint with a ``<mimic>`` follows the joint it mimics (``multiplier · q + offset``, recursively); any
other joint stays at 0. Every link's collision geometry becomes convex parts: box, sphere,
cylinder, and meshes as their convex hulls.
"""

from __future__ import annotations

import difflib
import logging
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import InputError
from grasp_cli.geometry.parts import ConvexPart, Frustum, Polytope, Sphere
from grasp_cli.geometry.transforms import matrix_from_rpy, unit
from grasp_cli.hand.chains import Body, Finger, Joint, JointDrive
from grasp_cli.model.hand_model import UrdfFingerModel, UrdfHandModel

log = logging.getLogger(__name__)

#: a scenario field's location for messages: ``where("hand", "fingers", 0)`` -> "file:3:5: ..."
Where = Callable[..., str]

#: joint limits are met when the driven range is inside them up to this (rad or length)
LIMIT_SLACK = 1e-9


@dataclass(frozen=True)
class UrdfHand:
    """What a URDF contributes to a :class:`~grasp_cli.hand.chains.Hand`."""

    fingers: list[Finger]
    bodies: list[Body]
    drives: list[JointDrive]
    T_H_root: FloatArray  # (4, 4) the root link in H


@dataclass(frozen=True)
class _Drive:
    """A joint's value as ``gain · β_finger + offset`` (``finger`` None: the constant offset)."""

    finger: int | None
    gain: float
    offset: float


class _Source:
    """A URDF file: its yourdfpy model and where its elements are (for messages)."""

    def __init__(self, path: Path, packages: dict[str, Path]) -> None:
        self.path = path
        self.lines = _element_lines(path)
        self.handler = mesh_resolver(path, packages)
        self.robot = _parse(path, self.handler).robot
        self.joints = {j.name: j for j in self.robot.joints}
        self.links = {link.name: link for link in self.robot.links}
        self.parent_joint = self._tree()

    def _tree(self) -> dict[str, Any]:
        """Each link's parent joint, once the joints are known to form a tree (every walk up or
        down the hand would otherwise never end).

        Raises:
            InputError: naming the joint, if a joint names a link the URDF does not have, a
                link has two parent joints, or the joints close a loop.
        """
        parent: dict[str, Any] = {}
        for j in self.robot.joints:
            for link in (j.parent, j.child):
                if link not in self.links:
                    raise self.fail("joint", j.name, f"joint {j.name!r} names the link "
                                    f"{link!r}, which the URDF does not have")  # fmt: skip
            if j.child in parent:
                raise self.fail("joint", j.name, (
                    f"link {j.child!r} is the child of joints {parent[j.child].name!r} and "
                    f"{j.name!r}: a URDF is a tree, each link has one parent joint"))  # fmt: skip
            parent[j.child] = j
        rooted: set[str] = set()  # links whose parent joints lead to a link without one
        for start in parent:
            path, link = [start], parent[start].parent
            while link in parent and link not in rooted:
                if link in path:
                    raise self.fail("joint", parent[link].name, (
                        f"the joints above link {link!r} close a loop: a URDF is a tree, so "
                        "following parent joints must reach a link without one"))  # fmt: skip
                path.append(link)
                link = parent[link].parent
            rooted.update(path)
        return parent

    def where(self, tag: str, name: str) -> str:
        """``file:line: `` of the element ``<tag name=...>`` (or just the file)."""
        line = self.lines.get((tag, name))
        return f"{self.path}:{line}: " if line else f"{self.path}: "

    def fail(self, tag: str, name: str, message: str) -> InputError:
        return InputError(f"{self.where(tag, name)}{message}")

    def chain(self, root: str, link: str) -> list[Any]:
        """The joints from ``root`` down to ``link``, in order (empty when link is root)."""
        joints: list[Any] = []
        current = link
        while current != root:
            joint = self.parent_joint.get(current)
            if joint is None:
                raise self.fail(
                    "link",
                    link,
                    f"the hand's root link {root!r} is not above link {link!r}: give as root a "
                    "link on the path from the robot's base to every tip link",
                )
            joints.append(joint)
            current = joint.parent
        return joints[::-1]

    def below(self, root: str) -> list[str]:
        """The root and every link below it, parents first."""
        children: dict[str, list[str]] = {}
        for j in self.robot.joints:
            children.setdefault(j.parent, []).append(j.child)
        out, todo = [], [root]
        while todo:
            link = todo.pop(0)
            out.append(link)
            todo += children.get(link, [])
        return out


def urdf_hand(
    model: UrdfHandModel, base_dir: Path, where: Where, tips: dict[str, ConvexPart]
) -> UrdfHand:
    """Fingers, bodies and drives of a URDF hand section (paths relative to ``base_dir``;
    ``where`` locates a scenario field for messages; ``tips``: the fingertips the scenario gives
    itself, by finger, instead of the tip links' geometry)."""
    path = base_dir / model.urdf.file
    packages = {name: base_dir / folder for name, folder in model.urdf.packages.items()}
    src = _Source(path, packages)
    root = model.urdf.root
    _known(src, "link", root, where("hand", "urdf", "root"))
    drives = _drives(src, model, where)
    # the scenario gives H in the root link; chains start from the root link in H
    T_root_H = _matrix(model.frame.position, model.frame.rpy)
    T_H_root = np.asarray(np.linalg.inv(T_root_H))
    fingers = [
        _finger(src, model, i, f, drives, T_H_root, where, tips.get(f.name))
        for i, f in enumerate(model.fingers)
    ]
    bodies = _bodies(src, model, drives, T_H_root)
    depth = {j.name: (i, k) for i, f in enumerate(fingers)
             for k, j in enumerate(j for j in f.joints if j.kind != "fixed")}  # fmt: skip
    reported = [
        JointDrive(name, d.finger, d.gain, d.offset,
                   depth[name][1] if depth.get(name, (None,))[0] == d.finger else -1)
        for name, d in drives.items()
        if _moves(src.joints[name])
    ]  # fmt: skip
    return UrdfHand(fingers, bodies, reported, T_H_root)


def mesh_resolver(path: Path, packages: dict[str, Path]) -> Callable[[str], str]:
    """Where a mesh file name of the URDF is: ``package://NAME/`` in ``packages`` when given,
    else searched beside the URDF and above it (yourdfpy's rule); relative names beside it."""
    import yourdfpy

    def resolve(name: str) -> str:
        if name.startswith("package://"):
            package, _, rest = name[len("package://") :].partition("/")
            if package in packages:
                return str(packages[package] / rest)
            found = _find_package(path.parent, package, rest)
            if found is not None:
                return str(found)
            return str(yourdfpy.filename_handler_magic(name, dir=str(path.parent)))
        plain = Path(name[len("file://") :] if name.startswith("file://") else name)
        return str(plain if plain.is_absolute() else path.parent / plain)

    return resolve


def _find_package(start: Path, package: str, rest: str) -> Path | None:
    """``package://package/rest`` the way ROS tools find it without an index: a folder named
    after the package that holds the URDF, or one beside it or beside any folder above it."""
    for folder in [start.resolve(), *start.resolve().parents]:
        roots = [folder, folder / package] if folder.name == package else [folder / package]
        for root in roots:
            if (root / rest).exists():
                return root / rest
    return None


def _parse(path: Path, resolve: Callable[[str], str]) -> Any:
    import yourdfpy

    try:
        return yourdfpy.URDF.load(
            str(path),
            build_scene_graph=False,
            load_meshes=False,
            build_collision_scene_graph=False,
            load_collision_meshes=False,
            filename_handler=resolve,
        )
    except Exception as exc:  # yourdfpy raises many kinds for malformed descriptions
        raise InputError(f"{path}: not a valid URDF: {exc}") from None


def _element_lines(path: Path) -> dict[tuple[str, str], int]:
    """Line of every named link, joint and mesh; a strict parse, so syntax errors are located."""
    from lxml import etree

    try:
        tree = etree.parse(str(path), etree.XMLParser(remove_blank_text=True))
    except etree.XMLSyntaxError as exc:
        line, column = exc.position
        raise InputError(f"{path}:{line}:{column}: XML syntax error: {exc.msg}") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read the URDF file: {exc}") from None
    lines: dict[tuple[str, str], int] = {}
    for element in tree.getroot().iter("link", "joint", "mesh"):
        key = element.get("filename" if element.tag == "mesh" else "name")
        if key is not None and element.sourceline is not None:
            lines.setdefault((str(element.tag), key), int(element.sourceline))
    return lines


def _known(src: _Source, tag: str, name: str, field: str) -> None:
    """``field`` is the message prefix that locates the name in the scenario."""
    names = src.links if tag == "link" else src.joints
    if name in names:
        return
    close = difflib.get_close_matches(name, sorted(names), n=3)
    hint = (
        f"; did you mean {' or '.join(repr(c) for c in close)}?"
        if close
        else f" (it has {len(names)} {tag}s)"
    )
    raise InputError(f"{field}{src.path} has no {tag} named {name!r}{hint}")


def _moves(joint: Any) -> bool:
    return str(joint.type) in ("revolute", "continuous", "prismatic")


def _drives(src: _Source, model: UrdfHandModel, where: Where) -> dict[str, _Drive]:
    """The value of every moving joint below the root, as a function of the fingers' β."""
    chains = []
    for index, f in enumerate(model.fingers):
        _known(src, "link", f.tip_link, where("hand", "fingers", index, "tip_link"))
        chains.append({j.name for j in src.chain(model.urdf.root, f.tip_link)})
    explicit: dict[str, _Drive] = {}
    for index, (f, chain) in enumerate(zip(model.fingers, chains, strict=True)):
        for name, drive in f.joints.items():
            field = where("hand", "fingers", index, "joints", name)
            _known(src, "joint", name, field)
            if name not in chain:
                raise InputError(
                    f"{field}joint {name!r} is not on the chain from {model.urdf.root!r} to "
                    f"{f.tip_link!r}; a finger drives joints of its own chain"
                )
            if not _moves(src.joints[name]):
                raise InputError(
                    f"{field}joint {name!r} ({src.where('joint', name)[:-2]}) is "
                    f"{src.joints[name].type}; only revolute, continuous and prismatic joints "
                    "can be driven"
                )
            if name in explicit:
                raise InputError(f"{field}joint {name!r} is driven by two fingers")
            # a drive with gain 0 holds the joint still: it moves with no finger
            explicit[name] = _Drive(index if drive.gain else None, drive.gain, drive.offset)
    hand = set(src.below(model.urdf.root))
    drives: dict[str, _Drive] = {}
    for joint in src.robot.joints:
        if joint.child in hand and joint.parent in hand and _moves(joint):
            drives[joint.name] = _resolve(src, joint.name, explicit, [])
    for name, resolved in drives.items():
        _check_limits(src, src.joints[name], resolved, model.fingers)
    return drives


def _resolve(src: _Source, name: str, explicit: dict[str, _Drive], seen: list[str]) -> _Drive:
    """A joint's drive: the scenario's, else its mimic's (recursively), else the constant 0."""
    if name in explicit:
        return explicit[name]
    joint = src.joints[name]
    mimic = joint.mimic
    if mimic is None:
        return _Drive(None, 0.0, 0.0)
    if name in seen:
        loop = " -> ".join([*seen[seen.index(name) :], name])
        raise src.fail("joint", name, f"mimic joints follow each other in a loop: {loop}")
    if mimic.joint not in src.joints:
        raise src.fail(
            "joint", name, f"joint {name!r} mimics {mimic.joint!r}, which the URDF does not have"
        )
    leader = _resolve(src, mimic.joint, explicit, [*seen, name])
    multiplier = 1.0 if mimic.multiplier is None else float(mimic.multiplier)
    offset = 0.0 if mimic.offset is None else float(mimic.offset)
    return _Drive(leader.finger, multiplier * leader.gain, multiplier * leader.offset + offset)


def _check_limits(src: _Source, joint: Any, drive: _Drive, fingers: list[UrdfFingerModel]) -> None:
    """The joint's values over its finger's β bounds must lie within its URDF limits."""
    limit = joint.limit
    if str(joint.type) == "continuous" or limit is None:
        return
    lower = -math.inf if limit.lower is None else float(limit.lower)
    upper = math.inf if limit.upper is None else float(limit.upper)
    if drive.finger is None:
        values = [drive.offset]
        what = "stays at"
    else:
        beta = fingers[drive.finger].beta
        values = [drive.gain * beta.lo + drive.offset, drive.gain * beta.hi + drive.offset]
        what = f"takes, over finger {fingers[drive.finger].name!r}'s β in [{beta.lo}, {beta.hi}],"
    lo, hi = min(values), max(values)
    if lo < lower - LIMIT_SLACK or hi > upper + LIMIT_SLACK:
        shown = f"{lo:.6g}" if lo == hi else f"[{lo:.6g}, {hi:.6g}]"
        raise src.fail(
            "joint",
            joint.name,
            f"joint {joint.name!r} {what} {shown}, outside its limits [{lower:.6g}, {upper:.6g}]: "
            "narrow the finger's beta bounds or change the joint's gain and offset",
        )


def _matrix(position: Any, rpy: Any) -> FloatArray:
    out = np.eye(4)
    out[:3, :3] = matrix_from_rpy(np.asarray(rpy, dtype=np.float64))
    out[:3, 3] = np.asarray(position, dtype=np.float64)
    return out


def _origin(src: _Source, tag: str, name: str, origin: Any) -> FloatArray:
    """A URDF origin (4, 4); NaN or infinite entries are refused."""
    matrix = np.eye(4) if origin is None else np.asarray(origin, dtype=np.float64)
    if not np.all(np.isfinite(matrix)):
        raise src.fail(tag, name, f"the origin of {tag} {name!r} has a non-finite value")
    return matrix


def _chain_joints(
    src: _Source, urdf_joints: list[Any], drives: dict[str, _Drive], base: FloatArray
) -> tuple[Joint, ...]:
    """URDF joints as a chain in H: fixed joints folded into the next joint's origin; a
    trailing fixed transform becomes a fixed joint. ``base`` is the root link in H."""
    out = []
    pending = base
    for j in urdf_joints:
        pending = pending @ _origin(src, "joint", j.name, j.origin)
        if not _moves(j):
            continue
        axis = np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, dtype=float)
        if not np.all(np.isfinite(axis)) or np.linalg.norm(axis) == 0:
            raise src.fail("joint", j.name, f"joint {j.name!r} needs a finite, nonzero axis")
        d = drives[j.name]
        kind = "prismatic" if str(j.type) == "prismatic" else "revolute"
        out.append(
            Joint(j.name, kind, pending[:3, 3].copy(), pending[:3, :3].copy(), unit(axis),
                  d.gain, d.offset)
        )  # fmt: skip
        pending = np.eye(4)
    if not np.array_equal(pending, np.eye(4)):
        out.append(Joint("", "fixed", pending[:3, 3].copy(), pending[:3, :3].copy(),
                         np.array([1.0, 0.0, 0.0]), 0.0, 0.0))  # fmt: skip
    return tuple(out)


def _finger(
    src: _Source,
    model: UrdfHandModel,
    index: int,
    f: UrdfFingerModel,
    drives: dict[str, _Drive],
    base: FloatArray,
    where: Where,
    tip: ConvexPart | None,
) -> Finger:
    chain = src.chain(model.urdf.root, f.tip_link)
    for j in chain:
        d = drives.get(j.name)
        if d is not None and d.finger not in (None, index):
            other = model.fingers[d.finger].name
            raise InputError(
                f"{where('hand', 'fingers', index)}joint {j.name!r} on the chain of finger "
                f"{f.name!r} is driven by finger {other!r}; a joint shared by two fingers cannot "
                "follow both"
            )
    return Finger(
        name=f.name,
        joints=_chain_joints(src, chain, drives, base),
        tip_shape=_tip_shape(src, f, model.touch is not None and model.touch.links)
        if tip is None
        else tip,
        approach=None if f.approach is None else unit(np.array(f.approach)),
        beta_lo=f.beta.lo,
        beta_hi=f.beta.hi,
        tip_body=f.tip_link if tip is None else None,
        link=f.tip_link,
    )


#: directions at which the curved elements of a tip link are sampled for the hull that stands
#: for it where its elements touch one by one (links that touch)
TIP_SAMPLES = 64


def _tip_shape(src: _Source, f: UrdfFingerModel, links: bool = False) -> ConvexPart:
    """The tip link's collision geometry as one convex part (several: their hull). Where links
    touch (``links``) each element touches on its own and this part only stands for the tip
    (its reach, pictures), so a tip with curved elements is the hull of their support points in
    TIP_SAMPLES directions rather than an error."""
    shapes = _link_shapes(src, f.tip_link, f"{f.name} tip")
    if not shapes:
        raise src.fail(
            "link",
            f.tip_link,
            f"tip link {f.tip_link!r} of finger {f.name!r} has no collision geometry: add a "
            "<collision> to it, or give the fingertip with tip: in the scenario",
        )
    if len(shapes) == 1:
        return shapes[0]
    if links and not all(isinstance(s, Polytope) for s in shapes):
        from grasp_cli.geometry.support_distance import fibonacci_directions

        dirs = fibonacci_directions(TIP_SAMPLES)
        sampled = np.vstack([s.support_point(dirs) for s in shapes])
        return Polytope(name=f"{f.name} tip", vertices=sampled)
    if not all(isinstance(s, Polytope) for s in shapes):
        raise src.fail(
            "link",
            f.tip_link,
            f"tip link {f.tip_link!r} has {len(shapes)} collision elements, not all boxes or "
            "meshes, so their hull is not one of the convex shapes: give the fingertip with tip:",
        )
    points = np.vstack([s.position + s.vertices @ s.rotation.T for s in shapes])  # type: ignore[attr-defined]
    return Polytope(name=f"{f.name} tip", vertices=points)


def _link_shapes(src: _Source, link_name: str, name: str) -> list[ConvexPart]:
    """A link's collision elements as convex parts in its frame."""
    out: list[ConvexPart] = []
    for k, collision in enumerate(src.links[link_name].collisions):
        origin = _origin(src, "link", link_name, collision.origin)
        placed: dict[str, Any] = {
            "name": name if k == 0 else f"{name}.{k + 1}",
            "position": origin[:3, 3].copy(),
            "rotation": origin[:3, :3].copy(),
        }
        g = collision.geometry
        if g.box is not None:
            half = 0.5 * np.asarray(g.box.size, dtype=np.float64)
            corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
            out.append(Polytope(vertices=corners * half, **placed))
        elif g.sphere is not None:
            out.append(Sphere(radius=float(g.sphere.radius), **placed))
        elif g.cylinder is not None:
            half_length, radius = 0.5 * float(g.cylinder.length), float(g.cylinder.radius)
            out.append(
                Frustum(heights=(-half_length, half_length), radii=(radius, radius), **placed)
            )
        elif g.mesh is not None:
            out.append(Polytope(vertices=_mesh_vertices(src, link_name, g.mesh), **placed))
        else:
            raise src.fail("link", link_name, f"link {link_name!r} has an empty <geometry>")
    return out


def _mesh_vertices(src: _Source, link_name: str, mesh: Any) -> FloatArray:
    from grasp_cli.geometry.mesh import load_vertices_faces

    resolved = Path(src.handler(mesh.filename))
    if not resolved.is_file():
        line = src.lines.get(("mesh", mesh.filename))
        where = f"{src.path}:{line}: " if line else src.where("link", link_name)
        hint = (
            "; say where the package is with hand.urdf.packages"
            if str(mesh.filename).startswith("package://")
            else ""
        )
        raise InputError(
            f"{where}mesh {mesh.filename!r} of link {link_name!r} not found (looked for "
            f"{str(resolved)!r}){hint}"
        )
    scale = 1.0 if mesh.scale is None else np.asarray(mesh.scale, dtype=np.float64)
    vertices, _ = load_vertices_faces(resolved, 1.0)
    return np.asarray(vertices * scale, dtype=np.float64)


def _bodies(
    src: _Source,
    model: UrdfHandModel,
    drives: dict[str, _Drive],
    base: FloatArray,
) -> list[Body]:
    """Every link below the root with collision geometry, moving with the one finger that moves
    it (or rigid with the palm); then the links above the root (:func:`_above_root`)."""
    out = []
    for link in src.below(model.urdf.root):
        shapes = _link_shapes(src, link, link)
        if not shapes:
            continue
        chain = src.chain(model.urdf.root, link)
        movers = {drives[j.name].finger for j in chain if _moves(j)} - {None}
        if len(movers) > 1:
            names = sorted(model.fingers[i].name for i in movers if i is not None)
            raise src.fail(
                "link",
                link,
                f"link {link!r} moves with several fingers ({', '.join(names)}); each link may "
                "follow one finger's β",
            )
        finger = next(iter(movers)) if movers else None
        on_tip = True
        if finger is not None:
            tip_chain = [j.name for j in src.chain(model.urdf.root, model.fingers[finger].tip_link)
                         if _moves(j)]  # fmt: skip
            own = [j.name for j in chain if _moves(j)]
            on_tip = own == tip_chain[: len(own)]
        joints = _chain_joints(src, chain, drives, base)
        out.append(Body(link, finger, joints, tuple(shapes), on_tip))
    return out + _above_root(src, model, base)


def _above_root(src: _Source, model: UrdfHandModel, base: FloatArray) -> list[Body]:
    """Every link of the URDF's tree that is not below the root, with collision geometry
    (a wrist, a forearm, a palm above a finger's base), rigid with the palm where the URDF puts
    it with every joint not below the root at 0 (the hand is driven from its root: plan.json
    gives no value to those joints, so a robot holds them at 0 too)."""
    root = model.urdf.root
    below = set(src.below(root))

    def from_top(link: str) -> FloatArray:
        """The link's frame in the frame of its tree's top link, every joint at 0."""
        T = np.eye(4)
        while link in src.parent_joint:
            joint = src.parent_joint[link]
            T = _origin(src, "joint", joint.name, joint.origin) @ T
            link = joint.parent
        return T

    T_top_root = from_top(root)
    out = []
    for link in src.links:
        if link in below or not (shapes := _link_shapes(src, link, link)):
            continue
        if not _same_tree(src, link, root):
            continue
        T_H_link = base @ np.linalg.solve(T_top_root, from_top(link))
        frame = Joint("", "fixed", T_H_link[:3, 3].copy(), T_H_link[:3, :3].copy(),
                      np.array([1.0, 0.0, 0.0]), 0.0, 0.0)  # fmt: skip
        out.append(Body(link, None, (frame,), tuple(shapes)))
    return out


def _same_tree(src: _Source, a: str, b: str) -> bool:
    """Whether two links hang from the same top link."""

    def top(link: str) -> str:
        while link in src.parent_joint:
            link = src.parent_joint[link].parent
        return link

    return top(a) == top(b)


def link_visuals(
    model: UrdfHandModel, base_dir: Path, links: list[str], max_faces: int
) -> dict[str, tuple[FloatArray, Any]]:
    """The visual meshes of ``links`` (a URDF's own look of them, for pictures), each link's
    <visual> elements merged into one mesh in the link's frame and decimated to at most
    ``max_faces`` faces; links whose visuals are not meshes, or whose files cannot be read, are
    left out (a picture then shows their collision shapes). -> link -> (vertices, faces)"""
    from grasp_cli.geometry.mesh import load_vertices_faces, simplified

    path = base_dir / model.urdf.file
    packages = {name: base_dir / folder for name, folder in model.urdf.packages.items()}
    src = _Source(path, packages)
    out = {}
    for link in links:
        parts: list[tuple[FloatArray, Any]] = []
        offset = 0
        for visual in src.links[link].visuals if link in src.links else []:
            mesh = visual.geometry.mesh
            resolved = Path(src.handler(mesh.filename)) if mesh is not None else None
            if resolved is None or not resolved.is_file():
                parts = []
                break
            try:
                vertices, faces = load_vertices_faces(resolved, 1.0)
            except InputError:
                parts = []
                break
            scale = 1.0 if mesh.scale is None else np.asarray(mesh.scale, dtype=np.float64)
            origin = _origin(src, "link", link, visual.origin)
            placed = (np.asarray(vertices) * scale) @ origin[:3, :3].T + origin[:3, 3]
            parts.append((placed, np.asarray(faces) + offset))
            offset += len(placed)
        if parts:
            vertices = np.concatenate([p for p, _ in parts])
            faces = np.concatenate([f for _, f in parts])
            if len(faces) > max_faces:
                purpose = f"to draw link {link} (its visual mesh, for display only)"
                vertices, faces = simplified(vertices, faces, max_faces, purpose)
            out[link] = (vertices, faces)
    return out
