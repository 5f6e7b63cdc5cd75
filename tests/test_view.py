"""grasp view: the page's data against independent routes (the picture's hand pose, a fresh
scoring), and the page itself in a real browser, offline."""

from __future__ import annotations

import base64
import json
import time
from pathlib import Path

import numpy as np
import pytest
from browser import visit
from typer.testing import CliRunner

from grasp_cli.cli import app
from grasp_cli.model.grasps_file import load_grasps
from grasp_cli.model.scenario import load_scenario
from grasp_cli.picture import hand_pose
from grasp_cli.planning.problem import Problem, build_problem
from grasp_cli.quality.contacts import contact_sets
from grasp_cli.quality.scoring import score
from grasp_cli.viewer.scene import hand_shapes, shape_poses, sigma_curve, view_document

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"
runner = CliRunner()


def _decode(text: str, dtype: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(text), dtype=np.dtype(dtype).newbyteorder("<"))


@pytest.fixture(scope="module")
def gripper_plan(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The shipped gripper on the mug, planned with --view."""
    out = tmp_path_factory.mktemp("gripper")
    result = runner.invoke(
        app, ["plan", str(SCENARIOS / "gripper.yaml"), "-o", str(out), "-q", "--view"]
    )
    assert result.exit_code == 0, result.output
    return out


@pytest.mark.parametrize("name", ["gripper", "bulb_urdf"])
def test_the_hand_is_where_the_plan_puts_it(name: str, tmp_path: Path) -> None:
    """Every shape of the hand, placed from plan.json's executable pose (T_O_root and β), lies
    where the picture puts it from the placement grid (another route to the same pose)."""
    out = tmp_path / name
    assert (
        runner.invoke(
            app, ["plan", str(SCENARIOS / f"{name}.yaml"), "-o", str(out), "-q"]
        ).exit_code
        == 0
    )
    problem = build_problem(load_scenario(SCENARIOS / f"{name}.yaml"))
    records = load_grasps(out / "plan.json").grasps[:12]
    shapes = hand_shapes(problem)
    poses = shape_poses(problem, shapes, records)
    assert poses is not None and poses.shape == (len(records), len(shapes), 12)
    for g, record in enumerate(records):
        pose = hand_pose(problem, record.placement, record.joints)
        assert pose is not None
        expected = {**pose.links, **{f"{f} tip": m for f, m in pose.tips.items()}}
        for s, shape in enumerate(shapes):
            rot, pos = poses[g, s, :9].reshape(3, 3), poses[g, s, 9:]
            placed = shape.vertices @ rot.T + pos
            want = expected[shape.name][0]
            assert np.allclose(placed, want, rtol=0, atol=1e-9)  # the same mesh, placed


def test_the_page_carries_the_scored_forces_and_sigma(gripper_plan: Path) -> None:
    """σ and the forces at the peak in the page are score --detail's, σ within its 16-bit
    steps; the curve keeps each bin's largest σ."""
    scn = load_scenario(SCENARIOS / "gripper.yaml")
    problem = build_problem(scn)
    doc = load_grasps(gripper_plan / "plan.json")
    records = list(doc.grasps)
    document = view_document(scn, problem, doc, records, "plan.json", problem.tasks)
    scored = score(contact_sets(records, scn), problem.tasks, detail=True)
    grasps = document["grasps"]
    assert grasps["count"] == len(records) == len(scored)
    for task in problem.tasks:
        entry = grasps["tasks"][task.name]
        forces = _decode(entry["forces"], "float32").reshape(-1, 3)
        expected = np.concatenate(
            [
                s.detail[task.name].forces if task.name in s.detail else np.full((2, 3), np.nan)
                for s in scored
            ]
        )  # a grasp that cannot balance the task has no forces at a peak
        scale = float(np.nanmax(np.abs(expected)))
        assert np.allclose(forces, expected, rtol=1e-6, atol=1e-6 * scale, equal_nan=True)
        assert any(task.name in s.detail for s in scored)
        points = entry["sigma_points"]
        codes = _decode(entry["sigma"], "uint16").reshape(len(records), points)
        scales = _decode(entry["sigma_scale"], "float32")
        shown = np.where(codes == 65535, np.nan, (codes / 32767.0 - 1) * scales[:, None])
        for g, s in enumerate(scored):
            want = sigma_curve(s.sigma[task.name])
            step = 1.01 * scales[g] / 32767 + 1e-7 * scales[g]
            assert np.allclose(shown[g], want, rtol=0, atol=step, equal_nan=True)
            assert entry["quality"][g] == pytest.approx(s.quality[task.name], rel=1e-12)


def test_sigma_curve_keeps_each_bins_peak() -> None:
    """A bin shows its largest σ, or −1 when one of its samples cannot be balanced."""
    sigma = np.array([0.1, 0.5, 0.2, -1.0, 0.3, np.nan, 0.9, 0.4])
    assert np.array_equal(sigma_curve(sigma, 8), sigma, equal_nan=True)
    assert np.allclose(sigma_curve(sigma, 4), [0.5, -1.0, 0.3, 0.9])
    assert np.allclose(sigma_curve(sigma, 2), [-1.0, 0.9])
    assert np.isnan(sigma_curve(np.array([np.nan, np.nan, 1.0]), 2)[0])


def test_the_page_opens_offline_and_steps_between_grasps(gripper_plan: Path) -> None:
    """From file:// with the network off: no request leaves the file, nothing is logged as an
    error, the scene is drawn, the table has every grasp, and another grasp changes the scene."""
    page = gripper_plan / "view.html"
    count = len(json.loads((gripper_plan / "plan.json").read_text())["grasps"])
    with visit(page) as seen:
        assert seen.requests == []
        assert seen.errors == []
        assert seen.page.locator("#grasps tbody tr").count() == count
        before = seen.canvas()
        assert _drawn_share(before) > 0.05  # not the empty background
        first = seen.page.evaluate("graspView.selected")
        seen.page.locator("#grasps tbody tr").nth(5).click()
        assert seen.page.evaluate("graspView.selected") != first
        after = seen.canvas()
        assert after != before
        seen.page.keyboard.press("ArrowDown")
        assert seen.canvas() != after
        seen.page.locator("#filter").fill("no grasp has this")
        assert seen.page.evaluate("graspView.shown") == 0
        assert seen.errors == []


def _drawn_share(png: bytes) -> float:
    """The share of the screenshot's pixels that differ from the page's background."""
    import io

    from PIL import Image

    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)
    background = np.array([0xF4, 0xF5, 0xF7])
    return float(np.mean(np.abs(pixels - background).sum(axis=2) > 12))


def test_the_same_plan_gives_the_same_page(gripper_plan: Path, tmp_path: Path) -> None:
    """Same input, same bytes; and grasp plan --view (from the plan in memory) writes the page
    that grasp view writes from its plan.json."""
    args = ["view", str(gripper_plan / "plan.json"), "-s", str(SCENARIOS / "gripper.yaml"), "-q"]
    assert runner.invoke(app, [*args, "-o", str(tmp_path / "a.html")]).exit_code == 0
    assert runner.invoke(app, [*args, "-o", str(tmp_path / "b.html")]).exit_code == 0
    a = (tmp_path / "a.html").read_bytes()
    assert a == (tmp_path / "b.html").read_bytes()
    assert a == (gripper_plan / "view.html").read_bytes()


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["-o", "page.png"], "must name an .html file"),
        (["--task", "nope"], "no task 'nope'"),
        (["--top", "0"], "Invalid value"),
    ],
)
def test_bad_input_writes_nothing(
    gripper_plan: Path, tmp_path: Path, extra: list[str], message: str
) -> None:
    args = ["view", str(gripper_plan / "plan.json"), "-s", str(SCENARIOS / "gripper.yaml")]
    if "-o" not in extra:
        extra = [*extra, "-o", str(tmp_path / "page.html")]
    else:
        extra = ["-o", str(tmp_path / extra[1])]
    result = runner.invoke(app, [*args, *extra])
    assert result.exit_code == 2
    assert message in result.output
    assert "Traceback" not in result.output
    assert list(tmp_path.iterdir()) == []


def test_another_scenarios_plan_is_refused(gripper_plan: Path, tmp_path: Path) -> None:
    args = ["view", str(gripper_plan / "plan.json"), "-s", str(SCENARIOS / "mug.yaml")]
    result = runner.invoke(app, [*args, "-o", str(tmp_path / "v.html")])
    assert result.exit_code == 2 and "--force" in result.output
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_ten_thousand_grasps(bulb_plan_file: Path, tmp_path: Path) -> None:
    """A 10,000-grasp plan (the bulb's grasps again and again, under new ids): the page stays
    under 20 MB, has every grasp in its table, and steps from grasp to grasp in under a second
    (the median of ten steps, and the page's own timing of its last select: a wall-clock bound
    on one step would fail on a loaded 2-core machine, not on a slow page)."""
    plan = json.loads(bulb_plan_file.read_text())
    base = plan["grasps"]
    plan["grasps"] = [{**base[k % len(base)], "id": k + 1} for k in range(10_000)]
    for entry in plan["tasks"].values():
        entry["optimal"] = None
    big = tmp_path / "plan.json"
    big.write_text(json.dumps(plan))
    page = tmp_path / "view.html"
    result = runner.invoke(
        app, ["view", str(big), "-s", str(SCENARIOS / "bulb.yaml"), "-o", str(page), "-q"]
    )
    assert result.exit_code == 0, result.output
    assert page.stat().st_size < 20 * 2**20
    with visit(page) as seen:
        assert seen.errors == []
        assert seen.page.locator("#grasps tbody tr").count() == 10_000
        steps = []
        for _ in range(10):
            started = time.perf_counter()
            seen.page.keyboard.press("ArrowDown")
            seen.page.evaluate("graspView.selected")
            steps.append(time.perf_counter() - started)
        assert float(np.median(steps)) < 1.0, steps
        assert seen.page.evaluate("graspView.lastSelectMs") < 1000
        assert seen.errors == []


def test_a_large_mesh_is_decimated_for_display_and_said_so(bulb_problem: Problem) -> None:
    """A 100k-face surface is shown with at most MAX_FACES faces, still on the surface, and the
    page's notes say so."""
    import dataclasses

    import trimesh

    from grasp_cli.geometry.true_surface import TrueSurface
    from grasp_cli.viewer.scene import MAX_FACES, object_meshes

    ball = trimesh.creation.uv_sphere(radius=30.0, count=[230, 230])
    assert len(ball.faces) > 100_000
    surface = TrueSurface("ball", np.asarray(ball.vertices), np.asarray(ball.faces))
    problem = dataclasses.replace(bulb_problem, surfaces={"ball": surface})
    true, _, notes = object_meshes(problem)
    shown = next(m for m in true if m["name"] == "ball")
    assert shown["faces"] <= MAX_FACES and shown["source"] == len(ball.faces)
    vertices = _decode(shown["positions"], "float32").reshape(-1, 3)
    assert np.allclose(np.linalg.norm(vertices, axis=1), 30.0, rtol=5e-3)
    assert any("decimated for display" in n and "ball" in n for n in notes)


def test_a_grasps_file_of_contacts_and_hostile_ids(tmp_path: Path) -> None:
    """Contacts without hand poses (one of them a patch): the page draws them alone and says so;
    an id that looks like markup is shown as text, and breaks neither the page nor its script."""
    hostile = "</script><b>x</b>"
    grasps = tmp_path / "contacts.yaml"
    grasps.write_text(
        "grasps:\n"
        f"  - id: {json.dumps(hostile)}\n"
        "    contacts:\n"
        "      - {point: [0, 30, 0], normal: [0, -1, 0], body: f1,\n"
        "         patch: [[3, 30, 3], [-3, 30, 3], [-3, 30, -3], [3, 30, -3]]}\n"
        "      - {point: [0, -30, 0], normal: [0, 1, 0], body: f2}\n"
        "      - {point: [30, 0, 0], normal: [-1, 0, 0], body: f3}\n"
    )
    page = tmp_path / "view.html"
    args = ["view", str(grasps), "-s", str(SCENARIOS / "bulb.yaml"), "-o", str(page), "-q"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    data = page.read_text()
    assert '"patches":{"counts"' in data  # the patch's polygon is in the page
    with visit(page) as seen:
        assert seen.errors == [] and seen.requests == []
        assert seen.page.locator("#grasps tbody tr td").nth(1).inner_text() == hostile
        assert "no hand poses" in seen.page.locator("#notes").inner_text()
        assert _drawn_share(seen.canvas()) > 0.02


def test_the_scene_is_drawn_in_show_and_view(tmp_path: Path) -> None:
    """A table and a neighbour box around the object: grasp show's 3D scene names them, the
    table a square of its plane under the object, and the page carries them and draws more of
    the canvas than the same plan without its scene does."""
    import trimesh
    import yaml

    scenario = yaml.safe_load((ROOT / "scenarios" / "gripper.yaml").read_text())
    scenario["object"] = {"parts": [{"name": "box", "kind": "box", "size": [0.04, 0.06, 0.08],
                                     "pose": {"position": [0, 0, 0.04]}}]}  # fmt: skip
    scenario["hand"]["urdf"]["file"] = str(ROOT / "scenarios/hands/parallel_gripper.urdf")
    scenario["placements"][0]["near_uniform"] = {"count": 6}
    neighbour = {"name": "neighbour", "kind": "box", "size": [0.04, 0.04, 0.1],
                 "pose": {"position": [0.12, 0.0, 0.05]}}  # fmt: skip
    scenario["scene"] = {"table": {"rests": True}, "bodies": [neighbour]}
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(scenario, sort_keys=False))
    out = tmp_path / "out"
    assert runner.invoke(app, ["plan", str(path), "-o", str(out), "-q"]).exit_code == 0
    png = tmp_path / "g.png"
    args = ["show", str(out / "plan.json"), "-s", str(path), "-t", "lift", "-o", str(png)]
    assert runner.invoke(app, args).exit_code == 0
    glb = trimesh.load(tmp_path / "g.glb")
    table = glb.geometry["table"]
    assert np.allclose(table.vertices[:, 2], 0.0, atol=1e-7)  # the plane the box rests on
    assert np.ptp(table.vertices[:, 0]) == pytest.approx(2 * 0.8 * 0.08, rel=1e-6)  # float32
    assert "body neighbour" in glb.geometry
    page = tmp_path / "view.html"
    args = ["view", str(out / "plan.json"), "-s", str(path), "-o", str(page), "-q"]
    assert runner.invoke(app, args).exit_code == 0
    text = page.read_text()
    assert '"name": "table"' in text or '"name":"table"' in text
    with visit(page) as seen:
        assert seen.errors == []
        drawn = _drawn_share(seen.canvas())
    bare = yaml.safe_load(path.read_text())
    del bare["scene"]
    path.write_text(yaml.safe_dump(bare, sort_keys=False))
    args = ["view", str(out / "plan.json"), "-s", str(path), "-o", str(page), "-q", "--force"]
    assert runner.invoke(app, args).exit_code == 0
    with visit(page) as seen:
        assert _drawn_share(seen.canvas()) < drawn
