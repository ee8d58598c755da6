"""Recorder node: every contract topic, serialized as received, into a rosbag2 (MCAP) file.

Messages are time-stamped with the sim time of the latest /clock (the bag is on sim time). As a lock-step
peer it acknowledges the /clock (every tick, or every ``ack_period`` of sim time for a clock source that
gives it a wider window) only once all the contract topics it expects have a publisher, so that the
simulator does not run ahead of it and nothing is missed. It records everything that comes, but takes a
vehicle's outcome, which ends the run, only from that vehicle's simulator in this flight: sealed with the
vehicle's key (``keys``; none: no outcome is taken) and the flight nonce of its signed active plan
(uav_interfaces.seals); anything else on truth/outcome is dropped, and counted in ``checks``.
"""
from __future__ import annotations

from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from uav_msgs.msg import MissionOutcome, MissionPlan, SyncAck, SyncTick

from uav_interfaces.contract import (ACTIVE_PLAN, CLOCK, NAMESPACE, OUTCOME, SYNC_ACK, SYNC_TICK, TOPICS, Topic, qualified,
                                     vehicle_id)
from uav_interfaces.lockstep import AckSchedule
from uav_interfaces.plan_auth import announced_by
from uav_interfaces.ros import message_class, publisher, qos, subscription, sync_ack, topic_qos
from uav_interfaces.seals import Sealer, SealCheck
from uav_interfaces.work import WorkTimes

from uav_bags.bag import BagWriter

RECORD_DEPTH = 10000
FLUSH_PERIOD = 1.0  # sim time between chunks written out [s]: a SIGKILL loses at most this much


class RecorderNode(Node):
    """Records the contract's topics of each vehicle namespace in ``vehicles`` (default: the node's own
    ``namespace``; a fleet's recorder sits in ``/``), the shared ones (``/tf``, ``/clock``) once."""

    def __init__(self, bag_path: str, namespace: str = NAMESPACE, topics: list[Topic] | None = None,
                 expect: tuple[Topic, ...] = (), name: str = "recorder", ack_period: float = 0.0,
                 vehicles: tuple[str, ...] = (), keys: dict[str, bytes] | None = None, **kwargs):
        super().__init__(name, namespace=namespace, **kwargs)
        self.vehicles = vehicles or (namespace,)
        self.bag = BagWriter(bag_path)
        self.sim_time_ns = 0
        self.work = WorkTimes()  # "record": writing the bag
        self._next_flush = int(FLUSH_PERIOD * 1e9)
        self.outcomes: dict[str, MissionOutcome] = {}  # by vehicle namespace
        # by vehicle namespace (without its key a vehicle's outcome is not taken), its nonce from its signed active plan
        self.checks = {ns: SealCheck(key, vehicle_id(ns), self.get_logger().warning) for ns, key in (keys or {}).items()}
        lead = self.checks.get(self.vehicles[0])  # its acknowledgements are sealed with the first vehicle's key
        self._seal = Sealer(lead.key, lead.vehicle_id) if lead is not None else None
        self.expect = sorted({qualified(ns, t.name) for ns in self.vehicles for t in expect})
        self._ready = not self.expect
        self._acks = AckSchedule(ack_period)
        self._ack_pub = publisher(self, SyncAck, SYNC_ACK.name, qos(SYNC_ACK.qos))
        topics = list(TOPICS.values()) if topics is None else topics
        self.topics = {qualified(ns, t.name): t for ns in self.vehicles for t in topics}
        for full, topic in self.topics.items():
            subscription(self, message_class(topic.type), full, self._writer(full, topic),
                         topic_qos(topic, RECORD_DEPTH), raw=True)
        subscription(self, Clock, CLOCK.name, self._on_clock, topic_qos(CLOCK, RECORD_DEPTH), raw=True)
        self._last_clock_ns = self._last_tick_ns = -1
        if lead is not None:  # keyed: the bag's time is the sealed tick's, and a stranger's /clock moves nothing
            self._tick_topic = self.resolve_topic_name(SYNC_TICK.name)
            self._take_tick = lead.taking(SYNC_TICK.name, self._on_tick)
            subscription(self, SyncTick, SYNC_TICK.name, self._record_tick, topic_qos(SYNC_TICK, RECORD_DEPTH),
                         raw=True)

    @property
    def done(self) -> bool:
        """Whether every vehicle has announced its outcome."""
        return len(self.outcomes) == len(self.vehicles)

    def _writer(self, full: str, topic: Topic):
        def callback(data: bytes) -> None:
            with self.work.timed("record"):
                self.bag.write(full, topic.type, data, self.sim_time_ns)
            namespace = full.removesuffix("/" + topic.name)
            check = self.checks.get(namespace)
            if check is None:
                return
            if topic == ACTIVE_PLAN and not check.nonce:
                msg = deserialize_message(data, MissionPlan)
                if announced_by(msg, check.key, check.vehicle_id):
                    check.know(bytes(msg.flight_nonce))
            elif topic == OUTCOME:
                take = check.taking(OUTCOME.name, lambda outcome: self.outcomes.setdefault(namespace, outcome))
                take(deserialize_message(data, MissionOutcome))
        return callback

    def _on_clock(self, data: bytes) -> None:
        """/clock, recorded as it comes, a re-announcement once (a stranger's tick too: the summary counts it).
        Unkeyed, the bag's time is /clock's."""
        t_ns = _nanoseconds(deserialize_message(data, Clock).clock)
        if t_ns != self._last_clock_ns:
            self._last_clock_ns = t_ns
            self.bag.write(CLOCK.name, CLOCK.type, data, t_ns if self._seal is None else self.sim_time_ns)
        if self._seal is None:
            self._stepped(t_ns)

    def _record_tick(self, data: bytes) -> None:
        """A sealed tick, recorded as it comes, a re-announcement once (their number depends on how long the
        peers took), and taken if sealed."""
        tick = deserialize_message(data, SyncTick)
        t_ns = _nanoseconds(tick.clock)
        if t_ns != self._last_tick_ns:
            self._last_tick_ns = t_ns
            self.bag.write(self._tick_topic, SYNC_TICK.type, data, self.sim_time_ns)
        self._take_tick(tick)

    def _on_tick(self, msg: SyncTick) -> None:
        if _nanoseconds(msg.clock) >= self.sim_time_ns:  # a tick replayed from earlier in the flight: not again
            self._stepped(_nanoseconds(msg.clock))

    def _stepped(self, t_ns: int) -> None:
        """The clock is at ``t_ns``: flush now and then, acknowledge when due."""
        if t_ns >= self._next_flush:
            self.bag.flush()
            self._next_flush = t_ns + int(FLUSH_PERIOD * 1e9)
        self.sim_time_ns = t_ns
        if not self._ready:
            self._ready = all(self.count_publishers(t) > 0 for t in self.expect) and self._flight_known()
        if self._ready and self._acks.due(t_ns * 1e-9):
            ack = sync_ack(self, t_ns * 1e-9, t_ns * 1e-9)
            self._ack_pub.publish(self._seal(SYNC_ACK.name, ack) if self._seal is not None else ack)

    def _flight_known(self) -> bool:
        """Whether the first vehicle's flight nonce, which seals the acknowledgements, is known (or not needed)."""
        if self._seal is not None:
            self._seal.nonce = self.checks[self.vehicles[0]].nonce
        return self._seal is None or bool(self._seal.nonce)

    def missing(self, published: dict[str, int]) -> dict[str, int]:
        """Of ``published`` (messages per topic), how many of the topics it records it has not yet received."""
        counts = self.bag.counts
        return {t: n - counts.get(t, 0) for t, n in published.items() if t in self.topics and counts.get(t, 0) < n}

    def close(self) -> dict[str, int]:
        self.bag.close()
        return dict(self.bag.counts)


def _nanoseconds(t) -> int:
    return t.sec * 1_000_000_000 + t.nanosec
