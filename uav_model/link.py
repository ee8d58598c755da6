"""The onboard-cloud radio link as a model: latency, loss and outage, one direction at a time.

Every message sent at sim time t arrives at t + ``latency``, unless it is lost: with probability ``drop``
(independent per message: the n-th message of a stream, a topic, is lost by a counter-based draw of the
link's seed, direction, stream and n, so a seed fixes which messages are lost however the streams
interleave on their way to the link), or because the link is cut (``cut_from`` <= t < ``cut_until``).
Messages keep their order. The direct loop (uav_direct.loop) puts one in each direction between the
onboard cores and the cloud's; the relay node (uav_graph.relay) puts the same model on the ROS graph.
"""
from __future__ import annotations

import heapq
import math
import zlib
from collections import Counter
from dataclasses import dataclass

from .noise import uniform


@dataclass(frozen=True)
class LinkConfig:
    latency: float = 0.0        # one-way delay [s]
    drop: float = 0.0           # probability that a message is lost [0-1]
    cut_from: float = math.inf  # no message crosses from this sim time ... [s]
    cut_until: float = math.inf  # ... until this one [s]
    seed: int = 0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.latency) and self.latency >= 0.0):
            raise ValueError(f"link latency must be a finite number >= 0 s, got {self.latency}")
        if not 0.0 <= self.drop <= 1.0:
            raise ValueError(f"link drop must be a probability in [0, 1], got {self.drop}")
        if not self.cut_from <= self.cut_until:
            raise ValueError(f"link cut_from {self.cut_from} must not be after cut_until {self.cut_until}")

    @property
    def perfect(self) -> bool:
        return self.latency == 0.0 and self.drop == 0.0 and self.cut_from == math.inf


class Link:
    """One direction of the link: :meth:`send` messages, :meth:`deliver` the ones that have arrived."""

    def __init__(self, config: LinkConfig, direction: str):
        self.config = config
        self.direction = direction
        self._queue: list[tuple[float, int, object]] = []
        self._streams: Counter[str] = Counter()  # messages sent so far per stream
        self.sent = self.lost = self.delivered = 0

    def send(self, t: float, message, stream: str = "") -> bool:
        """Hand ``message``, the next of ``stream``, to the link at sim time ``t``; False when it is lost."""
        c = self.config
        self.sent += 1
        self._streams[stream] += 1
        key = zlib.crc32(f"{self.direction}/{stream}".encode())
        lost = uniform(c.seed % 2**64, key, self._streams[stream]) < c.drop  # the losses do not depend on the cut
        if lost or c.cut_from <= t < c.cut_until:
            self.lost += 1
            return False
        heapq.heappush(self._queue, (t + c.latency, self.sent, message))
        return True

    def deliver(self, t: float) -> list:
        """The messages that have arrived by sim time ``t``, in the order they were sent."""
        out = []
        while self._queue and self._queue[0][0] <= t + 1e-9:
            out.append(heapq.heappop(self._queue)[2])
        self.delivered += len(out)
        return out

    @property
    def in_flight(self) -> int:
        return len(self._queue)
