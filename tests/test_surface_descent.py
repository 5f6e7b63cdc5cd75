"""The certified descent in front of GJK: its bounds always bracket ρ, its certified rows are
exact, and it agrees with the project's own GJK/EPA (the independent method) on every tip kind ×
part kind, apart, touching and overlapping; where it stalls, GJK takes the row."""

from __future__ import annotations

import zlib

import numpy as np
import pytest
from test_pair_distance import (
    PAIRS,
    PART_NAMES,
    PARTS,
    TIPS,
    apart_and_overlapping,
    placed_support,
    poses,
)
from tiers import tiered

from grasp_cli.geometry.pair_distance import _centre, _general, pair_distance
from grasp_cli.geometry.parts import ConvexPart, EllipsoidPatch, Frustum
from grasp_cli.geometry.placed_support import support_gap
from grasp_cli.geometry.surface_descent import descend
from grasp_cli.geometry.transforms import matrix_from_rpy


def _descend(part: ConvexPart, tip: ConvexPart, rotation: np.ndarray, position: np.ndarray):
    centre = position + rotation @ _centre(tip)
    start = part.signed_distance(centre)[1]
    return descend(part, tip, rotation, position, start, np.full(len(position), np.inf), False)


@pytest.mark.parametrize("regime", ["outside", "contact", "inside"])
@pytest.mark.parametrize(("tip_name", "part_index"), tiered(PAIRS, 10))
def test_bounds_bracket_gjk_and_certified_rows_are_exact(
    tip_name: str, part_index: int, regime: str
) -> None:
    tip, part = TIPS[tip_name], PARTS[part_index]
    rng = np.random.default_rng(zlib.crc32(f"descent {tip_name} {part_index} {regime}".encode()))
    rotation, position = poses(part, tip, rng, regime, 6)
    found = _descend(part, tip, rotation, position)
    gjk = _general(part, tip, rotation, position, True, np.inf, False)  # GJK/EPA, no descent
    where = (tip_name, PART_NAMES[part_index], regime)
    # EPA stops 1e-10 short of a curved set's depth: the bracket holds to that
    assert np.all(found.lower <= gjk.rho + 1e-9), where
    assert np.all(found.rho >= gjk.rho - 1e-9), where
    ok = found.certified
    np.testing.assert_allclose(found.rho[ok], gjk.rho[ok], atol=1e-8, err_msg=str(where))
    # a certified normal attains the optimum of the support-function formula
    for k in np.flatnonzero(ok):
        n = found.normal[k][None, :]
        value = part.support(n) + placed_support(tip, rotation[k], position[k])(-n)
        assert value[0] == pytest.approx(-found.rho[k], abs=1e-10), where
    # and the points lie on the surfaces, ρ apart along the normal
    gap = found.tip_point[ok] - found.part_point[ok]
    np.testing.assert_allclose(gap, found.rho[ok, None] * found.normal[ok], atol=1e-9)
    np.testing.assert_allclose(part.signed_distance(found.part_point[ok])[0], 0.0, atol=1e-9)
    local = np.einsum("nji,nj->ni", rotation[ok], found.tip_point[ok] - position[ok])
    np.testing.assert_allclose(tip.signed_distance(local)[0], 0.0, atol=1e-9)


SMOOTH_TIPS = {
    "spheroid": EllipsoidPatch(a=1.0, b=0.6, position=np.array([0.1, 0.0, 0.4])),
    "capsule": TIPS["capsule"],
    "rounded box": TIPS["rounded box"],
}


@pytest.mark.parametrize("tip_name", list(SMOOTH_TIPS))
def test_smooth_tips_certify_on_curved_parts_without_gjk(tip_name: str) -> None:
    """Rounded or curved tips against curved parts: every pose apart or touching is certified by
    the descent itself (deep overlaps may have several local optima: GJK/EPA's)."""
    tip = SMOOTH_TIPS[tip_name]
    for index in (0, 1, 10, 12):  # balls, a spheroid, a rounded triaxial ellipsoid
        for regime in ("outside", "contact"):
            rng = np.random.default_rng(zlib.crc32(f"{tip_name} {index} {regime}".encode()))
            rotation, position = poses(PARTS[index], tip, rng, regime, 6)
            found = _descend(PARTS[index], tip, rotation, position)
            assert np.all(found.certified), (tip_name, PART_NAMES[index], regime)


def _bulb_neck_poses(tip: ConvexPart, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tip poses touching the bulb's neck (a frustum) on its side, its lower rim and its lower
    face, each found by GJK's normal. -> neck, rotation, position"""
    neck = Frustum(heights=(-10.0, -28.0), radii=(17.320508075688775, 6.928203230275511))
    rng = np.random.default_rng(4)
    rotation = np.stack([matrix_from_rpy(rng.uniform(-np.pi, np.pi, 3)) for _ in range(3 * n)])
    angle = rng.uniform(0, 2 * np.pi, 3 * n)
    radial = np.stack([np.cos(angle), np.sin(angle), np.zeros(3 * n)], axis=1)
    side = radial * 14.0 + [0, 0, -19.0]
    rim = radial * 7.5 + [0, 0, -29.0]
    face = radial * rng.uniform(0, 4, (3 * n, 1)) + [0, 0, -32.0]
    anchor = np.where((np.arange(3 * n) % 3 == 0)[:, None], side, rim)
    anchor = np.where((np.arange(3 * n) % 3 == 2)[:, None], face, anchor)
    position = anchor - rotation @ tip.position
    res = _general(neck, tip, rotation, position, True, np.inf, False)
    position = position - res.rho[:, None] * res.normal
    return neck, rotation, position


def test_touching_a_frustum_side_rim_and_face_is_certified_to_rounding() -> None:
    """At contact (ρ ≈ 0), where GJK converges slowly on curved sets, the descent's bounds meet
    within 1e-13 on the side (a ruled surface), the rim (an edge: the part's points against the
    tip's distance) and the flat face alike."""
    tip = EllipsoidPatch(a=7.5, b=5.0, position=np.array([0.0, 0.0, 60.0]))
    neck, rotation, position = _bulb_neck_poses(tip, 8)
    found = _descend(neck, tip, rotation, position)
    assert np.all(found.certified)
    assert np.all(found.rho - found.lower <= 1e-13 * (1 + np.abs(found.rho)))
    np.testing.assert_allclose(found.rho, 0.0, atol=1e-9)  # GJK's contact, to its accuracy


def test_stalled_rows_go_to_gjk_and_the_answer_is_unchanged(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """With the descent allowed no steps, pair_distance is GJK/EPA alone; with it, the same
    values (to GJK's accuracy) and every row the descent certified matches."""
    import grasp_cli.geometry.pair_distance as pd

    tip = TIPS["ellipsoid patch"]
    for index in (2, 5, 7, 11):  # a frustum, a box, a random polytope, a triaxial patch
        rng = np.random.default_rng(index)
        rotation, position = poses(PARTS[index], tip, rng, "contact", 10)
        with_descent = pair_distance(PARTS[index], tip, rotation, position)
        with monkeypatch.context() as m:
            m.setattr(pd, "descend", lambda *a, **k: descend(*a, **{**k, "steps": 0}))
            alone = pair_distance(PARTS[index], tip, rotation, position)
        np.testing.assert_allclose(with_descent.rho, alone.rho, atol=1e-8)
        np.testing.assert_allclose(with_descent.normal, alone.normal, atol=1e-5)


def test_sign_only_and_cutoff_stop_early_with_the_right_sign() -> None:
    part, tip = PARTS[2], TIPS["ellipsoid patch"]
    rotation, position = apart_and_overlapping(part, tip, np.random.default_rng(11), 20)
    exact = _general(part, tip, rotation, position, True, np.inf, False).rho
    centre = position + rotation @ _centre(tip)
    start = part.signed_distance(centre)[1]
    cutoff = np.full(len(position), 1e-6)
    found = descend(part, tip, rotation, position, start, cutoff, True)
    assert np.all(exact[found.inside] < 0)
    assert np.all(exact[found.far] >= 1e-6 - 1e-12)
    assert np.all(found.lower[found.far] >= 1e-6)
    assert np.all(found.lower <= exact + 1e-9)


def test_support_gap_is_a_lower_bound_attained_at_the_normal() -> None:
    part, tip = PARTS[10], TIPS["ellipsoid patch"]
    rng = np.random.default_rng(5)
    rotation, position = poses(part, tip, rng, "outside", 8)
    found = _descend(part, tip, rotation, position)
    assert np.all(found.certified)
    for _ in range(20):
        u = rng.normal(size=(8, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        assert np.all(support_gap(part, tip, rotation, position, u) <= found.rho + 1e-12)
    np.testing.assert_allclose(
        support_gap(part, tip, rotation, position, found.normal), found.rho, atol=1e-12
    )


def test_a_capsule_touching_with_the_inside_of_its_core_is_certified_without_gjk(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A capsule lying across a frustum's curved side, tilted, its nearest core point neither end
    nor middle (neither side's support point can be that point, so both sides stall): settled
    along its core segment, certified, equal to GJK/EPA, its points on both surfaces; pushed in,
    proven inside. Without that step the rows would go to GJK."""
    import grasp_cli.geometry.surface_descent as sd
    from grasp_cli.geometry.parts import Segment

    capsule = Segment(name="tip", ends=np.array([[0.0, -3.0, 0.0], [0.0, 3.0, 0.0]]), extension=2.0)
    neck = Frustum(heights=(0.0, 20.0), radii=(10.0, 5.0))
    rng = np.random.default_rng(5)
    n = 24
    phi, h = rng.uniform(0, 2 * np.pi, n), rng.uniform(5.0, 15.0, n)
    radius = 10.0 - 5.0 * h / 20.0
    surface = np.stack([radius * np.cos(phi), radius * np.sin(phi), h], axis=1)
    normal = np.stack([20.0 * np.cos(phi), 20.0 * np.sin(phi), np.full(n, 5.0)], axis=1)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    around = np.stack([-np.sin(phi), np.cos(phi), np.zeros(n)], axis=1)
    tilt = rng.uniform(-0.3, 0.3, n)[:, None]
    axis = np.cos(tilt) * around + np.sin(tilt) * np.cross(normal, around)
    x = np.cross(axis, normal)
    rotation = np.stack([x, axis, np.cross(x, axis)], axis=2)  # columns: local x, y (axis), z
    gaps = rng.uniform(0.01, 2.0, n)
    shift = rng.uniform(-2.0, 2.0, n)[:, None] * axis  # the nearest core point off the middle
    position = surface + (gaps + 2.0)[:, None] * normal - shift
    start = np.tile([0.0, 0.0, 1.0], (n, 1))
    cutoff = np.full(n, np.inf)

    found = descend(neck, capsule, rotation, position, start, cutoff, False)
    assert found.certified.all()
    gjk = _general(neck, capsule, rotation, position, True, np.inf, False)
    np.testing.assert_allclose(found.rho, gjk.rho, atol=1e-8)
    np.testing.assert_allclose(np.einsum("ni,ni->n", found.normal, gjk.normal), 1.0, atol=1e-8)
    np.testing.assert_allclose(neck.signed_distance(found.part_point)[0], 0.0, atol=1e-9)
    local = np.einsum("nji,nj->ni", rotation, found.tip_point - position)
    np.testing.assert_allclose(capsule.signed_distance(local)[0], 0.0, atol=1e-9)
    pushed = position - (gaps + 0.5)[:, None] * normal
    inside = descend(neck, capsule, rotation, pushed, start, cutoff, True)
    assert (inside.inside | (inside.certified & (inside.rho < 0))).all()
    monkeypatch.setattr(sd, "_along_segment", lambda *args: None)
    assert not descend(neck, capsule, rotation, position, start, cutoff, False).certified.all()
