#!/usr/bin/env python3
"""Record chosen topics of a running graph into a rosbag2 (MCAP) until Ctrl-C; nothing received is lost."""
import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import sys
from pathlib import Path

import rclpy
from rclpy.executors import ExternalShutdownException

from uav_setup.node_config import GRAPH_PARAMS
from uav_bags.recorder import RecorderNode
from uav_interfaces.contract import NAMESPACE, TOPICS
from uav_setup.cli import OneLineParser
from uav_interfaces.executor import StaticSingleThreadedExecutor


def main() -> int:
    parser = OneLineParser(description=__doc__)
    parser.add_argument("--out", type=Path, required=True, help="bag folder to create")
    parser.add_argument("--topics", nargs="*", default=sorted(TOPICS), help="contract topics (default all)")
    parser.add_argument("--namespace", default=NAMESPACE)
    parser.add_argument("--domain-id", type=int, default=None)
    args = parser.parse_args()
    unknown = sorted(set(args.topics) - set(TOPICS))
    if unknown:
        parser.error(f"--topics: unknown {unknown}; the contract has {sorted(TOPICS)}")
    if args.out.exists():
        parser.error(f"--out {args.out} exists; choose a new folder")
    rclpy.init(args=["record", "--ros-args", "--params-file", str(GRAPH_PARAMS)], domain_id=args.domain_id)
    executor = StaticSingleThreadedExecutor()
    node = RecorderNode(str(args.out), args.namespace, [TOPICS[t] for t in args.topics])
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        for _ in range(1000):  # drain what already arrived before closing the bag
            executor.spin_once(timeout_sec=0.0)
    finally:
        counts = node.close()
        print({k: v for k, v in sorted(counts.items())})
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
