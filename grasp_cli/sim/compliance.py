"""Compliant pads in MuJoCo: a bed of springs, calibrated to sink by the pad's compliance under
its force limit.

A pad that gives (``friction.compliance`` δ > 0) is simulated as its box cut into a grid of
``TILES`` × ``TILES`` boxes across its face (its two longest sides), each colliding on its own,
so the object's surface meets the pad wherever it comes within reach, as the planner's overlap
does. MuJoCo's box and convex-mesh colliders touch a geom lying flat on a face at four points
(``CORNERS``: a tile's corners); each contact is one spring, without torsional friction (the pad
twists through its tiles' lever arms, as a planned patch does). A pad that is not a box keeps
its one geom, its four springs.

MuJoCo's contacts are soft constraints. A contact of violation r and speed v is driven toward
the reference acceleration ``a_ref = −b v − k d r`` and regularised by ``R = (1 − d)/d · Â``
(Â: the two bodies' inverse weights along the normal, ``body_invweight0``; d: the impedance,
``solimp``, here constant); with ``solref`` given directly as (−K, −B), ``k = K / d²`` and
``b = B / d``. At rest the contact carries ``f = −a_ref / R``, so

    f = K r / ((1 − d) Â):

a spring of stiffness K / ((1 − d) Â), whatever d. Each geom's contacts, the pad pressed flat on
a face by its force limit f_U, each carry their share f_U / contacts at r = δ (the pad's
stiffness f_U / δ). The pad then sinks by δ under f_U on a face, and by more on a curved face
that fewer of its tiles touch: the bed of springs the planner's patch assumes
(:func:`grasp_cli.geometry.patch.pad_sink`). tests/test_compliance.py measures it in MuJoCo.

The impedance is the one free choice: with it the contact follows ``a_ref``, a critically
damped spring of time constant ``TIME_CONSTANT`` (MuJoCo's default), so
``d / (1 − d) = k_c Â τ²`` for a contact's stiffness k_c: stiff pads on light objects get an
impedance near 1 (a contact close to MuJoCo's rigid one, whose friction is as firm), soft pads
on heavy ones a lower one.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from grasp_cli.sim.geoms import GeomShape

#: tiles along each of a box pad's two longest sides
TILES = 5
#: the contacts MuJoCo makes between a geom and a face it lies flat on (a tile's corners)
CORNERS = 4
#: the time constant (s) of each contact's reference: a critically damped spring (MuJoCo's
#: default time constant)
TIME_CONSTANT = 0.02
#: MuJoCo's bounds on the impedance
IMPEDANCE = (1e-4, 0.9999)


@dataclass(frozen=True)
class Pad:
    """A compliant pad's geoms in a model: their names, the depth (m) the pad gives under its
    force limit (N), and the share of that force each geom carries at that depth."""

    names: tuple[str, ...]
    depth: float
    force: float

    @property
    def share(self) -> float:
        """The force of one contact pressed in by the depth, the pad flat on a face (N)."""
        return self.force / (len(self.names) * CORNERS)


def pads_setting(pads: dict[str, float]) -> dict[str, Any]:
    """verify.json's account of the compliant pads (finger -> how far it gives, m), if any."""
    if not pads:
        return {}
    return {
        "compliant_pads": {
            name: {"compliance": give, "tiles": TILES * TILES, "time_constant": TIME_CONSTANT}
            for name, give in pads.items()
        }
    }


def tiles(shape: GeomShape, count: int = TILES) -> list[GeomShape]:
    """A box geom cut into ``count`` × ``count`` boxes across its two longest sides (the pad's
    face); any other geom as it is."""
    if shape.kind != "box":
        return [shape]
    half = np.asarray(shape.size, dtype=np.float64)
    thin = int(np.argmin(half))
    across = [k for k in range(3) if k != thin]
    small = half.copy()
    small[across] /= count
    rotation = _rotation(shape.quaternion)
    out = []
    for i in range(count):
        for j in range(count):
            offset = np.zeros(3)
            offset[across[0]] = (2 * i + 1 - count) * small[across[0]]
            offset[across[1]] = (2 * j + 1 - count) * small[across[1]]
            out.append(
                replace(
                    shape,
                    name=f"{shape.name}.{i * count + j + 1}",
                    position=np.asarray(shape.position) + rotation @ offset,
                    size=small,
                    volume=shape.volume / count**2,
                    width=float(2.0 * small.min()),
                )
            )
    return out


def soften(model: Any, pads: list[Pad], object_body: int) -> None:
    """Set each pad geom's ``solref`` and ``solimp`` so that its contacts are the pad's share of
    its spring, each following a critically damped reference (module docstring)."""
    weights = model.body_invweight0[:, 0]
    tau = TIME_CONSTANT
    for pad in pads:
        stiffness = pad.share / pad.depth  # N/m, one contact's
        for name in pad.names:
            g = model.geom(name).id
            inverse = float(weights[model.geom_bodyid[g]] + weights[object_body])
            ratio = stiffness * inverse * tau**2  # d / (1 - d)
            d = float(np.clip(ratio / (1.0 + ratio), *IMPEDANCE))
            model.geom_solref[g] = [-stiffness * (1.0 - d) * inverse, -2.0 * d / tau]
            model.geom_solimp[g] = [d, d, pad.depth, 0.5, 2.0]


def _rotation(quaternion: Any) -> np.ndarray:
    """The rotation matrix (3, 3) of a unit quaternion (w, x, y, z), by MuJoCo."""
    import mujoco

    out = np.zeros(9)
    mujoco.mju_quat2Mat(out, np.asarray(quaternion, dtype=np.float64))
    return out.reshape(3, 3)
