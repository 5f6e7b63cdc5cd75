"""Patch contacts: a pad's polygon as vertex contacts that share one normal-force limit, against
a closed form, an LP written out independently (scipy's HiGHS), and the point contact it
reduces to."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linprog
from typer.testing import CliRunner

from grasp_cli.cli import app
from grasp_cli.errors import InputError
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
