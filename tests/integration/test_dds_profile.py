"""The shipped Fast DDS profile as the kernel applies it: a participant's UDP sockets get the receive
buffer the profile asks for (so that a loaded machine does not drop a fleet's best-effort sensor streams
the lock-step lets the simulator send ahead), capped as the kernel caps it; and discovery that reaches every participant on the machine, however many
ROS tools were open first."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from uav_setup import env

from .idle_nodes import idle_nodes

pytestmark = [pytest.mark.ros, pytest.mark.fast]

PROBE = """
import os, subprocess, time
import rclpy
print(os.getpid())
rclpy.init()
node = rclpy.create_node("probe")
time.sleep(0.5)
print(subprocess.run(["ss", "-uamnp"], capture_output=True, text=True).stdout)
"""


def test_the_graphs_udp_sockets_get_the_profiles_receive_buffer(domain_id):
    probe = subprocess.run([sys.executable, "-c", PROBE], env=env.ros_environment(domain_id=domain_id),
                           capture_output=True, text=True, timeout=60)
    assert probe.returncode == 0, probe.stderr[-2000:]
    pid, *lines = probe.stdout.splitlines()
    own = [lines[i + 1] for i, line in enumerate(lines[:-1]) if f"pid={pid}," in line]  # ss: socket, then its memory
    buffers = [int(m.group(1)) for line in own if (m := re.search(r"\brb(\d+)", line))]
    assert len(buffers) >= 3, probe.stdout  # discovery's and user data's unicast sockets
    asked = env.socket_buffers()["receiveBufferSize"]
    cap = int(Path("/proc/sys/net/core/rmem_max").read_text())
    # Linux doubles SO_RCVBUF for its bookkeeping; a request above rmem_max is cut to it
    assert max(buffers) == 2 * min(asked, cap), buffers


TALK = """
import sys, time
import rclpy
from std_msgs.msg import String
rclpy.init()
node = rclpy.create_node(sys.argv[1])
heard = []
if sys.argv[1] == "talker":
    pub = node.create_publisher(String, "probe", 10)
    node.create_timer(0.1, lambda: pub.publish(String(data="hello")))
else:
    node.create_subscription(String, "probe", lambda m: heard.append(m.data), 10)
end = time.monotonic() + float(sys.argv[2])
while time.monotonic() < end and not heard:
    rclpy.spin_once(node, timeout_sec=0.1)
print("heard" if heard else "silent", flush=True)
"""


def test_two_nodes_find_each_other_behind_five_participants_already_on_the_domain(domain_id):
    """The initial peer 127.0.0.1 has no port: discovery reaches the participant slots the profile's
    maxInitialPeersRange covers (Fast DDS's default, 4, left two late nodes deaf to each other)."""
    environment = env.ros_environment(domain_id=domain_id)
    idle, pair = idle_nodes(5, environment), []
    try:
        pair = [subprocess.Popen([sys.executable, "-c", TALK, role, "20"], env=environment, stdout=subprocess.PIPE,
                                 text=True) for role in ("talker", "listener")]
        assert pair[1].communicate(timeout=60)[0].strip() == "heard"
    finally:
        for node in idle + pair:
            node.kill()
            node.wait()
