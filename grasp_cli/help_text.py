"""The commands' help as the terminal shows it: prose wrapped once, flags shown as flags.

Typer's rich help keeps a docstring's hard line breaks and then wraps again at the terminal's
width, so a sentence broken at 90 columns in the source comes out at 80 as a full line, a short
one and a full one. :func:`reflow` joins each paragraph's lines first (blank lines stay
paragraph breaks; a line of its own that is a command example, ``[cyan]…[/]``, stays one), so
the terminal wraps each paragraph once. Typer 0.29 also shows every boolean option with a type,
``--force <bool>``, as if it took a value: :func:`show_flags_as_flags` leaves a flag's type out.
"""

from __future__ import annotations

import inspect
from typing import Any

import typer


def reflow(doc: str) -> str:
    """A docstring's paragraphs, each on one line (examples on a line of their own kept)."""
    paragraphs = inspect.cleandoc(doc).split("\n\n")
    return "\n\n".join(_join(p.splitlines()) for p in paragraphs)


def _join(lines: list[str]) -> str:
    out: list[str] = []
    for line in (s.strip() for s in lines):
        if out and not _example(line) and not _example(out[-1]):
            out[-1] = f"{out[-1]} {line}"
        else:
            out.append(line)
    return "\n".join(out)


def _example(line: str) -> bool:
    """Whether a line is a command example standing on its own (nothing joins onto it)."""
    return line.startswith("[cyan]") and line.endswith("[/]")


def reflow_commands(app: typer.Typer) -> None:
    """Every command's help (its docstring, or the help given) reflowed, and the app's own."""
    for info in app.registered_commands:
        doc = info.help or inspect.getdoc(info.callback) or ""
        info.help = reflow(doc)
    if isinstance(app.info.help, str):
        app.info.help = reflow(app.info.help)


def show_flags_as_flags() -> None:
    """Leave a boolean flag's type out of the rich help (``--force``, not ``--force <bool>``)."""
    from typer.core import TyperOption

    shown = TyperOption.display_type_rich
    if getattr(shown, "leaves_flags_bare", False):
        return

    def display(self: TyperOption, ctx: Any) -> str | None:
        return None if self.is_flag and not self.count else shown(self, ctx)

    display.leaves_flags_bare = True  # type: ignore[attr-defined]
    TyperOption.display_type_rich = display  # type: ignore[method-assign]
