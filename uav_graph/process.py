"""One node process of the graph: start its nodes, serve until Ctrl-C / SIGINT, stop, report.

SIGINT and SIGTERM set a flag that the serving loop checks between callbacks, instead of raising in
whatever line runs: a message being published when the runner stops the graph is published and counted,
never one without the other.

The onboard, estimator and cloud processes that ``scripts/run_mission.py`` starts all run through
:func:`serve`. When the runner sets ``UAV_RISK_PUBLISHED_DIR``, each process writes there, as it stops,
how many messages it published per topic (``<process>-<pid>.json``), so that a run in separate processes
can compare what was published with what the recorder holds, and where its time went (each node's timed
work, uav_interfaces/work.py, the process's CPU time, and the messages its executor took per topic). A
process killed with SIGKILL writes nothing.
"""
from __future__ import annotations

import json
import os
import signal
import sys
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from uav_interfaces.work import cpu_seconds, summed

PUBLISHED_DIR = "UAV_RISK_PUBLISHED_DIR"


def serve(name: str, make_nodes: Callable[[], list], drive: Callable | None = None,
          argv: list[str] | None = None) -> int:
    """Create ``make_nodes()`` in one executor; ``drive(executor, nodes, stop)`` runs first (the simulator's
    stepping, until ``stop()``), then the nodes are spun until SIGINT or SIGTERM. Returns the exit code."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.signals import SignalHandlerOptions

    from uav_interfaces.executor import StaticSingleThreadedExecutor

    rclpy.init(args=sys.argv if argv is None else argv, signal_handler_options=SignalHandlerOptions.NO)
    stopping = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stopping.set())
    executor = StaticSingleThreadedExecutor()
    nodes = make_nodes()
    for node in nodes:
        executor.add_node(node)
    try:
        if drive is not None:
            drive(executor, nodes, stopping.is_set)
        while not stopping.is_set() and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except ExternalShutdownException:
        pass
    finally:
        report_published(name, nodes, executor.taken)
        executor.shutdown()
        for node in reversed(nodes):
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def report_published(name: str, nodes: list, taken: dict[str, int]) -> Path | None:
    """Write the messages ``nodes`` published per topic, and those the process ``taken`` per topic, to the
    runner's folder, if it asked for them."""
    folder = os.environ.get(PUBLISHED_DIR)
    if not folder:
        return None
    path = Path(folder) / f"{name}-{os.getpid()}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    report = {"process": name, "published": published_by(nodes), "taken": dict(taken), "work_s": work_by(nodes),
              "cpu_s": cpu_seconds()}
    path.write_text(json.dumps(report, indent=1, sort_keys=True) + "\n")
    return path


def published_by(nodes: list) -> dict[str, int]:
    """Messages the ``nodes`` published per topic (each node's ``published()``), summed."""
    return summed(node.published() for node in nodes)


def work_by(nodes: list) -> dict[str, float]:
    """Wall seconds the ``nodes`` spent per kind of timed work, summed."""
    return summed(node.work.seconds for node in nodes if hasattr(node, "work"))


@dataclass(frozen=True)
class Reports:
    """What the processes of a run reported as they stopped (see :func:`report_published`)."""

    published: dict[str, int]               # messages published per topic, summed over the processes
    taken: dict[str, int]                   # messages taken per topic, summed over the processes
    work: dict[str, dict[str, float]]       # per process name (its restarts summed): CPU seconds and timed work
    count: int                              # how many processes reported


def collect(folder: Path) -> Reports:
    """The reports the processes of a run wrote to ``folder``, read once and summed."""
    reports = _reports(folder)
    work: dict[str, dict[str, float]] = {}
    for r in reports:
        entry = work.setdefault(r["process"], {})
        for kind, s in {"cpu": r["cpu_s"], **r["work_s"]}.items():
            entry[kind] = entry.get(kind, 0.0) + s
    return Reports(summed(r["published"] for r in reports), summed(r["taken"] for r in reports), work, len(reports))


def _reports(folder: Path) -> list[dict]:
    return [json.loads(path.read_text()) for path in sorted(Path(folder).glob("*.json"))]
