"""What touches: the combinations of finger roots (and idle fingers) that make a grasp.

Under the paper's rule every finger's tip touches, so a grasp takes one root of each finger. A
hand's :class:`~grasp_cli.hand.chains.TouchRule` may let fingers touch nothing. Such a finger
stands *idle*: ``closed``, it closed from β_lo to β_hi and met nothing on the way, so it may be
idle only at a placement where its tip clears the object at every joint sample of its range
(the bracketing grid's sign: no root there at all); ``open``, it stays at β_lo, where its tip
must clear the object. A grasp then takes, per finger, one of its roots or (where allowed)
:data:`IDLE`, with at least ``at_least`` contacts (touching fingers and the palm), every
required finger touching and at least one finger touching. An idle finger's β enters the
coupling like any other (coupled fingers move together: one that stops at a contact stops the
others), and its links, its tip among them, are checked against the object and the other
fingers as any link is (hand/collision.py).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Sequence

import numpy as np

from grasp_cli.arrays import BoolArray, FloatArray, IntArray
from grasp_cli.geometry.union import UnionObject
from grasp_cli.hand.chains import Finger, TouchRule

#: a combination's entry for a finger that touches nothing
IDLE = -1


def idle_placements(rule: TouchRule, grid: FloatArray) -> BoolArray:
    """Where a finger may stand idle, from ρ on its bracketing grid (P, G) -> (P,)"""
    if rule.every_finger:
        return np.zeros(len(grid), dtype=bool)
    if rule.idle == "closed":
        return np.asarray(np.all(grid > 0.0, axis=1))
    return np.asarray(grid[:, 0] > 0.0)


def combinations(
    rule: TouchRule, options: Sequence[IntArray], idle: Sequence[bool], palm: bool
) -> Iterator[tuple[int, ...]]:
    """Every combination at one placement that meets the rule: per finger the index of one of
    its roots (``options[k]``) or :data:`IDLE` where ``idle[k]``; ``palm``: the palm touches."""
    choices = [
        [*map(int, o), *([IDLE] if may_idle and not rule.every_finger else [])]
        for o, may_idle in zip(options, idle, strict=True)
    ]
    at_least = len(choices) if rule.at_least is None else rule.at_least
    for combo in itertools.product(*choices):
        touching = sum(1 for c in combo if c != IDLE)
        if touching == 0 or touching + int(palm) < at_least:
            continue
        if any(combo[k] == IDLE for k in rule.required):
            continue
        yield combo


def may_form(
    rule: TouchRule, has_root: Sequence[BoolArray], idle: Sequence[BoolArray], palm: BoolArray
) -> BoolArray:
    """Placements where some combination could meet the rule, before settling or the
    coupling: per finger (P,) whether it has a root and whether it may stand idle; palm (P,)"""
    if rule.every_finger:
        return np.asarray(np.logical_and.reduce(list(has_root)))
    roots = np.sum(list(has_root), axis=0)
    possible = np.all([r | i for r, i in zip(has_root, idle, strict=True)], axis=0)
    required = np.ones(len(palm), dtype=bool)
    for k in rule.required:
        required &= has_root[k]
    at_least = rule.at_least or 0
    return np.asarray(possible & required & (roots >= 1) & (roots + palm >= at_least))


def stands(combo: tuple[int, ...], rule: TouchRule) -> tuple[str, ...]:
    """Each finger's state in a grasp: ``touch``, or where it stands idle (``closed``/``open``)."""
    return tuple("touch" if c != IDLE else rule.idle for c in combo)


def idle_clear(
    obj: UnionObject,
    rule: TouchRule,
    finger: Finger,
    rotation: FloatArray,
    position: FloatArray,
    samples: int,
) -> BoolArray:
    """Whether an idle finger still touches nothing at n hand poses: its tip clears the object
    at β_lo (``open``), or at every one of ``samples`` joint samples of its range (``closed``:
    it closes that far without meeting the object), as the search decides it.
    rotation (n, 3, 3), position (n, 3) -> (n,)"""
    grid = np.linspace(finger.beta_lo, finger.beta_hi, samples)
    if rule.idle == "open":
        grid = grid[:1]
    n, g = len(position), len(grid)
    link_rot, link_pos = finger.link_poses(grid)  # (G, 3, 3), (G, 3)
    tip_rot = np.einsum("nij,gjk->ngik", rotation, link_rot).reshape(-1, 3, 3)
    tip_pos = (position[:, None] + np.einsum("nij,gj->ngi", rotation, link_pos)).reshape(-1, 3)
    rho = obj.tip_distance(finger.tip_shape, tip_rot, tip_pos, cutoff=0.0, sign_only=True)[0]
    return np.asarray(np.all(rho.reshape(n, g) > 0.0, axis=1))
