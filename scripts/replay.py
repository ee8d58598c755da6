#!/usr/bin/env python3
"""Republish a recorded flight's sensor topics and /clock on sim time (see uav_bags/replay.py).

With ``--estimator OUT`` the flight is instead replayed in lock-step through a fresh estimator with the
run's parameters (RUN/params.yaml), its outputs recorded to OUT/bag and compared with the recorded ones.
"""
import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import sys
from pathlib import Path

import rclpy
from rclpy.executors import ExternalShutdownException

from uav_setup.node_config import GRAPH_PARAMS
from uav_bags.replay import ReplayNode, drive
from uav_interfaces.contract import NAMESPACE
from uav_setup.cli import OneLineParser
from uav_interfaces.executor import StaticSingleThreadedExecutor


def main() -> int:
    parser = OneLineParser(description=__doc__)
    parser.add_argument("bag", type=Path, help="bag folder (e.g. OUT/bag)")
    parser.add_argument("--rate", type=float, default=1.0, help="x real time; 0 = lock-step with --peers")
    parser.add_argument("--peers", nargs="*", default=[], help="fully qualified lock-step peer node names")
    parser.add_argument("--namespace", default=NAMESPACE)
    parser.add_argument("--domain-id", type=int, default=None)
    parser.add_argument("--estimator", type=Path, metavar="OUT",
                        help="rerun the estimator on the flight and compare with its recorded outputs")
    args = parser.parse_args()
    if not args.bag.exists():
        parser.error(f"bag {args.bag} does not exist")
    if args.estimator:
        return rerun(args)
    rclpy.init(args=["replay", "--ros-args", "--params-file", str(GRAPH_PARAMS)], domain_id=args.domain_id)
    executor = StaticSingleThreadedExecutor()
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


def rerun(args) -> int:
    from uav_setup.env import default_domain_id
    from uav_bags.rerun import rerun_estimator

    run_dir = args.bag.resolve().parent
    if not (run_dir / "params.yaml").exists():
        print(f"error: {run_dir / 'params.yaml'} (the run's node parameters) not found", file=sys.stderr)
        return 2
    domain = args.domain_id if args.domain_id is not None else default_domain_id()
    result = rerun_estimator(run_dir, args.estimator, domain)
    same = True
    for topic, r in result.items():
        print(f"{topic}: recorded {r['recorded']}, rerun {r['rerun']}, identical {r['identical']}")
        same &= r["recorded"] == r["rerun"] == r["identical"]
    print("the rerun reproduces the recorded estimates" if same else "the rerun DIFFERS from the recording")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
