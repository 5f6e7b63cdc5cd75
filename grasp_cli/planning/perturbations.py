"""Errors in the hand's pose, as robust quality samples them
(:mod:`grasp_cli.planning.robustness`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.geometry.transforms import unit

#: the default shift, relative to the diagonal of the object's bounding box
DEFAULT_TRANSLATION = 0.01
#: the default turn (rad)
DEFAULT_ROTATION = 0.02


@dataclass(frozen=True)
class Perturbations:
    """How the hand's pose is perturbed: sizes (a length, rad), how many samples, the seed."""

    translation: float
    rotation: float
    samples: int
    seed: int

    def draws(self) -> tuple[FloatArray, FloatArray]:
        """The samples' shifts (S, 3) and turns (S, 3, 3), in O; the planned pose (no shift, no
        turn) first, so S = samples + 1."""
        rng = np.random.default_rng(self.seed)
        shift = unit(rng.standard_normal((self.samples, 3))) * self.translation
        axis = unit(rng.standard_normal((self.samples, 3))) * self.rotation
        from scipy.spatial.transform import Rotation  # slow to import: only where asked

        turns = Rotation.from_rotvec(axis).as_matrix()
        return np.r_[np.zeros((1, 3)), shift], np.r_[np.eye(3)[None], turns]

    def entry(self) -> dict[str, float | int]:
        """The settings as the report states them."""
        return {
            "translation": self.translation,
            "rotation": self.rotation,
            "samples": self.samples,
            "seed": self.seed,
        }
