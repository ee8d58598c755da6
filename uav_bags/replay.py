"""Replay node: republish a recorded flight's sensor topics, the vehicle's announcements of its active plan
(which carry the flight nonce the estimates are sealed to, uav_interfaces.seals) and its sealed clock ticks
(each also on /clock), on sim time.

Downstream nodes run with ``use_sim_time`` and see the flight as the vehicle sent it. Messages go out in
the order the simulator published them: by header stamp, /clock after the readings of its own stamp
(the bag's receive order can differ across topics). With ``rate`` 0 the replay is a lock-step clock
source like the simulator (it waits for ``peers``); with ``rate`` > 0 it runs free at that multiple of
real time.
"""
from __future__ import annotations

import struct
import time as wallclock
from pathlib import Path

from builtin_interfaces.msg import Time
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from rosbags.highlevel import AnyReader
from uav_msgs.msg import SyncAck

from uav_interfaces.contract import ACTIVE_PLAN, CLOCK, NAMESPACE, SYNC_ACK, SYNC_TICK, TOPICS, qualified
from uav_interfaces.lockstep import LockstepBarrier
from uav_interfaces.ros import message_class, publisher, qos, seconds, subscription, topic_qos


def header_stamp_ns(raw: bytes) -> int:
    """The stamp a serialized message starts with (std_msgs/Header, or rosgraph_msgs/Clock) [ns].

    CDR: a 4-byte encapsulation header, then builtin_interfaces/Time as int32 sec, uint32 nanosec.
    """
    endian = "<" if raw[1] == 1 else ">"
    sec, nanosec = struct.unpack_from(endian + "iI", raw, 4)
    return sec * 1_000_000_000 + nanosec


class ReplayNode(Node):
    def __init__(self, bag: str | Path, namespace: str = NAMESPACE, peers: tuple[str, ...] = (),
                 rate: float = 0.0, window: float = 0.05, **kwargs):
        super().__init__("replay", namespace=namespace, **kwargs)
        self.rate = rate
        self.barrier = LockstepBarrier(dict.fromkeys(peers, window))
        wanted = {qualified(namespace, n): t for n, t in TOPICS.items() if t.sensor}
        wanted[qualified(namespace, ACTIVE_PLAN.name)] = ACTIVE_PLAN
        self._tick = qualified(namespace, SYNC_TICK.name)
        wanted[self._tick] = SYNC_TICK
        self._reader = AnyReader([Path(bag)])
        self._reader.open()
        conns = [c for c in self._reader.connections if c.topic in wanted]
        self.pub = {c.topic: publisher(self, message_class(c.msgtype), c.topic, topic_qos(wanted[c.topic]))
                    for c in conns}
        self.pub[CLOCK.name] = publisher(self, Clock, CLOCK.name, topic_qos(CLOCK))
        recorded = [(conn, raw) for conn, _, raw in self._reader.messages(connections=conns)]
        recorded.sort(key=lambda item: (header_stamp_ns(item[1]), item[0].topic == self._tick))
        self._messages = iter([(conn, header_stamp_ns(raw), raw) for conn, raw in recorded])
        self._next = next(self._messages, None)
        self.published: dict[str, int] = {}
        self.time = 0.0
        self._wall0: float | None = None
        subscription(self, SyncAck, SYNC_ACK.name, lambda m: self.barrier.ack(m.node, seconds(m.stamp), seconds(m.clock)),
                     qos(SYNC_ACK.qos))

    @property
    def done(self) -> bool:
        return self._next is None

    def ready(self) -> bool:
        if self._next is None:
            return False
        t = self._next[1] * 1e-9
        if self.rate > 0:
            if self._wall0 is None:
                self._wall0 = wallclock.monotonic() - t / self.rate
            return wallclock.monotonic() - self._wall0 >= t / self.rate
        return self.barrier.may_advance_to(t) or t <= self.time

    def advance(self) -> None:
        """Publish every recorded message of the next time stamp."""
        if self._next is None:
            return
        t_ns = self._next[1]
        while self._next is not None and self._next[1] == t_ns:
            conn, _, raw = self._next
            self.pub[conn.topic].publish(bytes(raw))
            self.published[conn.topic] = self.published.get(conn.topic, 0) + 1
            if conn.topic == self._tick:  # and on /clock, for use_sim_time
                self.pub[CLOCK.name].publish(Clock(clock=Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)))
                self.published[CLOCK.name] = self.published.get(CLOCK.name, 0) + 1
            self._next = next(self._messages, None)
        self.time = t_ns * 1e-9

    def close(self) -> None:
        self._reader.close()


def drive(executor, replay: ReplayNode, poll: float = 0.002) -> None:
    """Replay to the end while servicing every node of ``executor``."""
    while replay.context.ok() and not replay.done:
        if replay.ready():
            replay.advance()
            executor.spin_once(timeout_sec=0.0)
        else:
            executor.spin_once(timeout_sec=poll)
