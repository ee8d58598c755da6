"""Two hosts on one machine (uav_graph/hosts.py): DDS between vehicle and cloud crosses the veth link
and nothing else, and taking the link down is a real cut. (The whole mission on two hosts:
tests/integration/test_closed_loop.py.)"""
from __future__ import annotations

import re
import subprocess
import sys
import textwrap
import threading
import time
import xml.etree.ElementTree as ET

import pytest

from uav_setup import env

from uav_graph import hosts
from uav_graph.hosts import HostPair

TALKER = """
import sys, time, rclpy
from std_msgs.msg import String
rclpy.init()
node = rclpy.create_node("talker")
pub = node.create_publisher(String, "chatter", 10)
t0, i = time.monotonic(), 0
while time.monotonic() - t0 < float(sys.argv[1]):
    pub.publish(String(data=str(i)))
    i += 1
    rclpy.spin_once(node, timeout_sec=0.05)
"""
LISTENER = """
import sys, time, rclpy
from rclpy.qos import qos_profile_sensor_data
from std_msgs.msg import String
rclpy.init()
node = rclpy.create_node("listener")
node.create_subscription(String, "chatter", lambda m: print(time.monotonic(), flush=True), qos_profile_sensor_data)
t0 = time.monotonic()
while time.monotonic() - t0 < float(sys.argv[1]):
    rclpy.spin_once(node, timeout_sec=0.05)
"""
RUN_FOR = 120.0  # [s] the scripts' own limit; the test stops them as soon as it has heard enough


def _hear(process: subprocess.Popen) -> list[float]:
    """The times a listener prints, gathered as they come by a thread that ends with the process."""
    times: list[float] = []

    def read() -> None:
        for line in process.stdout:
            times.append(float(line))
    threading.Thread(target=read, daemon=True).start()
    return times


def _wait_until(condition, what: str, timeout: float = RUN_FOR / 2) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"not within {timeout} s: {what}"
        time.sleep(0.1)


@pytest.mark.fast
def test_each_host_gets_its_own_addresses_and_a_profile_without_shared_memory():
    pair = HostPair.for_domain(42)
    assert (pair.onboard.address, pair.cloud.address) == ("10.203.42.1", "10.203.42.2")
    assert all(len(h.device) <= 15 for h in pair.hosts)  # Linux interface names
    root = ET.fromstring(pair.profile(pair.cloud).split("\n", 1)[1])
    ns = {"f": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}
    assert [t.text for t in root.iterfind(".//f:transport_descriptor/f:type", ns)] == ["UDPv4"]
    assert [a.text for a in root.iterfind(".//f:interfaceWhiteList/f:address", ns)] == ["10.203.42.2"]
    peers = [a.text for a in root.iterfind(".//f:initialPeersList//f:address", ns)]
    assert sorted(peers) == ["10.203.42.1", "10.203.42.2"]
    assert root.find(".//f:useBuiltinTransports", ns).text == "false"
    udp = root.find(".//f:transport_descriptor", ns)  # the socket buffers of the loopback profile
    assert {n: int(udp.findtext(f"f:{n}", namespaces=ns)) for n in env.socket_buffers()} == env.socket_buffers()
    with pytest.raises(ValueError, match="domain id 300"):
        HostPair.for_domain(300)


@pytest.mark.ros
def test_dds_crosses_only_the_link_and_a_cut_stops_it(tmp_path, domain_id):
    """A talker on the vehicle's host, a listener on each host. While the link is down the cloud's
    listener hears nothing and the vehicle's own keeps hearing; after it is up the cloud hears again.
    Every DDS socket is bound to the host's veth address."""
    reason = hosts.available()
    if reason:
        pytest.skip(reason)
    (tmp_path / "talker.py").write_text(textwrap.dedent(TALKER))
    (tmp_path / "listener.py").write_text(textwrap.dedent(LISTENER))
    pair = HostPair.for_domain(domain_id)
    pair.create()
    processes: list[subprocess.Popen] = []
    try:
        profiles = pair.write_profiles(tmp_path)

        def start(host, script: str) -> subprocess.Popen:
            environment = env.ros_environment(domain_id=domain_id, profile=profiles[host])
            processes.append(subprocess.Popen(pair.command(host, [sys.executable, str(tmp_path / script),
                                                                  str(RUN_FOR)]),
                                              env=environment, stdout=subprocess.PIPE, text=True))
            return processes[-1]
        listeners = {"cloud": start(pair.cloud, "listener.py"), "local": start(pair.onboard, "listener.py")}
        start(pair.onboard, "talker.py")
        heard = {name: _hear(process) for name, process in listeners.items()}
        # Start the clock once both listeners hear: on a loaded machine the processes take seconds to start.
        _wait_until(lambda: all(len(times) > 0 for times in heard.values()), "both listeners hear the talker")
        time.sleep(3.0)
        sockets = {host: subprocess.run(["ip", "netns", "exec", host.name, "ss", "-uanp"], capture_output=True,
                                        text=True).stdout for host in pair.hosts}
        cut = time.monotonic()
        pair.cut()
        time.sleep(3.0)
        restored = time.monotonic()
        pair.restore()
        _wait_until(lambda: all(sum(t > restored + 2.0 for t in times) > 20 for times in heard.values()),
                    "both listeners hear again after the link came back")
        counters = pair.counters(pair.cloud)
    finally:
        for process in processes:
            process.terminate()
            process.wait(timeout=60)
        pair.delete()
    for name, times in heard.items():
        assert sum(t < cut for t in times) > 20, name  # both heard before the cut (and after: waited for)
    assert not [t for t in heard["cloud"] if cut + 0.2 < t < restored]  # a real cut
    assert sum(cut + 0.2 < t < restored for t in heard["local"]) > 20  # inside the host, nothing changed
    assert counters["rx_packets"] > 50
    for host, table in sockets.items():
        bound = set(re.findall(r"(\d+\.\d+\.\d+\.\d+):\d+", table)) - {"0.0.0.0"}
        assert bound == {host.address}, (host.name, table)
