"""Tasks from a motion: symbolic derivatives against finite differences, Newton–Euler against
hand-derived cases and against a purely numerical route (finite differences of the path's own
rotation matrices), units, and bad values."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from grasp_cli.cli import app
from grasp_cli.geometry.transforms import matrix_from_rpy
from grasp_cli.model import expr
from grasp_cli.model.motion import motion_wrenches
from grasp_cli.model.scenario import load_scenario
from grasp_cli.model.task_model import MotionTask
from grasp_cli.planning.planner import plan
from grasp_cli.planning.problem import build_problem, task_samples

ROOT = Path(__file__).resolve().parent.parent
runner = CliRunner()
G = np.array([0.0, 0.0, -9.81])


def _task(**fields: object) -> MotionTask:
    base: dict[str, object] = {
        "kind": "motion",
        "name": "m",
        "period": 2.0,
        "samples": 40,
        "mass": 0.5,
        "inertia": [[0.01, 0, 0], [0, 0.02, 0], [0, 0, 0.03]],
    }
    return MotionTask.model_validate(base | fields)


@pytest.mark.parametrize(
    "text",
    ["3*t**2 + 2*t", "sin(2*t)*cos(t)", "exp(-t)/(1 + t**2)", "t**t", "atan2(sin(t), 2 + cos(2*t))",
     "sqrt(1 + t)", "log(t + 1)", "tan(t/3)", "asin(t/3)", "acos(t/3)", "atan(t)", "sinh(t)",
     "cosh(t)", "tanh(t)", "abs(t - 1)", "min(t, 1.3)", "max(sin(t), 0.5)", "-t", "2**t",
     "floor(3*t) + sign(t - 1)"],
)  # fmt: skip
def test_symbolic_derivatives_match_finite_differences(text: str) -> None:
    """First and second derivatives, away from kinks, to the differences' own error."""
    e = expr.parse(text, ("t",))
    first, second = expr.derivative(e), expr.derivative(expr.derivative(e))
    t = np.linspace(0.11, 1.93, 37)
    t = t[np.min(np.abs(t[:, None] - np.array([1.0, 1.3, 1 / 3, 2 / 3, 0.5236])), axis=1) > 0.02]
    h = 1e-4

    def f(x: np.ndarray) -> np.ndarray:
        return np.broadcast_to(e.evaluate({"t": x}), x.shape)

    fd1 = (f(t + h) - f(t - h)) / (2 * h)
    fd2 = (f(t + h) - 2 * f(t) + f(t - h)) / h**2
    assert np.allclose(
        np.broadcast_to(first.evaluate({"t": t}), t.shape), fd1, rtol=1e-6, atol=1e-6
    )
    assert np.allclose(
        np.broadcast_to(second.evaluate({"t": t}), t.shape), fd2, rtol=1e-4, atol=1e-4
    )


def test_an_object_at_rest_feels_its_weight() -> None:
    """w = (m g, c × m g) in O; with O turned, the weight is turned into O."""
    task = _task(com=[0.01, -0.02, 0.03], orientation=["0.3", "-0.2", "0.5"])
    _, w = motion_wrenches(task, {}, 1.0, 1.0)
    rotation = matrix_from_rpy(np.array([0.3, -0.2, 0.5]))
    weight = 0.5 * rotation.T @ G
    assert np.allclose(w[:, :3], weight, atol=1e-12)
    assert np.allclose(w[:, 3:], np.cross([0.01, -0.02, 0.03], weight), atol=1e-12)


def test_a_constant_spin_about_a_principal_axis_needs_no_moment() -> None:
    """Yaw = Ω t about the centre of mass on a principal axis: α = 0, ω × I ω = 0."""
    _, w = motion_wrenches(_task(orientation=["0", "0", "3*t"]), {}, 1.0, 1.0)
    assert np.allclose(w[:, 3:], 0.0, atol=1e-12)
    assert np.allclose(w[:, :3], 0.5 * G, atol=1e-12)  # gravity along the spin axis


def test_a_spin_about_a_non_principal_axis_needs_the_gyroscopic_moment() -> None:
    """ω = Ω z in O at all times: the contacts supply ω × I ω = Ω² (−I_yz, I_xz, 0)."""
    inertia = [[0.02, 0.0, 0.004], [0.0, 0.03, -0.003], [0.004, -0.003, 0.05]]
    _, w = motion_wrenches(_task(inertia=inertia, orientation=["0", "0", "3*t"]), {}, 1.0, 1.0)
    expected = 9.0 * np.array([0.003, 0.004, 0.0])
    assert np.allclose(-w[:, 3:], expected, atol=1e-12)


def test_a_translation_along_a_known_path() -> None:
    """x = A sin(ω t): the contacts supply m (−A ω² sin(ω t), 0, 0) − m g."""
    times, w = motion_wrenches(_task(position=["0.1*sin(4*t)", "0", "0"]), {}, 1.0, 1.0)
    supplied = 0.5 * (np.column_stack([-1.6 * np.sin(4 * times), 0 * times, 0 * times]) - G)
    assert np.allclose(-w[:, :3], supplied, atol=1e-12)
    assert np.allclose(w[:, 3:], 0.0, atol=1e-12)


def test_newton_euler_against_finite_differences_of_the_rotations() -> None:
    """A path moving in all six directions at once: the wrench from the symbolic derivatives
    equals the one from central differences of R(t) and p(t) (ω from Ṙ Rᵀ, α from ω's)."""
    inertia = [[0.02, 0.001, 0.004], [0.001, 0.03, -0.003], [0.004, -0.003, 0.05]]
    com = [0.02, -0.01, 0.05]
    position = ["0.2*sin(t)", "0.1*cos(2*t)", "0.05*t**2"]
    orientation = ["0.4*sin(1.5*t)", "0.3*cos(t) - 0.3", "t + 0.2*sin(3*t)"]
    task = _task(inertia=inertia, com=com, position=position, orientation=orientation)
    times, w = motion_wrenches(task, {}, 1.0, 1.0)
    exprs = [expr.parse(e, ("t",)) for e in position + orientation]

    def at(t: float) -> tuple[np.ndarray, np.ndarray]:
        v = np.array([float(e.evaluate({"t": t})) for e in exprs])
        return v[:3], matrix_from_rpy(v[3:])

    def omega(t: float, h: float = 1e-5) -> np.ndarray:
        (_, r_plus), (_, r), (_, r_minus) = at(t + h), at(t), at(t - h)
        skew = (r_plus - r_minus) / (2 * h) @ r.T
        return np.array([skew[2, 1], skew[0, 2], skew[1, 0]])

    h = 1e-4
    c, inertia_m = np.array(com), np.array(inertia)
    for k in (0, 7, 23, 39):
        t = times[k]
        (p_plus, _), (p0, r), (p_minus, _) = at(t + h), at(t), at(t - h)
        a_origin = (p_plus - 2 * p0 + p_minus) / h**2
        w_world = omega(t)
        alpha_world = (omega(t + h) - omega(t - h)) / (2 * h)
        arm = r @ c
        a_com = a_origin + np.cross(alpha_world, arm) + np.cross(w_world, np.cross(w_world, arm))
        force = r.T @ (0.5 * (a_com - G))
        w_o, alpha_o = r.T @ w_world, r.T @ alpha_world
        moment = inertia_m @ alpha_o + np.cross(w_o, inertia_m @ w_o) + np.cross(c, force)
        assert np.allclose(-w[k], np.r_[force, moment], rtol=1e-5, atol=1e-6)


def test_units_follow_the_scenario() -> None:
    """In mm and N: 1 kg accelerated at 2000 mm/s² needs 2 N; a spin-up of 3 rad/s² about a
    principal axis with 1000 kg mm² (0.001 kg m²) needs 0.003 N·m = 3 N·mm."""
    task = _task(mass=1.0, gravity=[0, 0, 0], position=["1000*t**2", "0", "0"],
                 orientation=["0", "0", "1.5*t**2"],
                 inertia=[[1000, 0, 0], [0, 1000, 0], [0, 0, 1000]])  # fmt: skip
    _, w = motion_wrenches(task, {}, 0.001, 1.0)
    rotation = [matrix_from_rpy(np.array([0, 0, 1.5 * t**2])) for t in np.arange(40) * 0.05]
    supplied = np.array([r.T @ [2.0, 0, 0] for r in rotation])
    assert np.allclose(-w[:, :3], supplied, atol=1e-12)
    assert np.allclose(-w[:, 3:], [0, 0, 3.0], atol=1e-9)


def test_a_scenario_with_a_motion_task_plans(tmp_path: Path) -> None:
    """The bulb held still (its weight, 0.05 kg) as a motion task gives the same Q as the same
    weight written out as a trajectory task."""
    text = (ROOT / "scenarios" / "bulb.yaml").read_text()
    head = text[: text.index("tasks:")]
    tasks = (
        "tasks:\n"
        "  - {name: still, kind: motion, period: 1, samples: 4, mass: 0.05,\n"
        "     inertia: [[10, 0, 0], [0, 10, 0], [0, 0, 10]]}\n"
        "  - {name: weight, kind: trajectory, period: 1, samples: 4,\n"
        "     wrench: [0, 0, -0.4905, 0, 0, 0]}\n"
    )
    path = tmp_path / "still.yaml"
    path.write_text(head + tasks)
    scn = load_scenario(path)
    samples = task_samples(scn)
    assert samples[0].kind == "motion" and samples[0].gravity is None
    assert np.allclose(samples[0].wrenches, samples[1].wrenches, atol=1e-15)  # mm, N: 0.4905 N
    result = plan(build_problem(scn), workers=1)
    for i, q in result.selections["still"].qualities.items():
        assert q.quality == pytest.approx(
            result.selections["weight"].qualities[i].quality, abs=1e-12
        )


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"inertia": [[1, 0, 0], [0, -1, 0], [0, 0, 1]]}, "inertia must be positive definite"),
        ({"inertia": [[1, 0.2, 0], [0, 1, 0], [0, 0, 1]]}, "inertia must be symmetric"),
        ({"inertia": [[1, 2, 0], [2, 1, 0], [0, 0, 1]]}, "leading 2 × 2 minor is -3"),
        ({"mass": 0}, "greater than 0"),
        ({"position": ["sin(w*t)", "0", "0"]}, "unknown name 'w'"),
    ],
)
def test_bad_motion_values_are_refused(fields: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        _task(**fields)


def test_grasp_validate_lists_a_motion_task(tmp_path: Path) -> None:
    text = (ROOT / "scenarios" / "bulb.yaml").read_text()
    path = tmp_path / "moving.yaml"
    path.write_text(text[: text.index("tasks:")] + (
        "tasks:\n  - {name: carry, kind: motion, period: 2, samples: 50, mass: 0.05,\n"
        "     inertia: [[10, 0, 0], [0, 10, 0], [0, 0, 10]],\n"
        "     position: [100*sin(pi*t), 0, 0], orientation: [0, 0, 0.5*t]}\n"
    ))  # fmt: skip
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 0, result.output
    assert "carry" in result.output and "motion" in result.output
    assert math.isfinite(task_samples(load_scenario(path))[0].wrenches.sum())


def test_mass_properties_of_a_union_of_overlapping_parts() -> None:
    """Two boxes overlapping by half make a 3 × 1 × 1 box (exact: polytope meshes, boolean
    union); a ball is within 0.1 % of ρ 4/3 π r³ and 2/5 m r² (its mesh is inscribed)."""
    from grasp_cli.geometry.mass import mass_properties
    from grasp_cli.geometry.parts import Polytope, Sphere
    from grasp_cli.geometry.union import UnionObject

    cube = np.array(np.meshgrid([0.0, 2.0], [0.0, 1.0], [0.0, 1.0])).reshape(3, -1).T
    boxes = UnionObject(
        (Polytope(name="a", vertices=cube), Polytope(name="b", vertices=cube + [1.0, 0, 0]))
    )
    mass, com, inertia = mass_properties(boxes, 1000.0, 0.01)  # cm: 3 cm³ of water
    assert mass == pytest.approx(0.003, rel=1e-9)
    assert np.allclose(com, [1.5, 0.5, 0.5], atol=1e-12)
    assert np.allclose(inertia, mass / 12 * np.diag([1 + 1, 9 + 1, 9 + 1]), rtol=1e-9, atol=1e-15)
    ball = UnionObject((Sphere(name="s", radius=2.0, position=np.array([0.0, 0.0, 5.0])),))
    mass, com, inertia = mass_properties(ball, 1000.0, 0.01)
    expected = 1000.0 * 4 / 3 * math.pi * 8 * 1e-6
    assert mass == pytest.approx(expected, rel=1e-3)
    assert np.allclose(com, [0, 0, 5.0], atol=1e-6)
    assert np.allclose(inertia, 0.4 * expected * 4 * np.eye(3), rtol=2e-3, atol=1e-9)


@pytest.mark.slow
def test_a_motion_task_with_a_density_weighs_the_object(tmp_path: Path) -> None:
    """The bulb in water at rest: its weight is ρ V g, with V its union's volume (mm³)."""
    from grasp_cli.geometry.mass import union_mesh
    from grasp_cli.planning.problem import build_object

    text = (ROOT / "scenarios" / "bulb.yaml").read_text()
    path = tmp_path / "dense.yaml"
    path.write_text(text[: text.index("tasks:")] + (
        "tasks:\n  - {name: still, kind: motion, period: 1, samples: 2, density: 1000}\n"
    ))  # fmt: skip
    scn = load_scenario(path)
    volume = union_mesh(build_object(scn)[0]).volume  # mm³
    w = task_samples(scn)[0].wrenches
    assert w[0, 2] == pytest.approx(-1000 * volume * 1e-9 * 9.81, rel=1e-9)
    assert np.allclose(w[0, :2], 0.0, atol=1e-12)
    with pytest.raises(ValueError, match="leave out mass"):
        _task(density=1000)  # with mass and inertia given as well
    with pytest.raises(ValueError, match="needs mass and inertia"):
        MotionTask.model_validate({"kind": "motion", "name": "m", "period": 1, "samples": 2})
