"""Placements refined around the grasps that carry a task (``search.refine``).

An outward_normal placement is its palm direction u (latitude φ, longitude ψ), the turn θ
about the normal and, where the family has one, the standoff d. Its neighbours at angle α are

    u_k = cos α · u + sin α · (cos(2πk/n) · north + sin(2πk/n) · east),   k = 0 … n−1

(at the same θ and d: u turned by α toward n points around it), and u at θ − α and θ + α. Each
is a placement of the family's own kind (the palm plane touches the object's hull where its
outward normal is u_k), so it is rebuilt from its values alone, as a grid's placement is.
Neighbours already planned (the grid's, an earlier round's, another neighbour's) are left out.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from grasp_cli.arrays import FloatArray, IntArray
from grasp_cli.geometry.union import UnionObject
from grasp_cli.search.placement import Placements, outward_normal_at

#: values that agree to this many decimals are the same placement (radians and lengths)
KEY_DECIMALS = 9


@dataclass(frozen=True)
class Refine:
    """How the planner refines (the scenario's ``search.refine``)."""

    rounds: int
    angle: float  # rad, the first round's
    directions: int
    quality: float
    tasks: tuple[str, ...]  # () : every task planned
    placements: int  # new placements a round at most


def refinable(family: Placements) -> bool:
    """Whether a family's placements are outward_normal ones, by latitude, longitude and θ
    (and a standoff): the kind that has neighbours."""
    return family.family == "normal" and len(family.names) in (3, 4)


def part_indices(owners: tuple[str, ...], part: str) -> list[int] | None:
    """The convex parts a family's palm rests on (None: the whole object)."""
    return [i for i, owner in enumerate(owners) if owner == part] if part else None


def placements_at(
    obj: UnionObject, owners: tuple[str, ...], family: Placements, values: FloatArray
) -> Placements:
    """The placements of ``family``'s kind at ``values`` (k, len(family.names)): latitude,
    longitude, θ (and the standoff), one placement per row, in order."""
    indices = part_indices(owners, family.part)
    v = np.asarray(values, dtype=np.float64).reshape(-1, len(family.names))
    out = outward_normal_at(lambda z: obj.support_point(z, indices), v[:, 0], v[:, 1], v[:, 2],
                            (family.names[0], family.names[1], family.names[2]),
                            family.part)  # fmt: skip
    if len(family.names) == 4:
        out = replace(out, names=family.names, values=v.copy(), standoff=v[:, 3].copy())
    return out


def neighbour_values(values: FloatArray, angle: float, directions: int) -> FloatArray:
    """The neighbours of placements ``values`` (k, 3 or 4) at ``angle``: ``directions`` turned
    palm directions, then θ − α and θ + α, per placement in order. returns : (k·(n+2), 3 or 4)"""
    lat, lon = values[:, 0], values[:, 1]
    cl, sl, co, so = np.cos(lat), np.sin(lat), np.cos(lon), np.sin(lon)
    u = np.stack([cl * co, cl * so, sl], axis=1)
    north = np.stack([-sl * co, -sl * so, cl], axis=1)
    east = np.stack([-so, co, np.zeros_like(lon)], axis=1)
    phi = 2.0 * np.pi * np.arange(directions) / directions
    ring = (np.cos(angle) * u[:, None]
            + np.sin(angle) * (np.cos(phi)[None, :, None] * north[:, None]
                               + np.sin(phi)[None, :, None] * east[:, None]))  # fmt: skip
    ring /= np.linalg.norm(ring, axis=2, keepdims=True)
    ring_lat = np.arcsin(np.clip(ring[..., 2], -1.0, 1.0))
    ring_lon = np.mod(np.arctan2(ring[..., 1], ring[..., 0]), 2.0 * np.pi)
    k, n = len(values), directions
    out = np.repeat(values[:, None, :], n + 2, axis=1).copy()
    out[:, :n, 0], out[:, :n, 1] = ring_lat, ring_lon
    out[:, n, 2] = values[:, 2] - angle
    out[:, n + 1, 2] = values[:, 2] + angle
    out[:, :, 2] = np.mod(out[:, :, 2], 2.0 * np.pi)
    return out.reshape(k * (n + 2), values.shape[1])


def keys(values: FloatArray) -> list[tuple[float, ...]]:
    """One key per placement (k, 3 or 4): a direction, a turn (mod 2π) and a standoff that
    agree to :data:`KEY_DECIMALS` decimals are one placement. At a pole every longitude is."""
    v = np.asarray(values, dtype=np.float64).copy()
    v[:, 2] = np.mod(v[:, 2], 2.0 * np.pi)
    pole = np.abs(np.abs(v[:, 0]) - np.pi / 2) < 10.0**-KEY_DECIMALS
    v[pole, 1] = 0.0
    r = np.round(v, KEY_DECIMALS) + 0.0  # -0.0 and 0.0 are one key
    two_pi = round(2.0 * np.pi, KEY_DECIMALS)
    r[:, 1:3][r[:, 1:3] == two_pi] = 0.0
    return [tuple(row) for row in r.tolist()]


def new_neighbours(
    values: FloatArray,
    rows: IntArray,
    angle: float,
    directions: int,
    seen: set[tuple[float, ...]],
    limit: int | None = None,
) -> FloatArray:
    """The neighbours of placements ``rows`` of a family (values (P, 3 or 4)) that are not in
    ``seen``, each once, in order, the first ``limit`` of them; ``seen`` takes them in.
    returns : (k, 3 or 4)"""
    candidates = neighbour_values(values[rows], angle, directions)
    keep: list[int] = []
    for i, key in enumerate(keys(candidates)):
        if limit is not None and len(keep) >= limit:
            break
        if key not in seen:
            seen.add(key)
            keep.append(i)
    return candidates[np.array(keep, dtype=np.intp)]
