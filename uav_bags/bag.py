"""Rosbag2 (MCAP) files written and read with rosbags, custom uav_msgs types included."""
from __future__ import annotations

from pathlib import Path
from typing import Any

from rosbags.interfaces import Connection, Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from uav_interfaces.contract import QOS_KINDS, qos_kind

MSG_DIR = Path(__file__).resolve().parents[1] / "msgs" / "uav_msgs" / "msg"


def typestore():
    """The Jazzy typestore plus the uav_msgs definitions from ``msgs/uav_msgs/msg``."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for path in sorted(MSG_DIR.glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"uav_msgs/msg/{path.stem}"))
    store.register(types)
    return store


def offered_qos(kind: str) -> Qos:
    """A contract QoS kind as the bag's metadata records it (``offered_qos_profiles``), so that a player
    offers each topic as it was published: latched topics replay latched."""
    reliability, durability, depth = QOS_KINDS[kind]
    never = QosTime(0, 0)
    return Qos(QosHistory.KEEP_LAST, depth, QosReliability[reliability.upper()], QosDurability[durability.upper()],
               never, never, QosLiveliness.AUTOMATIC, never, False)


class BagWriter:
    """Append serialized messages to a new MCAP bag; connections are added on first use.

    :meth:`flush` closes the pending chunk and writes it out, so that a recorder killed with SIGKILL
    leaves every flushed chunk readable (uav_bags/repair.py); MCAP's own chunks close at 1 MiB.
    """

    def __init__(self, path: str | Path):
        self.store = typestore()
        self.writer = Writer(Path(path), version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        self.connections: dict[str, Connection] = {}
        self.counts: dict[str, int] = {}

    def write(self, topic: str, msgtype: str, data: bytes, t_ns: int) -> None:
        """Append ``data`` of ``topic`` at ``t_ns``; a contract topic's metadata records its QoS."""
        conn = self.connections.get(topic)
        if conn is None:
            kind = qos_kind(topic)
            conn = self.writer.add_connection(topic, msgtype, typestore=self.store,
                                              offered_qos_profiles=[offered_qos(kind)] if kind else ())
            self.connections[topic] = conn
        self.writer.write(conn, t_ns, bytes(data))
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def flush(self) -> None:
        storage: Any = self.writer.storage  # the MCAP plugin's writer: rosbags' StorageWriter protocol names no chunk
        if storage.chunk.bio.tell():
            storage.close_chunk()
        storage.bio.flush()

    def close(self) -> None:
        self.writer.close()


def read_raw(path: str | Path, topics: list[str]) -> dict[str, list[bytes]]:
    """The serialized messages of ``topics`` in the bag at ``path``, in bag order."""
    return {topic: [raw for _, raw in items] for topic, items in _read(path, topics).items()}


def read_messages(path: str | Path, topics: list[str]) -> dict[str, list]:
    """Every message of ``topics`` in the bag at ``path``, deserialized by rosbags, in bag order."""
    store = typestore()
    return {topic: [store.deserialize_cdr(raw, msgtype) for msgtype, raw in items]
            for topic, items in _read(path, topics).items()}


def read_ros_messages(path: str | Path, topics: list[str]) -> dict[str, list]:
    """Every message of ``topics`` in the bag at ``path``, deserialized by rclpy, in bag order: as the nodes
    received them, for what checks a seal (uav_interfaces.plan_auth works on rclpy's messages)."""
    from rclpy.serialization import deserialize_message

    from uav_interfaces.ros import message_class

    return {topic: [deserialize_message(raw, message_class(msgtype)) for msgtype, raw in items]
            for topic, items in _read(path, topics).items()}


def _read(path: str | Path, topics: list[str]) -> dict[str, list[tuple[str, bytes]]]:
    from rosbags.highlevel import AnyReader

    found: dict[str, list[tuple[str, bytes]]] = {t: [] for t in topics}
    with AnyReader([Path(path)], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections if c.topic in found]
        if not conns:  # rosbags reads every connection when given none
            return found
        for conn, _, raw in reader.messages(connections=conns):
            found[conn.topic].append((conn.msgtype, bytes(raw)))
    return found
