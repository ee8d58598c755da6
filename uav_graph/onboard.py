"""The onboard process: the vehicle simulator and the estimator in one executor.

Run by ``scripts/run_mission.py``; ROS arguments (``--ros-args --params-file ... -r __ns:=/uav1``) pass
through. After the flight ends it keeps serving its latched topics until Ctrl-C / SIGINT.
"""
from __future__ import annotations

import sys

from uav_graph import env

env.ensure()

import rclpy  # noqa: E402
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor  # noqa: E402

from estimator_node.node import EstimatorNode  # noqa: E402
from uav_sim_node.node import UavSimNode, drive  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    rclpy.init(args=sys.argv if argv is None else argv)
    executor = SingleThreadedExecutor()
    sim, estimator = UavSimNode(), EstimatorNode()
    for node in (sim, estimator):
        executor.add_node(node)
    try:
        drive(executor, sim)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        for node in (estimator, sim):
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
