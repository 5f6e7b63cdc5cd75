"""What a URDF hand is made of, found from its geometry: the fingers, what each joint does, the
palm and a hand frame (``grasp hand``; ``grasp init`` writes it as a scenario).

The rules, in the order they run (lengths are the URDF's, angles in radians):

- **Root.** Without ``--root``, the hand is the lowest link above every fingertip. When that
  link carries two groups of two or more fingertips each (two hands), a root must be named.
- **Fingers.** A fingertip is a link with collision geometry below the root, reached through at
  least one moving joint, with no collision geometry below it; its finger is the chain of joints
  from the root to it. Two tips whose chains end in the same moving joint are one finger (the
  farther tip is kept).
- **Rest.** Every joint rests at 0, moved into its limits.
- **Joint roles.** A joint on two fingers' chains is *shared* and held at rest. A joint with a
  ``<mimic>`` follows its leader, as the URDF says. Of a finger's own joints, those that *close*
  it are the revolute joints whose axis (at rest, in the root frame) lies within 30° of its last
  revolute joint's, or its last prismatic joint when it has no revolute one; the others are
  *held*. A finger whose only joint mimics another finger's closing joint is driven by it too,
  and the mimic becomes a coupling between the two fingers' β.
- **Closing stroke.** β = 0 is the rest pose (a prismatic finger: fully open). The closing
  joints move together, each with a gain of ± its room (from its start to its limit, the way it
  turns) over the largest room, so every closing joint meets its limit at the end of the
  stroke, where β is the largest room (less, if a joint that mimics one of them would pass its
  own limit first). The sign is the one that moves the tip toward the palm's
  normal: forward along it and toward the line through the grasp along it, over the first 10 %
  of the stroke (the first guess, before the normal is known: the way with more room; a
  prismatic finger: toward the other fingertips).
- **Opposition.** With three or more fingers, the *thumb* is the finger whose closing axis lies
  more than 30° from the other fingers' mean axis while theirs agree within 15°. Its held joints
  are set, on a grid of five values each over their limits, where the thumb's tip passes nearest
  to the other fingertips' mean as all fingers close together. When the open thumb's tip then
  stands in front of the palm face, over the palm (inside its outline along the normal: where
  the object would be), the thumb could not open around an object, so its held joints *turn*
  instead: from rest to their grid values over the thumb's stroke (chosen the same way, on the
  turning path), and the thumb comes in from beside the palm. Other held joints stay at rest.
- **Palm normal.** For 200 directions, balls of three sizes are set against the palm's collision
  geometry (the links rigid with the root; without any, the fingers' first joints) at nine
  places on its face; a fingertip touches a ball when its closing path enters it from outside
  while the open finger's links stay out of it. The normal is the mean of the directions whose
  best ball is touched by the most fingertips, soonest (within 5 % of the stroke), turned to the
  area-weighted mean normal of the palm hull's facets within 45° of it. Signs, opposition and
  normal are found again with the new normal until the signs settle (four rounds at most).
- **Hand frame.** z is the palm normal; x is the fingers' mean direction from their first joint
  to their tip at rest (for a hand whose fingers stand along z: from the thumb, or the first
  finger, toward the others), made normal to z; each is taken as a root axis when within 2° of
  one. The origin is the palm's centre; the palm face is the palm's farthest point along z.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import InputError
from grasp_cli.geometry.support_distance import fibonacci_directions
from grasp_cli.geometry.transforms import tangent_basis
from grasp_cli.hand.chains import Joint, chain_poses
from grasp_cli.hand.urdf import _chain_joints, _Drive, _link_shapes, _moves

log = logging.getLogger(__name__)

#: joints whose axes lie within this angle of a finger's last joint's axis close it
PARALLEL = math.radians(30.0)
#: a finger whose closing axis is this far from the others' mean axis opposes them
OPPOSING = math.radians(30.0)
#: ... provided the others' axes all lie within this angle of their mean
AGREEING = math.radians(15.0)
#: palm facets within this angle of the direction toward the grasp make the palm's face
FACE = math.radians(45.0)
#: palm hull faces of at least this share of its area are the directions tried for the palm
#: normal (a palm without collision geometry: BALL_DIRECTIONS all round)
FACET_SHARE = 0.05
#: directions tried for the palm normal, and the balls set against the palm along each: radii
#: (fractions of the fingertips' farthest reach from the palm) and places on the palm face
#: (fractions of its half-width, along two axes)
BALL_DIRECTIONS = 200
BALL_RADII = (0.2, 0.3, 0.4)
BALL_SHIFTS = (-0.5, 0.0, 0.5)
#: directions whose fingertips touch their ball this much later (a fraction of the stroke) than
#: the best direction's still count toward the mean normal
EARLY = 0.05
#: a proposed axis this close to one of the root frame's axes is taken as that axis
SNAP = math.radians(2.0)
#: values tried per held joint of the thumb
OPPOSITION_GRID = 5
#: closure fractions sampled along each finger's stroke
SWEEP = 11
#: directions at which each collision shape is sampled for the palm and tip points
SHAPE_DIRECTIONS = 48


@dataclass(frozen=True)
class JointRole:
    """One moving joint of the hand and what it does.

    ``role`` is ``closes`` (``q = value + gain · β``), ``turns`` (the thumb's opposition,
    ``q = value + gain · β`` from rest), ``held`` (``q = value``), ``mimics`` (follows
    ``leader``, as its URDF says) or ``shared`` (on several fingers' chains; held at
    ``value``)."""

    name: str
    kind: str
    lower: float
    upper: float
    role: str
    gain: float
    value: float
    leader: str | None = None
    multiplier: float = 1.0
    mimic_offset: float = 0.0
    #: the URDF's effort limit (N for a prismatic joint, N·m for a revolute one); None: not given
    effort: float | None = None


@dataclass(frozen=True)
class FingerAnatomy:
    """A finger: its tip link, the joints on its chain, β's upper bound, whether it opposes."""

    name: str
    tip_link: str
    joints: tuple[JointRole, ...]
    beta_hi: float
    opposes: bool
    reach: float  # how far in front of the palm face the tip gets while closing
    tip_size: float  # the diagonal of the tip's collision geometry's bounding box
    tip_elements: int = 1  # collision elements of the tip link (several: the tip is their hull)
    #: the edge lengths of the tip link's collision box, where that is all it is (a flat pad)
    tip_box: tuple[float, float, float] | None = None

    @property
    def closing(self) -> tuple[JointRole, ...]:
        return tuple(j for j in self.joints if j.role == "closes")


@dataclass(frozen=True)
class HandAnatomy:
    """Everything ``grasp hand`` prints and ``grasp init`` writes."""

    path: Path
    root: str
    tree: tuple[tuple[str, int, str, str], ...]  # (link, depth, joint into it, joint type)
    fingers: tuple[FingerAnatomy, ...]
    palm_links: tuple[str, ...]
    shared: tuple[JointRole, ...]
    T_root_H: FloatArray  # (4, 4) the proposed hand frame in the root link
    palm_offset: float  # hand origin to the palm face along z
    size: float  # the diameter of the hand's collision geometry at rest

    @property
    def rpy(self) -> FloatArray:
        """The hand frame's URDF roll, pitch, yaw in the root link (scipy's, about fixed x, y,
        z; a frame pitched by ±π/2 takes any split of roll and yaw, as here yaw 0). (3,)"""
        import warnings

        from scipy.spatial.transform import Rotation

        with warnings.catch_warnings():  # scipy warns of that split
            warnings.simplefilter("ignore", UserWarning)
            return np.asarray(Rotation.from_matrix(self.T_root_H[:3, :3]).as_euler("xyz"))

    @property
    def normal(self) -> FloatArray:
        """The palm normal in the root link's frame. (3,)"""
        return np.asarray(self.T_root_H[:3, 2])


def analyse(path: Path, root: str | None = None) -> HandAnatomy:
    """The anatomy of the hand in the URDF file ``path`` below ``root`` (found when None)."""
    from grasp_cli.hand.urdf import _Source

    src = _Source(path, {})
    chosen = _root(src, root)
    tips = _tips(src, chosen)
    if not tips:
        raise InputError(
            f"{path}: no finger found below link {chosen!r}: a finger is a chain of moving "
            "(revolute, continuous or prismatic) joints from the root to a link with collision "
            "geometry; give the hand's palm link with --root, or add <collision> elements to "
            "the fingertip links"
        )
    return _Anatomist(src, chosen, tips).anatomy()


def _root(src: Any, root: str | None) -> str:
    """The named root (checked), else the lowest link above every fingertip."""
    if root is not None:
        if root not in src.links:
            import difflib

            close = difflib.get_close_matches(root, sorted(src.links), n=3)
            hint = f"; did you mean {' or '.join(map(repr, close))}?" if close else ""
            raise InputError(f"{src.path}: --root {root!r} is not a link of the URDF{hint}")
        return root
    children = {j.child for j in src.robot.joints}
    bases = [name for name in src.links if name not in children]
    if len(bases) != 1:
        raise InputError(
            f"{src.path}: the URDF has {len(bases)} links without a parent joint "
            f"({', '.join(bases[:5])}); name the hand's palm link with --root"
        )
    tips = _tips(src, bases[0])
    if not tips:
        return str(bases[0])
    chains = [[bases[0]] + [j.child for j in src.chain(bases[0], t)] for t in tips]
    lowest = _lowest_common(src, str(bases[0]), tips)
    groups: dict[str, list[str]] = {}
    for chain, tip in zip(chains, tips, strict=True):
        below = chain[chain.index(lowest) + 1] if chain[-1] != lowest else tip
        groups.setdefault(below, []).append(tip)
    hands = [g for g in groups.values() if len(g) >= 2]
    if len(hands) >= 2:
        roots = [_lowest_common(src, lowest, g) for g in hands]
        raise InputError(
            f"{src.path}: link {lowest!r} carries {len(hands)} groups of fingers, as a robot "
            f"with several hands does; name one hand's palm link with --root (candidates: "
            f"{', '.join(map(repr, roots))})"
        )
    return str(lowest)


def _lowest_common(src: Any, top: str, tips: list[str]) -> str:
    """The lowest link below ``top`` above every one of ``tips``."""
    chains = [[top] + [j.child for j in src.chain(top, t)] for t in tips]
    out = top
    for depth in range(1, min(len(c) for c in chains)):
        if len({c[depth] for c in chains}) != 1:
            break
        out = chains[0][depth]
    return out


def _tips(src: Any, root: str) -> list[str]:
    """Fingertip links below ``root``: collision geometry, a moving joint above, none below."""
    below = src.below(root)
    solid = {link for link in below if src.links[link].collisions}
    tips = []
    for link in below:
        if link not in solid or not any(_moves(j) for j in src.chain(root, link)):
            continue
        if any(other in solid for other in src.below(link) if other != link):
            continue
        tips.append(link)
    last: dict[str, str] = {}
    for link in tips:  # parents first: a later tip on the same last joint is farther
        moving = [j.name for j in src.chain(root, link) if _moves(j)]
        last[moving[-1]] = link
    return [t for t in tips if t in last.values()]


def _rest(joint: Any) -> float:
    lower, upper = _limits(joint)
    return float(min(max(0.0, lower), upper))


def _effort(joint: Any) -> float | None:
    """The joint's ``<limit effort>`` where it is a positive number, else None."""
    effort = getattr(joint.limit, "effort", None) if joint.limit is not None else None
    return float(effort) if effort is not None and math.isfinite(effort) and effort > 0 else None


def _limits(joint: Any) -> tuple[float, float]:
    limit = joint.limit
    if str(joint.type) == "continuous" or limit is None:
        return -math.pi, math.pi
    lower = -math.inf if limit.lower is None else float(limit.lower)
    upper = math.inf if limit.upper is None else float(limit.upper)
    return lower, upper


class _Anatomist:
    """Works out the anatomy of one hand (see the module's rules)."""

    def __init__(self, src: Any, root: str, tips: list[str]) -> None:
        self.src, self.root, self.tips = src, root, tips
        self.chains = [src.chain(root, t) for t in tips]
        self.moving = [[j for j in chain if _moves(j)] for chain in self.chains]
        counts: dict[str, int] = {}
        for joints in self.moving:
            for j in joints:
                counts[j.name] = counts.get(j.name, 0) + 1
        self.shared = {name for name, n in counts.items() if n > 1}
        hand_joints = [j for j in src.robot.joints if j.child in set(src.below(root))]
        self.q = {j.name: _rest(j) for j in hand_joints if _moves(j)}
        self._sampled: dict[str, FloatArray] = {}
        self.tip_points = [self._points(t).mean(axis=0) for t in tips]
        palm = [
            link
            for link in src.below(root)
            if src.links[link].collisions and not any(_moves(j) for j in src.chain(root, link))
        ]
        self.palm_links = tuple(palm)
        self.palm = (
            np.vstack([self._placed_points(link, self.q) for link in palm]) if palm else None
        )

    # -- geometry at given joint values -----------------------------------------------------

    def _points(self, link: str) -> FloatArray:
        """Sample points of a link's collision geometry in its own frame, once per link (its
        meshes are read from their files). (k, 3)"""
        if link not in self._sampled:
            dirs = fibonacci_directions(SHAPE_DIRECTIONS)
            shapes = _link_shapes(self.src, link, link)
            self._sampled[link] = np.vstack([s.support_point(dirs) for s in shapes])
        return self._sampled[link]

    def _chain(
        self, index: int, gains: dict[str, float], values: dict[str, float]
    ) -> tuple[Joint, ...]:
        """Finger ``index``'s chain in the root frame with ``q = values + gains · β``; mimic
        joints follow their leaders."""
        drives = {}
        for j in self.moving[index]:
            leader = j.mimic.joint if j.mimic is not None and j.name not in gains else None
            if leader is not None and leader in values:
                m = 1.0 if j.mimic.multiplier is None else float(j.mimic.multiplier)
                o = 0.0 if j.mimic.offset is None else float(j.mimic.offset)
                drives[j.name] = _Drive(0, m * gains.get(leader, 0.0), m * values[leader] + o)
            else:
                drives[j.name] = _Drive(0, gains.get(j.name, 0.0), values[j.name])
        return _chain_joints(self.src, self.chains[index], drives, np.eye(4))

    def _placed_points(self, link: str, values: dict[str, float]) -> FloatArray:
        chain = self.src.chain(self.root, link)
        drives = {j.name: _Drive(0, 0.0, values[j.name]) for j in chain if _moves(j)}
        rot, pos = chain_poses(_chain_joints(self.src, chain, drives, np.eye(4)), np.zeros(1))
        return np.asarray(self._points(link) @ rot[0].T + pos[0])

    def _tip_path(
        self, index: int, gains: dict[str, float], values: dict[str, float], beta: FloatArray
    ) -> FloatArray:
        """The tip point of finger ``index`` along β. beta : (n,) -> (n, 3)"""
        rot, pos = chain_poses(self._chain(index, gains, values), beta)
        return np.asarray(pos + rot @ self.tip_points[index])

    def _axes(self, index: int) -> dict[str, tuple[FloatArray, FloatArray]]:
        """Each moving joint's axis and position in the root frame at rest."""
        joints = self._chain(index, {}, self.q)
        out = {}
        for k, joint in enumerate(joints):
            if joint.kind == "fixed":
                continue
            rot, pos = chain_poses(joints[:k], np.zeros(1))
            axis = rot[0] @ joint.origin_rotation @ joint.axis
            out[joint.name] = (axis, pos[0] + rot[0] @ joint.origin_position)
        return out

    # -- the rules ----------------------------------------------------------------------------

    def anatomy(self) -> HandAnatomy:
        roles = [self._roles(i) for i in range(len(self.tips))]
        axes = [self._closing_axis(i, roles[i]) for i in range(len(self.tips))]
        thumb = self._thumb(axes)
        signs = [self._first_sign(i, roles[i]) for i in range(len(self.tips))]
        first = signs
        for sweep in (False, True):
            signs = first
            normal = np.zeros(3)
            for _ in range(4):
                gains, values, his = self._synergies(roles, signs)
                if thumb is not None:
                    values = self._oppose(thumb, roles, gains, values, his, sweep)
                normal, centre = self._normal(gains, values, his)
                new = [
                    self._closing_sign(i, roles[i], normal, centre) for i in range(len(self.tips))
                ]
                if new == signs:
                    break
                signs = new
            if thumb is None or sweep or not self._over_palm(thumb, gains, values, normal):
                break
        return self._result(roles, gains, values, his, thumb, normal)

    def _roles(self, index: int) -> dict[str, str]:
        axes = self._axes(index)
        own = [j for j in self.moving[index] if j.name not in self.shared]
        driven = [j for j in own if j.mimic is None or j.mimic.joint not in self.q]
        revolute = [j for j in driven if str(j.type) != "prismatic"]
        roles = {j.name: "shared" for j in self.moving[index] if j.name in self.shared}
        for j in own:
            roles[j.name] = "mimics" if j not in driven else "held"
        if revolute:
            last = axes[revolute[-1].name][0]
            for j in revolute:
                if abs(float(axes[j.name][0] @ last)) >= math.cos(PARALLEL):
                    roles[j.name] = "closes"
        elif driven:
            prismatic = [j for j in driven if str(j.type) == "prismatic"]
            roles[prismatic[-1].name] = "closes"
        if "closes" not in roles.values():  # it follows another finger's closing joint
            across = [j for j in own if j not in driven
                      and j.mimic.joint not in {k.name for k in own}]  # fmt: skip
            if across:
                roles[across[-1].name] = "closes"
        if "closes" not in roles.values():
            raise InputError(
                f"{self.src.path}: the finger ending at link {self.tips[index]!r} has no joint "
                "of its own that could close it (its joints are shared with other fingers or "
                "mimic joints outside the hand); give the hand's palm link with --root"
            )
        return roles

    def _closing_axis(self, index: int, roles: dict[str, str]) -> FloatArray:
        axes = self._axes(index)
        closing = [name for name, role in roles.items() if role == "closes"]
        return np.asarray(axes[closing[-1]][0])

    def _thumb(self, axes: list[FloatArray]) -> int | None:
        """The finger whose closing axis is more than 30° from the others' mean axis, the
        others' axes all lying within 15° of that mean (None: no such finger)."""
        if len(axes) < 3:
            return None
        for i, axis in enumerate(axes):
            others = [a for k, a in enumerate(axes) if k != i]
            aligned = [a if a @ others[0] >= 0 else -a for a in others]
            mean = np.sum(aligned, axis=0)
            if np.linalg.norm(mean) == 0:
                continue
            mean = mean / np.linalg.norm(mean)
            if all(_angle(a, mean) <= AGREEING for a in aligned) and _angle(axis, mean) > OPPOSING:
                return i
        return None

    def _relative(self, index: int, roles: dict[str, str]) -> dict[str, float]:
        """Each closing joint's sign relative to the finger's last closing joint."""
        axes = self._axes(index)
        closing = [name for name, role in roles.items() if role == "closes"]
        last = axes[closing[-1]][0]
        return {name: 1.0 if float(axes[name][0] @ last) >= 0 else -1.0 for name in closing}

    def _stroke(
        self, index: int, roles: dict[str, str], sign: float
    ) -> tuple[dict[str, float], dict[str, float], float]:
        """The closing stroke with this sign: each closing joint's gain and start, and β's upper
        bound. Every closing joint meets its limit at the end of the stroke: its gain is its
        room over the largest room (both rounded toward zero, so no joint passes a limit)."""
        opens, rooms = {}, {}
        for name, rel in self._relative(index, roles).items():
            joint = self.src.joints[name]
            lower, upper = _limits(joint)
            opens[name] = self._open(joint, rel * sign)
            rooms[name] = (
                upper - opens[name] if rel * sign > 0 else opens[name] - lower,
                rel * sign,
            )
        largest = max(room for room, _ in rooms.values())
        if not math.isfinite(largest) or largest <= 0:
            return {name: 0.0 for name in rooms}, opens, 0.0
        gains = {
            name: direction * _down(room / largest) for name, (room, direction) in rooms.items()
        }
        return gains, opens, _down(min(largest, self._mimic_room(index, roles, gains, opens)))

    def _mimic_room(
        self, index: int, roles: dict[str, str], gains: dict[str, float], opens: dict[str, float]
    ) -> float:
        """How far β can go before a joint that mimics a closing joint meets its own limit."""
        room = math.inf
        for joint in self.moving[index]:
            if roles.get(joint.name) != "mimics" or joint.mimic.joint not in gains:
                continue
            m = 1.0 if joint.mimic.multiplier is None else float(joint.mimic.multiplier)
            o = 0.0 if joint.mimic.offset is None else float(joint.mimic.offset)
            start, rate = m * opens[joint.mimic.joint] + o, m * gains[joint.mimic.joint]
            lower, upper = _limits(joint)
            if rate > 0:
                room = min(room, (upper - start) / rate)
            elif rate < 0:
                room = min(room, (start - lower) / -rate)
        return max(room, 0.0)

    def _open(self, joint: Any, direction: float) -> float:
        """Where a closing joint starts: at rest (a prismatic joint: at its opening limit)."""
        if str(joint.type) != "prismatic":
            return self.q[joint.name]
        lower, upper = _limits(joint)
        return lower if direction > 0 else upper

    def _first_sign(self, index: int, roles: dict[str, str]) -> float:
        """The first guess at the closing sign: revolute fingers bend the way their closing
        joints have more room; a prismatic finger moves toward the other fingertips."""
        relative = self._relative(index, roles)
        name = next(iter(relative))
        if str(self.src.joints[name].type) == "prismatic" and len(self.tips) > 1:
            axis, _ = self._axes(index)[name]
            tips = [self._tip_path(i, {}, self.q, np.zeros(1))[0] for i in range(len(self.tips))]
            others = np.mean([p for i, p in enumerate(tips) if i != index], axis=0)
            return 1.0 if float(axis @ (others - tips[index])) * relative[name] >= 0 else -1.0
        up, down = (self._stroke(index, roles, sign)[2] for sign in (1.0, -1.0))
        return 1.0 if up >= down else -1.0

    def _synergies(
        self, roles: list[dict[str, str]], signs: list[float]
    ) -> tuple[dict[str, float], dict[str, float], list[float]]:
        gains: dict[str, float] = {}
        values = dict(self.q)
        his = []
        for i, (r, s) in enumerate(zip(roles, signs, strict=True)):
            g, opens, hi = self._stroke(i, r, s)
            gains.update(g)
            values.update(opens)
            his.append(hi)
        return gains, values, his

    def _normal(
        self, gains: dict[str, float], values: dict[str, float], his: list[float]
    ) -> tuple[FloatArray, FloatArray]:
        """The palm normal and the centre of the ball that decided it (both in the root frame):
        the mean of the directions in which a ball set against the palm is touched by the most
        fingertips as they close, turned to the palm face that looks that way."""
        t = np.linspace(0.0, 1.0, 4 * SWEEP)
        paths = np.array(
            [self._tip_path(i, gains, values, t * his[i]) for i in range(len(self.tips))]
        )
        rest = [self._finger_points(i, values) for i in range(len(self.tips))]
        palm = self.palm if self.palm is not None else np.array([
            next(iter(self._axes(i).values()))[1] for i in range(len(self.tips))])  # fmt: skip
        extent = float(np.max(np.linalg.norm(paths.reshape(-1, 3) - palm.mean(axis=0), axis=1)))
        reach = np.array([self._tip_radius(i) for i in range(len(self.tips))])
        scored = [(c, *_best_ball(c, palm, paths, rest, extent, reach)) for c in self._candidates()]
        best = max(score for _, score, _ in scored)
        chosen = [
            c for c, score, _ in scored if score[0] == best[0] and score[1] >= best[1] - EARLY
        ]
        centres = [centre for _, score, centre in scored
                   if score[0] == best[0] and score[1] >= best[1] - EARLY]  # fmt: skip
        if best[0] == 0:
            raise InputError(
                f"{self.src.path}: no ball set against the palm is touched by any fingertip "
                "as the fingers close, so the palm's normal cannot be found; write the hand "
                "section by hand (docs/scenario.md)"
            )
        mean = np.sum(chosen, axis=0)
        toward = mean / np.linalg.norm(mean) if np.linalg.norm(mean) > 0 else chosen[0]
        face = toward if self.palm is None else self._face(toward)
        return np.asarray(face), np.asarray(np.mean(centres, axis=0))

    def _tip_radius(self, index: int) -> float:
        """The largest distance of the tip's collision geometry from its centre."""
        points = self._points(self.tips[index])
        return float(np.max(np.linalg.norm(points - self.tip_points[index], axis=1)))

    def _finger_points(self, index: int, values: dict[str, float]) -> FloatArray:
        """Sample points of every link body that moves with finger ``index``, at β = 0."""
        own = {j.name for j in self.moving[index]} - self.shared
        links = [
            link for link in self.src.below(self.root)
            if self.src.links[link].collisions
            and own & {j.name for j in self.src.chain(self.root, link)}
        ]  # fmt: skip
        return np.vstack([self._placed_points(link, values) for link in links])

    def _candidates(self) -> FloatArray:
        """Directions the palm may face: the outward normals of the palm hull's larger facets
        (5 % of its area or more, one per 5°), else (no palm geometry, or a flat one) 200
        directions all round. (k, 3)"""
        from grasp_cli.geometry.hull_faces import facet_groups
        from grasp_cli.geometry.parts import qhull

        if self.palm is None:
            return fibonacci_directions(BALL_DIRECTIONS)
        try:
            hull = qhull(self.palm)
        except InputError:
            return fibonacci_directions(BALL_DIRECTIONS)
        corners = self.palm[hull.simplices]
        areas = 0.5 * np.linalg.norm(
            np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1
        )
        normals = hull.equations[:, :3]
        # merge facets whose normals agree within 5° (a box's face is two triangles); each face
        # faces along its first (largest) facet's normal
        label = facet_groups(normals, areas)
        order = np.argsort(-areas, kind="stable")
        first = order[np.unique(label[order], return_index=True)[1]]  # by face number
        merged = [(normals[k], float(areas[label == label[k]].sum())) for k in first]
        total = float(areas.sum())
        large = [normal for normal, area in merged if area >= FACET_SHARE * total]
        return np.array(large) if large else fibonacci_directions(BALL_DIRECTIONS)

    def _face(self, toward: FloatArray) -> FloatArray:
        """The area-weighted mean outward normal of the palm hull's facets within 45° of
        ``toward`` (``toward`` itself when none is)."""
        from grasp_cli.geometry.parts import qhull

        assert self.palm is not None
        try:
            hull = qhull(self.palm)
        except InputError:  # a flat palm: its own plane
            return toward
        corners = self.palm[hull.simplices]
        areas = 0.5 * np.linalg.norm(
            np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1
        )
        normals = hull.equations[:, :3]
        near = normals @ toward >= math.cos(FACE)
        if not np.any(near):
            return toward
        mean = (areas[near, None] * normals[near]).sum(axis=0)
        return np.asarray(mean / np.linalg.norm(mean))

    def _closing_sign(
        self, index: int, roles: dict[str, str], normal: FloatArray, centre: FloatArray
    ) -> float:
        best, score = 1.0, -math.inf
        for sign in (1.0, -1.0):
            gains, opens, room = self._stroke(index, roles, sign)
            if room <= 0:
                continue
            step = 0.1 * room
            values = {**self.q, **opens}
            path = self._tip_path(index, gains, values, np.array([0.0, step]))
            forward = float((path[1] - path[0]) @ normal)
            inward = _off_axis(path[0], centre, normal) - _off_axis(path[1], centre, normal)
            if forward + inward > score:
                best, score = sign, forward + inward
        return best

    def _oppose(
        self,
        thumb: int,
        roles: list[dict[str, str]],
        gains: dict[str, float],
        values: dict[str, float],
        his: list[float],
        sweep: bool = False,
    ) -> dict[str, float]:
        """The thumb's held joints set (on a grid over their limits) where its tip passes
        nearest the other fingertips' mean as all fingers close. With ``sweep``, each held joint
        turns instead from rest to its grid value over the thumb's stroke: its gain is written
        into ``gains`` and its rest into the values returned."""
        held = [name for name, role in roles[thumb].items() if role == "held"]
        if not held:
            return values
        grids = []
        for name in held:
            lower, upper = _limits(self.src.joints[name])
            grids.append(np.linspace(lower, upper, OPPOSITION_GRID))
        t = np.linspace(0.0, 1.0, SWEEP)
        others = np.mean(
            [
                self._tip_path(i, gains, values, t * his[i])
                for i in range(len(self.tips))
                if i != thumb
            ],
            axis=0,
        )
        hi = his[thumb]
        best, best_gains, distance = values, dict(gains), math.inf
        for combo in np.array(np.meshgrid(*grids, indexing="ij")).reshape(len(held), -1).T:
            trial, turning = dict(values), dict(gains)
            for name, value in zip(held, map(float, combo), strict=True):
                if sweep and hi > 0:
                    trial[name] = self.q[name]
                    turning[name] = (value - self.q[name]) / hi
                else:
                    trial[name] = value
            path = self._tip_path(thumb, turning, trial, t * hi)
            gap = float(np.min(np.linalg.norm(path - others, axis=1)))
            if gap < distance - 1e-12:
                best, best_gains, distance = trial, turning, gap
        gains.update({name: best_gains[name] for name in held if name in best_gains})
        return best

    def _over_palm(
        self, thumb: int, gains: dict[str, float], values: dict[str, float], normal: FloatArray
    ) -> bool:
        """Whether the open thumb's tip stands in front of the palm face, over the palm (inside
        the outline of its collision geometry seen along the normal): where an object held
        against the palm would be, so the thumb could not open around one."""
        if self.palm is None:
            return False
        from scipy.spatial import Delaunay, QhullError

        tip = self._tip_path(thumb, gains, values, np.zeros(1))[0]
        if float(tip @ normal) <= float(np.max(self.palm @ normal)):
            return False
        u, v = (e[0] for e in tangent_basis(normal[None]))
        plane = np.column_stack([self.palm @ u, self.palm @ v])
        try:
            outline = Delaunay(plane)
        except QhullError:  # a palm seen edge-on along its normal has no outline
            return False
        return bool(outline.find_simplex(np.array([[tip @ u, tip @ v]]))[0] >= 0)

    def _result(
        self,
        roles: list[dict[str, str]],
        gains: dict[str, float],
        values: dict[str, float],
        his: list[float],
        thumb: int | None,
        normal: FloatArray,
    ) -> HandAnatomy:
        normal = _snapped(normal)
        x_axis = _snapped(self._x_axis(gains, values, normal, thumb))
        frame = np.eye(4)
        frame[:3, 0], frame[:3, 1], frame[:3, 2] = x_axis, np.cross(normal, x_axis), normal
        rest_points = self._rest_points(values)
        if self.palm is not None:
            origin = self.palm.mean(axis=0)
            offset = float(np.max((self.palm - origin) @ normal))
        else:  # no palm geometry: the palm face through the fingers' first joints
            bases = np.array([next(iter(self._axes(i).values()))[1] for i in range(len(self.tips))])
            origin, offset = bases.mean(axis=0), 0.0
        frame[:3, 3] = origin
        fingers = []
        for i, tip in enumerate(self.tips):
            path = self._tip_path(i, gains, values, np.linspace(0.0, his[i], SWEEP))
            joints = tuple(self._role(j, roles[i][j.name], gains, values) for j in self.moving[i])
            points = self._points(tip)
            fingers.append(FingerAnatomy(
                name=tip, tip_link=tip, joints=joints, beta_hi=his[i], opposes=i == thumb,
                tip_size=float(np.linalg.norm(np.ptp(points, axis=0))),
                tip_elements=len(self.src.links[tip].collisions),
                tip_box=_box(self.src.links[tip].collisions),
                reach=float(np.max((path - origin) @ normal) - offset),
            ))  # fmt: skip
        shared = tuple(
            self._role(self.src.joints[name], "shared", gains, values)
            for name in sorted(self.shared)
        )
        size = float(np.max(np.linalg.norm(rest_points[:, None] - rest_points[None], axis=2)))
        return HandAnatomy(
            path=self.src.path, root=self.root, tree=self._tree(), fingers=tuple(fingers),
            palm_links=self.palm_links, shared=shared, T_root_H=frame, palm_offset=offset,
            size=size,
        )  # fmt: skip

    def _x_axis(
        self,
        gains: dict[str, float],
        values: dict[str, float],
        normal: FloatArray,
        thumb: int | None,
    ) -> FloatArray:
        along = []
        for i in range(len(self.tips)):
            if i == thumb:
                continue
            base = next(iter(self._axes(i).values()))[1]
            along.append(self._tip_path(i, gains, values, np.zeros(1))[0] - base)
        direction = np.mean(along, axis=0)
        flat = direction - (direction @ normal) * normal
        if np.linalg.norm(flat) < 0.3 * np.linalg.norm(direction):  # fingers stand along z
            bases = np.array([next(iter(self._axes(i).values()))[1] for i in range(len(self.tips))])
            first = thumb if thumb is not None else 0
            rest = np.delete(bases, first, axis=0)
            direction = (rest.mean(axis=0) if len(rest) else bases[first]) - bases[first]
            flat = direction - (direction @ normal) * normal
        if np.linalg.norm(flat) == 0:
            flat = np.eye(3)[int(np.argmin(np.abs(normal)))]
            flat = flat - (flat @ normal) * normal
        return np.asarray(flat / np.linalg.norm(flat))

    def _rest_points(self, values: dict[str, float]) -> FloatArray:
        links = [link for link in self.src.below(self.root) if self.src.links[link].collisions]
        return np.vstack([self._placed_points(link, values) for link in links])

    def _role(
        self, joint: Any, role: str, gains: dict[str, float], values: dict[str, float]
    ) -> JointRole:
        lower, upper = _limits(joint)
        mimic = joint.mimic if role in ("mimics", "closes") else None
        if role == "held" and gains.get(joint.name, 0.0) != 0.0:
            role = "turns"  # the thumb's opposition, turned over its stroke
        return JointRole(
            name=joint.name, kind=str(joint.type), lower=lower, upper=upper, role=role,
            gain=gains.get(joint.name, 0.0) if role in ("closes", "turns") else 0.0,
            value=values[joint.name],
            leader=None if mimic is None else str(mimic.joint),
            multiplier=1.0 if mimic is None or mimic.multiplier is None
            else float(mimic.multiplier),
            mimic_offset=0.0 if mimic is None or mimic.offset is None else float(mimic.offset),
            effort=_effort(joint),
        )  # fmt: skip

    def _tree(self) -> tuple[tuple[str, int, str, str], ...]:
        rows = []
        parent = self.src.parent_joint

        def walk(link: str, depth: int) -> None:
            joint = parent.get(link) if link != self.root else None
            rows.append((link, depth, "" if joint is None else joint.name,
                         "" if joint is None else str(joint.type)))  # fmt: skip
            for j in self.src.robot.joints:
                if j.parent == link:
                    walk(j.child, depth + 1)

        walk(self.root, 0)
        return tuple(rows)


def _best_ball(
    c: FloatArray,
    palm: FloatArray,
    paths: FloatArray,
    rest: list[FloatArray],
    extent: float,
    tips: FloatArray,
) -> tuple[tuple[int, float], FloatArray]:
    """How many fingertips touch a ball set against the palm along ``c`` as they close, and how
    early in their stroke (minus the mean fraction of it), for the best of a few radii and places
    on the palm face; and that ball's centre.

    c : (3,) unit, palm : (k, 3), paths : (f, t, 3) tip centres from open to closed, rest : per
    finger (m, 3) link points at β = 0 (the open hand must not cut the ball), tips : (f,) each
    tip's radius about its centre"""
    height = float(np.max(palm @ c))
    u, v = (e[0] for e in tangent_basis(c[None]))
    flat = palm - np.outer(palm @ c, c)
    middle = flat.mean(axis=0)
    spread = max(float(np.max(np.linalg.norm(flat - middle, axis=1))), 1e-12)
    fractions = np.linspace(0.0, 1.0, paths.shape[1])
    best, where = (0, -math.inf), middle + height * c
    for share in BALL_RADII:
        radius = share * extent
        for a in BALL_SHIFTS:
            for b in BALL_SHIFTS:
                centre = middle + (a * u + b * v) * spread + (height + radius) * c
                inside = np.linalg.norm(paths - centre, axis=2) <= radius + tips[:, None]
                clear = np.array(
                    [np.min(np.linalg.norm(r - centre, axis=1)) > radius for r in rest]
                )
                touching = clear & ~inside[:, 0] & inside.any(axis=1)
                if not touching.any():
                    continue
                first = fractions[np.argmax(inside[touching], axis=1)]
                score = (int(touching.sum()), -float(first.mean()))
                if score > best:
                    best, where = score, centre
    return best, where


def _snapped(axis: FloatArray) -> FloatArray:
    """A unit axis within 2° of one of the root frame's axes becomes that axis exactly (the
    frame then reads as the URDF's own directions)."""
    nearest = np.eye(3)[int(np.argmax(np.abs(axis)))] * np.sign(axis[int(np.argmax(np.abs(axis)))])
    return nearest if float(axis @ nearest) >= math.cos(SNAP) else axis


def _down(value: float) -> float:
    """``value`` rounded toward zero to six decimals (what the scenario file says)."""
    return math.floor(value * 1e6) / 1e6


def _angle(a: FloatArray, b: FloatArray) -> float:
    """The angle between two unit axes, either way round (0 to π/2)."""
    return math.acos(min(1.0, abs(float(a @ b))))


def _off_axis(point: FloatArray, centre: FloatArray, normal: FloatArray) -> float:
    """Distance of ``point`` from the line through ``centre`` along ``normal``."""
    gap = point - centre
    return float(np.linalg.norm(gap - (gap @ normal) * normal))


def _box(collisions: list[Any]) -> tuple[float, float, float] | None:
    """The edge lengths of a link's one collision element where it is a box, else None."""
    if len(collisions) != 1 or collisions[0].geometry.box is None:
        return None
    a, b, c = (float(v) for v in collisions[0].geometry.box.size)
    return a, b, c
