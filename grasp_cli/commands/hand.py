"""``grasp hand``: what the tool finds in a URDF hand, printed."""

from __future__ import annotations

from pathlib import Path

from rich.console import Console

from grasp_cli.commands.session import configure_logging, guard


def run(urdf: Path, root: str | None, debug: bool = False) -> None:
    """The whole of ``grasp hand``: the hand's anatomy as tables."""
    from grasp_cli.hand.anatomy import analyse
    from grasp_cli.terminal import hand_summary

    configure_logging(debug)
    with guard(debug):
        hand = analyse(urdf, root)
    console = Console()
    for item in hand_summary(hand):
        console.print(item)
