"""The tolerances that several stages share (roots, bases, lengths, vertices, facing).

Lengths are in the scenario's length unit (the shipped scenarios use mm); joint values in rad (or
the length unit for prismatic joints).

The stopping and guard tolerances of one algorithm live beside it, each an UPPER_CASE constant
with what it bounds: the dual simplex's pivots and inverses (``quality/dual_simplex.py``), the
GJK/EPA gaps and tilts (``geometry/pair_distance.py``), the certified descent
(``geometry/surface_descent.py``), coal's distance (``geometry/coal_distance.py``), the joint grid
(``search/feasible.py``), a limiting contact's load (``quality/scoring.py``) and a URDF joint
limit's slack (``hand/urdf.py``). Batch sizes are in ``sizes.py``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt


@dataclass(frozen=True)
class Tolerances:
    #: width of the joint-variable bracket at which root refinement stops
    root: float = 1e-13
    #: a root estimate is final when |ρ| (a length) is below this
    root_residual: float = 1e-12
    #: relative slack when checking that a reused LP basis is still primal feasible
    basis_feasibility: float = 1e-9
    #: a length below which two points are considered the same (normals fall back to facet normals)
    zero_length: float = 1e-12
    #: two vertices of a polytope closer than this are merged
    vertex_merge: float = 1e-9
    #: a fingertip faces the object when the cosine of the angle between its approach direction and
    #: the outward contact normal is below ``-facing`` (0 accepts any strictly facing tip)
    facing: float = 0.0
    #: a yes/no taken at a threshold is *borderline* when its value lies within this relative
    #: distance of the threshold (lengths relative to the object's diameter, cosines and speed
    #: ratios to 1, coupling residuals to the coupling's tolerance): rounding in the last bits,
    #: which differ between machines, could take it either way (see search/borderline.py)
    borderline: float = 1e-7


tol = Tolerances()


def within_rounding(
    value: npt.NDArray[np.float64] | float, threshold: npt.NDArray[np.float64] | float, scale: float
) -> npt.NDArray[np.bool_]:
    """Which values lie within ``tol.borderline · scale`` of their threshold: decisions taken
    there are borderline (see search/borderline.py). (n,) -> (n,)"""
    return np.asarray(np.abs(np.asarray(value) - threshold) <= tol.borderline * scale)
