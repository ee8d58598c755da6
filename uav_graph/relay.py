"""The link relay node: the onboard-cloud radio link on the ROS graph, with latency, loss and outage.

With a relay in the run (``run_mission.py --link-latency S --link-drop P [--link-cut FROM UNTIL]``) the cloud
talks to ``link/<topic>`` instead of ``<topic>`` (remapped at its start), and this node, in the vehicle's
namespace (one per vehicle of a fleet, each its own link), carries each message across: up (onboard to cloud) the estimates, the active plan and the mission status; down the
plans and the answer on the pad. Every message goes through a :class:`uav_model.link.Link` on sim time: it is republished, bytes
unchanged (signatures hold), ``latency`` after it was received, unless the link loses it. The relay is
a lock-step peer, so the vehicle cannot outrun it; the take-over of a relayed plan still depends on when
its message is taken in, so runs through a relay agree within one lock-step window, not bit for bit.
"""
from __future__ import annotations

from rclpy.node import Node
from rclpy.serialization import deserialize_message
from uav_msgs.msg import MissionPlan, SyncAck, SyncTick

from uav_interfaces.contract import (ACTIVE_PLAN, CLEARANCE, PLAN, RELAY_NODE, SYNC_ACK, SYNC_TICK, UPLINK,
                                     qualified, vehicle_id)
from uav_interfaces.plan_auth import announced_by
from uav_interfaces.ros import message_class, publisher, qos, seconds, subscription, sync_ack, topic_qos
from uav_interfaces.seals import Sealer, SealCheck

from uav_model.link import Link, LinkConfig

DOWNLINK = (PLAN, CLEARANCE)  # what the link carries from the cloud to the vehicle (UPLINK: the other way)
PREFIX = "link/"


def cloud_remaps(vehicles: tuple[str, ...]) -> list[str]:
    """The cloud node's remapping rules (``-r from:=to``) onto the relays' side of each vehicle's link
    (``vehicles``: their namespaces; a fleet's vehicle has a relay, and a link, of its own)."""
    rules = []
    for namespace in vehicles:
        for topic in (*UPLINK, *DOWNLINK):
            rules += ["-r", f"{qualified(namespace, topic.name)}:={qualified(namespace, PREFIX + topic.name)}"]
    return rules


class LinkRelayNode(Node):
    def __init__(self, config: LinkConfig, key: bytes, **kwargs):
        super().__init__(RELAY_NODE, **kwargs)
        self.links = {"up": Link(config, "up"), "down": Link(config, "down")}
        self.seal = Sealer(key, vehicle_id(self.get_namespace()))  # its acknowledgements, once the flight is known
        self.check = SealCheck(key, self.seal.vehicle_id, self.get_logger().warning)  # the clock it steps on
        self.now = 0.0
        self._ack = publisher(self, SyncAck, SYNC_ACK.name, qos(SYNC_ACK.qos))
        self._out = {}
        for direction, topics in (("up", UPLINK), ("down", DOWNLINK)):
            for topic in topics:
                name = topic.name
                source, target = (name, PREFIX + name) if direction == "up" else (PREFIX + name, name)
                self._out[name] = publisher(self, message_class(topic.type), target, topic_qos(topic))
                subscription(self, message_class(topic.type), source, self._carry(direction, name),
                             topic_qos(topic, 1000), raw=True)
        subscription(self, SyncTick, SYNC_TICK.name, self.check.taking(SYNC_TICK.name, self._on_clock),
                     topic_qos(SYNC_TICK, 1000))
        self.get_logger().info(f"link: latency {config.latency:g} s, drop {config.drop:.0%}, "
                               f"cut from {config.cut_from:g} s to {config.cut_until:g} s")

    def _carry(self, direction: str, name: str):
        def callback(data: bytes) -> None:
            self.links[direction].send(self.now, (name, bytes(data)), name)
            if name == ACTIVE_PLAN.name and not self.seal.nonce:
                plan = deserialize_message(data, MissionPlan)
                if announced_by(plan, self.seal.key, self.seal.vehicle_id):
                    self.seal.nonce = bytes(plan.flight_nonce)
                    self.check.know(self.seal.nonce)
        return callback

    def _on_clock(self, msg: SyncTick) -> None:
        self.now = seconds(msg.clock)
        for link in self.links.values():
            for name, data in link.deliver(self.now):
                self._out[name].publish(data)
        self._ack.publish(self.seal(SYNC_ACK.name, sync_ack(self, self.now, self.now)))

    def counts(self) -> dict[str, dict[str, int]]:
        return {d: {"sent": k.sent, "lost": k.lost, "delivered": k.delivered} for d, k in self.links.items()}
