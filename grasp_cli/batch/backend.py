"""Where a batch's objects are planned: a Dask cluster, local or remote, behind one interface.

Locally (the default) a ``LocalCluster`` of single-threaded worker processes, one per core asked
for; with ``--scheduler`` the same work goes to an existing Dask scheduler (``dask scheduler`` and
``dask worker``, dask-jobqueue on Slurm or PBS, dask-kubernetes...). Either way each object is one
task, Dask's nannies restart a worker that dies and the scheduler reruns its task elsewhere (up to
``distributed.scheduler.allowed-failures`` times, then the object is recorded as failed).
"""

from __future__ import annotations

import logging
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from grasp_cli import __version__
from grasp_cli.batch.job import ERROR, Job, Outcome, plan_object
from grasp_cli.errors import InputError

log = logging.getLogger(__name__)


@contextmanager
def connect(workers: int, scheduler: str | None) -> Iterator[Any]:
    """A Dask client: on a new local cluster of ``workers`` processes, or on ``scheduler`` (an
    address such as tcp://host:8786, or a scheduler file)."""
    import dask
    from distributed import Client, LocalCluster

    if not log.isEnabledFor(logging.DEBUG):  # Dask's own chatter, unless --debug
        logging.getLogger("distributed").setLevel(logging.ERROR)
    # worker processes that may start children: a decomposition runs CoACD in a child process
    with dask.config.set({"distributed.worker.daemon": False}):
        if scheduler is None:
            cluster = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                silence_logs=logging.ERROR,
                preload=["grasp_cli.batch.worker_setup"],
            )
            try:
                with Client(cluster) as client:
                    yield client
            finally:
                cluster.close()
            return
        with _remote(scheduler) as client:
            _check_workers(client, scheduler)
            yield client


@contextmanager
def _remote(scheduler: str) -> Iterator[Any]:
    from distributed import Client

    # waits for the scheduler as long as Dask's distributed.comm.timeouts.connect (30 s)
    is_file = "://" not in scheduler and Path(scheduler).is_file()
    try:
        client = Client(scheduler_file=scheduler) if is_file else Client(scheduler)
    except (OSError, TimeoutError, ValueError) as exc:
        what = "scheduler file" if is_file else "address"
        raise InputError(
            f"cannot reach the Dask scheduler at {scheduler} ({what}): {exc}. Start one with "
            "`dask scheduler` (it prints its tcp:// address) and workers with `dask worker "
            "ADDRESS --nthreads 1`, or give a scheduler file (dask scheduler --scheduler-file)"
        ) from None
    with client:
        yield client


def _check_workers(client: Any, scheduler: str) -> None:
    """Refuse workers that run another grasp (their plans would differ); say when workers run
    several threads (each object is planned on one)."""
    try:
        versions = client.run(_worker_version)
    except ImportError:
        raise InputError(
            f"a worker of {scheduler} cannot import grasp_cli: install grasp on every worker "
            "(the same version as here)"
        ) from None
    other = {address: v for address, v in versions.items() if v != __version__}
    if other:
        raise InputError(
            f"workers of {scheduler} run another grasp version ({other}; this is "
            f"{__version__}): install the same version everywhere"
        )
    info = client.scheduler_info()["workers"]
    threads = {address: w.get("nthreads", 1) for address, w in info.items()}
    if any(n > 1 for n in threads.values()):
        log.warning(
            "workers of %s run several threads each; an object is planned on one thread, so "
            "start workers with --nthreads 1 and as many --nworkers as cores",
            scheduler,
        )
    if not info:
        log.warning("the scheduler %s has no workers yet: the objects wait for some", scheduler)


def _worker_version() -> str:
    import grasp_cli

    return grasp_cli.__version__


def outcomes(client: Any, jobs: list[Job]) -> Iterator[Outcome]:
    """Plan every job on the cluster; yield each outcome as it arrives (in completion order).

    A job whose task fails on the cluster (its worker died too often, or the task was lost) comes
    back as an ``error`` outcome with the reason. Stopping the iteration cancels what is left.
    """
    from distributed import as_completed

    run = uuid.uuid4().hex[:8]  # keys unique across runs sharing a scheduler
    futures = {
        client.submit(plan_object, job, key=f"grasp-plan-{job.name}-{run}", pure=False): job
        for job in jobs
    }
    try:
        for future in as_completed(futures):
            job = futures[future]
            try:
                yield future.result()
            except Exception as exc:
                yield Outcome(name=job.name, status=ERROR, message=_cluster_failure(exc))
            future.release()
    finally:
        client.cancel(list(futures))


def _cluster_failure(exc: Exception) -> str:
    from distributed import KilledWorker

    if isinstance(exc, KilledWorker):
        return (
            "the worker planning this object died, each time it was tried (out of memory, or a "
            "crash in a native library): plan it alone with grasp plan to see why"
        )
    return f"the cluster lost this object's task ({type(exc).__name__}: {exc})"
