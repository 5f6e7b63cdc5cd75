"""An ordered map over forked worker processes, for the search and the scoring.

Workers are forked, so they start at once with everything imported and the (read-only) payload in
place, unpickled; only the small work items and the results cross between processes. Results come
back in item order, so the outcome is the same with any number of workers.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

Item = TypeVar("Item")
Result = TypeVar("Result")

_PAYLOAD: Any = None
_FUNCTION: Any = None


def available_cores() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


def _worker_start() -> None:
    """Workers leave Ctrl-C (and SIGTERM) to the parent, which stops the pool."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _call(item: Any) -> Any:
    return _FUNCTION(_PAYLOAD, item)


def spans(count: int, step: int) -> list[tuple[int, int]]:
    """``[start, stop)`` ranges of at most ``step`` items covering ``count``: units of work."""
    return [(i, min(i + step, count)) for i in range(0, count, step)]


def ordered_map(
    function: Callable[[Any, Item], Result],
    payload: Any,
    items: Sequence[Item],
    workers: int,
) -> Iterator[Result]:
    """``function(payload, item)`` for each item, in order, over ``workers`` processes."""
    global _PAYLOAD, _FUNCTION
    if workers <= 1 or len(items) <= 1:
        for item in items:
            yield function(payload, item)
        return
    import multiprocessing

    from threadpoolctl import threadpool_limits

    _PAYLOAD, _FUNCTION = payload, function
    # BLAS on one thread while the pool runs, set before the fork so the workers inherit it: the
    # pool has a process per core already, and the BLAS threads of forked workers fighting over
    # the cores made two workers no faster than one (the gripper's search: 8.1 s with one worker
    # and with two; 4.0 s with two single-threaded)
    try:
        with (
            threadpool_limits(limits=1, user_api="blas"),
            multiprocessing.get_context("fork").Pool(workers, initializer=_worker_start) as pool,
        ):
            yield from pool.imap(_call, items)
    finally:
        _PAYLOAD = _FUNCTION = None
