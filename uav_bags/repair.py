"""Salvage a bag whose recorder died without closing it (kill -9, power loss).

The MCAP writer puts messages in chunks of about 1 MiB and appends each chunk to the file as it fills;
only ``close()`` writes the summary and ``metadata.yaml``. A killed recorder leaves the header, every
complete chunk and perhaps a torn last record, and no metadata: rosbags cannot open it. :func:`salvage`
reads the file record by record (MCAP spec: opcode u8, length u64, content), stops at the first torn
record, and writes every message of the complete chunks, with their schemas and channels, into a new,
properly closed bag.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field
from pathlib import Path

from uav_bags.bag import BagWriter

MAGIC = b"\x89MCAP0\r\n"
OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = 0x03, 0x04, 0x05, 0x06


@dataclass
class Salvage:
    messages: dict[str, int] = field(default_factory=dict)  # per topic
    chunks: int = 0
    torn_bytes: int = 0      # bytes after the last complete record


def _string(buf: memoryview, pos: int) -> tuple[str, int]:
    (n,) = struct.unpack_from("<I", buf, pos)
    return bytes(buf[pos + 4:pos + 4 + n]).decode(), pos + 4 + n


def _records(buf: memoryview):
    """(opcode, content) of each complete record of ``buf``; the end offset of the last one last."""
    pos = 0
    while pos + 9 <= len(buf):
        op, n = struct.unpack_from("<BQ", buf, pos)
        if pos + 9 + n > len(buf):
            break
        yield op, buf[pos + 9:pos + 9 + n]
        pos += 9 + n
    yield None, pos


def _chunk_records(content: memoryview) -> memoryview:
    pos = 8 + 8 + 8 + 4  # message start, end, uncompressed size, crc
    compression, pos = _string(content, pos)
    (n,) = struct.unpack_from("<Q", content, pos)
    data = content[pos + 8:pos + 8 + n]
    if compression == "":
        return data
    if compression == "zstd":
        import zstandard
        return memoryview(zstandard.ZstdDecompressor().decompressobj().decompress(bytes(data)))
    raise ValueError(f"chunk compression {compression!r} is not supported")


def salvage(mcap: str | Path, out: str | Path) -> Salvage:
    """Copy every message of the complete chunks of ``mcap`` into a new bag folder ``out``."""
    buf = memoryview(Path(mcap).read_bytes())
    if bytes(buf[:8]) != MAGIC:
        raise ValueError(f"{mcap} is not an MCAP file (magic {bytes(buf[:8])!r})")
    body = buf[8:]
    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, str]] = {}
    result = Salvage()
    writer = BagWriter(out)
    try:
        for op, content in _records(body):
            if op is None:
                result.torn_bytes = len(body) - content
                break
            if op != OP_CHUNK:
                continue
            result.chunks += 1
            for inner, rec in _records(_chunk_records(content)):
                if inner == OP_SCHEMA:
                    (sid,) = struct.unpack_from("<H", rec, 0)
                    schemas[sid], _ = _string(rec, 2)
                elif inner == OP_CHANNEL:
                    cid, sid = struct.unpack_from("<HH", rec, 0)
                    topic, _ = _string(rec, 4)
                    channels[cid] = (topic, schemas[sid])
                elif inner == OP_MESSAGE:
                    cid, _, log_time, _ = struct.unpack_from("<HIQQ", rec, 0)
                    topic, msgtype = channels[cid]
                    writer.write(topic, msgtype, bytes(rec[22:]), log_time)
                    result.messages[topic] = result.messages.get(topic, 0) + 1
    finally:
        writer.close()
    return result


def find_mcap(bag: str | Path) -> Path:
    """The MCAP file of a bag folder (or the file itself)."""
    bag = Path(bag)
    if bag.is_file():
        return bag
    found = sorted(bag.glob("*.mcap"))
    if not found:
        raise FileNotFoundError(f"no .mcap file in {bag}")
    return found[0]
