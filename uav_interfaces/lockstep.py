"""Deterministic lock-step between the simulator and the nodes that consume sim time.

Every peer reports, on ``sync/ack``, the sim time up to which it has processed its inputs and published
its outputs, and the last /clock tick it has handled. The clock source may run at most the peer's ``window`` ahead of each peer, and before any
step it waits for every peer's first report. Outputs of a peer stamped at t take effect at t + its
window (see the simulator's plan handling), a time the clock cannot have passed yet: so the result
depends on the scenario and the seed only, never on how fast each process happens to run. When the
flight ends, the clock source waits until every peer has handled its last tick (:meth:`heard`) before it
announces the outcome, so that every node has published all it will for the flight, whether the nodes
run in one process or in many, before anyone stops them.

The window is the latency the peer's outputs are modelled with. The onboard estimator's is short (the
flight controller flies on its estimates); the cloud's is the link-and-compute latency of a plan
(``contract.CLOUD_LATENCY``), so that its compute overlaps the flight instead of stopping it.
"""
from __future__ import annotations

import math
from collections.abc import Mapping


class LockstepBarrier:
    def __init__(self, windows: Mapping[str, float]):
        for peer, window in windows.items():
            if not window > 0.0:
                raise ValueError(f"lock-step window of {peer} must be > 0 s, got {window}")
        self.windows = dict(windows)
        self.acked: dict[str, float] = {p: -math.inf for p in windows}
        self.clocks: dict[str, float] = {p: -math.inf for p in windows}

    def ack(self, peer: str, time: float, clock: float) -> None:
        """``peer`` has processed its inputs up to ``time`` and handled the tick ``clock``."""
        if peer in self.acked:
            self.acked[peer] = max(self.acked[peer], time)
            self.clocks[peer] = max(self.clocks[peer], clock)

    def heard(self, clock: float) -> bool:
        """True when every peer has handled the tick ``clock``."""
        return all(c >= clock - 1e-9 for c in self.clocks.values())

    def may_advance_to(self, time: float) -> bool:
        """True when every peer has acknowledged within its window of ``time``."""
        return not self.waiting_for(time)

    def waiting_for(self, time: float) -> list[str]:
        return sorted(p for p, t in self.acked.items() if not (t >= 0.0 and t >= time - self.windows[p] - 1e-9))


class AckSchedule:
    """When a peer with a window much longer than a clock tick acknowledges: at its first tick, then every
    ``period`` of sim time, rather than at every tick; the period must be well inside the peer's window, or
    the clock would wait for it. Sooner when :meth:`due` is called with ``now`` true, and at a tick heard
    again: the clock source re-announces a tick while it waits for its peers, at the end of the flight
    for every peer to have handled it."""

    def __init__(self, period: float):
        self.period = period
        self.last = -math.inf
        self.heard = -math.inf

    def due(self, time: float, now: bool = False) -> bool:
        again, self.heard = time == self.heard, time
        if now or again or time >= self.last + self.period - 1e-9:
            self.last = time
            return True
        return False
