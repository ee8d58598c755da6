"""The estimator process: estimator_node on its own, so that the supervisor can restart it mid-flight.

A restarted estimator warm-starts from the checkpoint its predecessor kept (``checkpoint`` parameter,
estimator_node/checkpoint.py). Run by ``scripts/run_mission.py``; ROS arguments pass through.
"""
from __future__ import annotations

import sys

from uav_setup import env

env.ensure()

from estimator_node.node import EstimatorNode  # noqa: E402
from uav_graph.process import serve  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    return serve("estimator", lambda: [EstimatorNode()], argv=argv)


if __name__ == "__main__":
    sys.exit(main())
