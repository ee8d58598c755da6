"""The cloud process: cloud_planner_node in its own executor (it can run on another host).

Run by ``scripts/run_mission.py``; ROS arguments pass through. Serves until Ctrl-C / SIGINT.
"""
from __future__ import annotations

import sys

from uav_setup import env

env.ensure()

from cloud_planner_node.node import CloudPlannerNode  # noqa: E402
from uav_graph.process import serve  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    return serve("cloud", lambda: [CloudPlannerNode()], argv=argv)


if __name__ == "__main__":
    sys.exit(main())
