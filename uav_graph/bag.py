"""Rosbag2 (MCAP) files written and read with rosbags, custom uav_msgs types included."""
from __future__ import annotations

from pathlib import Path

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

MSG_DIR = Path(__file__).resolve().parents[1] / "msgs" / "msg"


def typestore():
    """The Jazzy typestore plus the uav_msgs definitions from ``msgs/msg``."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for path in sorted(MSG_DIR.glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"uav_msgs/msg/{path.stem}"))
    store.register(types)
    return store


class BagWriter:
    """Append serialized messages to a new MCAP bag; connections are added on first use."""

    def __init__(self, path: str | Path):
        self.store = typestore()
        self.writer = Writer(Path(path), version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        self.connections: dict[str, object] = {}
        self.counts: dict[str, int] = {}

    def write(self, topic: str, msgtype: str, data: bytes, t_ns: int) -> None:
        conn = self.connections.get(topic)
        if conn is None:
            conn = self.writer.add_connection(topic, msgtype, typestore=self.store)
            self.connections[topic] = conn
        self.writer.write(conn, t_ns, bytes(data))
        self.counts[topic] = self.counts.get(topic, 0) + 1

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


def _read(path: str | Path, topics: list[str]) -> dict[str, list[tuple[str, bytes]]]:
    from rosbags.highlevel import AnyReader

    found: dict[str, list[tuple[str, bytes]]] = {t: [] for t in topics}
    with AnyReader([Path(path)], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections if c.topic in found]
        for conn, _, raw in reader.messages(connections=conns):
            found[conn.topic].append((conn.msgtype, bytes(raw)))
    return found
