"""What long work reports while it runs: the planner's phases and how far each has come (the
terminal shows them as progress bars, terminal.py), and the report that shows nothing."""

from __future__ import annotations

from typing import Protocol


class Progress(Protocol):
    """What the planner reports while it works (the terminal shows it as progress bars)."""

    def start(self, phase: str, total: int) -> None: ...

    def advance(self, amount: int = 1) -> None: ...


class Silent:
    """Progress that shows nothing (a quiet command, a library caller)."""

    def start(self, phase: str, total: int) -> None:
        pass

    def advance(self, amount: int = 1) -> None:
        pass
