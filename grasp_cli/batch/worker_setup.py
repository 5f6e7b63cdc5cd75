"""Set-up of the local cluster's worker processes (a Dask preload module).

Ctrl-C in a terminal reaches every process of the foreground group, the workers too; the batch's
client handles it (it stops the cluster and writes the summary), so the workers ignore it rather
than each printing a traceback. For the same reason a worker whose heartbeat finds the scheduler
already gone (the cluster closing under it, as an interrupted batch closes it) says nothing: the
client has the batch's outcome, and Dask would print the lost connection's traceback.
"""

from __future__ import annotations

import logging
import signal
from typing import Any

#: what a local worker logs when its heartbeat finds the scheduler gone (distributed.worker)
HEARTBEAT_LOST = "Failed to communicate with scheduler during heartbeat"


class _ClosingCluster(logging.Filter):
    """Drops the heartbeat's lost-scheduler record, keeps every other."""

    def filter(self, record: logging.LogRecord) -> bool:
        return not record.getMessage().startswith(HEARTBEAT_LOST)


def dask_setup(worker: Any) -> None:
    """Called by Dask in each worker process as it starts (and restarts)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    quiet = logging.getLogger("distributed.worker")
    if not any(isinstance(f, _ClosingCluster) for f in quiet.filters):
        quiet.addFilter(_ClosingCluster())
