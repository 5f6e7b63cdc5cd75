"""Contact models: point, frictionless and soft (pads that resist a moment about the normal)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.planner import plan
from grasp_cli.planning.problem import build_problem
from grasp_cli.quality import SigmaProgram, task_quality
from grasp_cli.quality.contacts import edge_wrenches
from grasp_cli.quality.friction import Friction

HERE = Path(__file__).resolve().parent
TWIST = 20.0  # N·mm about the jaw line (x)


def _pads(tmp_path: Path, friction: str) -> Path:
    """tests/gripper_pads.yaml without the palm contact, with a twist task about x."""
    text = (HERE / "gripper_pads.yaml").read_text()
    text = text.replace("palm: {offset: h, contact: true}", "palm: {offset: h, contact: false}")
    text = text.replace("  default: {mu: 0.5, force_limit: 20, edges: 8}", friction)
    text += (
        "  - name: twist\n"
        "    kind: box\n"
        f"    lower: [0, 0, 0, {-TWIST}, 0, 0]\n"
        f"    upper: [0, 0, 0, {TWIST}, 0, 0]\n"
    )
    path = tmp_path / "pads.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("torsion", [1.0, 2.0, 5.0])
def test_soft_pads_hold_a_twist_that_point_contacts_cannot(tmp_path: Path, torsion: float) -> None:
    """Two opposed pads with the line between them along x: with point contacts no moment about
    that line can be resisted (Q = −1); soft pads share the twist, each up to torsion · f_n, so
    Q = M / (2 · torsion · f_U) in closed form."""
    point_text = "  default: {mu: 0.5, force_limit: 20, edges: 8, patch: false}"
    soft_text = point_text[:-1] + f", model: soft, torsion: {torsion}}}"
    point = plan(build_problem(load_scenario(_pads(tmp_path, point_text))))
    soft = plan(build_problem(load_scenario(_pads(tmp_path, soft_text))))
    assert len(soft.grasps) == len(point.grasps)
    along_x = [i for i, g in enumerate(point.grasps) if abs(g.normals[0, 0]) > 1 - 1e-12]
    assert len(along_x) >= 4
    expected = TWIST / (2 * torsion * 20.0)
    for i in along_x:
        assert point.selections["twist"].qualities[i].quality == -1
        assert soft.selections["twist"].qualities[i].quality == pytest.approx(expected, rel=1e-9)


def test_frictionless_contacts_push_only_along_their_normals(tmp_path: Path) -> None:
    text = "  default: {mu: 0.5, force_limit: 20, edges: 8, model: frictionless}"
    problem = build_problem(load_scenario(_pads(tmp_path, text)))
    assert np.all(problem.friction.mu == 0)
    result = plan(problem)
    for i in range(len(result.grasps)):  # lifting needs friction: impossible without it
        assert result.selections["lift"].qualities[i].quality == -1


def test_soft_contact_value_against_a_direct_lp() -> None:
    """Three soft contacts on a sphere and random wrenches: the LP over pyramid and torsion
    edges, solved with basis reuse, equals scipy's HiGHS on the same model written out with the
    contact forces as variables (normal, tangential edge weights and torsion split in two)."""
    from scipy.optimize import linprog

    rng = np.random.default_rng(4)
    angles = 2 * np.pi * np.arange(3) / 3
    normals = -np.stack([np.cos(angles), np.sin(angles), np.zeros(3)], axis=1)
    points = -10.0 * normals
    hints = np.tile([0.0, 0.0, 1.0], (3, 1))
    mu, limit, gamma, edges = 0.4, 10.0, 1.5, 6
    friction = Friction(np.full(3, mu), np.full(3, limit), (edges,) * 3, (), np.full(3, gamma))
    wrenches = rng.normal(size=(12, 6)) * [2, 2, 2, 5, 5, 5]
    ours = task_quality(SigmaProgram(edge_wrenches(points, normals, hints, friction)), wrenches)
    from grasp_cli.geometry.transforms import tangent_frames

    o, t = tangent_frames(normals, hints)
    for k, w in enumerate(wrenches):
        # variables: per contact l pyramid weights and 2 torsion weights, then σ
        columns = []
        for i in range(3):
            for h in range(1, edges + 1):
                a = 2 * np.pi * h / edges
                f = limit * (normals[i] + mu * np.cos(a) * o[i] + mu * np.sin(a) * t[i])
                columns.append(np.r_[f, np.cross(points[i], f)])
            for sign in (1.0, -1.0):
                f = limit * normals[i]
                columns.append(np.r_[f, np.cross(points[i], f) + sign * gamma * f])
        a_eq = np.hstack([np.array(columns).T, np.zeros((6, 1))])
        per = edges + 2
        a_ub = np.zeros((3, 3 * per + 1))
        for i in range(3):
            a_ub[i, i * per : (i + 1) * per] = 1.0
            a_ub[i, -1] = -1.0
        cost = np.zeros(3 * per + 1)
        cost[-1] = 1.0
        res = linprog(cost, A_ub=a_ub, b_ub=np.zeros(3), A_eq=a_eq, b_eq=-w, method="highs")
        if res.status == 2:
            assert np.isnan(ours.sigma[k]) or ours.sigma[k] < 0
        else:
            assert ours.sigma[k] == pytest.approx(res.fun, rel=1e-7, abs=1e-9)
