"""A client of the Foxglove WebSocket protocol, as Foxglove and Lichtblick speak it, for the live view's tests."""
from __future__ import annotations

import asyncio
import base64
import json
import struct
import time

SUBPROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA = 0x01  # the opcode of a binary message frame


def protobuf_class(schema_b64: str, name: str):
    """The message class of ``name`` from an advertised FileDescriptorSet, as a Foxglove client builds it."""
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    files = descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(schema_b64))
    pool = descriptor_pool.DescriptorPool()
    for f in files.file:
        pool.Add(f)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(name))


async def _connect(port: int, timeout: float):
    """The connection to the server on ``port``, retried until it serves (a run may still be starting)."""
    import websockets

    deadline = time.monotonic() + timeout
    while True:
        try:
            return await websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL], max_size=None)
        except OSError:
            if time.monotonic() > deadline:
                raise
            await asyncio.sleep(0.2)


async def watch(port: int, wanted: dict[str, int], to_the_end: bool = False,
                timeout: float = 240.0) -> tuple[dict[str, dict], dict[str, list[bytes]]]:
    """Connect, list the channels, subscribe to ``wanted`` (topic -> messages to collect) and collect them;
    ``to_the_end``: every message of those channels until the server closes (the flight ended)."""
    import websockets

    ws = await _connect(port, 120.0)
    async with ws:
        assert ws.subprotocol == SUBPROTOCOL
        channels: dict[str, dict] = {}
        got: dict[str, list[bytes]] = {t: [] for t in wanted}
        subscribed: dict[int, str] = {}
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and (to_the_end or any(len(got[t]) < n for t, n in wanted.items())):
            try:
                frame = await asyncio.wait_for(ws.recv(), 60.0)
            except websockets.ConnectionClosed:
                if to_the_end:
                    break
                raise
            if isinstance(frame, str):
                op = json.loads(frame)
                if op["op"] == "advertise":
                    for c in op["channels"]:
                        channels[c["topic"]] = c
                    new = [{"id": len(subscribed) + i + 1, "channelId": channels[t]["id"]}
                           for i, t in enumerate(t for t in wanted if t in channels and t not in subscribed.values())]
                    for s in new:
                        subscribed[s["id"]] = next(t for t, c in channels.items() if c["id"] == s["channelId"])
                    if new:
                        await ws.send(json.dumps({"op": "subscribe", "subscriptions": new}))
                continue
            if frame[0] == MESSAGE_DATA:
                sub, _log_time = struct.unpack_from("<IQ", frame, 1)
                topic = subscribed.get(sub)
                if topic is not None:
                    got[topic].append(bytes(frame[13:]))
        return channels, got
