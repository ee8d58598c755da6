"""Where the campaigns' flights run: Dask distributed (docs/design.md, "A fleet"), on one machine or many.

Without a scheduler address, :func:`map_unordered` starts a ``LocalCluster`` of ``workers`` worker
processes with one thread each (each flight's predictions then use the cores its worker has to itself,
``uav_studies.campaign.CampaignFlight.threads``); with ``scheduler`` (``tcp://HOST:8786``) it submits to a running
cluster, whose workers need this checkout, its set-up and the same ``PYTHONPATH`` (README "Campaigns on a
cluster"). Results come back as they finish, so the caller can write each one at once and an interrupted
campaign resumes. A job that raises ends the map with :class:`ClusterError` naming the job; what was
written before it stays.
"""
from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterable, Iterator
from typing import TypeVar

J = TypeVar("J")
R = TypeVar("R")


class ClusterError(RuntimeError):
    """No cluster at the scheduler's address, or a job failed on a worker; the message says which."""


def flight_threads(workers: int, scheduler: str | None) -> int:
    """The prediction threads each flight may use: its share of this machine's cores on a LocalCluster of
    ``workers``; one on a cluster, whose workers' cores this machine does not know."""
    return 1 if scheduler else max((os.cpu_count() or 1) // max(workers, 1), 1)


@contextlib.contextmanager
def client(workers: int, scheduler: str | None = None):
    """A Dask client: of a new LocalCluster of ``workers`` processes, or of the cluster at ``scheduler``."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        from cloud_planner_node.distributed import ClusterUnavailable, connect

        try:
            c = connect(scheduler)
        except ClusterUnavailable as exc:
            raise ClusterError(f"--scheduler {scheduler}: {exc}") from None
        with c:
            yield c
        return
    with LocalCluster(n_workers=max(workers, 1), threads_per_worker=1, processes=True, dashboard_address=None,
                      host="127.0.0.1") as cluster, Client(cluster) as c:
        yield c


def map_unordered(fn: Callable[[J], R], jobs: Iterable[J], workers: int = 1,
                  scheduler: str | None = None) -> Iterator[tuple[J, R]]:
    """(job, fn(job)) for every job, as each finishes, on the cluster :func:`client` gives."""
    jobs = list(jobs)
    if not jobs:
        return
    from dask.distributed import as_completed

    with client(workers, scheduler) as c:
        futures = {c.submit(fn, job, pure=False): job for job in jobs}
        for future in as_completed(futures):
            job = futures[future]
            try:
                result = future.result()
            except Exception as exc:  # a worker's failure arrives here as its own exception
                raise ClusterError(f"{job}: {type(exc).__name__}: {exc}") from None
            yield job, result
