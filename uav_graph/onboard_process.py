"""The onboard process: the vehicle simulator (the vehicle's world; the estimator has its own process).

Run by ``scripts/run_mission.py``; ROS arguments (``--ros-args --params-file ... -r __ns:=/uav1``) pass
through. After the flight ends it keeps serving its latched topics until Ctrl-C / SIGINT.
"""
from __future__ import annotations

import sys

from uav_setup import env

env.ensure()

from uav_graph.process import serve  # noqa: E402
from uav_sim_node.node import UavSimNode, drive  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    return serve("onboard", lambda: [UavSimNode()], lambda executor, nodes, stop: drive(executor, nodes[0], stop=stop),
                 argv)


if __name__ == "__main__":
    sys.exit(main())
