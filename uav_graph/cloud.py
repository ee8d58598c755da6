"""The cloud process: cloud_planner_node in its own executor (it can run on another host).

Run by ``scripts/run_mission.py``; ROS arguments pass through. Serves until Ctrl-C / SIGINT.
"""
from __future__ import annotations

import sys

from uav_graph import env

env.ensure()

import rclpy  # noqa: E402
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor  # noqa: E402

from cloud_planner_node.node import CloudPlannerNode  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    rclpy.init(args=sys.argv if argv is None else argv)
    executor = SingleThreadedExecutor()
    node = CloudPlannerNode()
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
