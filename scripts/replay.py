#!/usr/bin/env python3
"""Republish a recorded flight's sensor topics and /clock on sim time (see uav_graph/replay.py)."""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from uav_graph import env  # noqa: E402

env.ensure()
import rclpy  # noqa: E402
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor  # noqa: E402

from uav_graph.replay import ReplayNode, drive  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("bag", type=Path, help="bag folder (e.g. OUT/bag)")
    parser.add_argument("--rate", type=float, default=1.0, help="x real time; 0 = lock-step with --peers")
    parser.add_argument("--peers", nargs="*", default=[], help="fully qualified lock-step peer node names")
    parser.add_argument("--namespace", default="/uav1")
    parser.add_argument("--domain-id", type=int, default=None)
    args = parser.parse_args()
    if not args.bag.exists():
        parser.error(f"bag {args.bag} does not exist")
    rclpy.init(domain_id=args.domain_id)
    executor = SingleThreadedExecutor()
    node = ReplayNode(args.bag, args.namespace, tuple(args.peers), args.rate)
    executor.add_node(node)
    try:
        drive(executor, node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        print({k: v for k, v in sorted(node.published.items())})
        node.close()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
