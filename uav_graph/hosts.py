"""Two hosts on one machine: the vehicle and the cloud in their own network namespaces, joined by a veth pair.

``run_mission.py --two-host`` puts the onboard processes (simulator, estimator, and the runner with its
recorder) in one namespace and the cloud in another, each with one end of a veth pair and an address on
a /30 of its own (10.203.<domain>.1 onboard, .2 cloud). Each side gets a Fast DDS profile for that link
(:meth:`HostPair.profile`): UDPv4 only, bound to the host's own veth address, discovery through initial
peers at both addresses. Shared memory is left out on purpose: the namespaces share /dev/shm, and Fast
DDS would otherwise carry the traffic between the "hosts" through it, around the link. So every byte
between vehicle and cloud crosses the veth, and :meth:`HostPair.cut` (both ends down) is a real cut;
traffic inside a host goes to its own address and is not affected.

Needs root (CAP_NET_ADMIN) and iproute2's ``ip``. A pair is named after the run's ROS domain id, so
concurrent runs (each on its own domain) do not collide; :meth:`HostPair.create` first removes what a
killed run with the same id left.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from uav_setup.env import MAX_DOMAIN_ID, socket_buffers

SUBNET = "10.203"  # 10.203.<domain>.0/30 per pair


class HostError(RuntimeError):
    """The namespaces or the link could not be set up (names the command and what it said)."""


@dataclass(frozen=True)
class Host:
    name: str      # the network namespace (/run/netns/<name>)
    device: str    # its end of the veth pair
    address: str   # IPv4 on that end


@dataclass(frozen=True)
class HostPair:
    onboard: Host
    cloud: Host

    @classmethod
    def for_domain(cls, domain: int) -> HostPair:
        if not 0 <= domain <= MAX_DOMAIN_ID:
            raise ValueError(f"domain id {domain} outside the range Fast DDS takes, 0-{MAX_DOMAIN_ID}")
        return cls(Host(f"uav-d{domain}-onboard", f"uavd{domain}o", f"{SUBNET}.{domain}.1"),
                   Host(f"uav-d{domain}-cloud", f"uavd{domain}c", f"{SUBNET}.{domain}.2"))

    @property
    def hosts(self) -> tuple[Host, Host]:
        return self.onboard, self.cloud

    def peer(self, host: Host) -> Host:
        return self.cloud if host == self.onboard else self.onboard

    # -- life cycle ------------------------------------------------------------------------------------
    def create(self) -> None:
        """Make both namespaces and the link between them, up (a leftover pair of this name is removed)."""
        self.delete()
        _ip("link", "add", self.onboard.device, "type", "veth", "peer", "name", self.cloud.device)
        for host in self.hosts:
            _ip("netns", "add", host.name)
            _ip("link", "set", host.device, "netns", host.name)
            _ip("-n", host.name, "addr", "add", f"{host.address}/30", "dev", host.device)
            _ip("-n", host.name, "link", "set", "lo", "up")
        self.restore()

    def delete(self) -> None:
        """Remove both namespaces (the veth pair goes with them). Quiet when they do not exist."""
        for host in self.hosts:
            if (Path("/run/netns") / host.name).exists():
                _ip("netns", "delete", host.name)
        if Path(f"/sys/class/net/{self.onboard.device}").exists():
            _ip("link", "delete", self.onboard.device)

    def cut(self) -> None:
        """Take both ends of the link down: nothing crosses between the hosts until :meth:`restore`."""
        for host in self.hosts:
            _ip("-n", host.name, "link", "set", host.device, "down")

    def restore(self) -> None:
        for host in self.hosts:
            _ip("-n", host.name, "link", "set", host.device, "up")

    def command(self, host: Host, argv: list[str]) -> list[str]:
        """``argv`` to run inside ``host``."""
        return ["ip", "netns", "exec", host.name, *argv]

    def counters(self, host: Host) -> dict[str, int]:
        """What went through ``host``'s end of the link: packets and bytes, sent and received."""
        (link,) = json.loads(_ip("-n", host.name, "-s", "-j", "link", "show", "dev", host.device))
        stats = link["stats64"]
        return {f"{way}_{unit}": int(stats[way][unit]) for way in ("tx", "rx") for unit in ("packets", "bytes")}

    # -- DDS -------------------------------------------------------------------------------------------
    def profile(self, host: Host) -> str:
        """The Fast DDS profile of the processes on ``host`` (FASTRTPS_DEFAULT_PROFILES_FILE)."""
        own, other = host.address, self.peer(host).address

        def locator(address: str) -> str:
            return f"<locator><udpv4><address>{address}</address></udpv4></locator>"
        buffers = "".join(f"<{name}>{size}</{name}>" for name, size in socket_buffers().items())
        return f"""<?xml version="1.0" encoding="UTF-8"?>
<!-- {host.name}: DDS only over its end of the veth link to {self.peer(host).name} (uav_graph/hosts.py).
     UDPv4 bound to {own}, its socket buffers as on loopback; no shared memory, which would bypass the link. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>link_udp</transport_id>
      <type>UDPv4</type>
      <maxInitialPeersRange>16</maxInitialPeersRange>
      {buffers}
      <interfaceWhiteList><address>{own}</address></interfaceWhiteList>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="{host.name}" is_default_profile="true">
    <rtps>
      <userTransports><transport_id>link_udp</transport_id></userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <builtin>
        <initialPeersList>{locator(own)}{locator(other)}</initialPeersList>
        <metatrafficUnicastLocatorList>{locator(own)}</metatrafficUnicastLocatorList>
      </builtin>
      <defaultUnicastLocatorList>{locator(own)}</defaultUnicastLocatorList>
    </rtps>
  </participant>
</profiles>
"""

    def profile_paths(self, folder: Path) -> dict[Host, Path]:
        """Where :meth:`write_profiles` puts each host's profile."""
        return {host: Path(folder) / f"fastdds_{host.name}.xml" for host in self.hosts}

    def write_profiles(self, folder: Path) -> dict[Host, Path]:
        Path(folder).mkdir(parents=True, exist_ok=True)
        paths = self.profile_paths(folder)
        for host, path in paths.items():
            path.write_text(self.profile(host))
        return paths


class LinkCut:
    """Takes a two-host run's link down at sim time ``start`` and up again at ``end`` (inf: never)."""

    def __init__(self, hosts: HostPair, start: float, end: float):
        self.hosts, self.start, self.end = hosts, start, end
        self.cut_at: float | None = None
        self.restored_at: float | None = None

    def update(self, sim_time: float) -> None:
        if self.cut_at is None and sim_time >= self.start:
            self.hosts.cut()
            self.cut_at = round(sim_time, 6)
            print(f"link: cut at sim time {sim_time:.2f} s", file=sys.stderr)
        elif self.cut_at is not None and self.restored_at is None and sim_time >= self.end:
            self.hosts.restore()
            self.restored_at = round(sim_time, 6)
            print(f"link: restored at sim time {sim_time:.2f} s", file=sys.stderr)


def available() -> str:
    """Empty when two hosts can be made here, else why not."""
    if shutil.which("ip") is None:
        return "iproute2's ip is not installed"
    probe = f"uav-probe-{os.getpid()}"  # concurrent test workers probe at the same time
    try:
        _ip("netns", "add", probe)
    except HostError as exc:
        return f"{exc} (needs root / CAP_NET_ADMIN)"
    _ip("netns", "delete", probe)
    return ""


def _ip(*args: str) -> str:
    done = subprocess.run(["ip", *args], capture_output=True, text=True)
    if done.returncode != 0:
        raise HostError(f"ip {' '.join(args)}: {done.stderr.strip() or f'exit {done.returncode}'}")
    return done.stdout
