"""The ``grasp`` command in a child process, as the interrupt and batch tests run it."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from typing import Any

#: ``grasp`` from the code under test (no installed console script needed)
GRASP = [sys.executable, "-c", "from grasp_cli.cli import main; main()"]


def _default_sigint() -> None:
    # a shell's background job inherits SIGINT ignored, and Python then keeps ignoring it
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start(*args: str, env: dict[str, str] | None = None, **popen: Any) -> subprocess.Popen[str]:
    """``grasp ARGS`` running, its output piped, ready to receive Ctrl-C (``env`` adds to the
    environment; other keywords go to Popen, e.g. start_new_session)."""
    return subprocess.Popen(
        [*GRASP, *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=None if env is None else os.environ | env,
        preexec_fn=_default_sigint,
        **popen,
    )


def run(
    *args: str, timeout: float = 300, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    """``grasp ARGS`` to the end, its output captured."""
    return subprocess.run(
        [*GRASP, *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=None if env is None else os.environ | env,
    )
