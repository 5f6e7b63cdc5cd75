"""grasp verify: the MuJoCo model of a grasp, the loaded test, and the command."""

from __future__ import annotations

import json
import re
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

from grasp_cli.cli import app
from grasp_cli.model.grasps_file import load_grasps
from grasp_cli.model.scenario import load_scenario
from grasp_cli.planning.problem import build_problem
from grasp_cli.quality.contacts import contact_sets
from grasp_cli.sim.scene import build_scene
from grasp_cli.sim.settings import sim_settings
from grasp_cli.sim.trial import applied_wrench, task_wrenches
from grasp_cli.sim.verify import grasp_cases, verify

HERE = Path(__file__).resolve().parent
SCENARIOS = HERE.parent / "scenarios"
runner = CliRunner()

MU = 0.8
LIMIT = 20.0  # N per pad


def _jaws(tmp_path: Path, mu: float, load: float) -> Path:
    """tests/gripper_pads.yaml as a pure pinch: no palm, the jaws closing along x on the
    block's side faces from one placement, and a task that pulls the block down (along the
    faces) with ``load`` newtons. Two pads hold at most 2 μ f_max = 32 N."""
    text = (HERE / "gripper_pads.yaml").read_text()
    text = text.replace("palm: {offset: h, contact: true}", "palm: {offset: h, contact: false}")
    text = text.replace(
        "  default: {mu: 0.5, force_limit: 20, edges: 8}",
        f"  default: {{mu: {mu}, force_limit: {LIMIT}, edges: 8}}",
    )
    for axis in ("rho", "psi", "theta"):  # one placement: the palm above the block's centre
        text = re.sub(
            rf"\{{name: {axis}, .*\}}", f"{{name: {axis}, from: 0, to: 0, step: 1}}", text
        )
    text = text.replace(
        "    lower: [-1, -1, -5, -20, -20, -20]\n    upper: [1, 1, 5, 20, 20, 20]",
        f"    lower: [0, 0, {-load}, 0, 0, 0]\n    upper: [0, 0, {-load}, 0, 0, 0]",
    )
    path = tmp_path / f"jaws-{mu}-{load}.yaml"
    path.write_text(text)
    return path


def _plan_and_verify(tmp_path: Path, scenario: Path, *extra: str) -> dict:
    out = tmp_path / scenario.stem
    result = runner.invoke(app, ["plan", str(scenario), "-o", str(out), "-q"])
    assert result.exit_code in (0, 1), result.output
    result = runner.invoke(
        app, ["verify", str(out / "plan.json"), "-s", str(scenario), "-o", str(out), "-q", *extra]
    )
    assert result.exit_code == 0, result.output
    return json.loads((out / "verify.json").read_text())


@pytest.mark.parametrize(
    ("mu", "load", "held"),
    [
        (MU, 5.0, True),  # a small load, friction holds it
        (0.0, 5.0, False),  # no friction: it drops
        (MU, 24.0, True),  # Q = 0.75
        (MU, 48.0, False),  # twice that: more than the pads' force limit allows
    ],
)
def test_a_parallel_jaw_pinch_holds_what_its_force_limit_allows(
    tmp_path: Path, mu: float, load: float, held: bool
) -> None:
    doc = _plan_and_verify(tmp_path, _jaws(tmp_path, mu, load))
    (result,) = doc["results"]  # one placement, one grasp, one task
    expected_q = -1.0 if mu == 0 else load / (2 * mu * LIMIT)
    if mu > 0:  # the pyramid's edge points along the load: no loss from linearising the cone
        assert result["quality"] == pytest.approx(expected_q, rel=1e-6)
    else:
        assert result["quality"] == -1.0
    assert result["held"] is held
    if held:
        assert result["slip_sample"] is None
        assert result["relative_displacement"] < doc["settings"]["displacement"]
    elif mu > 0:  # too heavy: the pads grip, then the load pulls the block out
        assert result["settled"] is True
        assert result["slip_sample"] == 0
    else:  # frictionless pads cannot even fix the block along their faces
        assert result["slip_sample"] in (None, 0)


def _bulb_scene(bulb_plan_file: Path, grasp: int) -> tuple:
    scn = load_scenario(SCENARIOS / "bulb.yaml")
    problem = build_problem(scn)
    doc = load_grasps(bulb_plan_file)
    records = [r for r in doc.grasps if r.id == grasp]
    contacts = contact_sets(records, scn)
    (case,) = grasp_cases(problem, records, contacts, "plan.json")
    settings, _ = sim_settings(scn)
    return (
        problem,
        case,
        settings,
        build_scene(problem, case.contacts, case.pose, case.beta, settings),
    )


@pytest.mark.parametrize("gravity", [None, np.array([0.0, 0.0, -9.81])])
def test_the_wrench_on_the_object_is_the_tasks(bulb_plan_file: Path, gravity: object) -> None:
    """Read back from MuJoCo: the generalised force the applied wrench (and the weight) puts on
    the object's free joint equals that of the task's wrench applied at O's origin (computed
    by mj_applyFT), at a pose away from the planned one."""
    problem, _, settings, scene = _bulb_scene(bulb_plan_file, 5)
    model = scene.model
    data = mujoco.MjData(model)
    data.qpos[:] = scene.qpos0
    data.qpos[:3] += [0.002, -0.001, 0.003]  # moved and turned, so origin ≠ centre of mass
    data.qpos[3:7] = [np.cos(0.2), np.sin(0.2) * 0.6, 0.0, np.sin(0.2) * 0.8]
    model.opt.gravity[:] = np.zeros(3) if gravity is None else gravity
    mujoco.mj_forward(model, data)
    body = scene.object_body
    weight = np.zeros(3) if gravity is None else scene.mass * np.asarray(gravity)
    dofs = slice(0, 6)
    for wrench in task_wrenches(problem.tasks[0], settings)[::97]:
        data.xfrc_applied[body] = applied_wrench(data, body, wrench, weight)
        mujoco.mj_forward(model, data)
        simulated = np.zeros(model.nv)
        mujoco.mj_applyFT(
            model,
            data,
            data.xfrc_applied[body][:3].copy(),
            data.xfrc_applied[body][3:].copy(),
            data.xipos[body].copy(),
            body,
            simulated,
        )
        if gravity is not None:  # the weight, at the centre of mass
            mujoco.mj_applyFT(
                model, data, weight, np.zeros(3), data.xipos[body].copy(), body, simulated
            )
        task = np.zeros(model.nv)
        mujoco.mj_applyFT(
            model, data, wrench[:3].copy(), wrench[3:].copy(), data.xpos[body].copy(), body, task
        )
        assert np.allclose(simulated[dofs], task[dofs], rtol=1e-12, atol=1e-12)
        # and the force read from MuJoCo's data is the task's, less the weight
        assert np.allclose(data.xfrc_applied[body][:3] + weight, wrench[:3], atol=1e-12)


def test_no_contact_presses_harder_than_its_limit(bulb_plan_file: Path) -> None:
    """At rest on the settled grip, every finger and the palm press with nearly their force
    limit (the servos are stalled at their caps) and never more."""
    problem, case, settings, scene = _bulb_scene(bulb_plan_file, 5)
    model = scene.model
    data = mujoco.MjData(model)
    data.qpos[:] = scene.qpos0
    for drive in scene.drives:
        data.ctrl[drive.actuator] = drive.target
    for _ in range(round(settings.settle / settings.timestep)):
        mujoco.mj_step(model, data)
    pressing: dict[str, float] = {}
    for k in range(data.ncon):
        contact = data.contact[k]
        force = np.zeros(6)
        mujoco.mj_contactForce(model, data, k, force)
        names = {model.geom(g).name for g in contact.geom}
        hand = next(n for n in names if not n.startswith("object"))
        owner = hand.split(".")[0]
        pressing[owner] = pressing.get(owner, 0.0) + force[0]
    assert set(pressing) == {"palm", "f1", "f2", "f3"}
    limit = problem.friction.force_limit[0]
    for owner, normal in pressing.items():
        assert normal <= limit * (1 + 1e-3), owner
        assert normal >= 0.7 * limit, owner


def test_bulb_optima_hold_their_own_task_and_slip_under_the_other(
    bulb_plan_file: Path, tmp_path: Path
) -> None:
    """Each optimum (Q ≈ 0.77) holds under its task; under the other task its Q is above 1
    (a contact would need more than its limit) and the object slips."""
    args = _verify_args(bulb_plan_file, SCENARIOS / "bulb.yaml", tmp_path, "--optimal", "-q")
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    doc = json.loads((tmp_path / "verify.json").read_text())
    assert len(doc["results"]) == 4
    for r in doc["results"]:
        assert r["held"] is (r["quality"] < 1.0), r
        assert (r["slip_sample"] is None) is r["held"]
    first = (tmp_path / "verify.json").read_bytes()
    again = runner.invoke(app, args)
    assert again.exit_code == 0
    assert (tmp_path / "verify.json").read_bytes() == first  # same input, same bytes


def _verify_args(plan: Path, scenario: Path, out: Path, *extra: str) -> list[str]:
    return ["verify", str(plan), "-s", str(scenario), "-o", str(out), *extra]


def test_unknown_grasp_ids_are_refused(bulb_plan_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    result = runner.invoke(
        app, _verify_args(bulb_plan_file, SCENARIOS / "bulb.yaml", out, "-g", "5", "-g", "9999")
    )
    assert result.exit_code == 2
    assert "no grasp with id 9999" in result.output
    assert not out.exists()


def test_a_hand_too_thin_to_simulate_is_refused(bulb_plan_file: Path, tmp_path: Path) -> None:
    """A fingertip the planner can use (a pad 1e-4 mm thick) but the simulator cannot: the
    object's soft contacts would pass through it."""
    text = (SCENARIOS / "bulb.yaml").read_text()
    pad = (
        "tip: {kind: polytope, vertices: [[-3, -3, 60], [3, -3, 60], [-3, 3, 60], [3, 3, 60],"
        " [-3, -3, 60.0001], [3, -3, 60.0001], [-3, 3, 60.0001], [3.5, 3, 60.0001]]}"
    )
    text = text.replace("tip: {kind: ball, center: [0, 0, L], radius: r}", pad, 1)
    scenario = tmp_path / "thin.yaml"
    scenario.write_text(text)
    out = tmp_path / "out"
    result = runner.invoke(app, _verify_args(bulb_plan_file, scenario, out, "--force"))
    assert result.exit_code == 2, result.output
    assert "too thin for the simulator" in result.output
    assert "f1.tip" in result.output
    assert not out.exists()


def test_plan_verify_tests_each_optimum_under_its_own_task(tmp_path: Path) -> None:
    result = runner.invoke(
        app, ["plan", str(SCENARIOS / "bulb.yaml"), "-o", str(tmp_path), "--verify"]
    )
    assert result.exit_code == 0, result.output
    doc = json.loads((tmp_path / "verify.json").read_text())
    plan = json.loads((tmp_path / "plan.json").read_text())
    pairs = {(r["grasp"], r["task"]) for r in doc["results"]}
    assert pairs == {(v["optimal"], name) for name, v in plan["tasks"].items()}
    assert all(r["held"] for r in doc["results"])
    assert "held 2 of 2 trials" in result.output


@pytest.mark.parametrize("mass", [None, 0.05])
def test_the_objects_mass_comes_from_its_volume_or_the_scenario(
    bulb_plan_file: Path, tmp_path: Path, mass: float | None
) -> None:
    """Default: water's density over the parts' volumes (closed forms here: a ball and a
    frustum, in m³); or the scenario's mass."""
    text = (SCENARIOS / "bulb.yaml").read_text()
    if mass is not None:
        text = text.replace("object:\n  parts:", f"object:\n  mass: {mass}\n  parts:")
    path = tmp_path / "bulb.yaml"
    path.write_text(text)
    scn = load_scenario(path)
    problem = build_problem(scn)
    records = [r for r in load_grasps(bulb_plan_file).grasps if r.id == 5]
    (case,) = grasp_cases(problem, records, contact_sets(records, scn), "plan.json")
    settings, units = sim_settings(scn)
    assert units == {"length": "mm", "force": "N"}
    scene = build_scene(problem, case.contacts, case.pose, case.beta, settings)
    r0, alpha = 0.020, -np.pi / 6
    r1 = r0 * np.cos(alpha)
    r2 = r1 + 0.018 * np.tan(alpha)
    ball = 4 / 3 * np.pi * r0**3
    frustum = np.pi * 0.018 / 3 * (r1 * r1 + r1 * r2 + r2 * r2)
    expected = 1000.0 * (ball + frustum) if mass is None else mass
    # the frustum is a mesh of support points: its volume is within 0.1 %
    assert scene.mass == pytest.approx(expected, rel=1e-3)


def test_a_hand_from_urdf_verifies_as_the_same_hand_written_as_chains(
    bulb_plan_file: Path, tmp_path: Path
) -> None:
    """scenarios/bulb_urdf.yaml is bulb.yaml's hand in a URDF: the same trials, the same
    verdicts, the same motions (the model differs in nothing the physics sees)."""
    out = {}
    for name in ("bulb", "bulb_urdf"):
        folder = tmp_path / name
        assert (
            runner.invoke(
                app, ["plan", str(SCENARIOS / f"{name}.yaml"), "-o", str(folder), "-q"]
            ).exit_code
            == 0
        )
        result = runner.invoke(
            app,
            _verify_args(
                folder / "plan.json", SCENARIOS / f"{name}.yaml", folder, "--optimal", "-q"
            ),
        )
        assert result.exit_code == 0, result.output
        out[name] = json.loads((folder / "verify.json").read_text())["results"]
    assert out["bulb"] == out["bulb_urdf"]


def test_grasps_spread_over_processes_give_the_same_results(bulb_plan_file: Path) -> None:
    scn = load_scenario(SCENARIOS / "bulb.yaml")
    problem = build_problem(scn)
    records = [r for r in load_grasps(bulb_plan_file).grasps if r.id in (1, 5, 9)]
    cases = grasp_cases(problem, records, contact_sets(records, scn), "plan.json")
    settings, _ = sim_settings(scn)
    task = problem.tasks[1]
    pairs = [(i, task) for i in range(len(cases))]
    qualities = {(i, task.name): 0.0 for i in range(len(cases))}
    serial, _ = verify(problem, cases, pairs, settings, qualities, workers=1)
    parallel, _ = verify(problem, cases, pairs, settings, qualities, workers=2)
    assert serial == parallel
    assert [r.grasp for r in serial] == [r.id for r in records]


def test_plot_draws_each_trial(bulb_plan_file: Path, tmp_path: Path) -> None:
    args = _verify_args(bulb_plan_file, SCENARIOS / "bulb.yaml", tmp_path, "-g", "5", "--plot")
    result = runner.invoke(app, [*args, "-q"])
    assert result.exit_code == 0, result.output
    for task in ("a", "b"):
        png = tmp_path / f"verify-5-{task}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert png.stat().st_size > 20_000  # a drawn figure, not an empty canvas


def _world_box(model: mujoco.MjModel, data: mujoco.MjData, geom: int) -> np.ndarray:
    """The world-aligned box of one geom as MuJoCo places it. -> (2, 3) lower, upper"""
    rot, pos = data.geom_xmat[geom].reshape(3, 3), data.geom_xpos[geom]
    kind, size = model.geom_type[geom], model.geom_size[geom]
    if kind == mujoco.mjtGeom.mjGEOM_MESH:
        mesh = model.geom_dataid[geom]
        start, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
        points = model.mesh_vert[start : start + count].astype(np.float64) @ rot.T + pos
        return np.stack([points.min(axis=0), points.max(axis=0)])
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        return np.stack([pos - size[0], pos + size[0]])
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        ends = pos + np.outer([-size[1], size[1]], rot[:, 2])
        return np.stack([ends.min(axis=0) - size[0], ends.max(axis=0) + size[0]])
    assert kind == mujoco.mjtGeom.mjGEOM_BOX
    corners = np.array(np.meshgrid(*[[-1, 1]] * 3)).reshape(3, -1).T * size
    points = corners @ rot.T + pos
    return np.stack([points.min(axis=0), points.max(axis=0)])


@pytest.mark.parametrize("pulls", [False, True])
def test_every_link_of_a_urdf_hand_is_where_the_planner_puts_it(pulls: bool) -> None:
    """The Allegro hand (its palm links hang below the root through held joints) at a turned
    pose and half closed: every collision shape of every link, in the MuJoCo model, spans the
    world box the planner's own shape does (support function along ±x, ±y, ±z), to 0.2 mm
    (the simulator's hulls of curved shapes are inscribed in them)."""
    from grasp_cli.geometry.transforms import matrix_from_rpy
    from grasp_cli.hand.collision import body_poses
    from grasp_cli.quality.contacts import ContactSet
    from grasp_cli.quality.friction import Friction

    scn = load_scenario(SCENARIOS / "allegro_mug.yaml")
    problem = build_problem(scn)
    settings, _ = sim_settings(scn)
    hand = problem.hand
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = matrix_from_rpy(np.array([0.3, -0.5, 1.2])), [0.1, -0.05, 0.2]
    beta = np.array([0.5 * (f.beta_lo + f.beta_hi) for f in hand.fingers])
    empty = np.zeros((0, 3))
    nothing = ContactSet(
        0, (), empty, empty, empty, Friction(np.zeros(0), np.zeros(0), (), (), np.zeros(0))
    )
    scene = build_scene(problem, nothing, pose, beta, settings, settings.pulls if pulls else None)
    data = mujoco.MjData(scene.model)
    data.qpos[:] = scene.qpos0
    mujoco.mj_forward(scene.model, data)
    names = {scene.model.geom(g).name: g for g in range(scene.model.ngeom)}
    axes = np.vstack([np.eye(3), -np.eye(3)])
    checked = 0
    for body in hand.bodies:
        finger = body.finger
        tip = finger is not None and hand.fingers[finger].tip_body == body.name
        rot, pos = body_poses(body, beta[None], pose[None, :3, :3], pose[None, :3, 3])
        for k, shape in enumerate(body.shapes):
            if tip:
                label = f"{hand.fingers[finger].name}.tip"
            elif finger is None:
                label = f"{body.name}.{k + 1}"
            else:
                label = body.name if len(body.shapes) == 1 else f"{body.name}.{k + 1}"
            reach = pos[0] @ axes.T + shape.support(axes @ rot[0])
            expected = np.stack([-reach[3:], reach[:3]])
            np.testing.assert_allclose(
                _world_box(scene.model, data, names[label]), expected, atol=2e-4
            )
            checked += 1
    assert checked >= 20


def _pulls_scene(tmp_path: Path, mu: float = MU) -> tuple:
    """The jaws' pinch planned, and its model for the pulls protocol."""
    scenario = _jaws(tmp_path, mu, 5.0)
    out = tmp_path / "pinch"
    assert runner.invoke(app, ["plan", str(scenario), "-o", str(out), "-q"]).exit_code == 0
    scn = load_scenario(scenario)
    problem = build_problem(scn)
    records = load_grasps(out / "plan.json").grasps
    (case,) = grasp_cases(problem, records, contact_sets(records, scn), "plan.json")
    settings, _ = sim_settings(scn)
    assert settings.pulls is not None
    scene = build_scene(problem, case.contacts, case.pose, case.beta, settings, settings.pulls)
    return scenario, out, settings.pulls, scene


def test_the_pulls_read_back_through_mujoco_as_the_stated_forces(tmp_path: Path) -> None:
    """With contacts off, each pull accelerates the free object at F / m = 10 m/s² along its
    direction: MuJoCo's own motion gives back the force's size and direction (semi-implicit
    steps, and a step's body poses are those it started from: n steps into the pull the object
    is seen a·dt²·n(n−1)/2 away)."""
    from grasp_cli.sim.pulls import DIRECTIONS, run_pulls, squeeze_steps

    _, _, pulls, scene = _pulls_scene(tmp_path)
    scene.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    trial = run_pulls(scene, pulls)
    assert trial.force == pytest.approx(10.0 * 0.1, rel=1e-9)  # 10 × the protocol's 0.1 kg
    assert not trial.held
    for pull, direction in zip(trial.pulls, DIRECTIONS, strict=True):
        n = pull.steps - squeeze_steps(pulls)
        moved = np.array(pull.moved)
        distance = float(np.linalg.norm(moved))
        acceleration = 2.0 * distance / (pulls.timestep**2 * n * (n - 1))
        assert acceleration * scene.mass == pytest.approx(trial.force, rel=1e-9)
        np.testing.assert_allclose(moved / distance, direction, atol=1e-12)
        assert distance >= pulls.displacement > distance - acceleration * pulls.timestep**2 * n


def test_the_squeeze_presses_each_pad_with_the_grasps_grip(tmp_path: Path) -> None:
    """Two opposed pads: the grip presses each at its limit (20 N, grip 1); MuJoCo's contact
    forces on each pad after the squeeze sum to that within 1 %."""
    from grasp_cli.sim.pulls import squeeze

    _, _, pulls, scene = _pulls_scene(tmp_path)
    assert scene.grip == pytest.approx(1.0)
    model = scene.model
    data = squeeze(scene, pulls)
    for _ in range(100):  # let the pads' servos settle on the block
        mujoco.mj_step(model, data)
    pressed: dict[str, float] = {}
    force = np.zeros(6)
    for k in range(data.ncon):
        contact = data.contact[k]
        mujoco.mj_contactForce(model, data, k, force)
        name = model.geom(contact.geom1).name + model.geom(contact.geom2).name
        pad = "left" if "left" in name else "right"
        pressed[pad] = pressed.get(pad, 0.0) + float(force[0])
    assert pressed["left"] == pytest.approx(LIMIT, rel=0.01)
    assert pressed["right"] == pytest.approx(LIMIT, rel=0.01)


@pytest.mark.parametrize(("mu", "held"), [(0.6, True), (0.01, False)])
def test_a_pinch_holds_the_pulls_with_friction_and_drops_without(
    tmp_path: Path, mu: float, held: bool
) -> None:
    """20 N per pad: with μ 0.6 the pads' friction (24 N) holds a 1 N pull along their faces
    and the squeeze keeps the block where it is; with μ 0.01 (0.4 N) the block leaves the pads
    (pulled out, or squeezed out sideways)."""
    scenario, out, _, _ = _pulls_scene(tmp_path)
    scenario.write_text(scenario.read_text() + f"\nsimulation:\n  pulls: {{mu: {mu}}}\n")
    result = runner.invoke(
        app,
        ["verify", str(out / "plan.json"), "-s", str(scenario), "-o", str(out),
         "--protocol", "pulls", "--force"],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    assert f"held {int(held)} of 1 grasps" in result.output  # the summary's last lines
    doc = json.loads((out / "verify.json").read_text())
    assert doc["protocol"] == "pulls" and doc["settings"]["mu"] == mu
    assert doc["settings"]["pull_force"] == pytest.approx(1.0)
    (entry,) = doc["results"]
    assert entry["held"] is held
    moved = max(p["displacement"] for p in entry["pulls"])
    if held:
        assert moved < 0.1 * doc["settings"]["displacement"]
    else:
        assert moved >= doc["settings"]["displacement"]
    csv_rows = (out / "verify.csv").read_text().splitlines()
    assert csv_rows[0].startswith("grasp,held,failed,grip,quality_lift")
    assert len(csv_rows) == 2


def test_pulls_options_refuse_what_they_cannot_do(tmp_path: Path) -> None:
    scenario, out, _, _ = _pulls_scene(tmp_path)
    plan = str(out / "plan.json")
    common = [plan, "-s", str(scenario), "-o", str(tmp_path / "v"), "-q", "--protocol", "pulls"]
    robust = runner.invoke(app, ["verify", *common, "--top", "3", "--by", "robust"])
    assert robust.exit_code == 2
    assert "no robust qualities" in robust.output and "--robust" in robust.output
    plot = runner.invoke(app, ["verify", *common, "--plot"])
    assert plot.exit_code == 2 and "no pictures" in plot.output
    assert not (tmp_path / "v").exists()


def test_grip_forces_closed_forms() -> None:
    """Two opposed contacts press at their limits; three at 120° in a plane press equally;
    two on the same side cannot press at all (t = 0); every grip balances (no net wrench)."""
    from grasp_cli.quality.friction import Friction
    from grasp_cli.quality.grip import internal_forces

    def friction(c: int) -> Friction:
        return Friction(np.full(c, 0.5), np.full(c, 20.0), (8,) * c)

    hint = np.tile([0.0, 0.0, 1.0], (3, 1))
    opposed = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    forces, least = internal_forces(opposed, -opposed, hint[:2], friction(2), 1.0)
    assert least == pytest.approx(1.0)
    np.testing.assert_allclose(forces, -20.0 * opposed, atol=1e-9)
    angles = 2 * np.pi * np.arange(3) / 3
    ring = np.column_stack([np.cos(angles), np.sin(angles), np.zeros(3)])
    forces, least = internal_forces(ring, -ring, hint, friction(3), 0.5)
    assert least == pytest.approx(0.5)
    np.testing.assert_allclose(np.sum(forces * -ring, axis=1), 10.0, rtol=1e-9)
    np.testing.assert_allclose(forces.sum(axis=0), 0.0, atol=1e-9)
    np.testing.assert_allclose(np.cross(ring, forces).sum(axis=0), 0.0, atol=1e-9)
    same_side = np.array([[1.0, 0, 0], [1.0, 0.2, 0]])
    normals = -same_side / np.linalg.norm(same_side, axis=1, keepdims=True)
    _, least = internal_forces(same_side, normals, hint[:2], friction(2), 1.0)
    assert least == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("compliance", [0.0, 1e-4])
def test_grip_of_pads_offset_sideways(compliance: float) -> None:
    """Two parallel square pads (half side a) 2d apart along x, their centres offset by s along y
    so that the centres' line leaves the friction cone (s > 2 d μ): as points they cannot grip
    (t = 0), as patches whose faces still overlap (s < 2a) they press at the grip's share of
    their limits with no net wrench, rigid or giving; pads too far apart for any vertex pair to
    lie within the cone (s − 2a > 2 d μ) cannot grip either way."""
    from grasp_cli.quality.contacts import ContactSet
    from grasp_cli.quality.friction import Friction
    from grasp_cli.quality.grip import grip_forces

    mu, limit, d, a = 0.5, 20.0, 0.02, 0.02

    def pads(s: float) -> ContactSet:
        centres = np.array([[-d, -s / 2, 0.0], [d, s / 2, 0.0]])
        normals = np.array([[1.0, 0, 0], [-1.0, 0, 0]])  # inward
        square = np.array([[0, -a, -a], [0, a, -a], [0, a, a], [0, -a, a]], dtype=float)
        friction = Friction(np.full(2, mu), np.full(2, limit), (8, 8), ("left", "right"),
                            compliance=np.full(2, compliance))  # fmt: skip
        return ContactSet(1, ("left", "right"), centres, normals, np.tile([0.0, 0, 1], (2, 1)),
                          friction, patches=(centres[0] + square, centres[1] + square))  # fmt: skip

    near = pads(d * mu)  # the centres' line within the cone
    wide = pads(2.4 * d * mu + 0.5 * a)  # the centres' line outside it, the faces overlapping
    assert 2.4 * d * mu + 0.5 * a < 2 * a
    _, point = grip_forces(replace(wide, patches=()), None, 1.0)
    assert point == pytest.approx(0.0, abs=1e-9)
    for grasp in (near, wide):
        forces, least = grip_forces(grasp, None, 0.8)
        assert least == pytest.approx(0.8, rel=1e-9)
        np.testing.assert_allclose(forces[:, 0], [0.8 * limit, -0.8 * limit], rtol=1e-9)
        np.testing.assert_allclose(forces.sum(axis=0), 0.0, atol=1e-9)
    apart = pads(2 * a + 2.2 * d * mu)
    _, least = grip_forces(apart, None, 1.0)
    assert least == pytest.approx(0.0, abs=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("pulls", [False, True])
def test_fingers_start_touching_the_simulated_pieces_of_a_mesh(tmp_path: Path, pulls: bool) -> None:
    """The gripper on the mesh mug: planned contacts lie on the mug's own triangles, inside the
    convex pieces MuJoCo collides with by up to the model's error; each finger starts where its
    tip touches the pieces instead, so no contact starts deeper than 1e-5 m (at the planned β
    the pads sank up to 0.3 mm into them, and kicked the object away)."""
    from grasp_cli.sim.scene import touching

    out = tmp_path / "gripper"
    scenario = SCENARIOS / "gripper.yaml"
    assert runner.invoke(app, ["plan", str(scenario), "-o", str(out), "-q"]).exit_code == 0
    scn = load_scenario(scenario)
    problem = build_problem(scn)
    settings, _ = sim_settings(scn)
    records = load_grasps(out / "plan.json").grasps[:8]
    deepest, moved = 0.0, 0.0
    for case in grasp_cases(problem, records, contact_sets(records, scn), "plan.json"):
        beta = touching(problem, case.pose, case.beta)
        moved = max(moved, float(np.max(np.abs(beta - case.beta))))
        pulled = settings.pulls if pulls else None
        scene = build_scene(problem, case.contacts, case.pose, case.beta, settings, pulled)
        data = mujoco.MjData(scene.model)
        data.qpos[:] = scene.qpos0
        mujoco.mj_forward(scene.model, data)
        for k in range(data.ncon):
            deepest = min(deepest, float(data.contact[k].dist))
    assert deepest > -1e-5
    assert moved > 1e-5  # the fingers did move: the planned β sink into the pieces
