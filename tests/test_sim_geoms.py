"""Convex parts as MuJoCo geoms: exact primitives where MuJoCo has them, inscribed meshes
otherwise, checked against closed-form volumes and against the parts' own signed distances."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from grasp_cli.errors import InputError
from grasp_cli.geometry.parts import EllipsoidPatch, Frustum, Polytope, Segment, Sphere
from grasp_cli.geometry.transforms import matrix_from_rpy
from grasp_cli.sim.geoms import geom_shape

BOX = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)


def _compiled(shape):  # one geom on a free body, compiled by MuJoCo
    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(name="b")
    body.add_freejoint()
    kinds = {
        "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
        "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
        "ellipsoid": mujoco.mjtGeom.mjGEOM_ELLIPSOID,
        "box": mujoco.mjtGeom.mjGEOM_BOX,
        "mesh": mujoco.mjtGeom.mjGEOM_MESH,
    }
    geom = body.add_geom(
        type=kinds[shape.kind], pos=shape.position, quat=shape.quaternion, size=shape.size
    )
    geom.density = 1.0
    if shape.vertices is not None:
        spec.add_mesh(name="m", uservert=shape.vertices.ravel().tolist())
        geom.meshname = "m"
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


@pytest.mark.parametrize(
    ("part", "kind", "volume"),
    [
        (
            Sphere(radius=2.0, extension=0.5, position=np.array([1.0, 2, 3])),
            "sphere",
            4 / 3 * math.pi * 2.5**3,
        ),
        (
            Segment(ends=np.array([[0.0, 0, 0], [3, 4, 0]]), extension=1.0),
            "capsule",
            4 / 3 * math.pi + math.pi * 5.0,
        ),
        (EllipsoidPatch(a=1.0, b=3.0, a_y=2.0), "ellipsoid", 4 / 3 * math.pi * 6.0),
        (
            Polytope(
                vertices=BOX * [1.0, 2, 3], rotation=matrix_from_rpy(np.array([0.3, 0.2, 0.1]))
            ),
            "box",
            48.0,
        ),
    ],
)
def test_exact_primitives(part, kind: str, volume: float) -> None:
    """MuJoCo's own primitive, with the part's volume, and with MuJoCo's mass (density 1) equal
    to it; placed where the part is (its centre of mass)."""
    shape = geom_shape(part, "p", 1.0)
    assert shape.kind == kind
    assert shape.volume == pytest.approx(volume, rel=1e-12)
    model, data = _compiled(shape)
    assert model.body_mass[1] == pytest.approx(volume, rel=1e-9)
    lo, hi = part.bounding_box()
    assert np.allclose(data.xipos[1], 0.5 * (lo + hi), atol=1e-9)


def test_a_capsule_lies_along_its_segment() -> None:
    ends = np.array([[1.0, -2, 0.5], [-1.0, 3, 2.0]])
    shape = geom_shape(Segment(ends=ends, extension=0.3), "c", 1.0)
    model, data = _compiled(shape)
    axis = data.geom_xmat[0].reshape(3, 3)[:, 2]
    direction = (ends[1] - ends[0]) / np.linalg.norm(ends[1] - ends[0])
    assert abs(axis @ direction) == pytest.approx(1.0, abs=1e-12)
    assert model.geom_size[0][1] == pytest.approx(0.5 * np.linalg.norm(ends[1] - ends[0]))


def _frustum_volume(h: float, r1: float, r2: float) -> float:
    return math.pi * h / 3 * (r1 * r1 + r1 * r2 + r2 * r2)


@pytest.mark.parametrize(
    ("part", "volume"),
    [
        (Frustum(heights=(-1.0, 2.0), radii=(2.0, 1.0)), _frustum_volume(3.0, 2.0, 1.0)),
        (
            Frustum(
                heights=(0.0, 2.0),
                radii=(1.5, 0.0),
                rotation=matrix_from_rpy(np.array([1.0, 0, 0])),
            ),
            _frustum_volume(2.0, 1.5, 0.0),
        ),
        # a rounded box (Steiner): V + S r + π (a + b + c) r² + 4/3 π r³ for edges a, b, c
        (
            Polytope(vertices=BOX * [1.0, 0.5, 2.0], extension=0.2),
            2 * 1 * 4
            + 2 * (2 * 1 + 1 * 4 + 2 * 4) * 0.2
            + math.pi * 7 * 0.04
            + 4 / 3 * math.pi * 0.008,
        ),
        # half an ellipsoid: a barrel cut at its equator
        (EllipsoidPatch(a=1.0, b=2.0, latitudes=(0.0, math.pi / 2)), 2 / 3 * math.pi * 2.0),
    ],
)
def test_other_parts_become_inscribed_meshes(part, volume: float) -> None:
    """The hull of support points lies inside the part (signed distance ≤ 0) and misses little
    of its volume (the sampling's chord error: under 1 % on curved surfaces)."""
    shape = geom_shape(part, "m", 1.0)
    assert shape.kind == "mesh"
    sd, _ = part.signed_distance(shape.vertices)
    assert np.all(sd <= 1e-9)
    assert volume * 0.99 <= shape.volume <= volume * (1 + 1e-9)
    model, _ = _compiled(shape)
    assert model.body_mass[1] == pytest.approx(shape.volume, rel=1e-6)


def test_lengths_are_scaled_to_metres() -> None:
    shape = geom_shape(Sphere(radius=20.0, position=np.array([0.0, 0, 5])), "s", 0.001)
    assert shape.size[0] == pytest.approx(0.02)
    assert shape.position == pytest.approx([0.0, 0.0, 0.005])


def test_a_segment_without_thickness_is_refused() -> None:
    with pytest.raises(InputError, match="segment without thickness"):
        geom_shape(Segment(name="rod", ends=np.array([[0.0, 0, 0], [1, 0, 0]])), "rod", 1.0)


def test_the_simulator_collides_its_own_pieces_of_a_mesh(tmp_path) -> None:
    """``simulation.decomposition``: a ring planned on its hull (one piece) is simulated on
    CoACD's pieces of it. The pieces hold every vertex of the ring and leave its hole a hole,
    MuJoCo's object body collides exactly them (the planner's hull no longer), and verify.json
    says which pieces it collided beside the planner's. Without the setting nothing changes."""
    import trimesh
    from mesh_runs import mesh_scenario

    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.sim.pieces import pieces_entry, simulated_problem
    from grasp_cli.sim.scene import OBJECT_TYPE, _add_object
    from grasp_cli.sim.settings import sim_settings

    ring = trimesh.creation.annulus(r_min=6.0, r_max=10.0, height=4.0)
    ring.export(tmp_path / "ring.stl")
    plain = mesh_scenario(tmp_path / "ring.stl", "convex: hull", "ring")
    scn = load_scenario(plain)
    problem = build_problem(scn)
    assert simulated_problem(problem, scn) is problem and len(problem.object.parts) == 1
    settings = ("{threshold: 0.1, max_hulls: 8, resolution: 30, max_vertices: 16, "
                "iterations: 20, seed: 0}")  # fmt: skip
    finer = plain.with_name("finer.yaml")
    finer.write_text(plain.read_text() + f"\nsimulation:\n  decomposition: {settings}\n")
    scn = load_scenario(finer)
    assert scn.fingerprint() == load_scenario(plain).fingerprint()  # the plan stays valid
    problem = build_problem(scn)
    simulated = simulated_problem(problem, scn)
    pieces = simulated.object.parts
    assert len(problem.object.parts) == 1 and len(pieces) >= 3
    assert simulated.owners == ("mug",) * len(pieces)  # the scenario's part name
    stored = trimesh.load(tmp_path / "ring.stl", force="mesh")  # single precision, as read
    sd, _, _ = simulated.object.signed_distance(np.asarray(stored.vertices, dtype=float))
    assert np.max(sd) <= 1e-9
    centre, _, _ = simulated.object.signed_distance(np.zeros((1, 3)))
    assert centre[0] > 3.0  # the hole stays a hole (the hull fills it)
    assert problem.object.signed_distance(np.zeros((1, 3)))[0][0] < 0.0
    spec = mujoco.MjSpec()
    sim, _ = sim_settings(scn)
    _add_object(spec, simulated, sim, None)
    model = spec.compile()
    body = model.body("object").id
    mine = model.geom_bodyid == body
    colliding = np.flatnonzero(mine & (model.geom_contype == OBJECT_TYPE))
    assert len(colliding) == len(pieces)
    entry = pieces_entry(problem, simulated, scn)["object_pieces"]
    assert entry["decomposition"]["threshold"] == 0.1
    assert entry["parts"]["mug"]["pieces"] == len(pieces)
    assert entry["parts"]["mug"]["planner_pieces"] == 1
