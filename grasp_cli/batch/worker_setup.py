"""Set-up of the local cluster's worker processes (a Dask preload module).

Ctrl-C in a terminal reaches every process of the foreground group, the workers too; the batch's
client handles it (it stops the cluster and writes the summary), so the workers ignore it rather
than each printing a traceback.
"""

from __future__ import annotations

import signal
from typing import Any


def dask_setup(worker: Any) -> None:
    """Called by Dask in each worker process as it starts (and restarts)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
