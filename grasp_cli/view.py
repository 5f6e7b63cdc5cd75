"""The terminal view: progress bars while planning and the summary table afterwards."""

from __future__ import annotations

import math
from types import TracebackType

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
)
from rich.table import Table

from grasp_cli.planner import Plan

_PHASES = {"search": "Searching placements", "quality": "Scoring grasps × tasks"}


class ProgressView:
    """Rich progress bars, one per planner phase (a no-op when quiet)."""

    def __init__(self, console: Console, enabled: bool) -> None:
        self._progress = (
            Progress(
                TextColumn("{task.description:<24}"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                console=console,
                transient=False,
            )
            if enabled
            else None
        )
        self._task: TaskID | None = None

    def __enter__(self) -> ProgressView:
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


def _betas(beta: list[float]) -> str:
    texts = [f"{b / math.pi:.4f}π" for b in beta]
    return texts[0] if len(set(texts)) == 1 else " ".join(texts)


def summary(plan: Plan, paths: dict[str, str], elapsed: float) -> list[Table | str]:
    """Renderables for the end of ``grasp plan``."""
    s = plan.stats
    head = (
        f"[bold]{plan.problem.name}[/]: {s.feasible} feasible grasps from {s.placements} palm "
        f"placements (coupling tolerance {plan.problem.hand.coupling.tolerance:g})"
    )
    table = Table(title="Optimal grasp per task (Q: smaller is better, > 1 exceeds a limit)")
    table.add_column("task")
    table.add_column("grasp", justify="right")
    table.add_column("Q", justify="right")
    table.add_column("placement")
    table.add_column("β")
    names = [t.name for t in plan.problem.tasks]
    for name in names:
        table.add_column(f"Q for {name}", justify="right")
    for task in plan.problem.tasks:
        sel = plan.selections[task.name]
        if sel.optimal is None:
            table.add_row(task.name, "—", "none balances it", "", "", *[""] * len(names))
            continue
        g = plan.grasps[sel.optimal]
        place = " ".join(
            f"{k}={_angle(v)}" if abs(v) <= 2 * math.pi + 1e-9 else f"{k}={v:g}"
            for k, v in g.placement.items()
        )
        cross = []
        for other in names:
            q = plan.selections[other].qualities.get(sel.optimal)
            cross.append("pruned" if q is None else f"{q.quality:.4f}")
        table.add_row(
            task.name, str(g.id), f"{sel.quality:.4f}", place, _betas(list(g.beta)), *cross
        )
    timing = ", ".join(f"{k} {v:.2f} s" for k, v in plan.timings.items())
    tail = (
        f"{plan.lp_solves} LP solves and {plan.basis_checks} basis checks; {timing}; "
        f"{elapsed:.2f} s in all\nwrote " + "  ".join(paths.values())
    )
    return [head, table, tail]
