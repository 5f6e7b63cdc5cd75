"""grasp batch: the batch file, object discovery and naming, resume, failure isolation, and the
same results on a local pool and on a real Dask cluster (scheduler and two worker processes),
also when a worker is killed mid-run."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import trimesh
from processes import run, start

from grasp_cli.batch.records import OUTPUTS, RECORD
from grasp_cli.batch.spec import ObjectsModel, find_objects, load_batch
from grasp_cli.errors import InputError, ScenarioError
from grasp_cli.model.scenario import load_scenario

pytestmark = pytest.mark.slow  # batches of objects in worker processes

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"
#: measured per object, they vary from run to run
VARIABLE = ("seconds", "worker_peak_mib")


def _template(folder: Path, grid: int = 12) -> Path:
    """The shipped gripper scenario on a coarse grid (48 placements): ~0.1 s an object."""
    text = (SCENARIOS / "gripper.yaml").read_text()
    text = text.replace("file: hands/", f"file: {SCENARIOS}/hands/")
    text = text.replace("count: 60", f"count: {grid}").replace("step: pi/6", "step: pi/2")
    text = text.replace("to: 0.04, step: 0.01", "to: 0.02, step: 0.01")
    path = folder / "template.yaml"
    path.write_text(text)
    return path


def _blobs(folder: Path, count: int, seed: int = 3) -> list[Path]:
    """Random convex blobs (hulls of 24 Gaussian points), as STL files."""
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    paths = []
    for i in range(count):
        path = folder / f"blob{i}.stl"
        trimesh.convex.convex_hull(rng.normal(size=(24, 3)) * [1.0, 0.8, 0.6]).export(path)
        paths.append(path)
    return paths


def _batch(folder: Path, objects: str, grid: int = 12) -> Path:
    _template(folder, grid)
    path = folder / "batch.yaml"
    path.write_text(f"template: template.yaml\nobjects: {objects}\n")
    return path


def _rows(out: Path) -> list[dict[str, str]]:
    with (out / "summary.csv").open() as handle:
        return list(csv.DictReader(handle))


def _fixed(out: Path) -> list[dict[str, object]]:
    """summary.json's rows without what is measured (times, memory)."""
    rows = json.loads((out / "summary.json").read_text())["rows"]
    return [{k: v for k, v in r.items() if k not in VARIABLE} for r in rows]


# --- finding and naming objects -----------------------------------------------------------------


def test_objects_are_named_by_their_path_below_the_glob_root(tmp_path: Path) -> None:
    for name in ("a.obj", "cups/a.obj", "cups/a.stl", "cups/B a!.ply", "cups/b_a_.obj", "x.txt"):
        (tmp_path / "meshes" / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / "meshes" / name).write_text("")
    found = find_objects(ObjectsModel(files="meshes/**/*.*"), tmp_path, "batch.yaml")
    names = {o.source: o.name for o in found}
    assert names == {
        "meshes/a.obj": "a",
        "meshes/cups/B a!.ply": "cups__B_a_",
        "meshes/cups/a.obj": "cups__a",
        "meshes/cups/a.stl": "cups__a-2",  # same stem: made unique, in sorted order
        "meshes/cups/b_a_.obj": "cups__b_a_-2",  # same as "B a!" once made safe (any case)
        "meshes/x.txt": "x",
    }
    assert all(o.path.is_absolute() and o.path.is_file() for o in found)
    chosen = find_objects(
        ObjectsModel(files=["meshes/*.obj", "meshes/cups/*.obj"], exclude=["**/b_*"]),
        tmp_path,
        "batch.yaml",
    )
    assert [o.source for o in chosen] == ["meshes/a.obj", "meshes/cups/a.obj"]
    assert [o.name for o in chosen] == ["a", "a-2"]  # each glob's own root


def test_a_long_name_is_cut_and_kept_unique(tmp_path: Path) -> None:
    for stem in ("x" * 300, "x" * 299 + "y"):
        (tmp_path / f"{stem[:200]}" / f"{stem[200:]}.stl").parent.mkdir(exist_ok=True)
        (tmp_path / f"{stem[:200]}" / f"{stem[200:]}.stl").write_text("")
    names = [o.name for o in find_objects(ObjectsModel(files="*/*.stl"), tmp_path, "b")]
    assert len(set(names)) == 2 and all(len(n) <= 120 for n in names)


def test_both_forms_of_scale_serialise_cleanly() -> None:
    """The fingerprint dumps the objects section: no pydantic warning for either form."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fit = ObjectsModel.model_validate({"files": "*.stl", "scale": {"fit": 0.06}})
        factor = ObjectsModel.model_validate({"files": "*.stl", "scale": "1/1000"})
        assert fit.model_dump(mode="json")["scale"] == {"fit": 0.06}
        assert factor.model_dump(mode="json")["scale"] == 0.001


def test_a_glob_that_matches_nothing_says_so(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"matches no file .*'\*\*/\*\.obj' searches"):
        find_objects(ObjectsModel(files="meshes/*.obj"), tmp_path, "batch.yaml")


# --- bad batch files -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("template: t.yaml\nobjects: {files: '*.stl', scael: 2}\n", r"batch.yaml:2:\d+: objects"),
        ("template: t.yaml\nobjects: {files: '*.stl', scale: -1}\n", "objects.scale"),
        ("template: t.yaml\nobjects: {files: '*.stl', scale: {fit: 0}}\n", r"objects.scale.*fit"),
        ("template: t.yaml\nobjects: {files: '*.stl', convex: voxel}\n", "objects.convex"),
        ("objects: {files: '*.stl'}\n", "template: required field is missing"),
        ("template: missing.yaml\nobjects: {files: '*.stl'}\n", r"batch.yaml:1:\d+: template"),
    ],
)
def test_a_bad_batch_file_is_located(tmp_path: Path, text: str, expected: str) -> None:
    _template(tmp_path).rename(tmp_path / "t.yaml")
    _blobs(tmp_path, 1)
    path = tmp_path / "batch.yaml"
    path.write_text(text)
    with pytest.raises((ScenarioError, InputError), match=expected):
        load_batch(path)


def test_a_template_placement_naming_a_part_is_refused_with_its_line(tmp_path: Path) -> None:
    batch = _batch(tmp_path, "{files: 'meshes/*.stl'}")
    _blobs(tmp_path / "meshes", 1)
    template = tmp_path / "template.yaml"
    text = template.read_text().replace(
        "  - kind: outward_normal\n", "  - kind: outward_normal\n    part: mug\n"
    )
    template.write_text(text)
    line = text.splitlines().index("    part: mug") + 1
    with pytest.raises(ScenarioError, match=rf"template.yaml:{line}:\d+: placements\[0\].part"):
        load_batch(batch)


def test_a_wrong_template_field_is_reported_in_the_template(tmp_path: Path) -> None:
    batch = _batch(tmp_path, "{files: 'meshes/*.stl'}")
    _blobs(tmp_path / "meshes", 1)
    template = tmp_path / "template.yaml"
    template.write_text(template.read_text().replace("mu: 0.8", "mu: -0.8"))
    with pytest.raises(ScenarioError, match=r"template.yaml:\d+:\d+: friction.default.mu"):
        load_batch(batch)


def test_grasp_batch_on_a_bad_file_exits_2_and_writes_nothing(tmp_path: Path) -> None:
    batch = _batch(tmp_path, "{files: 'meshes/*.stl', scale: {fit: -2}}")
    _blobs(tmp_path / "meshes", 1)
    result = run("batch", str(batch), "-o", str(tmp_path / "out"))
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr and "objects.scale" in result.stderr
    assert not (tmp_path / "out").exists()


# --- a local run ----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def local_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """Six blobs and a file that is no mesh, planned on two local workers."""
    folder = tmp_path_factory.mktemp("batch")
    _blobs(folder / "meshes", 6)
    (folder / "meshes" / "broken.stl").write_text("solid nothing\nendsolid\n")
    batch = _batch(folder, "{files: 'meshes/*.stl', scale: {fit: 0.05}, origin: center}")
    result = run("batch", str(batch), "-o", str(folder / "out"), "--workers", "2")
    assert result.returncode == 1, result.stderr  # one object failed
    assert "Traceback" not in result.stderr and "Warning" not in result.stderr
    return batch, folder / "out"


def test_every_object_is_in_the_summary_and_a_broken_mesh_does_not_stop_the_rest(
    local_run: tuple[Path, Path],
) -> None:
    _, out = local_run
    rows = {r["object"]: r for r in _rows(out)}
    assert sorted(rows) == ["blob0", "blob1", "blob2", "blob3", "blob4", "blob5", "broken"]
    assert rows["broken"]["status"] == "error"
    assert "holds no triangles" in rows["broken"]["message"]
    assert sorted(p.name for p in (out / "broken").iterdir()) == [RECORD]
    done = [r for r in rows.values() if r["status"] != "error"]
    assert len(done) == 6 and {r["status"] for r in done} <= {"planned", "no_grasp"}
    assert any(r["status"] == "planned" for r in done)
    header = next(csv.reader((out / "summary.csv").open()))
    assert header == [
        "object", "source", "status", "feasible_grasps", "pieces", "lift_optimal", "lift_quality",
        "stir_optimal", "stir_quality", "decomposition_s", "search_s", "quality_s",
        "worker_peak_mib", "message",
    ]  # fmt: skip
    summary = json.loads((out / "summary.json").read_text())
    assert summary["counts"] == {
        "planned": sum(r["status"] == "planned" for r in done),
        "no_grasp": sum(r["status"] == "no_grasp" for r in done),
        "error": 1,
        "pending": 0,
    }
    assert not list(out.rglob("*.tmp"))


def test_a_batch_plan_is_the_plan_of_its_scenario_file(
    local_run: tuple[Path, Path], tmp_path: Path
) -> None:
    """plan.json as grasp plan writes it: planning OUT/x/scenario.yaml gives the same bytes;
    the summary's optimum and quality are the plan's."""
    _, out = local_run
    for row in _rows(out):
        if row["status"] == "error":
            continue
        folder = out / row["object"]
        assert sorted(p.name for p in folder.iterdir()) == sorted([*OUTPUTS, RECORD])
        again = run("plan", str(folder / "scenario.yaml"), "-o", str(tmp_path / row["object"]))
        assert again.returncode == (0 if row["status"] == "planned" else 1), again.stderr
        for name in ("plan.json", "grasps.csv"):
            assert (folder / name).read_bytes() == (tmp_path / row["object"] / name).read_bytes()
        tasks = json.loads((folder / "plan.json").read_text())["tasks"]
        for task in ("lift", "stir"):
            quality = tasks[task]["quality"]
            assert row[f"{task}_quality"] == ("" if quality is None else repr(quality))


def test_fit_and_center_place_each_mesh(local_run: tuple[Path, Path]) -> None:
    """{fit: 0.05} and origin: center, against the mesh's own bounding box (trimesh)."""
    batch, out = local_run
    from grasp_cli.planning.problem import build_problem

    for name in ("blob0", "blob3"):
        mesh = trimesh.load(batch.parent / "meshes" / f"{name}.stl")
        problem = build_problem(load_scenario(out / name / "scenario.yaml"))
        vertices = np.vstack([p.vertices + p.position for p in problem.object.parts])
        low, high = vertices.min(axis=0), vertices.max(axis=0)
        scale = 0.05 / float(np.ptp(mesh.bounds, axis=0).max())
        assert float((high - low).max()) == pytest.approx(0.05, rel=1e-9)
        assert np.allclose(high - low, np.ptp(mesh.bounds, axis=0) * scale, rtol=1e-9)
        assert np.allclose((low + high) / 2, 0.0, atol=1e-12)


def test_a_second_run_resumes_and_force_redoes(local_run: tuple[Path, Path]) -> None:
    batch, out = local_run
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.parent != out}
    fixed = _fixed(out)
    again = run("batch", str(batch), "-o", str(out), "-q")
    assert again.returncode == 1, again.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["resumed"] == 6  # the failed object is tried again, the rest skipped
    assert _fixed(out) == fixed
    after = {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.parent != out}
    changed = {p.relative_to(out).as_posix() for p in before if before[p] != after.get(p)}
    assert changed == {"broken/object.json"}


def test_a_changed_template_or_mesh_plans_again(tmp_path: Path) -> None:
    _blobs(tmp_path / "meshes", 3)
    batch = _batch(tmp_path, "{files: 'meshes/*.stl', scale: {fit: 0.05}}")
    out = tmp_path / "out"
    assert run("batch", str(batch), "-o", str(out), "-w", "1", "-q").returncode in (0, 1)
    _blobs(tmp_path / "meshes", 1, seed=9)  # blob0 is another mesh now
    template = tmp_path / "template.yaml"
    assert run("batch", str(batch), "-o", str(out), "-w", "1", "-q").returncode in (0, 1)
    assert json.loads((out / "summary.json").read_text())["resumed"] == 2
    template.write_text(template.read_text().replace("mu: 0.8", "mu: 0.7"))
    assert run("batch", str(batch), "-o", str(out), "-w", "1", "-q").returncode in (0, 1)
    assert json.loads((out / "summary.json").read_text())["resumed"] == 0
    assert "mu: 0.7" in (out / "blob1" / "scenario.yaml").read_text()
    forced = run("batch", str(batch), "-o", str(out), "-w", "1", "-q", "--force")
    assert forced.returncode in (0, 1)
    assert json.loads((out / "summary.json").read_text())["resumed"] == 0


# --- a Dask cluster -------------------------------------------------------------------------------


@pytest.fixture()
def cluster(tmp_path: Path, request: pytest.FixtureRequest) -> Iterator[Path]:
    """A real Dask cluster on this machine: `dask scheduler` and `dask worker --nworkers 2`
    processes; yields the scheduler file. ``request.param``: extra scheduler environment."""
    env = os.environ | getattr(request, "param", {})
    scheduler_file = tmp_path / "scheduler.json"
    common = {
        "stdout": subprocess.DEVNULL,
        "stderr": subprocess.DEVNULL,
        "env": env,
        "start_new_session": True,  # the worker's processes are killed together at the end
    }
    scheduler = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--scheduler-file",
         str(scheduler_file), "--port", "0", "--dashboard-address", ":0", "--no-show"],
        **common,  # type: ignore[call-overload]
    )  # fmt: skip
    worker = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_worker", "--scheduler-file",
         str(scheduler_file), "--nworkers", "2", "--nthreads", "1", "--no-dashboard"],
        **common,  # type: ignore[call-overload]
    )  # fmt: skip
    try:
        from distributed import Client

        deadline = time.monotonic() + 60
        while not scheduler_file.exists():
            assert time.monotonic() < deadline, "the scheduler did not start"
            time.sleep(0.2)
        with Client(scheduler_file=str(scheduler_file), timeout=30) as client:
            client.wait_for_workers(2, timeout=60)
        yield scheduler_file
    finally:
        for process in (worker, scheduler):
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=20)


def test_a_dask_cluster_gives_the_same_plans_and_summary(
    local_run: tuple[Path, Path], cluster: Path, tmp_path: Path
) -> None:
    batch, local = local_run
    remote = tmp_path / "remote"
    scheduler = json.loads(cluster.read_text())["address"]
    result = run("batch", str(batch), "-o", str(remote), "--scheduler", scheduler)
    assert result.returncode == 1, result.stderr
    assert _fixed(remote) == _fixed(local)
    for row in _rows(local):
        for name in OUTPUTS:
            if row["status"] != "error":
                here, there = local / row["object"] / name, remote / row["object"] / name
                assert here.read_bytes() == there.read_bytes(), (row["object"], name)


def _killing_a_worker(cluster: Path, tmp_path: Path) -> tuple[subprocess.Popen[str], Path]:
    """A batch of 12 slower objects on the cluster, with a worker killed (SIGKILL) once the
    first object is done; returns the finished batch process and its output folder."""
    from distributed import Client

    _blobs(tmp_path / "meshes", 12, seed=5)
    batch = _batch(tmp_path, "{files: 'meshes/*.stl', scale: {fit: 0.05}}", grid=40)
    out = tmp_path / "out"
    process = start("batch", str(batch), "-o", str(out), "--scheduler", str(cluster), "-q")
    deadline = time.monotonic() + 120
    while not list(out.glob(f"*/{RECORD}")):
        assert time.monotonic() < deadline and process.poll() is None, "no object finished"
        time.sleep(0.05)
    with Client(scheduler_file=str(cluster), timeout=30) as client:
        busy = client.processing()
        pids = client.run(os.getpid)
        victim = next((a for a, keys in busy.items() if keys), next(iter(pids)))
        os.kill(pids[victim], signal.SIGKILL)
    process.communicate(timeout=300)
    return process, out


def test_a_killed_worker_loses_nothing(cluster: Path, tmp_path: Path) -> None:
    """The worker's nanny restarts it and the scheduler reruns its object: every object is
    planned, as in a run without the kill."""
    process, out = _killing_a_worker(cluster, tmp_path)
    assert process.returncode in (0, 1)
    rows = _rows(out)
    assert len(rows) == 12 and all(r["status"] in ("planned", "no_grasp") for r in rows)


@pytest.mark.parametrize(
    "cluster", [{"DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "0"}], indirect=True
)
def test_an_object_whose_worker_dies_is_recorded_and_retried_on_resume(
    cluster: Path, tmp_path: Path
) -> None:
    """With no retries allowed, the killed worker's object is an error with the reason, the rest
    are planned; the next run plans only that object."""
    process, out = _killing_a_worker(cluster, tmp_path)
    assert process.returncode == 1
    rows = _rows(out)
    failed = [r for r in rows if r["status"] == "error"]
    assert len(rows) == 12 and len(failed) >= 1
    assert all("worker planning this object died" in r["message"] for r in failed)
    again = run("batch", str(out.parent / "batch.yaml"), "-o", str(out), "-w", "1", "-q")
    assert again.returncode in (0, 1), again.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["resumed"] == 12 - len(failed) and summary["counts"]["error"] == 0


def test_an_unreachable_scheduler_is_a_clear_error(tmp_path: Path) -> None:
    _blobs(tmp_path / "meshes", 1)
    batch = _batch(tmp_path, "{files: 'meshes/*.stl'}")
    quick = {"DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "2s"}
    result = run("batch", str(batch), "-o", str(tmp_path / "out"), "--scheduler",
                    "tcp://127.0.0.1:9", env=quick)  # fmt: skip
    assert result.returncode == 2, result.stderr
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_an_interrupted_batch_keeps_what_finished_and_resumes(
    tmp_path: Path, sig: signal.Signals
) -> None:
    """Ctrl-C (to the whole process group, as a terminal sends it: the local workers get it too)
    or SIGTERM (to the batch alone) once some objects are done: exit 130, no traceback, no
    partial file, every finished object's files intact and in the summary, the rest pending;
    the next run plans only the rest."""
    _blobs(tmp_path / "meshes", 30, seed=7)
    batch = _batch(tmp_path, "{files: 'meshes/*.stl', scale: {fit: 0.05}}", grid=40)
    out = tmp_path / "out"
    process = start("batch", str(batch), "-o", str(out), "-w", "2", start_new_session=True)
    deadline = time.monotonic() + 120
    while len(list(out.glob(f"*/{RECORD}"))) < 2:
        assert time.monotonic() < deadline and process.poll() is None, "nothing finished"
        time.sleep(0.05)
    if sig == signal.SIGINT:
        os.killpg(process.pid, sig)
    else:
        process.send_signal(sig)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr[-3000:]
    assert "Traceback" not in stderr and "interrupted" in stderr
    assert not list(out.rglob("*.tmp"))
    rows = _rows(out)
    done = [r for r in rows if r["status"] != "pending"]
    assert len(rows) == 30 and 2 <= len(done) < 30
    for row in done:
        record = json.loads((out / row["object"] / RECORD).read_text())
        assert record["status"] == row["status"]
        json.loads((out / row["object"] / "plan.json").read_text())
    again = run("batch", str(batch), "-o", str(out), "-w", "2", "-q")
    assert again.returncode in (0, 1), again.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["resumed"] >= len(done) and summary["counts"]["pending"] == 0


def test_a_local_worker_keeps_quiet_when_the_closing_cluster_drops_its_heartbeat() -> None:
    """An interrupted batch closes the cluster under its workers; a worker whose heartbeat then
    finds the scheduler gone would print Dask's traceback (seen on a loaded machine). The
    worker set-up drops exactly that record, once however often it runs, and keeps the rest."""
    import logging

    from grasp_cli.batch import worker_setup

    logger = logging.getLogger("distributed.worker")
    before = list(logger.filters)
    previous = signal.getsignal(signal.SIGINT)
    try:
        worker_setup.dask_setup(None)
        worker_setup.dask_setup(None)
        added = [f for f in logger.filters if f not in before]
        assert len(added) == 1

        def record(message: str) -> logging.LogRecord:
            return logging.LogRecord("distributed.worker", logging.ERROR, __file__, 1, message,
                                     None, None)  # fmt: skip

        assert not added[0].filter(record(worker_setup.HEARTBEAT_LOST + "."))
        assert added[0].filter(record("Compute Failed"))
    finally:
        for f in logger.filters[:]:
            if f not in before:
                logger.removeFilter(f)
        signal.signal(signal.SIGINT, previous)
