#!/usr/bin/env python3
"""Benchmark what one message costs in rclpy and Fast DDS between two processes, as the graph runs them.

Both ends use this project's transport: the loopback Fast DDS profile (config/fastdds_loopback.xml), the
graph's executor (uav_interfaces/executor.py), the sensor QoS and publishers and subscriptions without
QoS-event handlers (uav_interfaces/ros.py). No work is done with the messages, so the figures are the
floor under any node written on rclpy here:

- stream: sensor_msgs/Imu in bursts of ``--burst`` every ``--period`` ms (the simulator's ticks) to a sink
  in another process; CPU time per message of the publisher and of the sink (its executor, the take and
  the deserialisation, the callback, and Fast DDS's receiving thread);
- ping-pong: an Imu out and a nav_msgs/Odometry back, as the navigation loop does (the simulator waits
  for the estimate it flies on); wall time per round trip and CPU time per round trip of each side.

Compare with ``scripts/bench_mission.py``'s "ROS/DDS per taken" column: the same cost inside a flight.
Prints a markdown table; the README quotes it.
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import argparse
import json
import os
import subprocess
import sys
import time

from uav_setup import env
from uav_setup.cli import OneLineParser
from uav_setup.env import default_domain_id

READY_TIMEOUT = 20.0  # s for the two ends to discover each other


def _node(name: str):
    import rclpy
    from rclpy.node import Node

    from uav_interfaces.executor import StaticSingleThreadedExecutor

    rclpy.init()
    node, executor = Node(name), StaticSingleThreadedExecutor()
    executor.add_node(node)
    return node, executor


def _close(node) -> None:
    import rclpy

    node.destroy_node()
    rclpy.shutdown()


def _wait_for(executor, matched) -> None:
    end = time.monotonic() + READY_TIMEOUT
    while not matched():
        if time.monotonic() > end:
            raise SystemExit("bench_transport: the two processes did not discover each other")
        executor.spin_once(timeout_sec=0.05)
    time.sleep(0.5)  # discovery's own traffic settles


def serve(role: str, count: int) -> None:
    """The other process: ``sink`` takes ``count`` Imu messages; ``echo`` answers each with an Odometry.
    Prints its CPU time per message as one JSON line."""
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Imu

    from uav_interfaces.ros import publisher, qos, subscription

    node, executor = _node(f"bench_{role}")
    got = [0]
    out = publisher(node, Odometry, "bench/back", qos("sensor")) if role == "echo" else None
    answer = Odometry()

    def on_imu(msg: Imu) -> None:
        got[0] += 1
        if out is not None:
            answer.header.stamp = msg.header.stamp
            out.publish(answer)
    subscription(node, Imu, "bench/out", on_imu, qos("sensor", depth=1000))
    end, cpu0 = None, 0.0
    while got[0] < count and (end is None or time.monotonic() < end):
        executor.spin_once(timeout_sec=0.5)
        if end is None and got[0]:  # timed from the first message on
            end, cpu0 = time.monotonic() + 120.0, time.process_time()
    print(json.dumps({"got": got[0], "cpu_us": (time.process_time() - cpu0) / max(got[0] - 1, 1) * 1e6}), flush=True)


def _other(role: str, count: int) -> subprocess.Popen:
    """The other process, in this one's ROS domain."""
    return subprocess.Popen([sys.executable, __file__, "--serve", role, "--count", str(count)], stdout=subprocess.PIPE,
                            text=True)


def _report(proc: subprocess.Popen) -> dict:
    out, _ = proc.communicate(timeout=180)
    return json.loads(out.strip().splitlines()[-1])


def stream(count: int, burst: int, period: float) -> dict:
    from sensor_msgs.msg import Imu

    from uav_interfaces.ros import publisher, qos

    sink = _other("sink", count)
    node, executor = _node("bench_source")
    pub = publisher(node, Imu, "bench/out", qos("sensor"))
    _wait_for(executor, lambda: pub.get_subscription_count() > 0)
    msg = Imu()
    t0, cpu0 = time.perf_counter(), time.process_time()
    for i in range(count):
        msg.header.stamp.nanosec = i
        pub.publish(msg)
        if (i + 1) % burst == 0:
            time.sleep(period * 1e-3)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - t0
    received = _report(sink)
    _close(node)
    return {"sent": count, "got": received["got"], "pub_us": cpu / count * 1e6, "sink_us": received["cpu_us"],
            "wall_us": wall / count * 1e6}


def ping_pong(count: int) -> dict:
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Imu

    from uav_interfaces.ros import publisher, qos, subscription

    echo = _other("echo", count)
    node, executor = _node("bench_ping")
    back = [0]
    pub = publisher(node, Imu, "bench/out", qos("sensor"))
    subscription(node, Odometry, "bench/back", lambda _: back.__setitem__(0, back[0] + 1), qos("sensor", depth=1000))
    _wait_for(executor, lambda: pub.get_subscription_count() > 0 and node.count_publishers("bench/back") > 0)
    msg = Imu()
    t0, cpu0 = time.perf_counter(), time.process_time()
    for i in range(count):
        msg.header.stamp.nanosec = i
        pub.publish(msg)
        end = time.monotonic() + 1.0
        while back[0] <= i and time.monotonic() < end:  # best effort: a lost one is not waited for
            executor.spin_once(timeout_sec=0.1)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - t0
    answered = _report(echo)
    _close(node)
    return {"sent": count, "got": back[0], "pub_us": cpu / count * 1e6, "sink_us": answered["cpu_us"],
            "wall_us": wall / count * 1e6}


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=5000, help="messages per measurement")
    parser.add_argument("--burst", type=int, nargs="+", default=[1, 5], help="messages per burst of the stream")
    parser.add_argument("--period", type=float, default=5.0, help="ms between the stream's bursts")
    parser.add_argument("--domain-id", type=int, default=None)
    parser.add_argument("--serve", choices=["sink", "echo"], help=argparse.SUPPRESS)  # the other process
    args = parser.parse_args()
    if args.count < 2 or min(args.burst) < 1 or args.period < 0:
        parser.error(f"--count {args.count}, --burst {args.burst}, --period {args.period}: need a count of at "
                     "least 2, bursts of at least 1 and a period of at least 0")
    if args.domain_id is not None and not 0 <= args.domain_id <= env.MAX_DOMAIN_ID:
        parser.error(f"--domain-id {args.domain_id}: must be in [0, {env.MAX_DOMAIN_ID}] (Fast DDS refuses larger ids)")
    if args.serve:
        serve(args.serve, args.count)
        return 0
    os.environ["ROS_DOMAIN_ID"] = str(args.domain_id if args.domain_id is not None else default_domain_id())
    print(f"`scripts/bench_transport.py --count {args.count} --period {args.period:g}`: CPU time per message [us] "
          "of each process, wall time per message or round trip [us]\n")
    print("| measurement | sent | received | sender CPU | receiver CPU | wall |")
    print("|---|---:|---:|---:|---:|---:|")
    for burst in args.burst:
        r = stream(args.count, burst, args.period)
        print(f"| stream, bursts of {burst} every {args.period:g} ms | {r['sent']} | {r['got']} | {r['pub_us']:.0f} | "
              f"{r['sink_us']:.0f} | {r['wall_us']:.0f} |", flush=True)
    r = ping_pong(args.count)
    print(f"| ping-pong, Imu out and Odometry back | {r['sent']} | {r['got']} | {r['pub_us']:.0f} | {r['sink_us']:.0f} | "
          f"{r['wall_us']:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
