"""The terminal view: progress bars while planning and the summary table afterwards."""

from __future__ import annotations

import math
from types import TracebackType
from typing import TYPE_CHECKING, Any, Self

import numpy as np
from rich.console import Console
from rich.markup import escape
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
)
from rich.table import Table

from grasp_cli.geometry.parts import (
    ConvexPart,
    EllipsoidPatch,
    Frustum,
    Polytope,
    Segment,
    Sphere,
)
from grasp_cli.model.scenario import Scenario
from grasp_cli.planning.problem import Problem
from grasp_cli.quality.friction import EXACT

if TYPE_CHECKING:  # the planner (and HiGHS) only where a plan is shown, not for validate
    from grasp_cli.hand.anatomy import HandAnatomy
    from grasp_cli.planning.planner import Plan

_PHASES = {
    "search": "Searching placements",
    "refine": "Searching around the grasps that carry a task",
    "quality": "Scoring grasps × tasks",
    "metrics": "Classic metrics",
    "robustness": "Perturbing hand poses",
    "verify": "Simulating grasps × tasks",
    "view": "Scoring for the page",
    "pulls": "Pulling grasps (6 each)",
    "lift": "Lifting grasps off the table",
}


class _Bars:
    """A rich Progress that is started and stopped with the view (nothing at all when quiet)."""

    def __init__(self, console: Console, enabled: bool, *columns: Any) -> None:
        self._progress = (
            Progress(*columns, TimeElapsedColumn(), console=console, transient=False)
            if enabled
            else None
        )
        self._task: TaskID | None = None

    def __enter__(self) -> Self:
        if self._progress is not None:
            self._progress.start()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._progress is not None:
            self._progress.stop()


class ProgressView(_Bars):
    """Rich progress bars, one per planner phase (a no-op when quiet)."""

    def __init__(self, console: Console, enabled: bool) -> None:
        super().__init__(
            console,
            enabled,
            TextColumn("{task.description:<24}"),
            BarColumn(),
            MofNCompleteColumn(),
        )

    def start(self, phase: str, total: int) -> None:
        if self._progress is not None:
            self._task = self._progress.add_task(_PHASES.get(phase, phase), total=total)

    def advance(self, amount: int = 1) -> None:
        if self._progress is not None and self._task is not None:
            self._progress.advance(self._task, amount)


def _angle(value: float) -> str:
    """Angles as multiples of π where that is exact enough to read: 0, π/2, -3π/4, 2π/3."""
    ratio = value / math.pi
    for den in (1, 2, 3, 4, 6, 8, 12, 16, 24):
        num = round(ratio * den)
        if abs(ratio * den - num) < 1e-9:
            if num == 0:
                return "0"
            sign, num = ("-" if num < 0 else ""), abs(num)
            top = "π" if num == 1 else f"{num}π"
            return f"{sign}{top}" if den == 1 else f"{sign}{top}/{den}"
    return f"{value:.4g}"


def _betas(beta: list[float], angular: list[bool], stands: tuple[str, ...] = ()) -> str:
    """The fingers' β: angles in units of π, lengths as numbers, ``(off)`` after a finger that
    touches nothing; once when all agree."""
    texts = [f"{b / math.pi:.4f}π" if a else f"{b:.4g}" for b, a in zip(beta, angular, strict=True)]
    texts = [t if not stands or stands[k] == "touch" else f"{t} (off)" for k, t in enumerate(texts)]
    return texts[0] if len(set(texts)) == 1 else " ".join(texts)


def _value(value: float, angular: bool) -> str:
    return _angle(value) if angular else f"{value:g}"


def _quality_cell(q: Any) -> str:
    """A quality in the summary: pruned (not computed), — (not computable), or its value."""
    if q is None:
        return "pruned"
    return "—" if math.isnan(q.quality) else f"{q.quality:.4f}"


def _mesh_notes(problem: Problem) -> list[str]:
    """What became of each mesh part, and the warnings about it."""
    notes = [
        f"{name}: hulls of up to {m.hull_vertices:,} vertices are used with at most "
        f"{m.vertices} of them, rounded by up to {m.error:.3g} so they contain the exact ones "
        "(the part's max_vertices sets the count; by default the fewest within the fidelity)"
        for name, m in problem.meshes.items()
        if m.error > 0
    ]
    notes += [
        f"{name}: {m.faces:,} faces simplified to {m.simplified_faces:,} before decomposing "
        "(decomposition.max_faces)"
        for name, m in problem.meshes.items()
        if m.simplified_faces is not None
    ]
    notes += [
        f"[yellow]warning[/]: {name}: the planning model stands up to {m.surface_error.inside:.3g} "
        f"off the mesh's own surface (outside it by {m.surface_error.outside:.3g}), beyond the "
        f"fidelity {m.fidelity:.3g}: contacts are settled on the mesh, but links are checked "
        "against the model (a finer decomposition, a smaller threshold, brings it closer)"
        for name, m in problem.meshes.items()
        if m.surface_error is not None
        and m.fidelity is not None
        and m.surface_error.worst() > m.fidelity
    ]
    if not all(m.closed for m in problem.meshes.values()):
        notes += [
            f"[yellow]warning[/]: {name}: the mesh's triangles do not close a solid; its "
            "inside is taken as its hull's"
            for name, m in problem.meshes.items()
            if not m.closed
        ]
    return notes


def summary(plan: Plan, paths: dict[str, str], elapsed: float) -> list[Table | str]:
    """Renderables for the end of ``grasp plan``."""
    s = plan.stats
    head = (
        f"[bold]{plan.problem.name}[/]: {s.feasible} feasible grasps from {s.placements} palm "
        f"placements (coupling tolerance {plan.problem.hand.coupling.tolerance:g})"
    )
    hits = s.collisions
    if hits.rejected:
        worst = sorted(hits.by_body.items(), key=lambda kv: (-kv[1], kv[0]))[:3]
        head += (
            f"; {hits.rejected} more ruled out by the links' bodies (most by "
            + ", ".join(f"{name} {count}" for name, count in worst)
            + ")"
        )
    off = sum(1 for g in plan.grasps if len(g.touching) < len(g.beta))
    if off:
        head += f"; {off} of them with a finger that touches nothing"
    if s.recentred:
        head += f"; {s.recentred} of them with the object re-centred by the coupled fingers"
    if plan.refined:
        r = plan.refined
        head += (
            f"; {len(r)} round{'s' if len(r) > 1 else ''} of refinement added "
            f"{sum(x.placements for x in r):,} of the placements and "
            f"{sum(x.grasps for x in r):,} of the grasps "
            f"({sum(x.carrying for x in r):,} carry a task)"
        )
    notes = _mesh_notes(plan.problem) + _patch_notes(plan)
    if notes:
        head += "\n" + "\n".join(notes)
    table = Table(title="Optimal grasp per task (Q: smaller is better, > 1 exceeds a limit)")
    table.add_column("task")
    table.add_column("grasp", justify="right")
    table.add_column("Q", justify="right")
    robust = plan.robust
    if robust is not None:
        table.add_column("robust Q", justify="right")
    table.add_column("placement")
    table.add_column("β")
    table.add_column("contacts")
    names = [t.name for t in plan.problem.tasks]
    angular = [f.angular for f in plan.problem.hand.fingers]
    for name in names:
        table.add_column(f"Q for {name}", justify="right")
    rows: list[tuple[str, str, int | None]] = []
    for task in plan.problem.tasks:
        rows.append((task.name, task.name, plan.selections[task.name].optimal))
        if robust is not None:
            rows.append((f"{task.name} (robust)", task.name, robust[task.name].optimal))
    for label, name, index in rows:
        if index is None:
            blank = [""] * (len(names) + (3 if robust is None else 4))
            table.add_row(label, "—", "none balances it", *blank)
            continue
        g = plan.grasps[index]
        place = " ".join(
            f"{k}={_angle(v)}" if abs(v) <= 2 * math.pi + 1e-9 else f"{k}={v:g}"
            for k, v in g.placement.items()
        )
        cross = [_quality_cell(plan.selections[other].qualities.get(index)) for other in names]
        own = [_quality_cell(plan.selections[name].qualities.get(index))]
        if robust is not None:
            own.append(_quality_cell(robust[name].qualities.get(index)))
        kinds = _contact_kinds(g.patches, len(g.points))
        betas = _betas(list(g.beta), angular, g.stands)
        table.add_row(label, str(g.id), *own, place, betas, kinds, *cross)
    timing = ", ".join(f"{k} {v:.2f} s" for k, v in plan.timings.items())
    tail = (
        f"σ_min: {plan.counts.solves} HiGHS solves, {plan.counts.pivots} dual simplex pivots, "
        f"{plan.counts.checks} basis checks; {timing}; "
        f"{elapsed:.2f} s in all\nwrote " + "  ".join(paths.values())
    )
    return [head, table, tail]


def _contact_kinds(patches: tuple[Any, ...], count: int) -> str:
    """Each contact as ``point``, ``segment`` or ``patch N`` (its vertex count)."""
    out = []
    for k in range(count):
        patch = patches[k] if k < len(patches) else None
        size = 0 if patch is None else len(patch)
        out.append("point" if size == 0 else "segment" if size == 2 else f"patch {size}")
    return ", ".join(out)


def _patch_notes(plan: Plan) -> list[str]:
    """How many finger contacts touch along a patch or a segment (the rest are points)."""
    sizes = [0 if p is None else len(p) for g in plan.grasps for p in g.patches]
    polygons, segments = sum(s > 2 for s in sizes), sum(s == 2 for s in sizes)
    if not polygons and not segments:
        return []
    total = sum(len(g.points) for g in plan.grasps)
    return [
        f"contacts: {polygons} patches and {segments} segments (flat tip faces and edges on flat "
        f"faces) of {total}; the rest are points"
    ]


#: rows shown in the terminal; the files hold all of them
MAX_ROWS = 25


def score_summary(document: dict[str, Any], paths: dict[str, str]) -> list[Table | str]:
    """The grasp × task table of ``grasp score``."""
    tasks = list(document["tasks"])
    grasps = document["grasps"]
    table = Table(title=f"Quality of {len(grasps)} grasps (smaller is better, −1: cannot balance)")
    table.add_column("grasp")
    for t in tasks:
        table.add_column(f"task {t}", justify="right")
    best = {t: document["tasks"][t]["best"] for t in tasks}
    for g in grasps[:MAX_ROWS]:
        cells = []
        for t in tasks:
            q = g["quality"][t]
            text = "not computed" if q is None else f"{q:.4f}"
            cells.append(f"[bold green]{text}[/]" if g["id"] == best[t] else text)
        table.add_row(str(g["id"]), *cells)
    out: list[Table | str] = [table]
    if len(grasps) > MAX_ROWS:
        out.append(f"… and {len(grasps) - MAX_ROWS} more grasps in {paths['table']}")
    for g in grasps[:MAX_ROWS]:
        for t, d in g.get("detail", {}).items():
            when = f" (t = {d['time']:.4g})" if d["time"] is not None else ""
            loads = ", ".join(f"{c['body']} {c['load']:.3f}" for c in d["contacts"])
            out.append(
                f"grasp {g['id']}, task {t}: σ peaks at sample {d['peak_sample']}{when}: "
                f"{d['sigma']:.4f}; loads {loads}; limited by {', '.join(d['limiting']) or '—'}"
            )
    out.append("wrote " + "  ".join(paths.values()))
    return out


def _scene_line(problem: Problem) -> str:
    """What the scene asks of a grasp (with a newline), or nothing without a scene."""
    scene = problem.scene
    if not scene.any():
        return ""
    table = scene.table
    where = "no table"
    if table is not None:
        normal = ", ".join(f"{v:g}" for v in table.normal)
        where = f"a table at {table.height:.6g} along ({normal})"
    bodies = len(scene.bodies.parts) if scene.bodies is not None else 0
    return (f"scene: {where}, {bodies} bod{'y' if bodies == 1 else 'ies'} around the object; the "
            f"open hand comes in {scene.approach:g} along its z, the object is lifted "
            f"{scene.lift:g}\n")  # fmt: skip


def verify_summary(document: dict[str, Any], paths: dict[str, str]) -> list[Table | str]:
    """The grasp × task table of ``grasp verify`` (a grasp per row under the pulls protocol)."""
    if document.get("protocol") == "pulls":
        return _pulls_summary(document, paths)
    if document.get("protocol") == "lift":
        return _lift_summary(document, paths)
    results = document["results"]
    settings = document["settings"]
    limits = settings["held_if"]
    table = Table(
        title=f"{len(results)} simulated trials: held = moved under "
        f"{limits['displacement']:.3g} {settings['units']['length'].split()[0]} "
        f"({settings['displacement']:.1%} of the object's size) and turned under "
        f"{math.degrees(limits['rotation']):.2g}°"
    )
    for col, justify in (
        ("grasp", "left"),
        ("task", "left"),
        ("planned Q", "right"),
        ("held", "left"),
        ("moved", "right"),
        ("turned", "right"),
        ("slipped at", "right"),
    ):
        table.add_column(col, justify=justify)  # type: ignore[arg-type]
    for r in results[:MAX_ROWS]:
        held = "[green]yes[/]" if r["held"] else "[red]no[/]"
        moved = r["relative_displacement"]
        slip = "—" if r["slip_sample"] is None else f"sample {r['slip_sample']}"
        if not r["settled"]:
            slip = "settling (no load)"
        table.add_row(
            str(r["grasp"]),
            r["task"],
            f"{r['quality']:.4f}",
            held,
            "—" if moved is None else f"{moved:.2%}",
            f"{math.degrees(r['rotation']):.2f}°",
            slip,
        )
    out: list[Table | str] = [table]
    if len(results) > MAX_ROWS:
        out.append(f"… and {len(results) - MAX_ROWS} more trials in {paths['table']}")
    summary = document["summary"]
    out.append(f"held {summary['held']} of {summary['trials']} trials")
    out.append("wrote " + "  ".join(paths.values()))
    return out


def _touch_rule(problem: Problem) -> str:
    """Which fingers a grasp needs touching, in words."""
    rule, names = problem.hand.touch, problem.hand.finger_names
    links = (
        "; any link touches, stopping the joints before it while those after it close on"
        if rule.links
        else ""
    )
    if rule.every_finger:
        what = "some link of every finger" if rule.links else "every finger's tip"
        return f"touch: {what} touches in every grasp{links}"
    must = ", ".join(names[k] for k in rule.required)
    idle = "closed past the object" if rule.idle == "closed" else "held open"
    return (
        f"touch: at least {rule.at_least} contacts{f', {must} among them' if must else ''}; a "
        f"finger that touches nothing stands {idle}{links}"
    )


def describe(scn: Scenario, problem: Problem) -> list[Table | str]:
    """What a scenario describes, for ``grasp validate``."""
    parts = Table(title=f"{scn.name}: object parts")
    for col in ("part", "kind", "size", "rounding"):
        parts.add_column(col)
    for p in problem.object.parts:
        parts.add_row(p.name, p.kind, _size(p), f"{p.extension:g}" if p.extension else "—")
    fingers = Table(title="fingers")
    for col in ("finger", "joints", "β range", "tip"):
        fingers.add_column(col)
    for f in problem.hand.fingers:
        kinds = ", ".join(j.kind for j in f.joints)
        fingers.add_row(
            f.name,
            kinds,
            f"[{_value(f.beta_lo, f.angular)}, {_value(f.beta_hi, f.angular)}]",
            _tip(f.tip_shape),
        )
    places = Table(title="palm placements")
    for col in ("kind", "part", "parameters", "count"):
        places.add_column(col)
    for spec, fam in zip(scn.placements, problem.families, strict=True):
        counts = " × ".join(
            f"{name} ({len(set(np.round(fam.values[:, i], 12)))})"
            for i, name in enumerate(fam.names)
        )
        places.add_row(spec.kind, spec.part or "—", counts, str(len(fam)))
    tasks = Table(title="tasks")
    for col in ("task", "kind", "samples"):
        tasks.add_column(col)
    for t in problem.tasks:
        tasks.add_row(t.name, t.kind, str(len(t.wrenches)))
    contacts = Table(title="contacts")
    for col in ("contact", "model", "μ", "force limit", "friction cone"):
        contacts.add_column(col)
    friction = problem.friction
    for k, body in enumerate(friction.bodies):
        mu, torsion, edges = friction.mu[k], friction.torsions[k], friction.edges[k]
        model = "frictionless" if mu == 0 else "point"
        if torsion > 0:
            model = f"soft (torsion {torsion:g})"
        cone = "exact" if edges == EXACT else f"pyramid, {edges} edges"
        contacts.add_row(body, model, f"{mu:g}", f"{friction.force_limit[k]:g}", cone)
    bodies = Table(title="link bodies (checked against the object and each other)")
    for col in ("body", "moves with", "shapes"):
        bodies.add_column(col)
    names = problem.hand.finger_names
    for b in problem.hand.bodies:
        mover = "palm" if b.finger is None else names[b.finger]
        bodies.add_row(b.name, mover, ", ".join(_tip(s) for s in b.shapes))
    total = sum(len(f) for f in problem.families)
    c = problem.hand.coupling
    tail = (
        f"palm offset {problem.hand.palm_offset:g}, palm contact "
        f"{'yes' if problem.hand.palm_contact else 'no'}; coupling: {len(c.rhs)} equalities within "
        f"{c.tolerance:g}; collision tolerance {problem.hand.collision_tolerance:.3g}\n"
        f"{_touch_rule(problem)}\n{_scene_line(problem)}"
        f"{total} placements × {len(problem.hand.fingers)} fingers × "
        f"{problem.joint_samples} joint samples = "
        f"{total * len(problem.hand.fingers) * problem.joint_samples:,} distance evaluations "
        "to bracket the contacts\nvalid"
    )
    tables = [parts, fingers, contacts, places, tasks]
    return [*tables, bodies, tail] if problem.hand.bodies else [*tables, tail]


def _tip(tip: ConvexPart) -> str:
    """A fingertip in words: its kind, size and rounding."""
    if isinstance(tip, Sphere):
        return f"ball r {tip.radius + tip.extension:g}"
    if isinstance(tip, Segment):
        return f"capsule {_size(tip)}, radius {tip.extension:g}"
    rounding = f", rounded {tip.extension:g}" if tip.extension else ""
    return f"{tip.kind} {_size(tip)}{rounding}"


def _size(part: ConvexPart) -> str:
    if isinstance(part, Sphere):
        return f"radius {part.radius:g}"
    if isinstance(part, Frustum):
        return ", ".join(
            f"r {r:.4g} at z {z:.4g}" for z, r in zip(part.heights, part.radii, strict=True)
        )
    if isinstance(part, EllipsoidPatch):
        return (
            f"a {part.a:g}{f', a_y {part.a_y:g}' if part.triaxial else ''}, b {part.b:g}, "
            f"latitude [{_angle(part.latitudes[0])}, "
            f"{_angle(part.latitudes[1])}]"
        )
    if isinstance(part, Polytope):
        return f"{len(part.vertices)} vertices"
    if isinstance(part, Segment):
        return f"length {float(np.linalg.norm(part.ends[1] - part.ends[0])):.4g}"
    return ""


class BatchProgressView(_Bars):
    """A bar over a batch's objects with the running counts (a no-op when quiet)."""

    def __init__(self, console: Console, enabled: bool) -> None:
        super().__init__(
            console,
            enabled,
            TextColumn("Planning objects"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[counts]}"),
        )
        self._counts = {"planned": 0, "no_grasp": 0, "error": 0}

    def start(self, total: int, done: list[dict[str, Any]]) -> None:
        for record in done:
            self._counts[record["status"]] += 1
        if self._progress is not None:
            self._task = self._progress.add_task(
                "objects", total=total, completed=len(done), counts=self._text()
            )

    def advance(self, record: dict[str, Any]) -> None:
        self._counts[record["status"]] += 1
        if self._progress is not None and self._task is not None:
            self._progress.update(self._task, advance=1, counts=self._text())

    def _text(self) -> str:
        c = self._counts
        failed = f"[red]{c['error']} failed[/]" if c["error"] else "0 failed"
        return f"{c['planned']} planned · {c['no_grasp']} no grasp · {failed}"


def batch_summary(
    records: list[dict[str, Any]], resumed: int, seconds: float, paths: dict[str, str]
) -> list[Table | str]:
    """The end of ``grasp batch``: counts by status, time per phase, the failures."""
    from grasp_cli.batch.records import PHASES, counts

    found = counts(records)
    table = Table(title=f"{len(records)} objects in {seconds:.1f} s ({resumed} already done)")
    for col in ("status", "objects", *(f"{p} (s)" for p in PHASES)):
        table.add_column(col, justify="left" if col == "status" else "right")
    for status, label in (
        ("planned", "planned"),
        ("no_grasp", "no grasp"),
        ("error", "[red]failed[/]"),
        ("pending", "[yellow]not finished[/]"),
    ):
        if not found[status]:
            continue
        rows = [r for r in records if r["status"] == status]
        times = [sum(r.get("seconds", {}).get(p, 0.0) for r in rows) for p in PHASES]
        table.add_row(label, str(found[status]), *(f"{t:.1f}" for t in times))
    out: list[Table | str] = [table]
    failed = [r for r in records if r["status"] == "error"]
    for r in failed[:MAX_ROWS]:
        out.append(f"[red]failed[/] {r['object']} ({r['source']}): {escape(r['message'])}")
    if len(failed) > MAX_ROWS:
        out.append(f"… and {len(failed) - MAX_ROWS} more failures in {paths['table']}")
    out.append("wrote " + "  ".join(paths.values()))
    return out


def hand_summary(hand: HandAnatomy) -> list[Table | str]:
    """What ``grasp hand`` found in a URDF hand: its tree, fingers and joints, palm and frame."""
    tree = Table(title=f"{hand.path.name}: the hand below {hand.root}", show_lines=False)
    for col in ("link", "joint", "type"):
        tree.add_column(col)
    tips = {f.tip_link for f in hand.fingers}
    for link, depth, joint, kind in hand.tree:
        mark = " [green](fingertip)[/]" if link in tips else ""
        mark += " [cyan](palm)[/]" if link in hand.palm_links else ""
        tree.add_row("  " * depth + escape(link) + mark, escape(joint), kind)
    joints = Table(title="fingers and their joints (q = value + gain · β)")
    for col in ("finger", "joint", "type", "limits", "does", "gain", "value"):
        joints.add_column(col)
    for f in hand.fingers:
        name = f.name + (" (thumb)" if f.opposes else "")
        for k, j in enumerate(f.joints):
            does = {
                "closes": "closes",
                "turns": "turns into opposition",
                "held": "held",
                "shared": "held (shared)",
            }.get(j.role, f"mimics {j.leader} × {j.multiplier:g}")
            joints.add_row(
                escape(name) if k == 0 else "",
                escape(j.name),
                j.kind,
                f"[{j.lower:.4g}, {j.upper:.4g}]",
                escape(does),
                f"{j.gain:+.4g}" if j.role in ("closes", "turns") else "",
                f"{j.value:.4g}",
            )
        joints.add_row("", "β", "", f"[0, {f.beta_hi:.4g}]", f"reach {f.reach:.4g}", "", "")
    rpy = hand.rpy
    x, y, z = hand.T_root_H[:3, 3]
    nx, ny, nz = hand.normal
    lines = [
        f"palm: {', '.join(hand.palm_links) or 'no collision geometry (the fingers’ first joints)'}"
        f"; its normal in {hand.root}: ({nx:.3f}, {ny:.3f}, {nz:.3f}); face "
        f"{hand.palm_offset:.4g} from the hand frame's origin (lengths in the URDF's unit; "
        "reach: how far a fingertip gets past the palm face as it closes)",
        f"hand frame in {hand.root}: position ({x:.4g}, {y:.4g}, {z:.4g}), rpy "
        f"({rpy[0]:.4f}, {rpy[1]:.4f}, {rpy[2]:.4f})",
        "how these were found: docs/scenario.md, 'Your own hand'; `grasp init` writes them as a "
        "scenario",
    ]
    return [tree, joints, *lines]


def _pulls_summary(document: dict[str, Any], paths: dict[str, str]) -> list[Table | str]:
    """The table of ``grasp verify --protocol pulls``: a row per grasp."""
    results = document["results"]
    settings = document["settings"]
    force = settings["pull_force"]
    table = Table(
        title=f"{len(results)} grasps, six pulls of {force:.3g} N each: held = moved under "
        f"{settings['displacement'] * 100:.3g} cm and turned under "
        f"{math.degrees(settings['rotation']):.3g}°"
    )
    tasks = list(results[0]["quality"]) if results else []
    robust = bool(results) and "robust_quality" in results[0]
    table.add_column("grasp")
    for t in tasks:
        table.add_column(f"Q {t}", justify="right")
        if robust:
            table.add_column(f"robust {t}", justify="right")
    for col in ("grip", "held", "let go", "moved", "turned"):
        table.add_column(col, justify="left" if col in ("held", "let go") else "right")
    for r in results[:MAX_ROWS]:
        cells = []
        for t in tasks:
            cells.append(_number(r["quality"].get(t)))
            if robust:
                cells.append(_number(r["robust_quality"].get(t)))
        moved = max(p["displacement"] for p in r["pulls"])
        turned = max(p["rotation"] for p in r["pulls"])
        table.add_row(
            str(r["grasp"]),
            *cells,
            _number(r["grip"]),
            "[green]yes[/]" if r["held"] else "[red]no[/]",
            r["failed"] or "—",
            f"{moved * 1000:.3g} mm",
            f"{math.degrees(turned):.3g}°",
        )
    return _per_grasp_tail(table, document, paths)


def _lift_summary(document: dict[str, Any], paths: dict[str, str]) -> list[Table | str]:
    """The table of ``grasp verify --protocol lift``: a row per grasp."""
    results = document["results"]
    settings = document["settings"]
    table = Table(
        title=f"{len(results)} grasps lifted off the table: held = ends under "
        f"{settings['displacement'] * 100:.3g} cm and {math.degrees(settings['rotation']):.3g}° "
        "from where the lift takes it"
    )
    tasks = list(results[0]["quality"]) if results else []
    table.add_column("grasp")
    for t in tasks:
        table.add_column(f"Q {t}", justify="right")
    for col in ("held", "failed", "moved before lift", "off target", "turned"):
        table.add_column(col, justify="left" if col in ("held", "failed") else "right")
    for r in results[:MAX_ROWS]:
        table.add_row(
            str(r["grasp"]),
            *(_number(r["quality"].get(t)) for t in tasks),
            "[green]yes[/]" if r["held"] else "[red]no[/]",
            r["failed"] or "—",
            f"{r['before_lift'] * 1000:.3g} mm",
            f"{r['displacement'] * 1000:.3g} mm",
            f"{math.degrees(r['rotation']):.3g}°",
        )
    return _per_grasp_tail(table, document, paths)


def _per_grasp_tail(
    table: Table, document: dict[str, Any], paths: dict[str, str]
) -> list[Table | str]:
    """A protocol's table of grasps, then how many more there are, how many held, the files."""
    results = document["results"]
    out: list[Table | str] = [table]
    if len(results) > MAX_ROWS:
        out.append(f"… and {len(results) - MAX_ROWS} more grasps in {paths['table']}")
    summary = document["summary"]
    out.append(f"held {summary['held']} of {summary['grasps']} grasps")
    out.append("wrote " + "  ".join(paths.values()))
    return out


def _number(value: float | None) -> str:
    return "—" if value is None else f"{value:.4f}"
