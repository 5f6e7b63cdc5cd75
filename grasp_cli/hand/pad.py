"""A rubber pad's compliance from its material: how far a box pad gives pressed flat on a face.

Young's modulus from the rubber's Shore A hardness S by Gent's relation (A. N. Gent, 1958):
``E = 0.0981 (56 + 7.62336 S) / (0.137505 (254 − 2.54 S))`` MPa. A pad bonded to its finger
and pressed over its face is a bonded block: its compression modulus is
``E_c = E (1 + 2 φ s²)`` with s its shape factor (the loaded area over the free area around its
edges) and φ ≈ 0.9 for a soft rubber (Gent and Lindley's bonded-block correction). Pressed by
force F it gives ``δ = F t / (E_c A)`` (t its thickness, A its face).
"""

from __future__ import annotations

import numpy as np

from grasp_cli.arrays import FloatArray

#: the pads ``grasp init`` assumes and the shipped gripper's: silicone rubber of Shore 30A
SHORE_A = 30.0
#: the bonded-block correction's factor for a soft rubber
PHI = 0.9


def young_modulus(shore_a: float = SHORE_A) -> float:
    """Young's modulus (Pa) of a rubber of Shore A hardness ``shore_a`` (Gent's relation)."""
    return 0.0981e6 * (56.0 + 7.62336 * shore_a) / (0.137505 * (254.0 - 2.54 * shore_a))


def pad_compliance(size: FloatArray, force: float, shore_a: float = SHORE_A) -> float:
    """How far (m) a bonded rubber box pad of edge lengths ``size`` (3,) (m; its thinnest side
    is its thickness) gives pressed flat on a face by ``force`` (N)."""
    edges = np.sort(np.asarray(size, dtype=np.float64))
    thickness, a, b = float(edges[0]), float(edges[1]), float(edges[2])
    shape = a * b / (2.0 * thickness * (a + b))
    stiff = young_modulus(shore_a) * (1.0 + 2.0 * PHI * shape**2)
    return force * thickness / (stiff * a * b)
