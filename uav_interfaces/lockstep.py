"""Deterministic lock-step between the simulator and the nodes that consume sim time.

Every peer reports, on ``sync/ack``, the sim time up to which it has processed its inputs. The clock
source may run at most ``window`` seconds ahead of the slowest peer, and before any step it waits for
every peer's first report. Outputs of a peer stamped at t take effect at t + window (see the simulator's
plan handling), a time the clock cannot have passed yet: so the result depends on the scenario and the
seed only, never on how fast each process happens to run.
"""
from __future__ import annotations

import math


class LockstepBarrier:
    def __init__(self, peers: list[str] | tuple[str, ...], window: float):
        if window <= 0.0:
            raise ValueError(f"lockstep window must be > 0 s, got {window}")
        self.window = window
        self.acked: dict[str, float] = {p: -math.inf for p in peers}

    def ack(self, peer: str, time: float) -> None:
        if peer in self.acked and time > self.acked[peer]:
            self.acked[peer] = time

    def may_advance_to(self, time: float) -> bool:
        """True when every peer has acknowledged within ``window`` of ``time``."""
        return all(t >= 0.0 and t >= time - self.window - 1e-9 for t in self.acked.values())

    def waiting_for(self, time: float) -> list[str]:
        return sorted(p for p, t in self.acked.items() if not (t >= 0.0 and t >= time - self.window - 1e-9))
