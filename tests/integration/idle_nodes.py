"""Idle rclpy nodes, as a user's ROS tools open on the domain (ros2 topic echo, a bridge) before a run."""
from __future__ import annotations

import subprocess
import sys

IDLE = """
import sys
import rclpy
rclpy.init()
node = rclpy.create_node(sys.argv[1])
print("up", flush=True)
while True:
    rclpy.spin_once(node, timeout_sec=0.5)
"""


def idle_nodes(count: int, environment: dict) -> list[subprocess.Popen]:
    """``count`` idle rclpy nodes, each a participant of its own, up before the call returns."""
    nodes = [subprocess.Popen([sys.executable, "-c", IDLE, f"idle_tool_{k}"], env=environment,
                              stdout=subprocess.PIPE, text=True) for k in range(count)]
    for node in nodes:
        assert node.stdout.readline().strip() == "up"
    return nodes
