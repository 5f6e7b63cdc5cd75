"""The physics check: one grasp's trial in MuJoCo against its parts."""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import (  # noqa: E402
    BULB,
    median_time,
)


def bench_verify() -> None:
    """One grasp under one 500-sample task in MuJoCo: the whole trial (model, settling, the
    replay) against the bare simulator stepping the same model as many times."""
    import mujoco

    from grasp_cli.model.grasps_file import load_grasps
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.planner import plan
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.quality.contacts import contact_sets
    from grasp_cli.report import write_plan
    from grasp_cli.sim.scene import build_scene
    from grasp_cli.sim.settings import sim_settings
    from grasp_cli.sim.trial import run_trial
    from grasp_cli.sim.verify import grasp_cases

    scn = load_scenario(BULB)
    problem = build_problem(scn)
    settings, _ = sim_settings(scn)
    with tempfile.TemporaryDirectory() as tmp:
        result = plan(problem)
        path = write_plan(result, Path(tmp))["plan"]
        doc = load_grasps(path)
    optimum = doc.tasks["a"]["optimal"]
    records = [r for r in doc.grasps if r.id == optimum]
    (case,) = grasp_cases(problem, records, contact_sets(records, scn), "plan.json")
    task = problem.tasks[0]

    def trial() -> object:
        scene = build_scene(problem, case.contacts, case.pose, case.beta, settings)
        return run_trial(scene, task, settings, None)

    steps = run_trial(
        build_scene(problem, case.contacts, case.pose, case.beta, settings), task, settings, None
    ).steps
    scene = build_scene(problem, case.contacts, case.pose, case.beta, settings)
    build = median_time(
        lambda: build_scene(problem, case.contacts, case.pose, case.beta, settings), 5
    )
    whole = median_time(trial, 5)

    def bare() -> None:
        data = mujoco.MjData(scene.model)
        data.qpos[:] = scene.qpos0
        for _ in range(steps):
            mujoco.mj_step(scene.model, data)

    stepping = median_time(bare, 5)
    print(
        f"verify, bulb optimum under task a (500 samples, {steps} steps): median {whole:.2f} s "
        f"(model {build:.3f} s); bare mj_step x {steps}: {stepping:.2f} s "
        f"(the test costs {whole / stepping:.2f}x the bare simulator)"
    )
