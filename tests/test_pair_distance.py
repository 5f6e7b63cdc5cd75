"""Signed distance between a fingertip and an object part, for every tip kind × part kind.

Each pair is checked outside, at contact and overlapping against two independent methods: the
generic support-function solver on the Minkowski difference (dense directions, then local
refinement) and a dense brute force (the hull of differences of sampled surface points). The
reported normal must attain the optimum of the support-function formula, and the reported points
must lie on the two surfaces, the normal's length ρ apart.
"""

from __future__ import annotations

import zlib

import numpy as np
import pytest
from test_geometry import parts_under_test, surface_in_object_frame
from tiers import tiered

from grasp_cli.geometry.pair_distance import pair_distance
from grasp_cli.geometry.parts import (
    ConvexPart,
    EllipsoidPatch,
    Frustum,
    Polytope,
    Segment,
    Sphere,
)
from grasp_cli.geometry.support_distance import signed_distance_by_support
from grasp_cli.geometry.transforms import matrix_from_rpy
from grasp_cli.geometry.union import UnionObject

RNG = np.random.default_rng(20261213)
BOX = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)

#: fingertips, each in its link's frame (off the link origin, and turned)
TIPS: dict[str, ConvexPart] = {
    "ball": Sphere(radius=1.2, position=np.array([0.2, -0.1, 0.3])),
    "box pad": Polytope(vertices=BOX * [1.0, 0.6, 0.3], position=np.array([0.0, 0.0, 0.5])),
    "rounded box": Polytope(
        vertices=BOX * [0.8, 0.5, 0.2], extension=0.25, rotation=matrix_from_rpy([0.3, 0, 0.2])
    ),
    "capsule": Segment(ends=np.array([[0, 0, -1.0], [0, 0.2, 1.0]]), extension=0.4),
    "frustum": Frustum(heights=(0.0, 1.5), radii=(0.9, 0.3)),
    "ellipsoid patch": EllipsoidPatch(a=1.0, b=0.6, latitudes=(-0.8, 0.6)),
}
PARTS = parts_under_test(np.random.default_rng(20070101))
#: contact points, relative to the part's size
POINT_TOLERANCE = 1e-5

PART_NAMES = [
    "sphere",
    "rounded sphere",
    "frustum",
    "cone",
    "rounded inverted cone",
    "box",
    "rounded hexahedron",
    "random polytope",
    "ellipsoid patch",
    "rounded ellipsoid patch",
    "spheroid",
    "triaxial ellipsoid patch",
    "rounded triaxial ellipsoid",
]


def placed_support(tip: ConvexPart, rotation: np.ndarray, position: np.ndarray):
    """Support function of the tip placed at (rotation, position)."""

    def h(z: np.ndarray) -> np.ndarray:
        return np.asarray(z @ position + tip.support(z @ rotation))

    return h


def generic_rho(part, tip, rotation, position) -> tuple[float, np.ndarray]:
    """ρ = sd(0, P − F) by the generic solver, with its normal (out of the part)."""
    h_tip = placed_support(tip, rotation, position)

    def h_diff(z: np.ndarray) -> np.ndarray:
        return np.asarray(part.support(z) + h_tip(-z))

    sd, normal = signed_distance_by_support(h_diff, np.zeros((1, 3)), samples=6000, starts=8)
    return float(sd[0]), normal[0]


def tip_surface(tip: ConvexPart) -> tuple[np.ndarray, float]:
    if isinstance(tip, Segment):
        t = np.linspace(0, 1, 400)[:, None]
        local = tip.ends[0] + t * (tip.ends[1] - tip.ends[0])
        return local @ tip.rotation.T + tip.position, 0.0
    return surface_in_object_frame(tip)


def brute_rho(part, tip, rotation, position, rng) -> tuple[float, float]:
    """ρ from the hull of differences of sampled surface points (unrounded), minus the
    extensions; returns the value and its sampling error bound."""
    p_pts, p_step = surface_in_object_frame(part)
    t_pts, t_step = tip_surface(tip)
    p_pts = p_pts[rng.choice(len(p_pts), min(len(p_pts), 700), replace=False)]
    t_pts = t_pts[rng.choice(len(t_pts), min(len(t_pts), 700), replace=False)]
    t_pts = position + t_pts @ rotation.T
    diffs = (p_pts[:, None, :] - t_pts[None, :, :]).reshape(-1, 3)
    hull = Polytope(vertices=diffs)
    sd, _ = hull.signed_distance(np.zeros((1, 3)))
    # sparse samples leave gaps: the error is about the spacing of the kept samples
    step = 4.0 * (p_step + t_step) * 30.0
    return float(sd[0]) - part.extension - tip.extension, step


def poses(
    part: ConvexPart, tip: ConvexPart, rng: np.random.Generator, regime: str, n: int
) -> tuple[np.ndarray, np.ndarray]:
    """n tip poses around the part: ``outside`` (apart), ``inside`` (overlapping) or
    ``contact`` (moved along the reported normal until they touch)."""
    surface, _ = surface_in_object_frame(part)
    centre = surface.mean(axis=0)
    rotation = np.stack([matrix_from_rpy(rng.uniform(-np.pi, np.pi, 3)) for _ in range(n)])
    picks = surface[rng.integers(0, len(surface), n)]
    scale = {"outside": 1.6, "inside": 0.85, "contact": 1.4}[regime]
    anchor = centre + scale * (picks - centre)
    position = anchor - rotation @ tip.position
    if regime == "contact":
        res = pair_distance(part, tip, rotation, position)
        position = position - res.rho[:, None] * res.normal
    return rotation, position


PAIRS = [(t, p) for t in TIPS for p in range(len(PARTS))]


@pytest.mark.parametrize("regime", ["outside", "contact", "inside"])
@pytest.mark.parametrize(("tip_name", "part_index"), tiered(PAIRS, 10))
def test_pair_distance_matches_generic_solver(tip_name: str, part_index: int, regime: str) -> None:
    tip, part = TIPS[tip_name], PARTS[part_index]
    rng = np.random.default_rng(zlib.crc32(f"{tip_name} {part_index} {regime}".encode()))
    rotation, position = poses(part, tip, rng, regime, 3)
    res = pair_distance(part, tip, rotation, position)
    for k in range(len(position)):
        expected, _ = generic_rho(part, tip, rotation[k], position[k])
        assert res.rho[k] == pytest.approx(expected, abs=1e-7), (tip_name, PART_NAMES[part_index])
        if regime == "contact":
            assert abs(res.rho[k]) < 1e-8
        # the normal attains the optimum: h_P(n) + h_F(−n) = −ρ
        n = res.normal[k][None, :]
        value = part.support(n) + placed_support(tip, rotation[k], position[k])(-n)
        assert value[0] == pytest.approx(-res.rho[k], abs=1e-7)
        assert np.linalg.norm(res.normal[k]) == pytest.approx(1.0, abs=1e-12)
    # the points lie on the surfaces, ρ apart along the normal (GJK's points of a curved face
    # are combinations of its support points: they sink below it by the chord's sagitta)
    size = 1.0 + float(np.abs(surface_in_object_frame(part)[0]).max())
    on_part, _ = part.signed_distance(res.part_point)
    local_tip = np.einsum("nji,nj->ni", rotation, res.tip_point - position)
    on_tip, _ = tip.signed_distance(local_tip)
    np.testing.assert_allclose(on_part, 0.0, atol=POINT_TOLERANCE * size)
    np.testing.assert_allclose(on_tip, 0.0, atol=POINT_TOLERANCE * size)
    gap = np.einsum("ni,ni->n", res.tip_point - res.part_point, res.normal)
    np.testing.assert_allclose(gap, res.rho, atol=POINT_TOLERANCE * size)
    apart = res.rho > -1e-9  # apart or touching: the points face each other along the normal
    np.testing.assert_allclose(
        (res.tip_point - res.part_point)[apart],
        res.rho[apart, None] * res.normal[apart],
        atol=POINT_TOLERANCE * size,
    )


@pytest.mark.parametrize(("tip_name", "part_index"), tiered(PAIRS[::3], 4))
def test_pair_distance_matches_brute_force(tip_name: str, part_index: int) -> None:
    tip, part = TIPS[tip_name], PARTS[part_index]
    rng = np.random.default_rng(part_index)
    for regime in ("outside", "inside"):
        rotation, position = poses(part, tip, rng, regime, 1)
        res = pair_distance(part, tip, rotation, position)
        brute, step = brute_rho(part, tip, rotation[0], position[0], rng)
        # the sampled hull lies inside the true difference: ρ_brute ≥ ρ, by at most the gaps
        assert res.rho[0] <= brute + 1e-9
        assert res.rho[0] >= brute - step


def test_ball_tip_and_ball_part_take_the_closed_forms() -> None:
    """A ball on either side is the point distance to the other set; GJK on an ellipsoid patch
    shaped as the same ball agrees with it."""
    ball_shape = EllipsoidPatch(a=1.2, b=1.2, position=np.array([0.2, -0.1, 0.3]))
    rng = np.random.default_rng(7)
    for part in PARTS:
        if isinstance(part, Sphere):
            continue
        for regime in ("outside", "contact", "inside"):
            rotation, position = poses(part, TIPS["ball"], rng, regime, 4)
            closed = pair_distance(part, TIPS["ball"], rotation, position)
            general = pair_distance(part, ball_shape, rotation, position)
            np.testing.assert_allclose(general.rho, closed.rho, atol=1e-8)
            out = closed.rho > 1e-6
            tol = POINT_TOLERANCE * 10.0
            np.testing.assert_allclose(general.normal[out], closed.normal[out], atol=tol)
            np.testing.assert_allclose(general.part_point[out], closed.part_point[out], atol=tol)


def apart_and_overlapping(
    part: ConvexPart, tip: ConvexPart, rng: np.random.Generator, n: int
) -> tuple[np.ndarray, np.ndarray]:
    """n poses apart, then n overlapping. -> rotation (2n, 3, 3), position (2n, 3)"""
    rot_out, pos_out = poses(part, tip, rng, "outside", n)
    rot_in, pos_in = poses(part, tip, rng, "inside", n)
    return np.concatenate([rot_out, rot_in]), np.concatenate([pos_out, pos_in])


def test_sign_only_and_cutoff_keep_the_sign() -> None:
    part, tip = PARTS[2], TIPS["box pad"]
    rotation, position = apart_and_overlapping(part, tip, np.random.default_rng(3), 20)
    exact = pair_distance(part, tip, rotation, position)
    quick = pair_distance(part, tip, rotation, position, cutoff=1e-6, sign_only=True)
    np.testing.assert_array_equal(np.sign(quick.rho), np.sign(exact.rho))
    deep = exact.rho < 0
    assert np.all(np.isneginf(quick.rho[deep]) | (quick.rho[deep] < 0))
    # below the cutoff exact, above it a lower bound that is itself above the cutoff
    near = exact.rho < 1e-6
    np.testing.assert_allclose(quick.rho[near & ~deep], exact.rho[near & ~deep], atol=1e-9)
    assert np.all(quick.rho[~near] <= exact.rho[~near] + 1e-12)
    assert np.all(quick.rho[~near] >= 1e-6)


@pytest.mark.parametrize(("tip_name", "part_index"), tiered(PAIRS, 10))
def test_sign_only_values_bound_the_distance_from_the_right_side(
    tip_name: str, part_index: int
) -> None:
    """What the coarse-to-fine grid relies on: a sign-only value v has the exact sign, and |v|
    is at most |ρ| to within 1e−5 of itself (an overlap: v ≥ ρ, or −inf; apart: a lower bound
    or an estimate that good)."""
    part, tip = PARTS[part_index], TIPS[tip_name]
    rng = np.random.default_rng(zlib.crc32(f"{tip_name}{part_index}".encode()))
    for regime in ("outside", "inside"):
        rotation, position = poses(part, tip, rng, regime, 40)
        exact = pair_distance(part, tip, rotation, position).rho
        quick = pair_distance(part, tip, rotation, position, cutoff=1e-6, sign_only=True).rho
        np.testing.assert_array_equal(np.sign(quick), np.sign(exact))
        finite = np.isfinite(quick)
        assert finite.mean() > 0.5  # most overlaps keep a magnitude
        slack = 1e-5 * np.abs(quick[finite]) + 1e-9
        assert np.all(np.abs(quick[finite]) <= np.abs(exact[finite]) + slack)


def test_union_tip_distance_is_the_nearest_part() -> None:
    obj = UnionObject(tuple(PARTS[:4]))
    tip = TIPS["capsule"]
    rng = np.random.default_rng(11)
    rotation = np.stack([matrix_from_rpy(rng.uniform(-np.pi, np.pi, 3)) for _ in range(60)])
    position = rng.uniform(-8, 8, (60, 3))
    rho, normal, point, which = obj.tip_distance(tip, rotation, position)
    each = np.stack([pair_distance(p, tip, rotation, position).rho for p in obj.parts])
    np.testing.assert_allclose(rho, each.min(axis=0), atol=1e-10)
    np.testing.assert_array_equal(which, np.argmin(each, axis=0))
    cut, _, _, _ = obj.tip_distance(tip, rotation, position, cutoff=0.5)
    below = rho < 0.5
    np.testing.assert_allclose(cut[below], rho[below], atol=1e-10)
    assert np.all(cut[~below] >= 0.5) and np.all(cut[~below] <= rho[~below] + 1e-12)


def test_box_pad_flat_on_a_face_reports_a_point_of_the_patch() -> None:
    """A pad pressed flat on a box face: the normal is the face normal and the contact point
    lies in the overlap of the two faces (the contact is a patch; one point of it is kept)."""
    box = Polytope(vertices=BOX * 2.0)
    pad = Polytope(vertices=BOX * [0.5, 0.5, 0.1])
    rotation = np.eye(3)[None]
    for gap in (0.3, 0.0, -0.05):
        position = np.array([[0.7, -0.4, 2.1 + gap]])
        res = pair_distance(box, pad, rotation, position)
        assert res.rho[0] == pytest.approx(gap, abs=1e-12)
        np.testing.assert_allclose(res.normal[0], [0, 0, 1], atol=1e-12)
        assert res.part_point[0, 2] == pytest.approx(2.0, abs=1e-12)
        assert abs(res.part_point[0, 0] - 0.7) <= 0.5 + 1e-9
        assert abs(res.part_point[0, 1] + 0.4) <= 0.5 + 1e-9


def _random_polytope(rng: np.random.Generator, count: int) -> Polytope:
    points = rng.normal(size=(count, 3)) * rng.uniform(0.5, 2.0, 3)
    return Polytope(vertices=points, position=rng.normal(size=3) * 3.0)


def test_shallow_overlaps_without_depth_match_epa_on_polytope_pairs() -> None:
    """With depth=False a shallow overlap must still come out exact. Edge and corner contacts
    turn the normal a little at every moving-apart pass; an unsettled pass used to be taken as
    is, off by about t·|Δn|² (3e-7 where EPA gives 5e-10 on a gripper pad), which broke the
    root search's refinement. Pairs are brought to contact along random directions, then moved
    by ±1e-9 and ±1e-7."""
    rng = np.random.default_rng(5)
    pad = Polytope(vertices=BOX * [1.0, 0.2, 1.0])
    worst = 0.0
    for _ in range(16):
        part = _random_polytope(rng, 24)
        rotation = matrix_from_rpy(rng.uniform(-np.pi, np.pi, 3))[None]
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        far = part.position + 10.0 * u
        lo, hi = 0.0, 10.0  # bisect the move along u for contact
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            gap = pair_distance(part, pad, rotation, (far - mid * u)[None]).rho[0]
            lo, hi = (mid, hi) if gap > 0 else (lo, mid)
        for step in (-1e-7, -1e-9, 1e-9, 1e-7):
            position = (far - (lo + step) * u)[None]
            fast = pair_distance(part, pad, rotation, position, depth=False).rho[0]
            exact = pair_distance(part, pad, rotation, position).rho[0]
            assert np.isfinite(fast)
            worst = max(worst, abs(fast - exact))
    assert worst < 1e-11


def test_coal_and_the_own_gjk_agree_on_polytope_pairs() -> None:
    """Polytope pairs go to coal; the project's GJK/EPA (kept for curved parts) must give the
    same distances, normals and nearest-point gaps, apart and overlapping."""
    from grasp_cli.geometry.pair_distance import _general

    rng = np.random.default_rng(11)
    for _ in range(6):
        part = _random_polytope(rng, 20)
        tip = Polytope(vertices=rng.normal(size=(10, 3)), extension=rng.uniform(0, 0.3))
        n = 30
        rotation = np.stack([matrix_from_rpy(rng.uniform(-np.pi, np.pi, 3)) for _ in range(n)])
        position = part.position + rng.normal(size=(n, 3)) * 2.5
        fast = pair_distance(part, tip, rotation, position)
        own = _general(part, tip, rotation, position, True, np.inf, False)
        assert np.any(fast.rho < 0) and np.any(fast.rho > 0)
        assert fast.rho == pytest.approx(own.rho, abs=1e-9)
        assert fast.normal == pytest.approx(own.normal, abs=1e-6)
        gap = np.einsum("ni,ni->n", fast.tip_point - fast.part_point, fast.normal)
        assert gap == pytest.approx(fast.rho, abs=1e-9)


def test_coal_takes_cylinders_and_agrees_with_the_curved_sets_way(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A URDF link's cylinder (a frustum of equal radii, off its frame's origin, rounded or not)
    against a polytope, either way round, and against another cylinder: coal answers (its
    answers are used, not only tried), and distance and normal agree with the project's own
    route for curved sets (surface descent, then GJK/EPA) and, at every overlap, with the
    generic support-function solver; a cone is not handed to coal."""
    from grasp_cli.geometry import coal_distance
    from grasp_cli.geometry.pair_distance import _curved

    used = []
    answer = coal_distance.polytope_distance

    def spy(*args: object) -> tuple[np.ndarray, ...]:
        out = answer(*args)  # type: ignore[arg-type]
        used.append(int(np.count_nonzero(out[4])))
        return out

    monkeypatch.setattr(coal_distance, "polytope_distance", spy)
    rng = np.random.default_rng(5)
    cylinder = Frustum(heights=(-0.2, 1.4), radii=(0.35, 0.35), position=np.array([0.1, 0, 0.3]),
                       rotation=matrix_from_rpy([0.4, -0.2, 0.1]))  # fmt: skip
    rounded = Frustum(heights=(0.0, 0.8), radii=(0.5, 0.5), extension=0.15)
    for part, tip in [
        (_random_polytope(rng, 20), cylinder),
        (rounded, Polytope(vertices=BOX * [0.6, 0.4, 0.3], position=np.array([0, 0.2, 0.1]))),
        (Frustum(heights=(-1.0, 1.0), radii=(0.7, 0.7)), rounded),
    ]:
        assert coal_distance.has_shape(part) and coal_distance.has_shape(tip)
        n = 24
        rotation = np.stack([matrix_from_rpy(rng.uniform(-np.pi, np.pi, 3)) for _ in range(n)])
        position = part.position + rng.normal(size=(n, 3)) * 1.2
        before = len(used)
        fast = pair_distance(part, tip, rotation, position)
        apart = int(np.count_nonzero(fast.rho > 0))
        # the first call answers the pair (the cores: at least as many apart); overlaps moved
        # apart to be taken again the curved sets' way call coal again
        assert len(used) > before and used[before] >= apart - 2
        own = _curved(part, tip, rotation, position, True, np.full(n, np.inf), False, None)
        assert np.any(fast.rho < 0) and np.any(fast.rho > 0)
        assert fast.rho == pytest.approx(own.rho, abs=1e-8)
        assert fast.normal == pytest.approx(own.normal, abs=1e-5)
        # every overlap (where coal is not trusted, and the curved sets' way uses coal for the
        # pairs moved apart) and some of the rest, against the generic solver
        for k in sorted(set(np.flatnonzero(fast.rho < 0)) | set(range(0, n, 6))):
            expected, _ = generic_rho(part, tip, rotation[k], position[k])
            assert fast.rho[k] == pytest.approx(expected, abs=1e-7)
    assert not coal_distance.has_shape(Frustum(heights=(0.0, 1.0), radii=(0.5, 0.0)))


def test_an_unconfirmed_coal_answer_is_taken_again(monkeypatch: pytest.MonkeyPatch) -> None:
    """With its tolerance too tight coal's GJK stops early and reports 0 for a box pad 0.45 from
    a polytope (seen while choosing the tolerance); the support-function check catches it and
    the own GJK answers."""
    from grasp_cli.geometry import coal_distance

    monkeypatch.setattr(coal_distance, "COAL_TOLERANCE", 1e-15)
    tip, part = TIPS["box pad"], PARTS[PART_NAMES.index("random polytope")]
    rng = np.random.default_rng(zlib.crc32(b"box pad 7 outside"))
    rotation, position = poses(part, tip, rng, "outside", 3)
    raw = coal_distance.polytope_distance(part, tip, rotation, position)
    checked = pair_distance(part, tip, rotation, position).rho
    expected = np.array(
        [generic_rho(part, tip, r, p)[0] for r, p in zip(rotation, position, strict=True)]
    )
    assert checked == pytest.approx(expected, abs=1e-7)
    wrong = np.abs(raw[0] - expected) > 1e-6
    assert np.any(wrong)  # the tight tolerance does make coal fail here
    assert not np.any(raw[4] & wrong)  # and every wrong raw answer was flagged


@pytest.mark.parametrize("tip_name", tiered(sorted(TIPS), 3))
def test_separation_bound_is_a_lower_bound_and_cutoffs_keep_near_pairs_exact(
    tip_name: str,
) -> None:
    """The support-function bound never exceeds ρ; with a cutoff every pair nearer than it is
    still exact, and every other pair reports a value at least the cutoff."""
    from grasp_cli.geometry.pair_distance import separation_bound

    tip = TIPS[tip_name]
    rng = np.random.default_rng(zlib.crc32(tip_name.encode()))
    for part in PARTS:
        rotation, position = poses(part, tip, rng, "outside", 12)
        position = position + rng.normal(size=position.shape) * 2.0
        exact = pair_distance(part, tip, rotation, position).rho
        bound, direction = separation_bound(part, tip, rotation, position)
        assert np.all(bound <= exact + 1e-9)
        assert np.linalg.norm(direction, axis=1) == pytest.approx(1.0)
        cutoff = float(np.median(exact))
        cut = pair_distance(part, tip, rotation, position, cutoff=cutoff).rho
        near = exact < cutoff
        assert cut[near] == pytest.approx(exact[near], abs=1e-9)
        assert np.all(cut[~near] >= cutoff - 1e-9)


def test_a_flat_tetrahedron_with_opposite_edges_is_not_taken_as_a_volume() -> None:
    """A GJK simplex met on a cone's hull (a batch object's gripper search): its last two edges
    are exact opposites, so it spans no volume. The affine solve flags it; an LU solve raised
    'Singular matrix' where rounding left the determinant just above the test."""
    from grasp_cli.geometry.pair_distance import _affine_weights

    ws = np.array(
        [[[0.0026147749461439655, 0.003153756212229599, -0.007274570079753264],
          [-0.00012975607179715326, -0.024711934522174454, 0.052725429920246744],
          [-0.00012975607179715153, 0.0034240686171351335, -0.007274570079753264],
          [0.005359305964085083, 0.0028834438073240647, -0.007274570079753264]]]
    )  # fmt: skip
    weights, regular = _affine_weights(ws)
    assert not regular[0]
    assert np.all(np.isfinite(weights))
    # a true tetrahedron still gives the origin's barycentric weights
    tetra = np.array([[[1.0, 1, 1], [-1, -1, 1], [-1, 1, -1], [1, -1, -1]]])
    weights, regular = _affine_weights(tetra)
    assert regular[0] and np.allclose(weights, 0.25) and np.allclose(weights @ tetra[0], 0)


def test_a_box_pressed_flat_on_a_face_is_confirmed_along_that_face(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A box set flat on a facet of a polytope, 1e−7 apart or into it (a link closing on a
    mesh piece): EPA's normal there is loose (about 1e−5 rad), so the support functions along
    it fall short of coal's value; the candidate optima near it (facet normals, edge cross
    products) confirm it. The value and normal then agree with the project's own GJK/EPA, and
    the own GJK is not needed."""
    from grasp_cli.geometry import coal_distance
    from grasp_cli.geometry.pair_distance import _general

    rescued = []
    candidates = coal_distance._candidate_normals

    def spy(*args: object) -> tuple[np.ndarray, np.ndarray]:
        out = candidates(*args)  # type: ignore[arg-type]
        rescued.append(int(np.count_nonzero(out[1])))
        return out

    monkeypatch.setattr(coal_distance, "_candidate_normals", spy)
    rng = np.random.default_rng(71)
    box = Polytope(vertices=BOX * np.array([0.05, 0.03, 0.02]))
    for _ in range(8):
        part = _random_polytope(rng, 30)
        planes = part.facet_planes
        facet = int(rng.integers(len(planes)))
        m = part.rotation @ planes[facet, :3]
        centroid = part.position + part.rotation @ part.triangles[facet].mean(axis=0)
        x = np.cross(m, [1.0, 0.0, 0.0] if abs(m[0]) < 0.9 else [0.0, 1.0, 0.0])
        x /= np.linalg.norm(x)
        frame = np.stack([x, np.cross(m, x), m], axis=1)  # the box's z along the face normal
        rows = []
        for gap in (-1e-7, -1e-8, 1e-8, 1e-7):
            spin = matrix_from_rpy(np.array([0.0, 0.0, rng.uniform(-np.pi, np.pi)]))
            rows.append((frame @ spin, centroid + (0.02 + gap) * m))
        rotation = np.stack([r for r, _ in rows])
        position = np.stack([p for _, p in rows])
        fast = pair_distance(part, box, rotation, position)
        own = _general(part, box, rotation, position, True, np.inf, False)
        assert fast.rho == pytest.approx(own.rho, abs=1e-12)
        assert fast.rho == pytest.approx([-1e-7, -1e-8, 1e-8, 1e-7], abs=1e-12)
        np.testing.assert_allclose(fast.normal, np.broadcast_to(m, (4, 3)), atol=1e-9)
    assert sum(rescued) > 0  # the case does reach the candidates
