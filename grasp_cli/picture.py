"""Pictures of a grasp: the object, fingertips, palm and hand, contact normals and the forces at
the peak sample (PNG, with σ over the task beside it), and a 3D scene (GLB) for a viewer."""

from __future__ import annotations

import io
import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from grasp_cli.arrays import FloatArray, IntArray
from grasp_cli.files import write_atomic
from grasp_cli.geometry.tessellation import ball_mesh, part_mesh
from grasp_cli.planning.planner import Plan
from grasp_cli.planning.problem import Problem
from grasp_cli.quality.contacts import ContactSet
from grasp_cli.quality.scoring import PeakDetail
from grasp_cli.quality.task import TaskSamples
from grasp_cli.search.placement import Placements
from grasp_cli.search.refine import placements_at, refinable

#: length of drawn normals, and of a force at its contact's limit, relative to the object's size
NORMAL_SCALE = 0.25
FORCE_SCALE = 0.5


@dataclass(frozen=True)
class HandPose:
    """Where the hand is, when the grasp came from a plan: palm disc and finger chains in O."""

    palm_centre: FloatArray  # (3,)
    palm_normal: FloatArray  # (3,) into the object
    chains: list[FloatArray]  # per finger (k, 3)
    axle: FloatArray  # (2, 3) hand origin to palm centre
    tips: dict[str, tuple[FloatArray, FloatArray]]  # finger -> tip mesh in O (vertices, triangles)
    links: dict[str, tuple[FloatArray, FloatArray]]  # link body shape -> mesh in O


def hand_pose(
    problem: Problem,
    placement: dict[str, float],
    joints: dict[str, float],
    shift: FloatArray | None = None,
    holds: tuple[FloatArray, ...] = (),
) -> HandPose | None:
    """Rebuild the hand pose of a planned grasp from its placement parameters and joints (and
    its shift from the placement, where coupled fingers re-centred the object; ``holds``: each
    finger's moving joints' β where links held them)."""
    found = _placement_of(problem, placement) if joints else None
    if found is not None:
        family, rows = found
        rotation, position = family.hand_poses(problem.hand.palm_offset)
        r, p = rotation[rows[0]], position[rows[0]]
        moved = np.zeros(3) if shift is None else np.asarray(shift, dtype=np.float64)
        p = p + moved
        posture = [holds[k] if holds else joints.get(f.name, 0.0)
                   for k, f in enumerate(problem.hand.fingers)]  # fmt: skip
        chains = [
            p + f.chain_points(posture[k]) @ r.T
            for k, f in enumerate(problem.hand.fingers)
            if f.name in joints
        ]
        tips = {}
        for k, f in enumerate(problem.hand.fingers):
            if f.name in joints:
                row = np.atleast_1d(posture[k])[None] if holds else np.array([joints[f.name]])
                link_rot, link_pos = f.link_poses(row)
                v, t = part_mesh(f.tip_shape)
                tips[f.name] = (p + (link_pos[0] + v @ link_rot[0].T) @ r.T, t)
        palm = family.point[rows[0]] + moved
        beta = np.array([joints.get(n, 0.0) for n in problem.hand.finger_names])
        links = link_meshes(problem, r, p, beta, holds)
        return HandPose(palm, family.normal[rows[0]], chains, np.array([p, palm]), tips, links)
    return None


def _placement_of(
    problem: Problem, placement: dict[str, float]
) -> tuple[Placements, IntArray] | None:
    """The family and rows of a planned grasp's placement parameters: one of the scenario's
    families, or (a placement that search.refine added) one rebuilt from the values alone."""
    for family in problem.families:
        if set(family.names) != set(placement):
            continue
        wanted = np.array([placement[n] for n in family.names])
        rows = np.flatnonzero(np.all(np.abs(family.values - wanted) < 1e-9, axis=1))
        if len(rows):
            return family, rows
    for family in problem.families:
        if set(family.names) == set(placement) and refinable(family):
            values = np.array([[placement[n] for n in family.names]])
            return placements_at(problem.object, problem.owners, family, values), np.zeros(1, int)
    return None


def link_meshes(
    problem: Problem,
    rotation: FloatArray,
    position: FloatArray,
    beta: FloatArray,
    holds: tuple[FloatArray, ...] = (),
) -> dict[str, tuple[FloatArray, FloatArray]]:
    """Every collision shape of the hand's links as a mesh in O, for a hand pose and β (and
    the holds of links that touched, per finger (k,)).

    rotation (3, 3), position (3,) the hand frame in O; beta (m,)"""
    from grasp_cli.hand.collision import body_poses

    held = tuple(h[None] for h in holds) if holds else None
    out = {}
    for body in problem.hand.bodies:
        rot, pos = body_poses(body, beta[None, :], rotation[None], position[None], held)
        for k, shape in enumerate(body.shapes):
            v, t = part_mesh(shape, 400)
            name = body.name if len(body.shapes) == 1 else f"{body.name}.{k + 1}"
            out[name] = (pos[0] + v @ rot[0].T, t)
    return out


def tip_meshes(
    problem: Problem, grasp: ContactSet, pose: HandPose | None
) -> dict[str, tuple[FloatArray, FloatArray]]:
    """The fingertips to draw: from the hand pose when known, else balls on the contacts of ball
    tips (a hand-written grasp says where a ball touches, not how another shape is turned)."""
    if pose is not None:
        return pose.tips
    radii = {f.name: f.ball_radius for f in problem.hand.fingers}
    out = {}
    for body, point, normal in zip(grasp.bodies, grasp.points, grasp.normals, strict=True):
        radius = radii.get(body)
        if radius:
            out[body] = ball_mesh(point - radius * normal, radius, 200)
    return out


def _view(normal: FloatArray) -> tuple[float, float]:
    """Elevation and azimuth (degrees): from 22° above, looking across the palm normal's
    horizontal part turned 35° toward the palm (a three-quarter view); a palm facing up or down
    is seen from the side."""
    horizontal = np.array([normal[0], normal[1]])
    if np.linalg.norm(horizontal) < 0.3:
        return 22.0, -60.0
    facing = math.degrees(math.atan2(horizontal[1], horizontal[0]))
    return 22.0, facing + 90.0 + 35.0


def render_png(
    path: Path,
    problem: Problem,
    grasp: ContactSet,
    tips: dict[str, tuple[FloatArray, FloatArray]],
    pose: HandPose | None,
    task: TaskSamples,
    sigma: FloatArray,
    quality: float,
    peak: PeakDetail | None,
    title: str,
) -> None:
    """Draw the grasp (left) and σ over the task's samples (right) into ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(13, 6.2), dpi=110)
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    meshes = [part_mesh(p) for p in problem.object.parts]
    object_points = np.vstack([v for v, _ in meshes] + [grasp.points])
    size = float(np.max(np.ptp(object_points, axis=0)))
    links = list(pose.links.values()) if pose else []
    around = problem.scene.meshes(problem.object)
    everything = np.vstack(
        [object_points]
        + (pose.chains + [pose.axle] if pose else [])
        + [v for v, _ in links]
        + [v for v, _ in around.values()]
    )
    _draw_scene(ax, around)
    _draw_bodies(ax, meshes, list(tips.values()), links)
    if pose is not None:
        _draw_palm(ax, pose, size)
        for chain in pose.chains:
            ax.plot(*chain.T, color="#555555", lw=2.5, marker="o", ms=3)
        ax.plot(*pose.axle.T, color="#555555", lw=4)
    _draw_contacts(ax, grasp, peak, size)
    normal = pose.palm_normal if pose is not None else grasp.normals.mean(axis=0)
    _frame(ax, everything, normal, title)
    _sigma_panel(fig.add_subplot(1, 2, 2), task, sigma, quality, peak)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    plt.close(fig)
    write_atomic(path, buffer.getvalue())


Triangles = tuple[FloatArray, FloatArray]  # vertices (n, 3), triangles (t, 3)


def _draw_bodies(
    ax: Any, parts: list[Triangles], tips: list[Triangles], links: list[Triangles]
) -> None:
    """The object's parts (a colour each, in turn), the fingertips and the hand's links."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    palette = itertools.cycle(("#9fb4c7", "#c7b49f", "#a9c79f", "#c79fc0"))
    for (vertices, triangles), colour in zip(parts, palette, strict=False):  # palette cycles
        ax.add_collection3d(
            Poly3DCollection(
                vertices[triangles.astype(np.intp)], facecolor=colour, edgecolor="none", alpha=0.35
            )
        )
    for v, t in tips:
        ax.add_collection3d(
            Poly3DCollection(
                v[t.astype(np.intp)], facecolor="#e3a857", edgecolor="none", alpha=0.55
            )
        )
    for v, t in links:
        ax.add_collection3d(
            Poly3DCollection(
                v[t.astype(np.intp)], facecolor="#8a8a8a", edgecolor="none", alpha=0.35
            )
        )


def _draw_scene(ax: Any, around: dict[str, Triangles]) -> None:
    """The table (sand) and the scene's bodies (grey), faint behind the grasp."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    for name, (v, t) in around.items():
        colour, alpha = ("#d8c8a8", 0.3) if name == "table" else ("#9a9a9a", 0.2)
        ax.add_collection3d(
            Poly3DCollection(v[t.astype(np.intp)], facecolor=colour, edgecolor="none", alpha=alpha)
        )


def _draw_contacts(ax: Any, grasp: ContactSet, peak: PeakDetail | None, size: float) -> None:
    """The contact points, their inward normals, the forces at the peak and the bodies' names."""
    ax.scatter(*grasp.points.T, color="black", s=18, depthshade=False)
    n_len = NORMAL_SCALE * size
    ax.quiver(
        *grasp.points.T,
        *(n_len * grasp.normals).T,
        color="#2a6fdb",
        lw=1.2,
        arrow_length_ratio=0.2,
        label="inward normal",
    )
    if peak is not None:
        scale = FORCE_SCALE * size / grasp.friction.force_limit[:, None]
        ax.quiver(
            *grasp.points.T,
            *(scale * peak.forces).T,
            color="#d62728",
            lw=2.2,
            arrow_length_ratio=0.15,
            label="contact force at peak (limit = long arrow)",
        )
    for body, point in zip(grasp.bodies, grasp.points, strict=True):
        ax.text(*(point - 0.12 * size * np.array([0, 0, 1])), body, fontsize=8)
    for patch in grasp.patches:  # a patch contact's polygon, closed
        if patch is not None and len(patch) > 1:
            ax.plot(*np.vstack([patch, patch[:1]]).T, color="#111111", lw=1.6)


def _frame(ax: Any, everything: FloatArray, normal: FloatArray, title: str) -> None:
    """Equal axes around ``everything`` (n, 3), seen against the palm's ``normal``."""
    centre = 0.5 * (everything.min(axis=0) + everything.max(axis=0))
    half = 0.55 * float(np.max(np.ptp(everything, axis=0)))
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    elev, azim = _view(normal / max(float(np.linalg.norm(normal)), 1e-12))
    ax.view_init(elev=elev, azim=azim)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title, fontsize=11)


def _draw_palm(ax: Any, pose: HandPose, size: float) -> None:
    n = pose.palm_normal
    a = np.cross(n, [1.0, 0.0, 0.0])
    if np.linalg.norm(a) < 1e-6:
        a = np.cross(n, [0.0, 1.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(n, a)
    angle = np.linspace(0, 2 * np.pi, 48)
    r = 0.3 * size
    ring = pose.palm_centre + r * (np.cos(angle)[:, None] * a + np.sin(angle)[:, None] * b)
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    ax.add_collection3d(
        Poly3DCollection(
            [ring],
            facecolor="#777777",
            alpha=0.35,
            edgecolor="#444444",
        )
    )


def _sigma_panel(
    ax: Any, task: TaskSamples, sigma: FloatArray, quality: float, peak: PeakDetail | None
) -> None:
    shown = np.where(sigma < 0, np.nan, sigma)
    if task.times is not None:
        ax.plot(task.times, shown, color="#1f77b4", lw=1.5)
        ax.set_xlabel("t")
        x_peak = task.times[peak.sample] if peak is not None else None
    else:
        ax.bar(np.arange(len(sigma)), shown, color="#1f77b4")
        ax.set_xlabel("vertex of the wrench box")
        x_peak = peak.sample if peak is not None else None
    ax.axhline(1.0, color="#d62728", ls="--", lw=1, label="a contact at its limit")
    if peak is not None and x_peak is not None:
        ax.plot(
            [x_peak],
            [peak.sigma],
            "o",
            color="#d62728",
            label=f"peak: Q = {quality:.4f}, limited by {', '.join(peak.limiting) or '—'}",
        )
    ax.set_ylabel("σ_min (largest normal force / its limit)")
    finite = np.asarray(shown)[np.isfinite(shown)]  # none where no sample balances
    ax.set_ylim(0, max(1.1, float(finite.max()) * 1.1 if len(finite) else 1.1))
    ax.set_title(
        f"task {task.name}: σ_min over {len(sigma)} "
        f"{'samples' if task.times is not None else 'vertices'}",
        fontsize=11,
    )
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)


def render_glb(
    path: Path,
    problem: Problem,
    grasp: ContactSet,
    tips: dict[str, tuple[FloatArray, FloatArray]],
    pose: HandPose | None,
    peak: PeakDetail | None,
) -> None:
    """A trimesh scene of the same picture, as binary glTF."""
    import trimesh as _trimesh

    trimesh: Any = _trimesh  # trimesh's own annotations are partial
    scene = trimesh.Scene()
    meshes = []
    for part in problem.object.parts:
        v, t = part_mesh(part)
        meshes.append((v, t))
        mesh = trimesh.Trimesh(v, t, process=False)
        mesh.visual.face_colors = [160, 180, 200, 140]
        scene.add_geometry(mesh, geom_name=f"part {part.name}")
    for name, (v, t) in problem.scene.meshes(problem.object).items():
        mesh = trimesh.Trimesh(v, t, process=False)
        mesh.visual.face_colors = [216, 200, 168, 90] if name == "table" else [154, 154, 154, 80]
        scene.add_geometry(mesh, geom_name=name)
    size = float(np.max(np.ptp(np.vstack([grasp.points] + [v for v, _ in meshes]), axis=0)))
    for k, (body, point, normal) in enumerate(
        zip(grasp.bodies, grasp.points, grasp.normals, strict=True)
    ):
        if body in tips:
            tip = trimesh.Trimesh(*tips[body], process=False)
            tip.visual.face_colors = [227, 168, 87, 200]
            scene.add_geometry(tip, geom_name=f"tip {body}")
        scene.add_geometry(
            _arrow(point, point + NORMAL_SCALE * size * normal, size * 0.006, [42, 111, 219, 255]),
            geom_name=f"normal {k} {body}",
        )
        if peak is not None:
            end = point + FORCE_SCALE * size * peak.forces[k] / grasp.friction.force_limit[k]
            scene.add_geometry(
                _arrow(point, end, size * 0.01, [214, 39, 40, 255]), geom_name=f"force {k} {body}"
            )
    if pose is not None:
        for name, (v, t) in pose.links.items():
            link = trimesh.Trimesh(v, t, process=False)
            link.visual.face_colors = [138, 138, 138, 150]
            scene.add_geometry(link, geom_name=f"link {name}")
        for i, chain in enumerate(pose.chains):
            for j in range(len(chain) - 1):
                scene.add_geometry(
                    _arrow(chain[j], chain[j + 1], size * 0.012, [90, 90, 90, 255], head=False),
                    geom_name=f"finger {i} link {j}",
                )
    data = scene.export(file_type="glb")
    write_atomic(path, data)


def _arrow(
    start: FloatArray, end: FloatArray, radius: float, colour: list[int], head: bool = True
) -> Any:
    import trimesh as _trimesh

    trimesh: Any = _trimesh
    vector = end - start
    length = float(np.linalg.norm(vector))
    if length < 1e-9:
        length, vector = 1e-9, np.array([0.0, 0.0, 1e-9])
    shaft = trimesh.creation.cylinder(radius=radius, segment=[start, end])
    parts = [shaft]
    if head:
        cone = trimesh.creation.cone(radius=3 * radius, height=min(6 * radius, 0.4 * length))
        direction = vector / length
        cone.apply_transform(trimesh.geometry.align_vectors([0, 0, 1], direction))
        cone.apply_translation(end)
        parts.append(cone)
    mesh = trimesh.util.concatenate(parts)
    mesh.visual.face_colors = colour
    return mesh


def draw_grasp(
    problem: Problem,
    grasp: ContactSet,
    pose: HandPose | None,
    task: TaskSamples,
    png: Path,
    glb: Path | None,
) -> list[Path]:
    """Score ``grasp`` for ``task`` with detail and draw it; returns the files written."""
    from grasp_cli.quality.scoring import score

    (scored,) = score([grasp], [task], detail=True)
    tips = tip_meshes(problem, grasp, pose)
    q = scored.quality[task.name]
    peak = scored.detail.get(task.name)
    title = f"{problem.name}: grasp {grasp.id}, task {task.name}, Q = {q:.4f}"
    png.parent.mkdir(parents=True, exist_ok=True)
    render_png(png, problem, grasp, tips, pose, task, scored.sigma[task.name], q, peak, title)
    written = [png]
    if glb is not None:
        render_glb(glb, problem, grasp, tips, pose, peak)
        written.append(glb)
    return written


def draw_optima(plan: Plan, folder: Path) -> dict[str, Path]:
    """``optimal-TASK.png`` for each task that has an optimum."""
    problem = plan.problem
    out = {}
    for task in problem.tasks:
        index = plan.selections[task.name].optimal
        if index is None:
            continue
        g = plan.grasps[index]
        cs = ContactSet(
            g.id, g.bodies, g.points, g.normals, g.tangents, problem.friction.of(g.bodies, g.links),
            patches=g.patches,
        )  # fmt: skip
        joints = dict(zip(problem.hand.finger_names, map(float, g.beta), strict=True))
        pose = hand_pose(problem, g.placement, joints, g.shift, g.holds)
        png = folder / f"optimal-{task.name}.png"
        draw_grasp(problem, cs, pose, task, png, None)
        out[task.name] = png
    return out
