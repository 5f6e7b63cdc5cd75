"""Signed distance and support functions: closed forms against the generic support-function
solver and against dense brute force on sampled surfaces."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import Delaunay
from tiers import tiered

from grasp_cli.errors import InputError
from grasp_cli.geometry import Frustum, Polytope, Sphere, UnionObject
from grasp_cli.geometry.parts import ConvexPart, EllipsoidPatch
from grasp_cli.geometry.support_distance import fibonacci_directions, signed_distance_by_support
from grasp_cli.geometry.transforms import matrix_from_rpy

RNG = np.random.default_rng(20070101)


def random_pose(rng: np.random.Generator) -> dict[str, np.ndarray]:
    return {
        "position": rng.uniform(-5, 5, 3),
        "rotation": matrix_from_rpy(rng.uniform(-np.pi, np.pi, 3)),
    }


# --- dense surface samples, in the part's own frame -------------------------------------------


def sphere_surface(radius: float, n: int = 60000) -> np.ndarray:
    return radius * fibonacci_directions(n)


def frustum_surface(heights: tuple[float, float], radii: tuple[float, float], n: int = 400):
    z = np.linspace(0, 1, n)[:, None]
    a = np.linspace(0, 2 * np.pi, 4 * n, endpoint=False)[None, :]
    r = np.broadcast_to(radii[0] + (radii[1] - radii[0]) * z, (n, 4 * n))
    h = np.broadcast_to(heights[0] + (heights[1] - heights[0]) * z, (n, 4 * n))
    side = np.stack([r * np.cos(a), r * np.sin(a), h], -1).reshape(-1, 3)
    caps = []
    for hk, rk in zip(heights, radii, strict=True):
        s = np.broadcast_to(np.sqrt(np.linspace(0, 1, n // 2))[:, None] * rk, (n // 2, 4 * n))
        caps.append(
            np.stack([s * np.cos(a), s * np.sin(a), np.full(s.shape, hk)], -1).reshape(-1, 3)
        )
    return np.vstack([side, *caps])


def ellipsoid_patch_surface(part: EllipsoidPatch, n: int = 500) -> np.ndarray:
    a_y = part.a if part.a_y is None else part.a_y
    g = np.linspace(*part.latitudes, n)[:, None]
    a = np.linspace(0, 2 * np.pi, 2 * n, endpoint=False)[None, :]
    c = np.broadcast_to(np.cos(g), (n, 2 * n))
    band = np.stack(
        [part.a * c * np.cos(a), a_y * c * np.sin(a), np.broadcast_to(part.b * np.sin(g), c.shape)],
        -1,
    )
    caps = []
    for (z_k, _), gamma in zip(part.cuts, part.latitudes, strict=True):
        s = np.broadcast_to(np.sqrt(np.linspace(0, 1, n // 2))[:, None], (n // 2, 2 * n))
        s = s * np.cos(gamma)
        caps.append(
            np.stack([part.a * s * np.cos(a), a_y * s * np.sin(a), np.full(s.shape, z_k)], -1)
        )
    return np.vstack([band.reshape(-1, 3), *(c.reshape(-1, 3) for c in caps)])


def polytope_surface(part: Polytope, n: int = 150) -> np.ndarray:
    u, v = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    keep = (u + v) <= 1
    u, v = u[keep], v[keep]
    tri = part._triangles
    pts = (
        tri[:, 0, None, :]
        + u[None, :, None] * (tri[:, 1] - tri[:, 0])[:, None, :]
        + v[None, :, None] * (tri[:, 2] - tri[:, 0])[:, None, :]
    )
    return pts.reshape(-1, 3)


def surface_in_object_frame(part: ConvexPart) -> tuple[np.ndarray, float]:
    """Surface samples of the unrounded part (object frame) and their spacing."""
    if isinstance(part, Sphere):
        local, spacing = sphere_surface(part.radius), part.radius * 0.02
    elif isinstance(part, Frustum):
        local = frustum_surface(part.heights, part.radii)
        spacing = max(
            max(part.radii) * 2 * np.pi / 1600, abs(part.heights[1] - part.heights[0]) / 400
        )
    elif isinstance(part, EllipsoidPatch):
        local = ellipsoid_patch_surface(part)
        spacing = max(part.a, part.b) * 2 * np.pi / 1000
    else:
        assert isinstance(part, Polytope)
        local = polytope_surface(part)
        spacing = np.max(np.ptp(part._hull_vertices, axis=0)) / 75
    return local @ part.rotation.T + part.position, float(spacing)


def inside_unrounded(part: ConvexPart, points: np.ndarray) -> np.ndarray:
    local = (points - part.position) @ part.rotation
    if isinstance(part, Sphere):
        return np.linalg.norm(local, axis=1) <= part.radius
    if isinstance(part, Frustum):
        (z0, r0), (z1, r1) = sorted(zip(part.heights, part.radii, strict=True))
        z = local[:, 2]
        frac = np.clip((z - z0) / (z1 - z0), 0, 1)
        return (z >= z0) & (z <= z1) & (np.hypot(local[:, 0], local[:, 1]) <= r0 + frac * (r1 - r0))
    if isinstance(part, EllipsoidPatch):
        (z_lo, _), (z_hi, _) = part.cuts
        a_y = part.a if part.a_y is None else part.a_y
        x, y, z = local.T
        inside = (x / part.a) ** 2 + (y / a_y) ** 2 + (z / part.b) ** 2 <= 1
        return inside & (z >= z_lo) & (z <= z_hi)
    assert isinstance(part, Polytope)
    return Delaunay(part._hull_vertices).find_simplex(local) >= 0


def brute_force_sd(part: ConvexPart, points: np.ndarray) -> tuple[np.ndarray, float]:
    surface, spacing = surface_in_object_frame(part)
    d = np.array([np.min(np.linalg.norm(surface - p, axis=1)) for p in points])
    sign = np.where(inside_unrounded(part, points), -1.0, 1.0)
    return sign * d - part.extension, spacing


def parts_under_test(rng: np.random.Generator) -> list[ConvexPart]:
    box = np.array([[x, y, z] for x in (-3, 3) for y in (-2, 2) for z in (-1.5, 1.5)], float)
    hexa = (
        np.array(
            [[sx * 12, sy * 16, -12] for sx in (-1, 1) for sy in (-1, 1)]
            + [[sx * 8, sy * 12, -50] for sx in (-1, 1) for sy in (-1, 1)],
            float,
        )
        / 5
    )
    return [
        Sphere(radius=3.0, **random_pose(rng)),
        Sphere(radius=2.0, extension=0.5, **random_pose(rng)),
        Frustum(heights=(-1.0, -4.6), radii=(3.46, 1.39), **random_pose(rng)),
        Frustum(heights=(0.0, 4.0), radii=(2.5, 0.0), **random_pose(rng)),  # a cone
        Frustum(heights=(1.0, -2.0), radii=(0.0, 3.0), extension=0.4, **random_pose(rng)),
        Polytope(vertices=box, **random_pose(rng)),
        Polytope(vertices=hexa, extension=0.4, **random_pose(rng)),
        Polytope(vertices=rng.normal(size=(12, 3)) * 3, **random_pose(rng)),
        EllipsoidPatch(a=1.0, b=2.0, latitudes=(-np.pi / 6, np.pi / 6), **random_pose(rng)),
        EllipsoidPatch(a=3.0, b=1.5, latitudes=(-1.2, 0.4), extension=0.3, **random_pose(rng)),
        EllipsoidPatch(a=2.0, b=2.5, **random_pose(rng)),  # a whole spheroid
        # three distinct semi-axes
        EllipsoidPatch(a=3.0, a_y=1.8, b=1.2, latitudes=(-0.7, 0.9), **random_pose(rng)),
        EllipsoidPatch(a=1.5, a_y=2.5, b=2.0, extension=0.3, **random_pose(rng)),
    ]


PART_COUNT = 13


def query_points(part: ConvexPart, rng: np.random.Generator, n: int) -> np.ndarray:
    """Points around the part: inside, near the surface and far."""
    surface, _ = surface_in_object_frame(part)
    centre = surface.mean(axis=0)
    picks = surface[rng.integers(0, len(surface), n)]
    scale = rng.choice([-0.6, -0.2, -0.02, 0.02, 0.3, 1.5], n)[:, None]
    return picks + scale * (picks - centre)


@pytest.mark.parametrize("index", tiered(range(PART_COUNT), 5))
def test_closed_form_matches_generic_solver_and_brute_force(index: int) -> None:
    rng = np.random.default_rng(100 + index)
    part = parts_under_test(rng)[index]
    points = query_points(part, rng, 30)
    sd, normal = part.signed_distance(points)
    generic, generic_normal = signed_distance_by_support(part.support, points)
    np.testing.assert_allclose(sd, generic, atol=1e-7)
    brute, spacing = brute_force_sd(part, points)
    # Sampled surfaces over-estimate |sd| by at most the sample spacing, never under-estimate it.
    assert np.all(np.abs(sd + part.extension) <= np.abs(brute + part.extension) + 1e-9)
    np.testing.assert_allclose(sd, brute, atol=spacing)
    # Normals: where the nearest point is unique (not deep inside on a ridge), both agree.
    unique = np.abs(sd) > 1e-3
    if isinstance(part, Frustum | EllipsoidPatch):  # on the axis every azimuth is a valid normal
        local = (points - part.position) @ part.rotation
        unique &= np.hypot(local[:, 0], local[:, 1]) > 1e-6
    agree = np.sum(normal[unique] * generic_normal[unique], axis=1)
    assert np.mean(agree > 1 - 1e-5) > 0.9
    assert np.allclose(np.linalg.norm(normal, axis=1), 1.0)


@pytest.mark.parametrize("index", range(PART_COUNT))
def test_support_function_matches_surface_samples(index: int) -> None:
    rng = np.random.default_rng(200 + index)
    part = parts_under_test(rng)[index]
    z = rng.normal(size=(40, 3))
    surface, spacing = surface_in_object_frame(part)
    brute = np.max(z @ surface.T, axis=1) + part.extension * np.linalg.norm(z, axis=1)
    h = part.support(z)
    assert np.all(h >= brute - 1e-9)
    np.testing.assert_allclose(h, brute, atol=spacing * np.linalg.norm(z, axis=1).max())


def test_inside_a_box_near_a_corner_picks_the_nearest_face() -> None:
    box = Polytope(
        vertices=np.array([[x, y, z] for x in (-3, 3) for y in (-2, 2) for z in (-1, 1)], float)
    )
    points = np.array([[2.9, 1.8, 0.0], [2.95, 1.95, 0.99], [0.0, 0.0, 0.0], [-2.5, 0.0, 0.2]])
    sd, normal = box.signed_distance(points)
    np.testing.assert_allclose(sd, [-0.1, -0.01, -1.0, -0.5], atol=1e-12)
    np.testing.assert_allclose(normal[0], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(normal[1], [0, 0, 1], atol=1e-12)
    generic, _ = signed_distance_by_support(box.support, points)
    np.testing.assert_allclose(generic, sd, atol=1e-8)


def test_frustum_points_on_the_axis() -> None:
    cone = Frustum(heights=(0.0, 4.0), radii=(2.0, 0.0))
    slope = np.hypot(2.0, 4.0)
    points = np.array([[0, 0, 6.0], [0, 0, -1.0], [0, 0, 1.0], [0, 0, 4.0]])
    sd, normal = cone.signed_distance(points)
    # Above the apex the apex is nearest; below, the base; inside on the axis, the base or the side.
    inside_side = -(4.0 - 1.0) * 2.0 / slope
    np.testing.assert_allclose(sd, [2.0, 1.0, max(-1.0, inside_side), 0.0], atol=1e-12)
    np.testing.assert_allclose(normal[0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(normal[1], [0, 0, -1], atol=1e-12)
    generic, _ = signed_distance_by_support(cone.support, points)
    np.testing.assert_allclose(generic, sd, atol=1e-8)


@pytest.mark.parametrize("index", range(PART_COUNT))
def test_ball_at_contact_has_zero_gap(index: int) -> None:
    """A ball of radius r centred at surface point + r·normal touches: sd = r exactly."""
    rng = np.random.default_rng(300 + index)
    part = parts_under_test(rng)[index]
    points = query_points(part, rng, 20)
    sd, normal = part.signed_distance(points)
    surface_points = points - sd[:, None] * normal
    r = 1.7
    centres = surface_points + r * normal
    sd_c, normal_c = part.signed_distance(centres)
    np.testing.assert_allclose(sd_c, r, atol=1e-9)
    np.testing.assert_allclose(normal_c, normal, atol=1e-7)


def test_ellipsoid_patch_rim_and_caps() -> None:
    """The paper's barrel: a = 10, b = 20, |γ| ≤ π/6 spans z ∈ [−10, 10] with rims of radius
    10 cos(π/6)."""
    e = EllipsoidPatch(a=10.0, b=20.0, latitudes=(-np.pi / 6, np.pi / 6))
    rim = 10 * np.cos(np.pi / 6)
    points = np.array(
        [
            [0, 0, 12.0],
            [rim + 1, 0, 10.0 + 1e-9],
            [rim, 0, 14.0],
            [0, 0, 0.0],
            [0, 0, -10.0],
            [0, 3.0, 9.5],
        ]
    )
    sd, normal = e.signed_distance(points)
    np.testing.assert_allclose(
        sd[[0, 3, 4, 5]], [2.0, -10 * np.sqrt(1 - 0.0), 0.0, -0.5], atol=1e-9
    )
    assert sd[1] > 0 and sd[2] == pytest.approx(4.0, abs=1e-9)
    np.testing.assert_allclose(normal[0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(
        e.support(np.array([[0, 0, 1.0], [1.0, 0, 0], [0, 0, -2.0]])),
        [10.0, 10.0, 20.0],
        atol=1e-12,
    )
    generic, _ = signed_distance_by_support(e.support, points)
    np.testing.assert_allclose(generic, sd, atol=1e-8)


def test_union_cutoff_is_exact_below_and_a_bound_above() -> None:
    """With a cutoff, the union's distance is exact wherever it is below the cutoff and a lower
    bound of at least the cutoff elsewhere; without one, it equals the plain minimum over parts."""
    rng = np.random.default_rng(9)
    parts = tuple(parts_under_test(rng)[i] for i in (0, 3, 5, 8))
    union = UnionObject(parts)
    points = rng.uniform(-15, 15, size=(3000, 3))
    exact = np.min([p.signed_distance(points)[0] for p in parts], axis=0)
    sd, _, which = union.signed_distance(points)
    np.testing.assert_array_equal(sd, exact)
    assert np.all(which == np.argmin([p.signed_distance(points)[0] for p in parts], axis=0))
    cut, _, _ = union.signed_distance(points, cutoff=1.0)
    below = exact < 1.0
    np.testing.assert_array_equal(cut[below], exact[below])
    assert np.all(cut[~below] >= 1.0) and np.all(cut[~below] <= exact[~below] + 1e-12)


def test_union_takes_the_nearest_part() -> None:
    a = Sphere(name="a", radius=1.0)
    b = Sphere(name="b", radius=1.0, position=np.array([5.0, 0.0, 0.0]))
    union = UnionObject((a, b))
    sd, normal, which = union.signed_distance(np.array([[2.0, 0, 0], [3.5, 0, 0], [-3.0, 0, 0]]))
    np.testing.assert_allclose(sd, [1.0, 0.5, 2.0])
    assert which.tolist() == [0, 1, 0]
    np.testing.assert_allclose(normal[1], [-1, 0, 0])


@pytest.mark.parametrize(
    "vertices",
    [
        np.zeros((4, 3)),
        np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float),  # planar
        np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 3], [4, 4, 4]], float),  # collinear
        np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float),
    ],
)
def test_degenerate_polytopes_are_rejected(vertices: np.ndarray) -> None:
    with pytest.raises(InputError, match="vertices"):
        Polytope(name="p", vertices=vertices)


def test_triaxial_formulas_reduce_to_the_spheroid() -> None:
    """The three-semi-axis code (Eberly in 3-D, caps as filled ellipses) on a spheroid agrees with
    the meridian-plane code of the paper's case."""
    rng = np.random.default_rng(77)
    e = EllipsoidPatch(a=2.0, b=3.0, latitudes=(-0.6, 1.0))
    points = rng.normal(size=(400, 3)) * 3.0
    points[:20, :2] = 0.0  # on the axis
    sd, normal = e._local_signed_distance(points)
    sd3, normal3 = e._triaxial_signed_distance(points)
    np.testing.assert_allclose(sd3, sd, atol=1e-12)
    off_axis = np.hypot(points[:, 0], points[:, 1]) > 1e-9
    np.testing.assert_allclose(normal3[off_axis], normal[off_axis], atol=1e-9)
    z = rng.normal(size=(400, 3))
    np.testing.assert_allclose(e._triaxial_support(z), e._local_support(z), atol=1e-12)
    z_unit = z / np.linalg.norm(z, axis=1, keepdims=True)
    np.testing.assert_allclose(
        e._triaxial_support_point(z_unit), e._local_support_point(z_unit), atol=1e-9
    )


def _bisected_root(n: np.ndarray, r: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Eberly's root by plain bisection (80 halvings), the method the Newton solver replaced."""
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        value = np.sum((n / (mid[:, None] + r)) ** 2, axis=1) - 1.0
        lo, hi = np.where(value > 0, mid, lo), np.where(value > 0, hi, mid)
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("scale", [1e-3, 1.0, 30.0, 1e7])
def test_ellipse_root_by_newton_matches_bisection(scale: float) -> None:
    """The safeguarded Newton root of Eberly's equation equals bisection's to rounding, for
    points near the centre, near the ellipse (1e-9 off it) and far away."""
    from grasp_cli.geometry.ellipse import _root

    rng = np.random.default_rng(int(scale * 10) % 2**32)
    e0, e1 = 7.5, 5.0
    t = rng.uniform(0, np.pi / 2, 2000)
    near = np.stack([e0 * np.cos(t), e1 * np.sin(t)], axis=1)
    near *= 1 + 1e-9 * rng.normal(size=(2000, 1))
    y = np.concatenate([np.abs(rng.normal(size=(2000, 2))) * scale, np.abs(near)])
    z0, z1 = y[:, 0] / e0, y[:, 1] / e1
    g = z0 * z0 + z1 * z1 - 1.0
    r0 = (e0 / e1) ** 2
    n = np.stack([r0 * z0, z1], axis=1)
    lo, hi = z1 - 1.0, np.where(g < 0, 0.0, np.hypot(n[:, 0], z1) - 1.0)
    newton = _root(r0, z0, z1, g)
    bisected = _bisected_root(n, np.array([r0, 1.0]), lo, hi)
    np.testing.assert_allclose(newton, bisected, rtol=0, atol=4e-15 * (1 + np.abs(bisected)).max())
    residual = np.sum((n / (newton[:, None] + [r0, 1.0])) ** 2, axis=1) - 1.0
    assert np.abs(residual).max() < 1e-8  # the equation is stiff near the centre, as bisection's


def test_normals_of_points_just_off_a_smooth_face_are_the_face_normal() -> None:
    """A point 1e-12 outside a frustum's side or an ellipsoid patch's band gets the surface's own
    normal, exact to rounding: the offset to the nearest point has no direction at that size
    (from the offset it was off by ~1e-4, which stalled the descent's certificate)."""
    frustum = Frustum(heights=(-10.0, -28.0), radii=(17.320508075688775, 6.928203230275511))
    side = np.array([12.124355652982141, 0.0, -19.0])  # on the side, half-way down
    outward = np.array([np.cos(np.pi / 6), 0.0, -np.sin(np.pi / 6)])  # the side leans 30°
    normal_side = frustum.signed_distance((side + 1e-12 * outward)[None, :])[1][0]
    np.testing.assert_allclose(normal_side, outward, atol=1e-14)
    patch = EllipsoidPatch(a=7.5, b=5.0)
    t = 0.4
    on = np.array([7.5 * np.cos(t), 0.0, 5.0 * np.sin(t)])
    grad = np.array([np.cos(t) / 7.5, 0.0, np.sin(t) / 5.0])
    grad /= np.linalg.norm(grad)
    np.testing.assert_allclose(
        patch.signed_distance((on + 1e-12 * grad)[None, :])[1][0], grad, atol=1e-12
    )
    tri = EllipsoidPatch(a=7.5, a_y=6.0, b=5.0)
    on = np.array([7.5 * np.cos(t) * np.cos(0.3), 6.0 * np.cos(t) * np.sin(0.3), 5.0 * np.sin(t)])
    grad = on / np.array([7.5, 6.0, 5.0]) ** 2
    grad /= np.linalg.norm(grad)
    np.testing.assert_allclose(
        tri.signed_distance((on + 1e-12 * grad)[None, :])[1][0], grad, atol=1e-9
    )
