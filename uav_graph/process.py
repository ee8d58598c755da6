"""One node process of the graph: start its nodes, serve until Ctrl-C / SIGINT, stop, report.

The onboard, estimator and cloud processes that ``scripts/run_mission.py`` starts all run through
:func:`serve`. When the runner sets ``UAV_RISK_PUBLISHED_DIR``, each process writes there, as it stops,
how many messages it published per topic (``<process>-<pid>.json``), so that a run in separate processes
can compare what was published with what the recorder holds. A process killed with SIGKILL writes nothing.
"""
from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Callable

PUBLISHED_DIR = "UAV_RISK_PUBLISHED_DIR"


def serve(name: str, make_nodes: Callable[[], list], drive: Callable | None = None,
          argv: list[str] | None = None) -> int:
    """Create ``make_nodes()`` in one executor; ``drive(executor, nodes)`` runs first (the simulator's
    stepping), then the nodes are spun until SIGINT. Returns the process's exit code."""
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    rclpy.init(args=sys.argv if argv is None else argv)
    executor = SingleThreadedExecutor()
    nodes = make_nodes()
    for node in nodes:
        executor.add_node(node)
    try:
        if drive is not None:
            drive(executor, nodes)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        report_published(name, nodes)
        executor.shutdown()
        for node in reversed(nodes):
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def report_published(name: str, nodes: list) -> Path | None:
    """Write the messages ``nodes`` published per topic to the runner's folder, if it asked for them."""
    folder = os.environ.get(PUBLISHED_DIR)
    if not folder:
        return None
    path = Path(folder) / f"{name}-{os.getpid()}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(published_by(nodes), indent=1, sort_keys=True) + "\n")
    return path


def published_by(nodes: list) -> dict[str, int]:
    """Messages the ``nodes`` published per topic (each node's ``published()``), summed."""
    return _summed(node.published() for node in nodes)


def collect_published(folder: Path) -> tuple[dict[str, int], int]:
    """The counts the processes of a run reported (see :func:`report_published`), summed per topic, and
    how many processes reported."""
    reports = sorted(Path(folder).glob("*.json"))
    return _summed(json.loads(path.read_text()) for path in reports), len(reports)


def _summed(counts) -> dict[str, int]:
    total: dict[str, int] = {}
    for c in counts:
        for topic, n in c.items():
            total[topic] = total.get(topic, 0) + int(n)
    return total
