"""Where a node's wall time goes: each kind of work timed, for the mission benchmark (scripts/bench_mission.py).

A node keeps a :class:`WorkTimes` and wraps its work in ``with work.timed("kind"):``; its process reports
the totals beside its CPU time as it stops (uav_graph/process.py). What a process spent on the CPU
outside its timed work is the ROS and DDS overhead of moving its messages.
"""
from __future__ import annotations

import os
import time
from contextlib import contextmanager


class WorkTimes:
    """Wall seconds spent per kind of work (``timed``), summed over the node's life."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}

    @contextmanager
    def timed(self, kind: str):
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.add(kind, time.perf_counter() - t0)

    def add(self, kind: str, seconds: float) -> None:
        self.seconds[kind] = self.seconds.get(kind, 0.0) + seconds


def cpu_seconds() -> float:
    """This process's CPU time so far (user and system) [s]."""
    t = os.times()
    return t.user + t.system


def summed(tallies):
    """Several tallies (dicts of seconds per kind of work, or of messages per topic) summed per key."""
    total: dict = {}
    for tally in tallies:
        for key, value in tally.items():
            total[key] = total.get(key, 0) + value
    return total
