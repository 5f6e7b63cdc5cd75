"""Palm placements: where the palm touches the object and how the hand is turned about the normal.

A placement gives the palm contact point ``r_p``, the inward normal ``n_p`` and two unit tangents
``o_p, t_p`` with ``o_p × t_p = n_p``; then the hand pose in O is

    R_OH = [o_p  t_p  n_p] · Rz(θ),     p_OH = r_p − h · n_p

with h the palm offset. With a standoff d ≥ 0 the palm plane stands off the surface along the
normal: ``p_OH = r_p − (h + d) · n_p``, and the palm touches the object only at d = 0. Each
placement family is a grid over named parameters (θ, then the standoff if any, last).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from grasp_cli.arrays import FloatArray, IntArray
from grasp_cli.geometry.hull_faces import Faces
from grasp_cli.geometry.transforms import matrix_about_z, unit


@dataclass(frozen=True)
class Placements:
    """A batch of P palm placements and the named parameters that produced them."""

    names: tuple[str, ...]
    values: FloatArray  # (P, len(names))
    point: FloatArray  # (P, 3) palm contact r_p
    normal: FloatArray  # (P, 3) inward normal n_p
    o: FloatArray  # (P, 3)
    t: FloatArray  # (P, 3)
    theta: FloatArray  # (P,)
    family: str = ""
    part: str = ""  # the object part the palm rests on
    standoff: FloatArray | None = None  # (P,) palm plane to the surface along n_p; None: all 0
    #: where a table thinned near-uniform directions: (kept, of a Fibonacci sphere of so many)
    thinned: tuple[int, int] | None = None

    def __len__(self) -> int:
        return len(self.theta)

    @property
    def distances(self) -> FloatArray:
        """The standoff of every placement. (P,)"""
        return np.zeros(len(self)) if self.standoff is None else self.standoff

    def take(self, rows: IntArray) -> Placements:
        """The placements ``rows`` (k,) of this batch, in that order."""
        return replace(
            self,
            values=self.values[rows],
            point=self.point[rows],
            normal=self.normal[rows],
            o=self.o[rows],
            t=self.t[rows],
            theta=self.theta[rows],
            standoff=None if self.standoff is None else self.standoff[rows],
        )

    def hand_poses(self, palm_offset: float) -> tuple[FloatArray, FloatArray]:
        """Hand poses in O. returns : R_OH (P, 3, 3), p_OH (P, 3)"""
        frame = np.stack([self.o, self.t, self.normal], axis=2)  # columns o, t, n
        rotation = frame @ matrix_about_z(self.theta)
        lift = palm_offset + self.distances
        return rotation, self.point - lift[:, None] * self.normal


def with_standoff(placements: Placements, distances: FloatArray, name: str) -> Placements:
    """Every placement at every standoff distance (the distance varies fastest), the distance
    reported as the parameter ``name``. distances : (k,) ≥ 0"""
    k = len(distances)
    rows = np.repeat(np.arange(len(placements)), k)
    d = np.tile(np.asarray(distances, dtype=np.float64), len(placements))
    return replace(
        placements,
        names=(*placements.names, name),
        values=np.column_stack([placements.values[rows], d]),
        point=placements.point[rows],
        normal=placements.normal[rows],
        o=placements.o[rows],
        t=placements.t[rows],
        theta=placements.theta[rows],
        standoff=d,
    )


def _grid(*axes: FloatArray) -> list[FloatArray]:
    """All combinations, the first axis outermost. returns : one (P,) array per axis"""
    return [g.ravel() for g in np.meshgrid(*axes, indexing="ij")]


def sphere_latlong(
    center: FloatArray,
    rotation: FloatArray,
    radius: float,
    latitudes: FloatArray,
    longitudes: FloatArray,
    thetas: FloatArray,
    names: tuple[str, str, str],
    part: str = "",
) -> Placements:
    """Palm on a sphere at latitude φ and longitude ψ (in the sphere part's frame).

    ``r_p = c + R (cos φ cos ψ, cos φ sin ψ, sin φ)``, ``n_p`` toward the centre,
    ``o_p = (−sin φ cos ψ, −sin φ sin ψ, cos φ)`` (north), ``t_p = (−sin ψ, cos ψ, 0)`` (east):
    the placement by outward normal of a sphere, on the grid of all (φ, ψ).
    """
    phi, psi = _grid(latitudes, longitudes)
    out = outward_normal(lambda u: center + radius * u, phi, psi, thetas, names, part, rotation)
    return replace(out, family="sphere")


def _latlong_frames(phi: FloatArray, psi: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Unit radial, north and east vectors at latitudes φ and longitudes ψ. -> 3 × (n, 3)"""
    cp, sp, cs, ss = np.cos(phi), np.sin(phi), np.cos(psi), np.sin(psi)
    radial = np.stack([cp * cs, cp * ss, sp], axis=1)
    north = np.stack([-sp * cs, -sp * ss, cp], axis=1)
    east = np.stack([-ss, cs, np.zeros_like(psi)], axis=1)
    return radial, north, east


def outward_normal(
    support_point: Callable[[FloatArray], FloatArray],
    latitudes: FloatArray,
    longitudes: FloatArray,
    thetas: FloatArray,
    names: tuple[str, str, str],
    part: str = "",
    rotation: FloatArray | None = None,
) -> Placements:
    """Palm on any convex part (or the hull of a union): where its outward normal points along
    u(φ, ψ) = (cos φ cos ψ, cos φ sin ψ, sin φ), the palm plane touches it at the support point.

    ``r_p = x*(u)``, ``n_p = −u``, tangents north and east of u as on a sphere. The directions
    (``latitudes[i]``, ``longitudes[i]``) come in pairs, in the frame ``rotation`` (default: O's);
    every θ is used with each.
    """
    pair, theta = _grid(np.arange(len(latitudes), dtype=np.float64), thetas)
    rows = pair.astype(np.intp)
    return outward_normal_at(support_point, latitudes[rows], longitudes[rows], theta, names,
                             part, rotation)  # fmt: skip


def outward_normal_at(
    support_point: Callable[[FloatArray], FloatArray],
    phi: FloatArray,
    psi: FloatArray,
    theta: FloatArray,
    names: tuple[str, str, str],
    part: str = "",
    rotation: FloatArray | None = None,
) -> Placements:
    """The placements of :func:`outward_normal` one per row: at direction (``phi[i]``,
    ``psi[i]``) and turn ``theta[i]``. phi, psi, theta : (P,)"""
    turn = np.eye(3) if rotation is None else rotation
    radial, north, east = (v @ turn.T for v in _latlong_frames(phi, psi))
    return Placements(
        names=names,
        values=np.stack([phi, psi, theta], axis=1),
        point=support_point(radial),
        normal=-radial,
        o=north,
        t=east,
        theta=theta,
        family="normal",
        part=part,
    )


def face_placements(
    faces: Faces, thetas: FloatArray, names: tuple[str, str, str], part: str = ""
) -> Placements:
    """Palm over the middle of each flat face of a hull, facing it, θ measured from the face's
    long axis: lined up with a box. Reported like :func:`outward_normal`'s, by the latitude and
    longitude of the face's outward normal and θ."""
    pair, theta = _grid(np.arange(len(faces.areas), dtype=np.float64), thetas)
    rows = pair.astype(np.intp)
    radial, o = faces.normals[rows], faces.axes[rows]
    lat = np.arcsin(np.clip(radial[:, 2], -1.0, 1.0))
    lon = np.mod(np.arctan2(radial[:, 1], radial[:, 0]), 2 * np.pi)
    return Placements(
        names=names,
        values=np.stack([lat, lon, theta], axis=1),
        point=faces.centres[rows],
        normal=-radial,
        o=o,
        t=np.cross(-radial, o),
        theta=theta,
        family="normal",
        part=part,
    )


def joined(first: Placements, second: Placements) -> Placements:
    """Two batches of placements with the same parameters, one after the other."""

    def both(a: FloatArray | None, b: FloatArray | None) -> FloatArray | None:
        return None if a is None or b is None else np.concatenate([a, b])

    return replace(
        first,
        values=np.concatenate([first.values, second.values]),
        point=np.concatenate([first.point, second.point]),
        normal=np.concatenate([first.normal, second.normal]),
        o=np.concatenate([first.o, second.o]),
        t=np.concatenate([first.t, second.t]),
        theta=np.concatenate([first.theta, second.theta]),
        standoff=both(first.standoff, second.standoff),
    )


def near_uniform_directions(count: int) -> tuple[FloatArray, FloatArray]:
    """Latitudes and longitudes of ``count`` near-uniform directions (a Fibonacci sphere)."""
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    return np.arcsin(z), np.mod(np.pi * (1.0 + 5.0**0.5) * i, 2 * np.pi)


def plane_polar(
    origin: FloatArray,
    outward: FloatArray,
    x_axis: FloatArray,
    radii: FloatArray,
    angles: FloatArray,
    thetas: FloatArray,
    names: tuple[str, str, str],
    part: str = "",
) -> Placements:
    """Palm on a plane at polar radius ϱ and angle ψ about ``origin``.

    With u the outward normal, x the in-plane axis of ψ = 0 and y = u × x:
    ``r_p = origin + ϱ (cos ψ x + sin ψ y)``, ``n_p = −u``, ``o_p = y``, ``t_p = x``.
    """
    u = unit(np.asarray(outward, dtype=np.float64))
    x = unit(x_axis - (x_axis @ u) * u)
    y = np.cross(u, x)
    rho, psi, theta = _grid(radii, angles, thetas)
    point = origin + rho[:, None] * (np.cos(psi)[:, None] * x + np.sin(psi)[:, None] * y)
    p = len(theta)
    return Placements(
        names=names,
        values=np.stack([rho, psi, theta], axis=1),
        point=point,
        normal=np.tile(-u, (p, 1)),
        o=np.tile(y, (p, 1)),
        t=np.tile(x, (p, 1)),
        theta=theta,
        family="plane",
        part=part,
    )
