"""The help of every command reads as prose at the terminal's width, flags look like flags, and
progress lines say what they do."""

from __future__ import annotations

import logging
import re

import numpy as np
import pytest
from typer.testing import CliRunner

from grasp_cli.cli import app
from grasp_cli.help_text import reflow

COMMANDS = [None] + [info.name for info in app.registered_commands]
SENTENCE_END = (".", ":", ";", "!", "?", ")")


def _help(command: str | None, width: int) -> list[str]:
    args = ["--help"] if command is None else [command, "--help"]
    result = CliRunner().invoke(app, args, env={"COLUMNS": str(width), "TERM": "dumb"})
    assert result.exit_code == 0, result.output
    return result.output.splitlines()


def _hard_breaks(rows: list[str], width: int) -> list[tuple[str, str]]:
    """Pairs of lines of one paragraph where the next line's first word would have fitted on
    the line before, which does not end a sentence: a break the terminal did not make."""
    found = []
    for a, b in zip(rows, rows[1:], strict=False):
        if not a.strip() or not b.strip() or a.rstrip().endswith(SENTENCE_END):
            continue
        if len(a.rstrip()) + 1 + len(b.split()[0]) <= width:
            found.append((a, b))
    return found


def _description(lines: list[str]) -> list[str]:
    """The text between the usage line and the first panel, without its one-space margin."""
    start = next(i for i, line in enumerate(lines) if "Usage:" in line) + 1
    stop = next((i for i, line in enumerate(lines) if line.startswith("╭")), len(lines))
    return [line[1:].rstrip() for line in lines[start:stop]]


def _command_cells(lines: list[str]) -> list[list[str]]:
    """The Commands panel's help cells, one list of lines per command."""
    if not any("Commands" in line for line in lines):
        return []
    start = next(i for i, line in enumerate(lines) if "Commands" in line) + 1
    cells: list[list[str]] = []
    for line in lines[start:]:
        if line.startswith("╰"):
            break
        body = line.strip("│").rstrip()
        name, text = body[:11].strip(), body[11:].rstrip()
        if name:
            cells.append([text])
        elif cells:
            cells[-1].append(text)
    return cells


@pytest.mark.parametrize("width", [80, 120])
@pytest.mark.parametrize("command", COMMANDS)
def test_help_wraps_once_at_the_terminal_width(command: str | None, width: int) -> None:
    lines = _help(command, width)
    text = _description(lines)
    assert text and any(t.strip() for t in text)
    assert _hard_breaks(text, width - 2) == []
    cells = _command_cells(lines)
    if command is None:
        assert len(cells) == len(COMMANDS) - 1
        cell = max(len(t) for c in cells for t in c)
        for c in cells:
            assert _hard_breaks(c, cell) == [], c


def test_the_root_help_gives_batch_and_view_as_one_paragraph_each() -> None:
    lines = _help(None, 80)
    cells = [" ".join(c) for c in _command_cells(lines)]
    assert any("the template scenario with its object replaced by each mesh in turn." in c
               for c in cells)  # fmt: skip
    assert any("with no network: each grasp in 3D" in c for c in cells)


@pytest.mark.parametrize("command", COMMANDS)
def test_flags_are_shown_as_flags(command: str | None) -> None:
    output = "\n".join(_help(command, 120))
    assert "<bool>" not in output
    assert re.search(r"--help\s+Show this message", output)


def test_a_value_option_still_shows_its_type() -> None:
    output = "\n".join(_help("plan", 120))
    assert re.search(r"--coupling-tolerance\s+<float", output)


def test_reflow_keeps_paragraphs_and_examples_on_their_own_lines() -> None:
    doc = """First line
    goes on here.

    The check:
    [cyan]grasp score a.json -s b.yaml[/]
    and then more
    words.
    """
    assert reflow(doc) == (
        "First line goes on here.\n\nThe check:\n[cyan]grasp score a.json -s b.yaml[/]\n"
        "and then more words."
    )


def test_decimating_a_hand_mesh_for_a_page_says_it_is_for_display() -> None:
    """The page decimates a hand's visual meshes for display only; its progress line says so
    (it used to say 'before decomposing', which the page does not do)."""
    from grasp_cli.geometry.mesh import simplified

    grid = np.stack(np.meshgrid(np.arange(12.0), np.arange(12.0)), axis=-1).reshape(-1, 2)
    vertices = np.column_stack([grid, np.zeros(len(grid))])
    faces = np.array([[i * 12 + j, i * 12 + j + 1, (i + 1) * 12 + j]
                      for i in range(11) for j in range(11)])  # fmt: skip
    lines: list[str] = []
    handler = logging.Handler(logging.INFO)
    handler.emit = lambda record: lines.append(record.getMessage())  # type: ignore[method-assign]
    logger = logging.getLogger("grasp.progress")  # a command's session stops its propagation
    level = logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    try:
        simplified(vertices, faces, 40, "to draw link palm (its visual mesh, for display only)")
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)
    text = "\n".join(lines)
    assert "simplifying 121 faces to 40 to draw link palm" in text
    assert "before decomposing" not in text
