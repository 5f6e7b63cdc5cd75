"""The scene: the open hand's way in against the object, by conservative advancement against
dense samples of the travel."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import median_time  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def bench_scene() -> None:
    """The shipped gripper's grasps on the mug, each open hand travelling 0.1 m along its z to
    the grasp: advancement (search/scene.py) against the open hand checked every tolerance
    (0.2 mm, 500 poses a travel), the plain way to the same kind of guarantee (no point of the
    travel deeper than 1.5 × the tolerance where advancement gives 1.25 ×)."""
    from grasp_cli.hand.collision import object_depth
    from grasp_cli.model.scenario import load_scenario
    from grasp_cli.planning.problem import build_problem
    from grasp_cli.search.feasible import search
    from grasp_cli.search.scene import posed_shapes, swept_hits

    problem = build_problem(load_scenario(ROOT / "scenarios" / "gripper.yaml"))
    hand, obj = problem.hand, problem.object
    grasps, _ = search(obj, hand, problem.families, problem.joint_samples, workers=1,
                       truth=problem.truth, patch_rules=problem.patch_rules)  # fmt: skip
    frames = np.stack([hand.hand_in_object(g.hand_pose) for g in grasps])
    rot, pos = frames[:, :3, :3], frames[:, :3, 3]
    z, length, tolerance = rot[:, :, 2], 0.1, hand.collision_tolerance
    lo = np.broadcast_to([f.beta_lo for f in hand.fingers], (len(grasps), len(hand.fingers)))
    start = posed_shapes(hand, lo, rot, pos - length * z)

    def advancement() -> np.ndarray:
        return swept_hits(obj, start, z, length, tolerance)

    def baseline() -> np.ndarray:
        hit = np.zeros(len(grasps), dtype=bool)
        for s in np.arange(0.0, length + tolerance, tolerance):
            for shape, r, p in start:
                hit |= object_depth(obj, shape, r, p + min(s, length) * z) < -tolerance
        return hit

    fast, slow = advancement(), baseline()
    t_fast, t_slow = median_time(advancement, 5), median_time(baseline, 1)
    agree = int(np.count_nonzero(fast == slow))
    print(f"scene: way in of {len(grasps)} gripper grasps on the mug: advancement "
          f"{t_fast * 1e3:.1f} ms, samples every tolerance {t_slow * 1e3:.0f} ms "
          f"({t_slow / t_fast:.0f}x); {agree}/{len(grasps)} verdicts agree, "
          f"{int(fast.sum())} blocked")  # fmt: skip


if __name__ == "__main__":
    bench_scene()
