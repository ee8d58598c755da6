"""ROS-side helpers shared by the node modules: QoS per contract kind, time stamps, quaternions."""
from __future__ import annotations

import importlib

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from std_msgs.msg import Header
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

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


def diagnostics(t: float, name: str, hardware_id: str, message: str, values: dict[str, object],
                warn: bool) -> DiagnosticArray:
    """One DiagnosticStatus (level WARN or OK) with ``values`` as key-value pairs, stamped ``t``."""
    status = DiagnosticStatus(level=DiagnosticStatus.WARN if warn else DiagnosticStatus.OK, name=name,
                              hardware_id=hardware_id, message=message,
                              values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
    return DiagnosticArray(header=Header(stamp=stamp(t)), status=[status])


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
