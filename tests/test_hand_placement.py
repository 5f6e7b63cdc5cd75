"""Forward kinematics and palm placements against the closed forms of the spec."""

from __future__ import annotations

import numpy as np
import pytest

from grasp_cli.geometry.parts import Sphere
from grasp_cli.geometry.transforms import matrices_from_axis_angles, matrix_from_rpy
from grasp_cli.hand.chains import Coupling, Finger, Joint
from grasp_cli.planning.problem import Problem
from grasp_cli.search.placement import plane_polar, sphere_latlong

L, R, ALPHA = 60.0, 10.0, np.pi / 3


def test_bulb_fingers_follow_the_spec_closed_form(bulb_problem: Problem) -> None:
    beta = np.linspace(0, np.pi / 2, 37)
    for i, finger in enumerate(bulb_problem.hand.fingers):
        kappa = 2 * np.pi * i / 3
        centre, approach = finger.tip(beta)
        reach = L * np.sin(beta) + R
        expected_c = np.stack([reach * np.cos(kappa), reach * np.sin(kappa), L * np.cos(beta)], 1)
        s = np.sin(beta - ALPHA)
        expected_d = np.stack([s * np.cos(kappa), s * np.sin(kappa), np.cos(beta - ALPHA)], 1)
        np.testing.assert_allclose(centre, expected_c, atol=1e-12)
        np.testing.assert_allclose(approach, expected_d, atol=1e-14)


def test_two_joint_chain_composes_like_homogeneous_matrices() -> None:
    rng = np.random.default_rng(7)
    joints = []
    for kind in ("revolute", "prismatic", "revolute"):
        axis = rng.normal(size=3)
        joints.append(
            Joint(
                "j",
                kind,
                rng.normal(size=3),
                matrix_from_rpy(rng.normal(size=3)),
                axis / np.linalg.norm(axis),
                gain=rng.uniform(0.5, 2),
                offset=rng.uniform(-1, 1),
            )
        )
    tip = rng.normal(size=3)
    ball = Sphere(radius=1.0, position=tip)
    finger = Finger("f", tuple(joints), ball, np.array([0, 0, 1.0]), 0.0, 1.0)
    beta = rng.uniform(0, 1, 5)
    centre, _ = finger.tip(beta)
    for k, b in enumerate(beta):
        t = np.eye(4)
        for j in joints:
            origin = np.eye(4)
            origin[:3, :3], origin[:3, 3] = j.origin_rotation, j.origin_position
            motion = np.eye(4)
            q = j.gain * b + j.offset
            if j.kind == "revolute":
                motion[:3, :3] = matrices_from_axis_angles(j.axis, np.array([q]))[0]
            else:
                motion[:3, 3] = j.axis * q
            t = t @ origin @ motion
        np.testing.assert_allclose(centre[k], (t @ np.r_[tip, 1.0])[:3], atol=1e-12)


def test_coupling_equal_bounds_the_spread() -> None:
    c = Coupling.all_equal(3, [0, 1, 2], 0.01)
    beta = np.array([[0.2, 0.205, 0.21], [0.2, 0.2, 0.2101], [0.3, 0.1, 0.3]])
    assert c.satisfied(beta).tolist() == [True, False, False]


def test_sphere_placement_matches_the_spec() -> None:
    phi, psi, theta = np.array([np.pi / 8]), np.array([3 * np.pi / 4]), np.array([np.pi / 12])
    p = sphere_latlong(np.zeros(3), np.eye(3), 20.0, phi, psi, theta, ("phi", "psi", "theta"))
    f, s = phi[0], psi[0]
    r_p = 20 * np.array([np.cos(f) * np.cos(s), np.cos(f) * np.sin(s), np.sin(f)])
    np.testing.assert_allclose(p.point[0], r_p, atol=1e-12)
    np.testing.assert_allclose(p.normal[0], -r_p / 20, atol=1e-15)
    np.testing.assert_allclose(p.o[0], [-np.sin(f) * np.cos(s), -np.sin(f) * np.sin(s), np.cos(f)])
    np.testing.assert_allclose(p.t[0], [-np.sin(s), np.cos(s), 0.0], atol=1e-15)
    np.testing.assert_allclose(np.cross(p.o, p.t), p.normal, atol=1e-15)
    rotation, position = p.hand_poses(30.0)
    np.testing.assert_allclose(rotation[0] @ rotation[0].T, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(rotation[0][:, 2], p.normal[0], atol=1e-15)  # hand z along n_p
    np.testing.assert_allclose(position[0] + 30.0 * p.normal[0], r_p, atol=1e-12)
    c, s_ = np.cos(theta[0]), np.sin(theta[0])
    np.testing.assert_allclose(rotation[0][:, 0], c * p.o[0] + s_ * p.t[0], atol=1e-15)


def test_plane_placement_matches_the_bottle_spec() -> None:
    rho, psi = np.array([0.0, 2.0, 4.0]), np.arange(16) * np.pi / 8
    p = plane_polar(
        np.array([0, 0, 10.0]),
        np.array([0, 0, 1.0]),
        np.array([1.0, 0, 0]),
        rho,
        psi,
        np.array([0.0]),
        ("rho", "psi", "theta"),
    )
    r, s = p.values[:, 0], p.values[:, 1]
    np.testing.assert_allclose(
        p.point, np.stack([r * np.cos(s), r * np.sin(s), 10 + 0 * r], 1), atol=1e-12
    )
    np.testing.assert_allclose(p.normal, np.tile([0, 0, -1.0], (len(r), 1)))
    np.testing.assert_allclose(p.o, np.tile([0, 1.0, 0], (len(r), 1)), atol=1e-15)
    np.testing.assert_allclose(p.t, np.tile([1.0, 0, 0], (len(r), 1)), atol=1e-15)


def test_bulb_grid_has_the_papers_320_placements(bulb_problem: Problem) -> None:
    (family,) = bulb_problem.families
    assert len(family) == 320
    assert sorted(set(np.round(family.values[:, 0] / (np.pi / 8), 9))) == [0, 1, 2, 3, 4]
    assert len(set(np.round(family.values[:, 1], 9))) == 8
    assert np.isclose(family.values[:, 2].max(), 7 * np.pi / 12)


def test_quaternions_from_matrices_match_scipy() -> None:
    """Against scipy's Rotation on random rotations and the awkward ones (half turns about each
    axis and about diagonals, where the trace is -1 and the w component vanishes)."""
    from scipy.spatial.transform import Rotation

    from grasp_cli.geometry.transforms import quaternion_from_matrix

    rng = np.random.default_rng(2)
    turns = [
        Rotation.from_rotvec(np.pi * np.array(a) / np.linalg.norm(a))
        for a in ([1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, 1, 1], [1, 1, 1], [1, -2, 0.5])
    ]
    rotations = list(Rotation.random(200, random_state=3)) + turns + [Rotation.identity()]
    rotations += [Rotation.from_rotvec(rng.normal(size=3) * 1e-9)]
    for r in rotations:
        ours = quaternion_from_matrix(r.as_matrix())
        theirs = r.as_quat(scalar_first=True)
        theirs = -theirs if theirs[0] < 0 else theirs
        if abs(theirs[0]) < 1e-12:  # a half turn: q and -q are the same rotation
            theirs = theirs if np.dot(theirs, ours) >= 0 else -theirs
        assert ours == pytest.approx(theirs, abs=1e-12)
