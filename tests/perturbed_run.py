"""Plan one shipped scenario with perturbed arithmetic and print its golden summary as JSON.

    python tests/perturbed_run.py NAME [--ulp K]

The environment carries the other perturbations (numpy's SIMD paths switched off with
``NPY_DISABLE_CPU_FEATURES``, BLAS threads); ``--ulp K`` moves every hand pose the search takes
(each placement's rotation and position) by K ulps of their own size: the input of every
decision the search makes, moved by the last bit.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("name")
    parser.add_argument("--ulp", type=int, default=0)
    args = parser.parse_args()
    if args.ulp:
        import numpy as np

        from grasp_cli.search.placement import Placements

        planned = Placements.hand_poses
        factor = 1.0 + args.ulp * float(np.finfo(np.float64).eps)

        def moved(self: Placements, offset: float) -> tuple[np.ndarray, np.ndarray]:
            rotation, position = planned(self, offset)
            return rotation * factor, position * factor

        Placements.hand_poses = moved  # type: ignore[method-assign]
    from golden_results import summarise

    sys.stdout.write(json.dumps(summarise(args.name)) + "\n")


if __name__ == "__main__":
    main()
