"""Every numerical tolerance of the tool, in one place.

Lengths are in the scenario's length unit (the shipped scenarios use mm); joint values in rad (or
the length unit for prismatic joints).
"""

from __future__ import annotations

from dataclasses import dataclass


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


tol = Tolerances()
