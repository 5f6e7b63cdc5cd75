"""Robust quality: the worst Q over perturbed hand poses, the fingers closed again at each."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from grasp_cli.hand.collision import CollisionCounts
from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.closing import reclose
from grasp_cli.planning.perturbations import Perturbations
from grasp_cli.planning.planner import plan
from grasp_cli.planning.problem import Problem, build_problem
from grasp_cli.planning.robustness import robust_qualities

ROOT = Path(__file__).resolve().parents[1]

#: a two-jaw hand (prismatic jaws along H's x, ball tips of radius 1 at z_H = 30, the palm
#: plane's depth) closing on an object below a palm placed on its top (units: mm)
JAWS = """
name: jaws
units: {{length: mm, force: N, moment: N*mm, angle: rad}}
object:
  parts:
    - {part}
hand:
  palm: {{offset: 30, contact: false}}
  fingers:
    - name: left
      joints:
        - {{name: left_slide, type: prismatic, axis: [1, 0, 0],
           origin: {{position: [-40, 0, 0], rpy: [0, 0, 0]}}}}
      tip: {{kind: ball, center: [0, 0, 30], radius: 1}}
      beta: {{lo: 0, hi: 40}}
    - name: right
      joints:
        - {{name: right_slide, type: prismatic, axis: [-1, 0, 0],
           origin: {{position: [40, 0, 0], rpy: [0, 0, 0]}}}}
      tip: {{kind: ball, center: [0, 0, 30], radius: 1}}
      beta: {{lo: 0, hi: 40}}
  coupling: {{equal: [left, right], tolerance: 0.01}}
friction:
  default: {{mu: 0.5, force_limit: 10, edges: 8, model: soft, torsion: 1}}
placements:
  - kind: plane_polar
    origin: [0, 0, {top}]
    outward_normal: [0, 0, 1]
    x_axis: [1, 0, 0]
    radius: {{name: r, from: 0, to: 0, step: 1}}
    angle: {{name: a, from: 0, to: 0, step: 1}}
    rotation: {{name: theta, from: 0, to: 0, step: 1}}
tasks:
  - name: lift
    kind: box
    lower: [-0.5, -0.5, -3, 0, 0, 0]
    upper: [0.5, 0.5, -2, 0, 0, 0]
{robustness}
"""


def jaws_problem(tmp_path: Path, part: str, top: float, robustness: str) -> Problem:
    path = tmp_path / "jaws.yaml"
    path.write_text(JAWS.format(part=part, top=top, robustness=robustness))
    return build_problem(load_scenario(path))


BOX = "{name: box, kind: box, size: [20, 20, 20]}"
#: the sphere's centre at the tips' height: the jaws close on its equator
BALL = "{name: ball, kind: sphere, radius: 10, pose: {position: [0, 0, 10]}}"


def _qualities(problem: Problem, perturbations: Perturbations) -> tuple[float, float]:
    result = plan(problem, workers=1)
    assert len(result.grasps) == 1
    nominal = result.selections["lift"].qualities[0].quality
    robust = robust_qualities(problem, result.grasps, perturbations)["lift"][0]
    return nominal, robust.quality


def test_a_grasp_at_the_edge_of_a_face_is_not_robust(tmp_path: Path) -> None:
    """The tips touch the box's side faces on their top edge: a shift up lifts them over it
    (2 mm, twice the tips' radius), so some perturbation loses a finger."""
    problem = jaws_problem(tmp_path, BOX, 10, "robustness: {translation: 2, rotation: 0.02}")
    result = plan(problem, workers=1)
    assert len(result.grasps) == 1
    grasp = result.grasps[0]
    np.testing.assert_allclose(grasp.points[:, 2], 10.0, atol=1e-9)  # on the edge
    assert result.selections["lift"].qualities[0].balanced
    assert problem.robustness is not None
    found = robust_qualities(problem, result.grasps, problem.robustness)["lift"][0]
    assert found.quality == -1.0
    assert found.reason is not None and "does not touch the object" in found.reason
    assert 0.0 < found.share < 1.0  # the planned pose and the shifts down still hold


def test_a_grasp_on_a_balls_equator_keeps_nearly_its_quality(tmp_path: Path) -> None:
    """Shifts of 0.02 mm and turns of 0.001 rad tilt the normals by about 0.002 rad: the robust
    quality is at least Q and within 1 % of it; and the loss is smooth, proportional to the
    perturbation's size (ten times the perturbation, ten times the loss)."""
    problem = jaws_problem(tmp_path, BALL, 10, "")
    nominal, small = _qualities(problem, Perturbations(0.02, 0.001, 24, 0))
    _, large = _qualities(problem, Perturbations(0.2, 0.01, 24, 0))
    assert nominal > 0
    assert nominal < small <= 1.01 * nominal
    assert (large - nominal) / (small - nominal) == pytest.approx(10.0, rel=0.02)


def test_reclosed_contacts_lie_on_the_ball_and_meet_the_coupling(tmp_path: Path) -> None:
    """An independent check of the re-closed grasps: every contact on the sphere (|c − o| = R),
    its inward normal radial, and the coupled jaws' β equal within the tolerance (the coupled
    jaws push the free ball until both touch)."""
    problem = jaws_problem(tmp_path, BALL, 10, "")
    result = plan(problem, workers=1)
    shift, turn = Perturbations(0.5, 0.05, 24, 3).draws()
    again = reclose(problem, result.grasps, shift, turn, CollisionCounts())
    assert again.formed.all()
    centre = np.array([0.0, 0.0, 10.0])
    radial = again.points - centre
    np.testing.assert_allclose(np.linalg.norm(radial, axis=2), 10.0, atol=1e-9)
    np.testing.assert_allclose(again.normals, -radial / 10.0, atol=1e-9)
    spread = np.abs(again.beta[:, 0] - again.beta[:, 1])
    assert spread.max() <= problem.hand.coupling.tolerance
    # the shifts really moved the jaws: without re-centring the spread would be up to 1 mm
    assert np.abs(again.beta[1:] - again.beta[0]).max() > 0.01


def test_no_perturbation_gives_the_nominal_quality_bit_for_bit() -> None:
    problem = build_problem(load_scenario(ROOT / "scenarios" / "bulb.yaml"))
    result = plan(problem, workers=1)
    found = robust_qualities(problem, result.grasps, Perturbations(0.0, 0.0, 4, 0))
    for task, sel in result.selections.items():
        nominal = [sel.qualities[i].quality for i in range(len(result.grasps))]
        assert [q.quality for q in found[task]] == nominal


def test_a_tiny_perturbation_closes_the_fingers_where_they_were() -> None:
    """Perturbations of 1e-9 mm and rad are computed in full (not taken as none): the fingers
    close again within 1e-6 of their β, and the qualities agree to 1e-6."""
    problem = build_problem(load_scenario(ROOT / "scenarios" / "bulb.yaml"))
    result = plan(problem, workers=1)
    grasps = result.grasps[:40]
    shift, turn = Perturbations(1e-9, 1e-9, 3, 0).draws()
    again = reclose(problem, grasps, shift, turn, CollisionCounts())
    assert again.formed.all()
    beta = np.repeat([g.beta for g in grasps], len(shift), axis=0)
    np.testing.assert_allclose(again.beta, beta, atol=1e-6)
    found = robust_qualities(problem, grasps, Perturbations(1e-9, 1e-9, 3, 0))
    for task, sel in result.selections.items():
        nominal = [sel.qualities[i].quality for i in range(len(grasps))]
        np.testing.assert_allclose([q.quality for q in found[task]], nominal, rtol=1e-6)


def test_the_palm_is_pressed_back_onto_the_bulb() -> None:
    """At a turned pose the palm plane touches the bulb's head again (a sphere of radius 20
    at the origin): its contact is the sphere's point along the palm's normal."""
    problem = build_problem(load_scenario(ROOT / "scenarios" / "bulb.yaml"))
    result = plan(problem, workers=1)
    grasps = [g for g in result.grasps if "palm" in g.bodies][:10]
    shift, turn = Perturbations(1.0, 0.05, 6, 1).draws()
    again = reclose(problem, grasps, shift, turn, CollisionCounts())
    palm = again.points[:, -1]
    np.testing.assert_allclose(np.linalg.norm(palm, axis=1), 20.0, rtol=1e-12)
    np.testing.assert_allclose(palm / 20.0, -again.normals[:, -1], atol=1e-12)


@pytest.mark.slow
def test_pruned_robust_optimum_equals_the_exhaustive_one() -> None:
    problem = build_problem(load_scenario(ROOT / "scenarios" / "bulb.yaml"), robust=True)
    full = plan(problem, workers=1)
    pruned = plan(problem, workers=1, best_only=True)
    assert full.robust is not None and pruned.robust is not None
    for task, sel in full.robust.items():
        assert pruned.robust[task].optimal == sel.optimal
        assert pruned.robust[task].quality == sel.quality
        assert len(pruned.robust[task].qualities) < len(sel.qualities)
        for i, bound in pruned.robust[task].lower_bounds.items():
            assert bound <= sel.qualities[i].quality


@pytest.mark.slow
def test_robust_qualities_do_not_depend_on_the_workers() -> None:
    problem = build_problem(load_scenario(ROOT / "scenarios" / "bulb.yaml"), robust=True)
    one, two = plan(problem, workers=1), plan(problem, workers=2)
    assert one.robust is not None and two.robust is not None
    for task, sel in one.robust.items():
        assert [q.quality for q in sel.qualities.values()] == [
            q.quality for q in two.robust[task].qualities.values()
        ]


def test_the_draws_are_deterministic_and_of_the_stated_sizes() -> None:
    a = Perturbations(2.0, 0.05, 24, 7).draws()
    b = Perturbations(2.0, 0.05, 24, 7).draws()
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    shift, turn = a
    assert len(shift) == 25 and np.array_equal(shift[0], np.zeros(3))
    np.testing.assert_allclose(np.linalg.norm(shift[1:], axis=1), 2.0, rtol=1e-14)
    angle = np.arccos(np.clip((np.trace(turn[1:], axis1=1, axis2=2) - 1) / 2, -1, 1))
    np.testing.assert_allclose(angle, 0.05, rtol=1e-9)
    assert not np.array_equal(Perturbations(2.0, 0.05, 24, 8).draws()[0], shift)


@pytest.mark.slow
def test_the_gripper_on_the_mesh_mug() -> None:
    """Mesh contacts with box pads: after a tiny perturbation every pad settles again on the
    mug's own triangles with its β and normal (to 1e-6). A pad flat on a flat face may touch
    it at another point of the face (its nearest point is not unique); it is then a contact
    patch, and the same patch forms again. The qualities agree wherever every contact stayed or
    formed the same patch (nine in ten rows or more). No perturbation gives Q bit for bit."""
    problem = build_problem(load_scenario(ROOT / "scenarios" / "gripper.yaml"))
    result = plan(problem)
    grasps = result.grasps[:: max(1, len(result.grasps) // 40)]
    shift, turn = Perturbations(1e-9, 1e-9, 2, 0).draws()
    again = reclose(problem, grasps, shift, turn, CollisionCounts())
    assert again.formed.all()
    rows = np.repeat(np.arange(len(grasps)), len(shift))
    planned = {name: np.array([getattr(grasps[k], name) for k in rows])
               for name in ("beta", "points", "normals")}  # fmt: skip
    np.testing.assert_allclose(again.beta, planned["beta"], atol=1e-6)
    np.testing.assert_allclose(again.normals, planned["normals"], atol=1e-6)
    stayed = np.abs(again.points - planned["points"]).max(axis=2) < 1e-6  # (rows, contacts)

    def patch_of(patches: tuple[np.ndarray | None, ...], k: int) -> np.ndarray | None:
        return patches[k] if patches else None

    for r, k in np.ndindex(*stayed.shape):  # a point may move within the same patch
        before, after = patch_of(grasps[rows[r]].patches, k), patch_of(again.patches[r], k)
        if before is None or after is None:
            stayed[r, k] &= before is None and after is None
            continue
        stayed[r, k] = before.shape == after.shape and np.allclose(
            np.sort(before, axis=0), np.sort(after, axis=0), atol=1e-6
        )
    stayed = stayed.all(axis=1)
    assert stayed.mean() > 0.9
    found = robust_qualities(problem, grasps, Perturbations(1e-9, 1e-9, 2, 0))
    zero = robust_qualities(problem, grasps, Perturbations(0.0, 0.0, 2, 0))
    index = {g.id: i for i, g in enumerate(result.grasps)}
    same = stayed.reshape(len(grasps), -1).all(axis=1)
    for task, sel in result.selections.items():
        nominal = np.array([sel.qualities[index[g.id]].quality for g in grasps])
        assert [q.quality for q in zero[task]] == nominal.tolist()
        tiny = np.array([q.quality for q in found[task]])
        ok = (nominal >= 0) & same
        np.testing.assert_allclose(tiny[ok], nominal[ok], rtol=1e-5)


def test_ranking_by_robustness_puts_the_robust_grasps_first() -> None:
    """grasp verify --top N --by robust: grasps robust to every perturbation by their robust
    quality, then the others by the share of perturbations they survive, then by Q; grasps that
    do not balance the task at all are left out."""
    from grasp_cli.model.grasps_file import GraspRecord, best_records

    contact = [{"point": [0, 0, 0], "normal": [0, 0, 1]}]
    rows = [  # id: Q, robust quality, share
        (1, 0.2, -1.0, 0.5),
        (2, 0.3, 0.6, 1.0),
        (3, 0.4, 0.5, 1.0),
        (4, 0.1, -1.0, 0.9),
        (5, -1.0, -1.0, 0.0),
        (6, 0.25, -1.0, 0.9),
    ]
    records = [
        GraspRecord(id=i, contacts=contact, quality={"t": q}, robust_quality={"t": r},
                    robust_share={"t": f})
        for i, q, r, f in rows
    ]  # fmt: skip
    ranked = [r.id for r in best_records(records, ["t"], 10, "robust", "plan.json")]
    assert ranked == [3, 2, 4, 6, 1]
    assert [r.id for r in best_records(records, ["t"], 3, "quality", "plan.json")] == [4, 1, 6]
