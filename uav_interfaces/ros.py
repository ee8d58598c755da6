"""ROS-side helpers shared by the node modules: QoS per contract kind, parameters declared from config
dataclasses, time stamps, quaternions."""
from __future__ import annotations

from collections.abc import Mapping

import importlib

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Quaternion, Transform, TransformStamped, Vector3
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Header
from uav_msgs.msg import MissionStatus, SyncAck

from uav_model.parameters import build, default_of, parameter_fields

from .contract import QOS_KINDS, Topic

_RELIABILITY = {"best_effort": ReliabilityPolicy.BEST_EFFORT, "reliable": ReliabilityPolicy.RELIABLE}
_DURABILITY = {"volatile": DurabilityPolicy.VOLATILE, "transient_local": DurabilityPolicy.TRANSIENT_LOCAL}


def qos(kind: str, depth: int | None = None, keep_all: bool = False) -> QoSProfile:
    """The QoS of a contract kind; ``depth`` overrides the history depth (recorders want it deep);
    ``keep_all``: a reliable reader that drops nothing (a writer that outpaces it waits instead)."""
    if kind not in QOS_KINDS:
        raise ValueError(f"unknown QoS kind {kind!r}, expected one of {sorted(QOS_KINDS)}")
    reliability, durability, default_depth = QOS_KINDS[kind]
    return QoSProfile(history=HistoryPolicy.KEEP_ALL if keep_all else HistoryPolicy.KEEP_LAST,
                      depth=depth or default_depth, reliability=_RELIABILITY[reliability],
                      durability=_DURABILITY[durability])


def topic_qos(topic: Topic, depth: int | None = None, keep_all: bool = False) -> QoSProfile:
    return qos(topic.qos, depth, keep_all)


def declare_config(node, cls, prefix: str = ""):
    """Declare each parameter field of config class ``cls`` on ``node`` as ``prefix`` + its name, with a
    read-only ``ParameterDescriptor`` (description, unit and range: uav_model.parameters), and build
    ``cls`` by keyword from the values set (the node's YAML and overrides). A value out of its range or
    choices raises ValueError naming the parameter and the value."""
    values = {}
    for f, spec in parameter_fields(cls):
        default = default_of(f)
        descriptor = ParameterDescriptor(description=spec.text(), read_only=True)
        numeric = isinstance(default, (int, float)) and not isinstance(default, bool)
        if numeric and (spec.low is not None or spec.high is not None):
            if isinstance(default, int):
                descriptor.integer_range = [IntegerRange(from_value=int(-2**63 if spec.low is None else spec.low),
                                                         to_value=int(2**63 - 1 if spec.high is None else spec.high),
                                                         step=1)]
            else:
                descriptor.floating_point_range = [FloatingPointRange(
                    from_value=float(-1e308 if spec.low is None else spec.low),
                    to_value=float(1e308 if spec.high is None else spec.high), step=0.0)]
        value = list(default) if isinstance(default, tuple) else default
        if value == []:  # an empty list has no type of its own: the field's annotation gives it
            value = Parameter.Type.DOUBLE_ARRAY if "float" in str(f.type) else Parameter.Type.STRING_ARRAY
        declared = node.declare_parameter(prefix + f.name, value, descriptor)
        values[prefix + f.name] = declared.value if declared.value is not None else default
    return build(cls, values, prefix)


# rclpy gives every publisher and subscription two QoS-event handlers by default (incompatible QoS, incompatible
# type), and its executor walks each of them on every wait: on the simulator node they made a callback cost
# 2.5x as much (340 against 130 us, 16 publishers). The graph's own publishers and subscriptions go without
# them (their QoS is the contract's); an outside node with an incompatible QoS still hears of it on its side.
_NO_PUBLISHER_EVENTS = PublisherEventCallbacks(use_default_callbacks=False)
_NO_SUBSCRIPTION_EVENTS = SubscriptionEventCallbacks(use_default_callbacks=False)


def publisher(node, msg_type, topic: str, qos_profile: QoSProfile):
    """``node.create_publisher`` without the default QoS-event handlers (above)."""
    return node.create_publisher(msg_type, topic, qos_profile, event_callbacks=_NO_PUBLISHER_EVENTS)


def subscription(node, msg_type, topic: str, callback, qos_profile: QoSProfile, raw: bool = False):
    """``node.create_subscription`` without the default QoS-event handlers (above)."""
    return node.create_subscription(msg_type, topic, callback, qos_profile, raw=raw,
                                    event_callbacks=_NO_SUBSCRIPTION_EVENTS)


class CountingPublisher:
    """A publisher that counts what it publishes: after a clean stop a recorder must hold as many."""

    def __init__(self, publisher):
        self.publisher, self.count = publisher, 0

    @property
    def topic_name(self) -> str:
        return self.publisher.topic_name

    def publish(self, msg) -> None:
        self.publisher.publish(msg)
        self.count += 1


def published_counts(publishers) -> dict[str, int]:
    """Messages published per fully qualified topic by ``publishers`` (CountingPublisher)."""
    counts: dict[str, int] = {}
    for p in publishers:
        counts[p.topic_name] = counts.get(p.topic_name, 0) + p.count
    return counts


def diagnostics(t: float, name: str, hardware_id: str, message: str, values: Mapping[str, object],
                warn: bool) -> DiagnosticArray:
    """One DiagnosticStatus (level WARN or OK) with ``values`` as key-value pairs, stamped ``t``."""
    status = DiagnosticStatus(level=DiagnosticStatus.WARN if warn else DiagnosticStatus.OK, name=name,
                              hardware_id=hardware_id, message=message,
                              values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
    return DiagnosticArray(header=Header(stamp=stamp(t)), status=[status])


def identity_transform(t: float, parent: str, child: str) -> TransformStamped:
    """Frame ``child`` coincident with ``parent`` from sim time ``t`` on, for /tf_static."""
    return TransformStamped(header=Header(stamp=stamp(t), frame_id=parent), child_frame_id=child,
                            transform=Transform(rotation=Quaternion(w=1.0)))


def odometry_transform(odometry, parent: str) -> TransformStamped:
    """An Odometry's pose as the transform of its child frame in ``parent``, at its stamp, for /tf."""
    p, q = odometry.pose.pose.position, odometry.pose.pose.orientation
    return TransformStamped(header=Header(stamp=odometry.header.stamp, frame_id=parent),
                            child_frame_id=odometry.child_frame_id,
                            transform=Transform(translation=Vector3(x=p.x, y=p.y, z=p.z),
                                                rotation=Quaternion(x=q.x, y=q.y, z=q.z, w=q.w)))


# mission/status event codes by the simulator's event names (uav_sim_node.flight.Event.kind), which are the
# message's constants in lower case, and back
STATUS_CODES = {k.lower(): v for k, v in vars(MissionStatus).items() if k.isupper() and isinstance(v, int)}
STATUS_NAMES = {v: k for k, v in STATUS_CODES.items()}
END_EVENTS = frozenset({MissionStatus.LANDED, MissionStatus.CRASHED, MissionStatus.COLLIDED,
                        MissionStatus.TIMEOUT, MissionStatus.HELD_ON_PAD})  # the mission/status events that end a flight


def sync_ack(node, processed: float, clock: float):
    """The lock-step acknowledgement of ``node``: inputs processed up to ``processed``, the /clock tick
    ``clock`` handled (uav_interfaces.lockstep)."""
    return SyncAck(node=node.get_fully_qualified_name(), stamp=stamp(processed), clock=stamp(clock))


def stamp(t: float) -> Time:
    """Sim time in seconds to builtin_interfaces/Time (rounded to the nanosecond)."""
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def seconds(t: Time) -> float:
    return t.sec + t.nanosec * 1e-9


def quaternion_from_euler(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the ZYX rotation Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def message_class(type_name: str):
    """The Python message class of a ROS 2 type name ``pkg/msg/Name``."""
    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)
