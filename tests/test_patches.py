"""Patch contacts: a pad's polygon as vertex contacts that share one normal-force limit, against
a closed form, an LP written out independently (scipy's HiGHS), and the point contact it
reduces to."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.optimize import linprog
from typer.testing import CliRunner

from grasp_cli.cli import app
from grasp_cli.errors import InputError
from grasp_cli.geometry.patch import Faces, PatchTolerance, contact_patch, seating_angle
from grasp_cli.geometry.transforms import tangent_frames
from grasp_cli.quality import SigmaProgram
from grasp_cli.quality.contacts import edge_wrenches
from grasp_cli.quality.friction import EXACT, Friction
from grasp_cli.quality.patches import patch_edge_wrenches, vertex_forces

ROOT = Path(__file__).resolve().parent.parent
runner = CliRunner()


def _friction(c: int, mu: float, limit: float, edges: int = 4) -> Friction:
    return Friction(
        np.full(c, mu), np.full(c, limit), (edges,) * c, tuple(f"pad{i}" for i in range(c))
    )


def _square(d: float, z: float) -> np.ndarray:
    return np.array([[d, d, z], [-d, d, z], [-d, -d, z], [d, -d, z]])


def _two_pads(d: float, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[np.ndarray]]:
    points = np.array([[0, 0, h], [0, 0, -h]], dtype=float)
    normals = np.array([[0, 0, -1], [0, 0, 1]], dtype=float)  # inward: into the box
    hints = np.array([[1, 0, 0], [1, 0, 0]], dtype=float)
    return points, normals, hints, [_square(d, h), _square(d, -h)]


@pytest.mark.parametrize(
    ("mu", "d", "limit", "twist"), [(0.5, 10.0, 20.0, 30.0), (0.8, 4.0, 40.0, 5.0)]
)
def test_two_square_pads_resist_a_twist_by_their_corners(
    mu: float, d: float, limit: float, twist: float
) -> None:
    """Two square pads (half side d) squeezing a box, a twist τ about their normal: each corner's
    friction at its lever arm. With a four-edge pyramid along the square's sides each corner
    gives μ d per unit of its normal force, so σ = τ / (2 μ d f_U). Point contacts at the pads'
    centres cannot resist it at all."""
    points, normals, hints, patches = _two_pads(d, 25.0)
    friction = _friction(2, mu, limit)
    program = SigmaProgram(patch_edge_wrenches(points, normals, hints, friction, patches))
    wrench = np.array([[0, 0, 0, 0, 0, twist]], dtype=float)
    assert program.sigmas(wrench)[0] == pytest.approx(twist / (2 * mu * d * limit), rel=1e-9)
    point = SigmaProgram(edge_wrenches(points, normals, hints, friction))
    assert point.sigmas(wrench)[0] == -1


def test_a_patch_of_one_vertex_is_the_point_contact() -> None:
    rng = np.random.default_rng(3)
    points = rng.normal(size=(3, 3)) * 20
    normals = -points / np.linalg.norm(points, axis=1, keepdims=True)
    hints = rng.normal(size=(3, 3))
    friction = _friction(3, 0.6, 15.0, 6)
    wrenches = rng.normal(size=(30, 6)) * [1, 1, 1, 20, 20, 20]
    as_points = SigmaProgram(edge_wrenches(points, normals, hints, friction)).sigmas(
        wrenches, False
    )
    patches = [points[i : i + 1] for i in range(3)]
    as_patches = SigmaProgram(patch_edge_wrenches(points, normals, hints, friction, patches))
    assert np.allclose(as_patches.sigmas(wrenches, False), as_points, rtol=1e-12, atol=1e-12)


def _independent_sigma(
    patches: list[np.ndarray], normals: np.ndarray, hints: np.ndarray, mu: float, limit: float,
    edges: int, wrench: np.ndarray,
) -> float:  # fmt: skip
    """σ_min written out from scratch: a pyramid at every vertex, the vertices of a contact
    sharing its limit; scipy's linprog."""
    o, t = tangent_frames(normals, hints)
    columns, owner = [], []
    for i, patch in enumerate(patches):
        for vertex in patch:
            for h in range(1, edges + 1):
                a = 2 * np.pi * h / edges
                f = limit * (normals[i] + mu * np.cos(a) * o[i] + mu * np.sin(a) * t[i])
                columns.append(np.r_[f, np.cross(vertex, f)])
                owner.append(i)
    n, c = len(columns), len(patches)
    a_eq = np.c_[np.array(columns).T, np.zeros(6)]
    a_ub = np.zeros((c, n + 1))
    a_ub[owner, np.arange(n)] = 1.0
    a_ub[:, n] = -1.0
    cost = np.r_[np.zeros(n), 1.0]
    found = linprog(cost, A_ub=a_ub, b_ub=np.zeros(c), A_eq=a_eq, b_eq=-wrench, method="highs")
    return float(found.fun) if found.status == 0 else -1.0


def worst_sigma(grasp: Any, friction: Friction, wrenches: np.ndarray) -> float:
    """A planned grasp's σ over ``wrenches`` written out from scratch (an 8-edge pyramid at
    each patch vertex, the first contact's μ and limit): :func:`_independent_sigma`'s worst."""
    patches = [np.asarray(p) for p in grasp.patches if p is not None]
    mu, limit = float(friction.mu[0]), float(friction.force_limit[0])
    return max(
        _independent_sigma(patches, grasp.normals, grasp.tangents, mu, limit, 8, np.array(w))
        for w in wrenches
    )


def test_patch_lp_against_the_lp_written_out() -> None:
    """Random pads (3 to 6 vertices in their planes) on a ball: the batched LP with basis reuse
    gives scipy's σ_min for each of 40 wrenches."""
    rng = np.random.default_rng(11)
    c, mu, limit, edges = 3, 0.5, 10.0, 5
    directions = np.array([[1, 0, 0], [-0.5, 0.8, 0.2], [-0.4, -0.8, -0.3]])
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    points = 30 * directions
    normals = -directions
    hints = rng.normal(size=(c, 3))
    o, t = tangent_frames(normals, hints)
    patches = []
    for i in range(c):
        k = rng.integers(3, 7)
        angles = np.sort(rng.uniform(0, 2 * np.pi, k))
        radius = rng.uniform(2, 6, k)
        patches.append(
            points[i]
            + (radius * np.cos(angles))[:, None] * o[i]
            + (radius * np.sin(angles))[:, None] * t[i]
        )
    program = SigmaProgram(
        patch_edge_wrenches(points, normals, hints, _friction(c, mu, limit, edges), patches)
    )
    wrenches = rng.normal(size=(40, 6)) * [3, 3, 3, 30, 30, 30]
    found = program.sigmas(wrenches, stop_at_infeasible=False)
    for w, sigma in zip(wrenches, found, strict=True):
        expected = _independent_sigma(patches, normals, hints, mu, limit, edges, w)
        assert sigma == pytest.approx(expected, rel=1e-7, abs=1e-9)
    # each pad's vertex forces add up to its force, and their normal parts to its load
    sigma, weights = program.solve_with_weights(-wrenches[0])
    at = vertex_forces(program.edges, weights)
    _, forces = program.contact_forces(-wrenches[0])
    starts = np.r_[0, np.cumsum([len(p) for p in patches])]
    for i in range(c):
        assert np.allclose(at[starts[i] : starts[i + 1]].sum(axis=0), forces[i], atol=1e-9)
        assert forces[i] @ normals[i] <= sigma * limit * (1 + 1e-9)


def test_a_patch_refuses_the_exact_cone() -> None:
    points, normals, hints, patches = _two_pads(5.0, 10.0)
    friction = Friction(np.full(2, 0.5), np.full(2, 10.0), (EXACT, 4), ("left", "right"))
    with pytest.raises(InputError, match="patch with edges: exact"):
        patch_edge_wrenches(points, normals, hints, friction, patches)


def _pads_file(path: Path, z_off: float = 0.0, edges: str = "") -> Path:
    pad = lambda z, n: (  # noqa: E731
        f"      - point: [0, 0, {z}]\n        normal: [0, 0, {n}]\n        body: pad\n"
        f"        mu: 0.6\n        force_limit: 40\n{edges}"
        f"        patch: [[8, 8, {z + z_off}], [-8, 8, {z}], [-8, -8, {z}], [8, -8, {z}]]\n"
    )
    path.write_text("grasps:\n  - id: squeeze\n    contacts:\n" + pad(20, -1) + pad(-20, 1))
    return path


def test_grasp_score_reads_patches_and_reports_each_vertex(tmp_path: Path) -> None:
    grasps = _pads_file(tmp_path / "pads.yaml")
    out = tmp_path / "score"
    args = ["score", str(grasps), "-s", str(ROOT / "scenarios" / "bulb.yaml"), "--detail"]
    result = runner.invoke(app, [*args, "-o", str(out), "-q"])
    assert result.exit_code == 0, result.output
    document = json.loads((out / "score.json").read_text())
    (grasp,) = document["grasps"]
    for detail in grasp.get("detail", {}).values():
        for contact in detail["contacts"]:
            vertices = np.array(contact["patch_forces"])
            assert vertices.shape == (4, 3)
            assert np.allclose(vertices.sum(axis=0), contact["force"], atol=1e-9)
    assert grasp["quality"]  # scored for the bulb's tasks


@pytest.mark.parametrize(
    ("z_off", "edges", "message"),
    [(0.5, "", "patch vertex 1 is 0.5 off the contact's plane"),
     (0.0, "        edges: exact\n", "patch with edges: exact")],
)  # fmt: skip
def test_a_bad_patch_is_refused(tmp_path: Path, z_off: float, edges: str, message: str) -> None:
    grasps = _pads_file(tmp_path / "pads.yaml", z_off, edges)
    out = tmp_path / "score"
    args = ["score", str(grasps), "-s", str(ROOT / "scenarios" / "bulb.yaml"), "-o", str(out)]
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    assert message in result.output and "Traceback" not in result.output
    assert not out.exists()


# --- patches found where a flat pad meets a flat face (geometry/patch.py, search/patches.py) ---

RULE = PatchTolerance(gap=0.2, angle=np.radians(5.0))
BLOCK = Faces(  # a 100 × 100 × 40 block, its top face at z = 0
    np.array([[x, y, z] for x in (-50, 50) for y in (-50, 50) for z in (-40, 0)], dtype=float),
    np.vstack([np.eye(3), -np.eye(3)]),
)


def _pad(centre: np.ndarray, rotation: np.ndarray, half: tuple[float, float, float]) -> Faces:
    """A box pad (half sizes) at ``centre`` turned by ``rotation``: its vertices and normals."""
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * half
    normals = np.vstack([np.eye(3), -np.eye(3)])
    return Faces(centre + corners @ rotation.T, normals @ rotation.T)


def _turn(axis: int, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    i, j = [k for k in range(3) if k != axis]
    out = np.eye(3)
    out[i, i], out[i, j], out[j, i], out[j, j] = c, -s, s, c
    return out


def _area(vertices: np.ndarray) -> float:
    x, y = vertices[:, 0], vertices[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


UP = np.array([0.0, 0.0, 1.0])  # the block's outward normal at its top face


def test_a_pad_flat_on_a_face_touches_along_its_whole_face() -> None:
    """Closed forms: a 20 × 20 pad face down on the block's top is its square; overhanging the
    edge by 5 mm, the 15 × 20 rectangle left on the face; turned 45° about the normal, the turned
    square (area 400); a pad face smaller than nothing: a vertex gives no patch."""
    flat = contact_patch(_pad(np.array([0, 0, 2.0]), np.eye(3), (10, 10, 2)), BLOCK,
                         np.zeros(3), UP, RULE)  # fmt: skip
    assert flat is not None and len(flat) == 4
    assert np.allclose(np.sort(np.abs(flat[:, :2]), axis=0), 10.0, atol=1e-12)
    assert np.allclose(flat[:, 2], 0.0, atol=1e-12)
    edge = contact_patch(_pad(np.array([45, 0, 2.0]), np.eye(3), (10, 10, 2)), BLOCK,
                         np.array([45.0, 0, 0]), UP, RULE)  # fmt: skip
    assert edge is not None
    assert np.allclose(sorted(set(np.round(edge[:, 0], 9))), [35.0, 50.0])
    assert _area(edge) == pytest.approx(15 * 20, rel=1e-12)
    turned = contact_patch(_pad(np.array([0, 0, 2.0]), _turn(2, np.pi / 4), (10, 10, 2)), BLOCK,
                           np.zeros(3), UP, RULE)  # fmt: skip
    assert turned is not None and _area(turned) == pytest.approx(400.0, rel=1e-12)
    assert np.max(np.abs(turned[:, :2])) == pytest.approx(10 * np.sqrt(2), rel=1e-12)


def test_a_tilted_pad_seats_within_the_angle_and_touches_by_its_edge_beyond() -> None:
    """Tilted 3° (within 5°) the pad seats flat: its whole face, projected. Tilted 10° it
    touches by its lower edge: a 20 mm segment. Tilted about two axes by 30° it touches by a
    corner: a point contact (None)."""
    half = (10.0, 10.0, 2.0)
    for tilt, count, extent in ((3.0, 4, 20 * np.cos(np.radians(3))), (10.0, 2, 20.0)):
        rotation = _turn(1, np.radians(tilt))
        pad = _pad(np.zeros(3), rotation, half)
        lift = -pad.vertices[:, 2].min()
        pad = Faces(pad.vertices + [0, 0, lift], pad.normals)
        patch = contact_patch(pad, BLOCK, np.zeros(3), UP, RULE)
        assert patch is not None and len(patch) == count
        assert float(np.ptp(patch[:, 0 if count == 4 else 1])) == pytest.approx(extent, rel=1e-9)
    corner = _pad(np.zeros(3), _turn(0, np.radians(30)) @ _turn(1, np.radians(30)), half)
    corner = Faces(corner.vertices + [0, 0, -corner.vertices[:, 2].min()], corner.normals)
    assert contact_patch(corner, BLOCK, np.zeros(3), UP, RULE) is None


def test_a_curved_tip_stays_a_point_contact() -> None:
    """A faceted ball (an icosphere's hull as a polytope tip) has facets of several planes
    within the angle of the normal: it is curved, and its contact a point."""
    import trimesh

    ball = trimesh.creation.icosphere(subdivisions=3, radius=10.0)
    tip = Faces(np.asarray(ball.vertices) + [0, 0, 10.0], np.asarray(ball.face_normals))
    assert contact_patch(tip, BLOCK, np.zeros(3), UP, RULE) is None


def test_patch_area_against_a_dense_grid() -> None:
    """Random prism pads (a convex polygon of 5 to 14 sides, extruded) on a block face, partly
    over its edge: the patch's area against a grid count of the points inside both the pad's
    polygon and the face (half-plane tests, no shapely), within 1 %; and every vertex of the
    patch, cut to at most 8, lies in both."""
    from scipy.spatial import ConvexHull

    rng = np.random.default_rng(5)
    step = 0.1
    grid = np.stack(np.meshgrid(np.arange(-80, 80, step), np.arange(-80, 80, step)), -1)
    grid = grid.reshape(-1, 2)
    for _ in range(6):
        sides = int(rng.integers(5, 15))
        angles = np.sort(rng.uniform(0, 2 * np.pi, sides))
        polygon = np.c_[15 * np.cos(angles), 15 * np.sin(angles)] * rng.uniform(
            0.6, 1.0, (sides, 1)
        )
        polygon += rng.uniform(-45, 45, 2)
        hull = ConvexHull(polygon)
        prism = np.vstack([np.c_[polygon, np.zeros(sides)], np.c_[polygon, np.full(sides, 3.0)]])
        tip = Faces(prism, np.asarray(ConvexHull(prism).equations[:, :3]))
        patch = contact_patch(tip, BLOCK, np.zeros(3), UP, RULE)
        inside_pad = np.all(grid @ hull.equations[:, :2].T + hull.equations[:, 2] <= 0, axis=1)
        inside_face = np.all(np.abs(grid) <= 50, axis=1)
        expected = float(np.sum(inside_pad & inside_face)) * step**2
        assert patch is not None and len(patch) <= 8
        area = _area(patch)
        full = min(len(polygon), 8) == len(patch)
        if full:
            assert area == pytest.approx(expected, rel=1e-2)
        else:  # cut to 8 vertices: smaller, never larger
            assert area <= expected * 1.01
        assert np.all(patch[:, :2] @ hull.equations[:, :2].T + hull.equations[:, 2] <= 1e-9)
        assert np.all(np.abs(patch[:, :2]) <= 50 + 1e-9)


def test_planned_pads_on_a_block_are_patches_scored_as_the_lp_written_out(tmp_path: Path) -> None:
    """The pads scenario (8 × 8 pad cores on a 40 × 30 × 20 block): every grasp whose jaws close
    along x touches by two patches, each the pad core's 8 × 8 face on the block's side; its
    σ_min under the twist task is the one scipy's HiGHS finds for those vertices, and σ's value
    survives plan.json (grasp score reads the patches back)."""
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem

    text = (ROOT / "tests" / "gripper_pads.yaml").read_text()
    text = text.replace("palm: {offset: h, contact: true}", "palm: {offset: h, contact: false}")
    text += "  - name: twist\n    kind: box\n    lower: [0, 0, 0, -20, 0, 0]\n"
    text += "    upper: [0, 0, 0, 20, 0, 0]\n"
    path = tmp_path / "pads.yaml"
    path.write_text(text)
    result = plan(build_problem(load_scenario(path)), workers=1)
    along_x = [g for g in result.grasps if abs(g.normals[0, 0]) > 1 - 1e-12]
    assert len(along_x) >= 4
    friction = result.problem.friction
    for g in along_x:
        assert len(g.patches) == 2 and all(p is not None and len(p) == 4 for p in g.patches)
        for patch in g.patches:
            assert patch is not None
            assert np.allclose(np.abs(patch[:, 0]), 20.0, atol=1e-9)  # on the block's side
            assert _area(patch[:, 1:]) == pytest.approx(64.0, rel=1e-9)
        index = result.grasps.index(g)
        q = result.selections["twist"].qualities[index].quality
        worst = worst_sigma(g, friction, result.problem.tasks[-1].wrenches)
        assert q == pytest.approx(worst, rel=1e-7)
    out = tmp_path / "out"
    assert runner.invoke(app, ["plan", str(path), "-o", str(out), "-q"]).exit_code == 0
    scored = tmp_path / "scored"
    args = ["score", str(out / "plan.json"), "-s", str(path), "-o", str(scored), "-q"]
    assert runner.invoke(app, args).exit_code == 0
    planned = json.loads((out / "plan.json").read_text())["grasps"]
    again = json.loads((scored / "score.json").read_text())["grasps"]
    assert [g["quality"] for g in again] == [g["quality"] for g in planned]
    assert any("patch" in c for g in planned for c in g["contacts"])


def _pads_scenario(tmp_path: Path, placements: str, search: str) -> Path:
    """tests/gripper_pads.yaml without the palm contact, with other placements and search."""
    text = (ROOT / "tests" / "gripper_pads.yaml").read_text()
    text = text.replace("palm: {offset: h, contact: true}", "palm: {offset: h, contact: false}")
    start, stop = text.index("placements:"), text.index("tasks:")
    text = text[:start] + placements + text[stop:] + search
    path = tmp_path / "pads.yaml"
    path.write_text(text)
    return path


def test_coupled_jaws_recentre_on_a_free_block(tmp_path: Path) -> None:
    """A palm placement 3 mm off the block's middle at 45°, jaws along y (θ = 0): the jaws
    touch at β 6·sin 45° apart, far outside the coupling (1e−6), so without re-centring there
    is no grasp. With ``search.recentre`` the hand shifts by −3 sin 45° along y (closed form:
    the block's sides are at y = ±15) and nowhere else, the jaws close equally, both pads are
    patches, and the shift reaches plan.json, grasp score and grasp show's rebuilt hand."""
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.picture import hand_pose
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem

    placements = (
        "placements:\n  - kind: plane_polar\n    part: block\n    origin: [0, 0, 0]\n"
        "    outward_normal: [0, 0, 1]\n    x_axis: [1, 0, 0]\n"
        "    radius: {name: rho, from: 3, to: 3, step: 1}\n"
        "    angle: {name: psi, from: pi/4, to: pi/4, step: 1}\n"
        "    rotation: {name: theta, from: 0, to: 0, step: 1}\n"
    )
    fixed = plan(build_problem(load_scenario(_pads_scenario(tmp_path, placements, ""))))
    assert fixed.grasps == []
    path = _pads_scenario(tmp_path, placements, "search: {recentre: true}\n")
    problem = build_problem(load_scenario(path))
    result = plan(problem, workers=1)
    assert result.stats.recentred == 1 and len(result.grasps) == 1
    g = result.grasps[0]
    assert g.shift is not None
    assert np.allclose(g.shift, [0, -3 * np.sin(np.pi / 4), 0], atol=1e-9)
    assert abs(g.beta[0] - g.beta[1]) <= 1e-6
    assert len(g.patches) == 2 and all(p is not None and len(p) == 4 for p in g.patches)
    T_O_H = problem.hand.hand_in_object(g.hand_pose)
    assert np.allclose(T_O_H[:2, 3], [3 * np.cos(np.pi / 4), 0], atol=1e-9)
    out, scored = tmp_path / "out", tmp_path / "scored"
    assert runner.invoke(app, ["plan", str(path), "-o", str(out), "-q"]).exit_code == 0
    document = json.loads((out / "plan.json").read_text())
    assert document["search"]["recentred"] == 1
    entry = document["grasps"][0]
    assert np.allclose(entry["shift"], g.shift, atol=1e-12)
    args = ["score", str(out / "plan.json"), "-s", str(path), "-o", str(scored), "-q"]
    assert runner.invoke(app, args).exit_code == 0
    again = json.loads((scored / "score.json").read_text())["grasps"][0]["quality"]
    assert again == entry["quality"]
    rebuilt = hand_pose(problem, entry["placement"], entry["joints"], np.array(entry["shift"]))
    assert rebuilt is not None and np.allclose(rebuilt.axle[0], T_O_H[:3, 3], atol=1e-9)


def test_perturbed_pads_form_their_patches_again(tmp_path: Path) -> None:
    """Robust quality re-forms the patches: at perturbations of 1e−9 the pads' patches and Q
    come back within 1e−6. Turned by 2°, a pad whose face may seat within 5° (patch_angle)
    still touches by a four-vertex patch on the block's side; with the default angle (its far
    side within the gap: here 0.06 over 13, 0.3°) it touches by an edge, a segment."""
    from grasp_cli.hand.collision import CollisionCounts
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.closing import reclose
    from grasp_cli.planning.perturbations import Perturbations
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.planning.robustness import robust_qualities

    text = (ROOT / "tests" / "gripper_pads.yaml").read_text()
    placements = text[text.index("placements:") : text.index("tasks:")]
    problem = build_problem(load_scenario(_pads_scenario(tmp_path, placements, "")))
    result = plan(problem, workers=1)
    grasps = [g for g in result.grasps if g.patches][:4]
    assert len(grasps) == 4
    tiny = Perturbations(1e-9, 1e-9, 3, 0)
    shift, turn = tiny.draws()
    again = reclose(problem, grasps, shift, turn, CollisionCounts())
    assert again.formed.all()
    samples = len(shift)
    for k, g in enumerate(grasps):
        for row in range(k * samples, (k + 1) * samples):
            for planned, formed in zip(g.patches, again.patches[row], strict=True):
                assert planned is not None and formed is not None
                assert np.allclose(np.sort(formed, axis=0), np.sort(planned, axis=0), atol=1e-6)
    found = robust_qualities(problem, grasps, tiny)
    for task, sel in result.selections.items():
        nominal = [sel.qualities[result.grasps.index(g)].quality for g in grasps]
        assert np.allclose([q.quality for q in found[task]], nominal, rtol=1e-6)
    turn = Perturbations(0.0, np.radians(2), 4, 1).draws()
    moved = np.tile(~np.all(turn[1] == np.eye(3), axis=(1, 2)), len(grasps))  # not the plan
    turned = reclose(problem, grasps, *turn, CollisionCounts())
    formed = [p for row, ok in zip(turned.patches, turned.formed & moved, strict=True) if ok
              for p in row]  # fmt: skip
    assert formed and all(p is None or len(p) == 2 for p in formed)
    seating = tmp_path / "seating.yaml"
    seating.write_text(
        (tmp_path / "pads.yaml").read_text().replace("edges: 8}", "edges: 8, patch_angle: 0.0873}")
    )
    loose = build_problem(load_scenario(seating))
    again = reclose(loose, plan(loose, workers=1).grasps[:4], *turn, CollisionCounts())
    formed = [p for row, ok in zip(again.patches, again.formed & moved, strict=True) if ok
              for p in row]  # fmt: skip
    assert formed and all(p is not None and len(p) == 4 for p in formed)


def test_by_default_a_face_seats_while_its_far_side_is_within_the_gap() -> None:
    """Without patch_angle the seating angle is atan(gap / the tip's size), and past it a face
    whose vertices all stay within the gap of the support plane still counts: a 20 × 20 pad
    face with a gap of 0.2 touches whole up to a tilt of atan(0.2 / 20) and by its lower edge
    beyond it."""
    rule = PatchTolerance(gap=0.2)
    limit = seating_angle(0.2, float(np.sqrt(20**2 + 4**2 + 20**2)))
    assert limit == pytest.approx(np.arctan(0.2 / np.sqrt(816)), rel=1e-12)
    edge = np.arctan(0.2 / 20.0)
    for tilt, count in ((0.9 * limit, 4), (0.95 * edge, 4), (1.05 * edge, 2)):
        pad = _pad(np.zeros(3), _turn(1, tilt), (10.0, 10.0, 2.0))
        pad = Faces(pad.vertices + [0, 0, -pad.vertices[:, 2].min()], pad.normals)
        patch = contact_patch(pad, BLOCK, np.zeros(3), UP, rule)
        assert patch is not None and len(patch) == count
