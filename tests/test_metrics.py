"""The classic metrics, each by a second method: ε by an LP for the radial distance of the wrench
space (no hull), the volume by cones from the origin over the hull's facets, the singular value
from the eigenvalues of G Gᵀ; closed forms on polytopes and on symmetric grasps of a ball."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial import ConvexHull
from typer.testing import CliRunner

from grasp_cli.cli import app
from grasp_cli.geometry.parts import Polytope, Sphere
from grasp_cli.geometry.union import UnionObject
from grasp_cli.planning.planner import Plan
from grasp_cli.quality.friction import Friction
from grasp_cli.quality.metrics import (
    QHULL,
    contact_wrenches,
    grasp_metrics,
    hull_epsilon,
    hull_volume,
    linf_epsilon,
    metrics_of,
    torque_length,
)

ROOT = Path(__file__).resolve().parent.parent
runner = CliRunner()


def radial(points: np.ndarray, u: np.ndarray) -> float:
    """How far the ray along u stays in the hull of points (with the origin): max t such that
    t u = Σ λ p, Σ λ ≤ 1, λ ≥ 0, by linprog."""
    n = len(points)
    cost = np.r_[np.zeros(n), -1.0]
    a_eq = np.hstack([points.T, -u[:, None]])
    result = linprog(cost, A_ub=np.r_[np.ones(n), 0.0][None], b_ub=[1.0], A_eq=a_eq,
                     b_eq=np.zeros(6), bounds=[(0, None)] * (n + 1), method="highs")  # fmt: skip
    assert result.status == 0, result.message
    return float(-result.fun)


def _ring(c: int, radius: float = 20.0, tilt: float = 0.0) -> np.ndarray:
    """c points equally spaced on a circle of the ball (at height ``tilt`` · radius)."""
    angle = 2 * np.pi * np.arange(c) / c
    z = tilt * radius
    r = math.sqrt(radius**2 - z**2)
    return np.column_stack([r * np.cos(angle), r * np.sin(angle), np.full(c, z)])


def _friction(c: int, mu: float = 0.5, edges: int = 8) -> Friction:
    return Friction(np.full(c, mu), np.full(c, 10.0), (edges,) * c, (), np.zeros(c))


def test_closed_forms_on_polytopes() -> None:
    """The cross-polytope (±e_k): ε = 1/√6, volume 2⁶/6!; the cube [−1, 1]⁶: ε = 1, volume 64."""
    cross = np.vstack([np.eye(6), -np.eye(6)])
    assert hull_epsilon(cross)[0] == pytest.approx(1 / math.sqrt(6), rel=1e-12)
    assert hull_volume(cross) == pytest.approx(64 / 720, rel=1e-12)
    cube = np.array(np.meshgrid(*[[-1.0, 1.0]] * 6)).reshape(6, -1).T
    assert hull_epsilon(cube)[0] == pytest.approx(1.0, rel=1e-12)
    assert hull_volume(cube) == pytest.approx(64.0, rel=1e-12)
    assert hull_epsilon(cube + 1.5)[0] == 0.0  # the origin outside


def test_epsilon_equals_the_radial_lp_at_the_nearest_facet_and_bounds_every_direction() -> None:
    """ε from Qhull's facets = the LP's radial distance along the nearest facet's normal (the
    nearest boundary point lies on that ray), and no sampled direction gets closer; on random
    force-closure grasps of 4 contacts on a ball, and on grasps that are not (ε = 0)."""
    rng = np.random.default_rng(0)
    closed = open_ = 0
    while closed < 3:
        points = rng.normal(size=(4, 3))
        points *= 20 / np.linalg.norm(points, axis=1, keepdims=True)
        hints = rng.normal(size=(4, 3))
        stacked = np.vstack(
            contact_wrenches(points, -points / 20, hints, _friction(4), 20).per_contact
        )
        epsilon, normal = hull_epsilon(stacked)
        if normal is None:
            assert epsilon == 0.0
            open_ += 1
            continue
        closed += 1
        assert radial(stacked, normal) == pytest.approx(epsilon, rel=1e-7)
        for u in rng.normal(size=(300, 6)):
            assert radial(stacked, u / np.linalg.norm(u)) >= epsilon * (1 - 1e-7)


def test_the_volume_is_the_sum_of_cones_over_the_facets() -> None:
    """Qhull's volume = Σ |det(facet's vertices)| / 6! (cones from the interior origin over the
    simplicial facets); doubling the torque length divides it by 2³ (three moment axes)."""
    points = _ring(3, tilt=0.3)
    points = np.vstack([points, [[0, 0, -20.0]]])
    wrenches = contact_wrenches(
        points, -points / 20, np.tile([0, 0, 1.0], (4, 1)), _friction(4), 20
    )
    stacked = np.vstack(wrenches.per_contact)
    hull = ConvexHull(stacked, qhull_options=QHULL)
    cones = sum(abs(np.linalg.det(stacked[s])) for s in hull.simplices) / math.factorial(6)
    assert hull_volume(stacked) == pytest.approx(cones, rel=1e-10)
    doubled = contact_wrenches(points, -points / 20, np.tile([0, 0, 1.0], (4, 1)), _friction(4), 40)
    assert hull_volume(np.vstack(doubled.per_contact)) == pytest.approx(cones / 8, rel=1e-10)


@pytest.mark.parametrize(
    ("points", "expected"),
    [
        (
            _ring(3),
            math.sqrt(1.5),
        ),  # Σ r rᵀ = 3R²/2 diag(1, 1, 0): moments' block diag(1.5, 1.5, 3)
        (
            np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) * 20 / math.sqrt(3),
            math.sqrt(8 / 3),
        ),  # a tetrahedron: Σ r rᵀ = 4R²/3 I  # fmt: skip
    ],
)
def test_min_singular_closed_forms_on_a_ball(points: np.ndarray, expected: float) -> None:
    """Contacts equally spaced on a ball of radius R = L: G Gᵀ = [[c I, 0], [0, c I − Σ r rᵀ / R²]]
    whatever the tangents, so the smallest singular value is known; by SVD and by eigenvalues."""
    c = len(points)
    rng = np.random.default_rng(1)
    wrenches = contact_wrenches(points, -points / 20, rng.normal(size=(c, 3)), _friction(c), 20.0)
    value = grasp_metrics(wrenches, ("min_singular",))["min_singular"]
    assert value == pytest.approx(expected, rel=1e-12)
    g = wrenches.grasp_matrix
    assert math.sqrt(np.linalg.eigvalsh(g @ g.T).min()) == pytest.approx(value, rel=1e-10)


def test_two_contacts_have_no_closure() -> None:
    points = np.array([[20.0, 0, 0], [-20.0, 0, 0]])
    found = metrics_of(
        [(points, -points / 20, np.tile([0, 0, 1.0], (2, 1)), _friction(2))],
        ("epsilon_l1", "volume", "min_singular"),
        20.0,
    )[0]
    assert found["epsilon_l1"] == 0.0 and found["volume"] == 0.0
    assert found["min_singular"] == pytest.approx(0.0, abs=1e-12)  # no moment about the x axis


def test_the_torque_length_is_the_farthest_point_of_the_object() -> None:
    ball = Sphere(name="b", radius=5.0, position=np.array([3.0, 4.0, 0.0]))
    assert torque_length(UnionObject((ball,))) == pytest.approx(10.0, rel=1e-12)
    box = Polytope(
        name="p", vertices=np.array(np.meshgrid([-1, 1], [-2, 2], [-3, 3])).reshape(3, -1).T * 1.0
    )
    both = UnionObject((ball, box))
    assert torque_length(both) == pytest.approx(10.0, rel=1e-12)
    assert torque_length(UnionObject((box,))) == pytest.approx(math.sqrt(14), rel=1e-12)


def test_plan_and_score_report_the_same_metrics(tmp_path: Path, bulb_plan: Plan) -> None:
    out = tmp_path / "plan"
    names = ["-m", "epsilon_l1", "-m", "volume", "-m", "min_singular"]
    result = runner.invoke(
        app, ["plan", str(ROOT / "scenarios" / "bulb.yaml"), "-o", str(out), "-q", *names]
    )
    assert result.exit_code == 0, result.output
    plan = json.loads((out / "plan.json").read_text())
    length = plan["settings"]["metrics"]["torque_length"]
    assert length == pytest.approx(torque_length(bulb_plan.problem.object), rel=1e-12)
    header = (out / "grasps.csv").read_text().splitlines()[0].split(",")
    assert header[-3:] == ["metric_epsilon_l1", "metric_volume", "metric_min_singular"]
    best = plan["tasks"]["a"]["optimal"]
    entry = next(g for g in plan["grasps"] if g["id"] == best)
    assert entry["metrics"]["epsilon_l1"] > 0 and entry["metrics"]["volume"] > 0
    bulb = str(ROOT / "scenarios" / "bulb.yaml")
    score_out = str(tmp_path / "score")
    scored = runner.invoke(
        app,
        ["score", str(out / "plan.json"), "-s", bulb, "--optimal", "-o", score_out, "-q", *names],
    )
    assert scored.exit_code == 0, scored.output
    document = json.loads((tmp_path / "score" / "score.json").read_text())
    again = next(g for g in document["grasps"] if g["id"] == best)
    assert again["metrics"] == entry["metrics"]
    assert document["metrics"]["torque_length"] == length
    # without --metric nothing changes: the shipped plan.json has no metrics
    plain = runner.invoke(
        app, ["plan", str(ROOT / "scenarios" / "bulb.yaml"), "-o", str(tmp_path / "p"), "-q"]
    )
    assert plain.exit_code == 0
    assert "metrics" not in (tmp_path / "p" / "plan.json").read_text()


def test_an_unknown_metric_is_a_clear_error(tmp_path: Path) -> None:
    bulb = str(ROOT / "scenarios" / "bulb.yaml")
    result = runner.invoke(app, ["plan", bulb, "-o", str(tmp_path / "o"), "-m", "epsilon_l2"])
    assert result.exit_code == 2
    assert (
        "unknown metric 'epsilon_l2': choose from epsilon_l1, epsilon_linf, volume, min_singular"
        in result.output
    )


@pytest.mark.parametrize("length", ["0", "inf"])
def test_a_torque_length_that_is_not_a_length_is_a_clear_error(tmp_path: Path, length: str) -> None:
    """0 would divide the moments by zero, and inf wrote 'Infinity' into plan.json, which is
    not JSON."""
    bulb = str(ROOT / "scenarios" / "bulb.yaml")
    out = tmp_path / "o"
    args = ["plan", bulb, "-o", str(out), "-m", "volume", "--torque-length", length]
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    assert f"the torque length must be a positive, finite length (found {length})" in result.output
    assert not out.exists()


def _linf_radial(sets: list[np.ndarray], u: np.ndarray) -> float:
    """The radial distance along u in the L∞ wrench space, by linprog: max t with t u = Σ λ p,
    each contact's weights summing to at most 1."""
    points = np.vstack(sets)
    owner = np.repeat(np.arange(len(sets)), [len(s) for s in sets])
    n = len(points)
    budget = np.zeros((len(sets), n + 1))
    budget[owner, np.arange(n)] = 1.0
    result = linprog(np.r_[np.zeros(n), -1.0], A_ub=budget, b_ub=np.ones(len(sets)),
                     A_eq=np.hstack([points.T, -u[:, None]]), b_eq=np.zeros(6),
                     bounds=[(0, None)] * (n + 1), method="highs")  # fmt: skip
    assert result.status == 0, result.message
    return float(-result.fun)


def test_linf_epsilon_closed_form_the_cube() -> None:
    """Six segments [−e_k, e_k] (each with the origin) sum to the cube [−1, 1]⁶: ε = 1."""
    sets = [np.vstack([np.zeros(6), e, -e]) for e in np.eye(6)]
    assert linf_epsilon(sets) == pytest.approx(1.0, rel=1e-12)


def test_linf_epsilon_against_the_whole_minkowski_sum() -> None:
    """Grasps of 4 contacts with 4-edge pyramids (5⁴ = 625 vertex sums, few enough for Qhull):
    the grown inner hull gives the hull of every sum's ε; the radial LP (each contact's weights
    at most 1) agrees along the nearest facet's normal and is never closer; ε_L∞ ≥ ε_L1."""
    import itertools

    rng = np.random.default_rng(4)
    checked = 0
    while checked < 3:
        points = rng.normal(size=(4, 3))
        points *= 20 / np.linalg.norm(points, axis=1, keepdims=True)
        wrenches = contact_wrenches(points, -points / 20, rng.normal(size=(4, 3)),
                                    _friction(4, mu=0.6, edges=4), 20.0)  # fmt: skip
        sets = [np.vstack([np.zeros((1, 6)), w]) for w in wrenches.per_contact]
        sums = np.array([sum(c) for c in itertools.product(*sets)])
        whole, normal = hull_epsilon(sums)
        grown = linf_epsilon(sets)
        assert grown == pytest.approx(whole, rel=1e-9, abs=1e-12)
        if normal is None:
            continue
        checked += 1
        assert _linf_radial(sets, normal) == pytest.approx(whole, rel=1e-7)
        for u in rng.normal(size=(100, 6)):
            assert _linf_radial(sets, u / np.linalg.norm(u)) >= whole * (1 - 1e-7)
        assert grown >= hull_epsilon(np.vstack(wrenches.per_contact))[0]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("scenario", "expected"),
    [
        ("bulb", {"epsilon_l1": 0.096509, "epsilon_linf": 0.361294, "volume": 0.003234,
                  "min_singular": 1.130188}),
        ("bottle", {"epsilon_l1": 0.040992, "epsilon_linf": 0.113569, "volume": 0.000479,
                    "min_singular": 0.58076}),
    ],
)  # fmt: skip
def test_the_papers_optima_metrics(scenario: str, expected: dict[str, float]) -> None:
    """The values in docs/method.md, each with its second method: ε_L1 = the radial LP along the
    nearest facet's normal, ε_L∞ ≤ the radial L∞ LP along 200 directions, the volume = the cones
    over the facets, the singular value = √ of G Gᵀ's smallest eigenvalue."""
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import plan as make_plan
    from grasp_cli.planning.problem import build_problem

    result = make_plan(build_problem(load_scenario(ROOT / "scenarios" / f"{scenario}.yaml")))
    length = torque_length(result.problem.object)
    rng = np.random.default_rng(0)
    for selection in result.selections.values():
        g = result.grasps[selection.optimal]
        friction = result.problem.friction.of(g.bodies)
        wrenches = contact_wrenches(g.points, g.normals, g.tangents, friction, length)
        found = grasp_metrics(wrenches, tuple(expected))
        assert found == pytest.approx(expected, abs=1e-6)
        stacked = np.vstack(wrenches.per_contact)
        epsilon, normal = hull_epsilon(stacked)
        assert normal is not None and radial(stacked, normal) == pytest.approx(epsilon, rel=1e-7)
        sets = [np.vstack([np.zeros((1, 6)), w]) for w in wrenches.per_contact]
        for u in rng.normal(size=(200, 6)):
            assert _linf_radial(sets, u / np.linalg.norm(u)) >= found["epsilon_linf"] * (1 - 1e-7)
        hull = ConvexHull(stacked, qhull_options=QHULL)
        cones = sum(abs(np.linalg.det(stacked[s])) for s in hull.simplices) / math.factorial(6)
        assert found["volume"] == pytest.approx(cones, rel=1e-9)
        gram = wrenches.grasp_matrix @ wrenches.grasp_matrix.T
        assert found["min_singular"] == pytest.approx(
            math.sqrt(np.linalg.eigvalsh(gram)[0]), rel=1e-9
        )
