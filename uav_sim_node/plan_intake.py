"""Every plan the vehicle receives, accounted for: flown, rejected by reason, or still queued.

A flood of hostile plans must not drown the genuine one nor the mission's event log: each plan is
counted as it arrives (``received = flown + sum(rejected) + queued``, reported on ``diagnostics`` and in
summary.json), and rejections are reported one by one on ``mission/status`` only up to ``report_rate``
per second of sim time (a token bucket of ``report_burst``); beyond that they are counted, and logged
in aggregate. The vehicle authenticates every plan it receives, whatever the rate: an HMAC costs
microseconds, and the oversized are refused before any hashing.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field


@dataclass
class PlanIntake:
    report_rate: float = 10.0     # rejections reported individually per second of sim time
    report_burst: float = 20.0    # ... and at most this many at once
    received: int = 0
    flown: int = 0
    rejected: Counter[str] = field(default_factory=Counter)
    unreported: int = 0           # rejections counted but not reported one by one (rate limit)
    _tokens: float = -1.0
    _t: float = 0.0

    def receive(self) -> None:
        self.received += 1

    def fly(self) -> None:
        self.flown += 1

    def reject(self, reason: str, t: float) -> bool:
        """Count a rejection at sim time ``t``; True if it may be reported on its own."""
        self.rejected[reason] += 1
        if self._tokens < 0:
            self._tokens, self._t = self.report_burst, t
        self._tokens = min(self.report_burst, self._tokens + (t - self._t) * self.report_rate)
        self._t = t
        if self._tokens >= 1.0:
            self._tokens -= 1.0
            return True
        self.unreported += 1
        return False

    @property
    def rejected_total(self) -> int:
        return sum(self.rejected.values())

    @property
    def queued(self) -> int:
        """Plans authenticated and waiting for their take-over time."""
        return self.received - self.flown - self.rejected_total

    def counts(self) -> dict[str, int]:
        """The counters by name (``rejected/<reason>`` per reason), as diagnostics and the summary carry them."""
        return {"received": self.received, "flown": self.flown, "queued": self.queued,
                "unreported": self.unreported, **{f"rejected/{r}": n for r, n in sorted(self.rejected.items())}}
