"""Where a flat fingertip face meets the object: the contact patch.

A polytope fingertip pressed on the object touches it wherever the two surfaces come within
``gap`` of each other (the depth a pad may be pressed in). At a contact with point ``c`` and
the object's outward normal ``u``, in the contact plane P (through ``c``, normal ``u``):

- the tip's **feature** is its face turned toward the object within ``angle`` (the tolerance on
  parallelism; by default the tilt at which the tip's far side, its size away, is still
  within ``gap``: :func:`seating_angle`), the face being every hull facet within that angle,
  which must be one plane. Facets of several planes within the angle are a curved tip: its
  contact stays a point (a soft point where the model says so). With no face that close, the
  tip's vertices within ``gap`` of its support plane make its feature if they lie in a plane
  (a face tilted so little that its far side is within the gap) or on a line (an edge: a
  segment); a vertex touches at a point.
- the object's feature is the touched convex part's (a polytope, a mesh's hull or piece: the
  shapes the simulator collides too) vertices within ``gap`` of its support plane along its
  face most in line with the contact normal, when one is within ``angle`` (the pad seats on
  that face; a scan's contact normal, taken from its own triangles, is noisy), else along the
  normal: a face, an edge (a segment) or a vertex (a point).

The patch is the overlap of the two features projected on P (their convex hulls intersected, by
shapely), lifted onto P: a polygon, a segment, or nothing more than a point (then the contact
is a point). A polygon of more than :data:`MAX_VERTICES` vertices keeps that many, dropping the
ones whose removal loses least area (Visvalingam): the patch shrinks, never grows, so the
forces found on it are ones the true patch can carry.

A **compliant** pad (``compliance`` δ > 0: how far it gives pressed flat on a face by its force
limit) is a bed of springs under its face: pressed by its force limit it moves on until the
volume it sweeps into the part is δ times its face's area (:func:`pad_sink`: on a face it sinks
by δ; on a cylinder of radius R, its face of length L and area A, by s with
(4/3) L √(2R) s^(3/2) = δ A; on a ball by s with π R s² = δ A), and it touches wherever it then
overlaps the part: the tip moved by s along its face's normal and the part intersected (their
half-spaces, by Qhull), moved along that normal onto P (:func:`pressed_patch`), so the patch
stays over the pad however it tilts on the part. On a cylinder that is a strip of
half-width √(2Rs − s²), on a ball a disc of that radius. Its normal force goes to its vertices
as a rigid pad's does; its friction is an even pressure's over it, not the vertices' own
(:mod:`grasp_cli.quality.patches`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.geometry.transforms import tangent_frames
from grasp_cli.tolerances import within_rounding

#: a tip's feature is flat when its vertices lie within this fraction of ``gap`` of one plane
FLAT = 0.1
#: a patch whose extent is below this fraction of the tip's size is a point
SMALLEST = 1e-3
#: the most vertices a patch keeps
MAX_VERTICES = 8
#: a compliant pad's face is sampled on this many cells a side to find its sink
SINK_CELLS = 48


class Faces(NamedTuple):
    """A polytope's vertices (k, 3) and its facets' outward unit normals (t, 3), placed in O."""

    vertices: FloatArray
    normals: FloatArray


class PatchTolerance(NamedTuple):
    """How a finger's flat tip face makes a patch: the depth a pad may be pressed in (a length),
    the tilt at which a face still seats flat (rad; None: :func:`seating_angle`) and how far
    the pad gives under its force limit (a length; 0: a rigid pad)."""

    gap: float
    angle: float | None = None
    compliance: float = 0.0


def seating_angle(gap: float, size: float) -> float:
    """The default tilt at which a tip's face counts as flat on the object: its far side, a tip's
    size (its bounding diagonal) away, is then still within ``gap``. rad"""
    return float(np.arctan2(gap, size))


def contact_patch(
    tip: Faces,
    part: Faces,
    point: FloatArray,
    outward: FloatArray,
    rule: PatchTolerance,
    near: list[bool] | None = None,
) -> FloatArray | None:
    """The patch of a contact, or None where the contact is a point.

    tip, part: the tip's and the touched part's vertices (k, 3) and facets' outward unit
    normals (t, 3) in O, without rounding; point (3,) the contact; outward (3,) the object's unit
    outward normal there; near: gets whether any of the patch's decisions (a face within the
    angle, a vertex within the gap, flat or not, large enough) was borderline, lengths taken
    relative to the tip's size (:mod:`grasp_cli.search.borderline`) -> (v, 3) in P, v ≥ 2
    """
    u = np.asarray(outward, dtype=np.float64)
    size = float(np.linalg.norm(np.ptp(tip.vertices, axis=0)))
    if rule.compliance > 0.0:
        flags = _Flags(size)
        patch = pressed_patch(tip, part, point, u, rule.compliance, flags)
        if near is not None:
            near.append(flags.any)
        return patch
    if rule.angle is None:  # the tilt at which the tip's far side stays within the gap
        rule = rule._replace(angle=seating_angle(rule.gap, size))
    flags = _Flags(size)
    touched, seat = part_feature(part, u, rule, flags)
    face = tip_feature(tip, seat, rule, flags)
    overlap = None
    if face is not None:
        frame = np.stack(tangent_frames(u[None, :], _hint(u)[None, :]), axis=1)[0]  # (2, 3)
        a, b = (face - point) @ frame.T, (touched - point) @ frame.T
        overlap = _overlap(a, b, SMALLEST * size, flags)
    if near is not None:
        near.append(flags.any)
    if overlap is None:
        return None
    return np.asarray(point + overlap @ frame, dtype=np.float64)


def pressed_patch(
    tip: Faces,
    part: Faces,
    point: FloatArray,
    outward: FloatArray,
    compliance: float,
    flags: _Flags | None = None,
) -> FloatArray | None:
    """A compliant pad's patch at its force limit: where the tip, moved on along its face's
    normal by the pad's sink (:func:`pad_sink`), overlaps the part, moved along that normal
    onto the contact plane P (through ``point``, normal ``outward``; where the pad lies flat on
    a face, the projection on P); None where the overlap is empty or smaller than a point.

    tip, part: vertices (k, 3) and facet outward unit normals (t, 3) in O; compliance: how far
    the pad gives pressed flat on a face by its force limit -> (v, 3) in P"""
    from scipy.optimize import linprog
    from scipy.spatial import HalfspaceIntersection

    u = np.asarray(outward, dtype=np.float64)
    size = float(np.linalg.norm(np.ptp(tip.vertices, axis=0)))
    flags = flags or _Flags(size)
    press = tip.normals[int(np.argmax(tip.normals @ -u))]  # the pad's face's outward normal
    sink = pad_sink(tip, part, press, compliance)
    if sink is None:
        return None
    moved = tip.vertices + sink * press
    normals = np.vstack([part.normals, tip.normals])
    offsets = np.concatenate([_offsets(part), np.max(moved @ tip.normals.T, axis=0)])
    # the overlap's deepest point (its Chebyshev centre): max r with n·x + r ≤ b for every plane
    centre = linprog(
        np.r_[0.0, 0.0, 0.0, -1.0],
        A_ub=np.hstack([normals, np.ones((len(normals), 1))]),
        b_ub=offsets,
        bounds=[(None, None)] * 3 + [(0.0, size)],
        method="highs",
    )
    smallest = SMALLEST * size
    if centre.status != 0:
        return None
    flags.length(float(centre.x[3]), 0.5 * smallest)
    if centre.x[3] <= 0.5 * smallest:
        return None
    corners = HalfspaceIntersection(
        np.hstack([normals, -offsets[:, None]]), centre.x[:3]
    ).intersections
    # onto P along the pad's normal (the way its springs press), not along P's: the patch
    # stays over the pad however the pad tilts on the part
    corners = corners - (((corners - point) @ u) / float(press @ u))[:, None] * press
    frame = np.stack(tangent_frames(u[None, :], _hint(u)[None, :]), axis=1)[0]  # (2, 3)
    flat = (corners - point) @ frame.T
    overlap = _overlap(flat, flat, smallest, flags)
    if overlap is None:
        return None
    if len(overlap) > 2:  # Qhull's corners along one edge of the overlap: keep its ends
        overlap = _fewest(overlap, smallest**2)
    return np.asarray(point + overlap @ frame, dtype=np.float64)


def pad_sink(
    tip: Faces,
    part: Faces,
    press: FloatArray,
    compliance: float,
    cells: int = SINK_CELLS,
    from_touch: bool = False,
) -> float | None:
    """How far a compliant pad moves along ``press`` (its face's outward unit normal) from where
    it stands until its springs carry its force limit: a bed of springs under the face, each
    pressing with the depth it is pushed in, as stiff as makes the pad sink by ``compliance``
    pressed flat on a face. So the volume the face sweeps into the part, ∑ a · max(0, s − g)
    over the face's ``cells`` × ``cells`` grid (g each cell's gap to the part along ``press``),
    equals compliance × the face's area; on a face g is one value and s = g + compliance. None
    where no part of the face would meet the part. ``from_touch``: s less the least gap (how
    far on from where the face first meets the part, past a rounded pad's rounding)."""
    import shapely

    top = tip.vertices @ press
    face = tip.vertices[top >= top.max() - 1e-9 * max(1.0, float(np.ptp(top)))]
    e1, e2 = tangent_frames(press[None, :], _hint(press)[None, :])
    plane = np.stack([e1[0], e2[0]])  # (2, 3)
    flat = face @ plane.T
    outline = shapely.MultiPoint(flat).convex_hull
    low, high = flat.min(axis=0), flat.max(axis=0)
    step = (high - low) / cells
    if outline.geom_type != "Polygon":
        return None
    grid = np.stack(
        np.meshgrid(*(low[k] + (np.arange(cells) + 0.5) * step[k] for k in range(2))), axis=-1
    ).reshape(-1, 2)
    grid = grid[shapely.contains_xy(outline, grid[:, 0], grid[:, 1])]
    starts = grid @ plane + top.max() * press  # (g, 3) on the face
    gaps = _entry(part, starts, press)
    gaps = np.sort(gaps[np.isfinite(gaps)])
    if not len(gaps):
        return None
    # the least s with ∑ max(0, s − g) = compliance × cells on the face (a cell's area cancels)
    target = compliance * len(grid)
    counts = np.arange(1, len(gaps) + 1)
    reach = (target + np.cumsum(gaps)) / counts  # s if exactly the first k cells are pressed
    k = int(np.argmax(reach <= np.r_[gaps[1:], np.inf]))  # the first that leaves the rest off
    return float(reach[k] - (gaps[0] if from_touch else 0.0))


def _entry(part: Faces, starts: FloatArray, direction: FloatArray) -> FloatArray:
    """How far each ray ``starts`` + t ``direction`` travels before it enters the part (inf
    where it misses it). starts (g, 3) -> (g,)"""
    along = part.normals @ direction  # (t,)
    room = _offsets(part)[None, :] - starts @ part.normals.T  # (g, t): b − n·x
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = room / along[None, :]
    entering, leaving = along < -1e-12, along > 1e-12
    first = np.max(np.where(entering[None, :], bound, -np.inf), axis=1)
    last = np.min(np.where(leaving[None, :], bound, np.inf), axis=1)
    beside = np.any((~entering & ~leaving)[None, :] & (room < 0.0), axis=1)
    return np.where((first <= last) & ~beside, first, np.inf)


def _offsets(faces: Faces) -> FloatArray:
    """Each facet's plane offset: n · x ≤ b over the polytope. (t,)"""
    return np.asarray(np.max(faces.vertices @ faces.normals.T, axis=0), dtype=np.float64)


class _Flags:
    """Whether any decision of one patch was borderline; lengths relative to ``scale``."""

    def __init__(self, scale: float) -> None:
        self.scale, self.any = scale, False

    def cosine(self, value: FloatArray, threshold: float) -> None:
        self.any |= bool(np.any(within_rounding(value, threshold, 1.0)))

    def length(self, value: FloatArray | float, threshold: float | FloatArray) -> None:
        self.any |= bool(np.any(within_rounding(np.asarray(value), threshold, self.scale)))


def tip_feature(
    tip: Faces, u: FloatArray, rule: PatchTolerance, flags: _Flags | None = None
) -> FloatArray | None:
    """The tip's vertices that touch the object: the face turned toward it within the rule's
    angle (all the tip's facets that near must be one plane), else the edge within its gap of
    the support plane; None for a vertex or a curved tip. u (3,) the outward normal the pad seats
    on (the part's face's, or the contact's) -> (f, 3)"""
    flags = flags or _Flags(1.0)
    align = tip.normals @ -u
    seated = align >= np.cos(_angle(rule))
    flags.cosine(align, float(np.cos(_angle(rule))))
    if np.any(seated):
        m = tip.normals[int(np.argmax(align))]
        if np.max(np.linalg.norm(tip.normals[seated] - m, axis=1)) > 1e-6:
            return None  # facets of several planes face the object: a curved tip
        return _plane_vertices(tip.vertices, m, FLAT * rule.gap, flags)
    edge = _plane_vertices(tip.vertices, -u, rule.gap, flags)
    return edge if _flat(edge, rule.gap, flags) else None


def part_feature(
    part: Faces, u: FloatArray, rule: PatchTolerance, flags: _Flags | None = None
) -> tuple[FloatArray, FloatArray]:
    """The part's vertices that a pad pressed on it touches, and the normal the pad seats on:
    where one of the part's faces is within the rule's angle of u, that face's normal and the
    vertices within the rule's gap of the part's support plane along it (a box's face; the top
    of a scan hull's face, whose many nearly coplanar facets the simulator collides too), else
    u and the vertices within the gap of the support plane along u (an edge, a vertex).
    u (3,) -> (f, 3), (3,)"""
    flags = flags or _Flags(1.0)
    align = part.normals @ u
    best = int(np.argmax(align))
    seat = part.normals[best] if align[best] >= np.cos(_angle(rule)) else u
    flags.cosine(align[best], float(np.cos(_angle(rule))))
    return _plane_vertices(part.vertices, seat, rule.gap, flags), np.asarray(seat)


def _angle(rule: PatchTolerance) -> float:
    assert rule.angle is not None, "contact_patch resolves the default"
    return rule.angle


def _plane_vertices(
    vertices: FloatArray, direction: FloatArray, depth: float, flags: _Flags
) -> FloatArray:
    """The vertices (k, 3) within ``depth`` of their support plane along ``direction``."""
    height = vertices @ direction
    flags.length(height, height.max() - depth)
    return np.asarray(vertices[height >= height.max() - depth])


def _hint(u: FloatArray) -> FloatArray:
    """A fixed direction off the normal, so a patch's frame depends on the normal alone."""
    axes = np.eye(3)
    return np.asarray(axes[int(np.argmin(np.abs(u)))], dtype=np.float64)


def _flat(points: FloatArray, gap: float, flags: _Flags) -> bool:
    """Whether points (k, 3) lie in one plane (or on a line) within FLAT · gap; one point is a
    vertex, not a face."""
    if len(points) < 2:
        return False
    centred = points - points.mean(axis=0)
    if len(points) < 4:
        return True
    normal = np.linalg.svd(centred, full_matrices=False)[2][-1]
    off = float(np.max(np.abs(centred @ normal)))
    flags.length(off, FLAT * gap)
    return off <= FLAT * gap


def _overlap(a: FloatArray, b: FloatArray, smallest: float, flags: _Flags) -> FloatArray | None:
    """The overlap of the convex hulls of two 2-D point sets: a polygon's vertices (counter-
    clockwise), a segment's two ends, or None (empty, or a point: extent below ``smallest``).

    a (k, 2), b (j, 2) -> (v, 2)"""
    import shapely

    if not len(a) or not len(b):
        return None
    hull_a = shapely.MultiPoint(a).convex_hull
    hull_b = shapely.MultiPoint(b).convex_hull
    common = hull_a.intersection(hull_b)
    if common.is_empty:
        return None
    coords = np.asarray(shapely.get_coordinates(common.convex_hull), dtype=np.float64)
    if len(coords) >= 2:
        flags.length(float(np.max(np.ptp(coords, axis=0))), smallest)
    if len(coords) < 2 or float(np.max(np.ptp(coords, axis=0))) < smallest:
        return None
    if common.convex_hull.geom_type == "Polygon":
        ring = coords[:-1]  # shapely closes the ring
        if shapely.Polygon(ring).exterior.is_ccw is False:
            ring = ring[::-1]
        return _fewest(ring)
    ends = coords[[0, -1]]
    return ends


def _fewest(ring: FloatArray, slack: float | None = None) -> FloatArray:
    """A convex polygon (v, 2) cut to at most MAX_VERTICES vertices, dropping each time the
    vertex whose triangle with its neighbours is smallest, and any whose (doubled) triangle is
    at most ``slack`` (an area: a vertex on the line of its neighbours)."""
    while len(ring) > 3:
        before, after = np.roll(ring, 1, axis=0), np.roll(ring, -1, axis=0)
        e, f = ring - before, after - before
        area = np.abs(e[:, 0] * f[:, 1] - e[:, 1] * f[:, 0])
        if len(ring) <= MAX_VERTICES and (slack is None or area.min() > slack):
            break
        ring = np.delete(ring, int(np.argmin(area)), axis=0)
    return ring
