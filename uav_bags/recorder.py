"""Recorder node: every contract topic, serialized as received, into a rosbag2 (MCAP) file.

Messages are time-stamped with the sim time of the latest /clock (the bag is on sim time). As a lock-step
peer it acknowledges the /clock (every tick, or every ``ack_period`` of sim time for a clock source that
gives it a wider window) only once all the contract topics it expects have a publisher, so that the
simulator does not run ahead of it and nothing is missed. It records everything that comes, but takes a
vehicle's outcome, which ends the run, only from that vehicle's simulator in this flight: sealed with the
vehicle's key (``keys``; none: no outcome is taken) and the flight nonce of its signed active plan (uav_interfaces.plan_auth); anything
else on truth/outcome is counted in ``refused_outcomes``, by reason.
"""
from __future__ import annotations

from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from uav_msgs.msg import MissionOutcome, MissionPlan, SyncAck

from uav_interfaces.contract import (ACTIVE_PLAN, CLOCK, NAMESPACE, OUTCOME, SYNC_ACK, TOPICS, Topic, qualified,
                                     vehicle_id)
from uav_interfaces.lockstep import AckSchedule
from uav_interfaces.plan_auth import announced_by, unsealed
from uav_interfaces.ros import message_class, publisher, qos, subscription, sync_ack, topic_qos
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
        self.keys = keys or {}  # by vehicle namespace; without its key a vehicle's outcome is not taken
        self.nonces: dict[str, bytes] = {}  # by vehicle namespace, from its signed active plan
        self.refused_outcomes: dict[str, int] = {}  # by reason (plan_auth.unsealed)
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

    @property
    def done(self) -> bool:
        """Whether every vehicle has announced its outcome."""
        return len(self.outcomes) == len(self.vehicles)

    def _writer(self, full: str, topic: Topic):
        def callback(data: bytes) -> None:
            with self.work.timed("record"):
                self.bag.write(full, topic.type, data, self.sim_time_ns)
            namespace = full.removesuffix("/" + topic.name)
            if topic == ACTIVE_PLAN and namespace in self.keys and namespace not in self.nonces:
                msg = deserialize_message(data, MissionPlan)
                if announced_by(msg, self.keys[namespace], vehicle_id(namespace)):
                    self.nonces[namespace] = bytes(msg.flight_nonce)
            elif topic == OUTCOME:
                self._outcome(namespace, deserialize_message(data, MissionOutcome))
        return callback

    def _outcome(self, namespace: str, msg: MissionOutcome) -> None:
        if namespace not in self.keys:
            return
        refused = unsealed(msg, self.keys[namespace], vehicle_id(namespace), self.nonces.get(namespace, b""))
        if refused:
            self.refused_outcomes[refused] = self.refused_outcomes.get(refused, 0) + 1
            self.get_logger().warning(f"{namespace}/{OUTCOME.name} ignored ({refused}): not this flight's simulator's")
        else:
            self.outcomes.setdefault(namespace, msg)

    def _on_clock(self, data: bytes) -> None:
        clock = deserialize_message(data, Clock)
        t_ns = clock.clock.sec * 1_000_000_000 + clock.clock.nanosec
        if t_ns != self.sim_time_ns or not self.bag.counts.get(CLOCK.name):  # not a re-announcement
            self.bag.write(CLOCK.name, CLOCK.type, data, t_ns)
        if t_ns >= self._next_flush:
            self.bag.flush()
            self._next_flush = t_ns + int(FLUSH_PERIOD * 1e9)
        self.sim_time_ns = t_ns
        if not self._ready:
            self._ready = all(self.count_publishers(t) > 0 for t in self.expect)
        if self._ready and self._acks.due(t_ns * 1e-9):
            self._ack_pub.publish(sync_ack(self, t_ns * 1e-9, t_ns * 1e-9))

    def missing(self, published: dict[str, int]) -> dict[str, int]:
        """Of ``published`` (messages per topic), how many of the topics it records it has not yet received."""
        counts = self.bag.counts
        return {t: n - counts.get(t, 0) for t, n in published.items() if t in self.topics and counts.get(t, 0) < n}

    def close(self) -> dict[str, int]:
        self.bag.close()
        return dict(self.bag.counts)
