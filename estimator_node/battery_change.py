"""A change test on the battery filter's voltage innovations: a cell going bad in the air.

The battery SPKF (battery.py) lets R0 walk as a pack ages (paper 4.5), at ``r0_walk``: far too slowly to
follow a cell that fails in flight. Left alone, the filter explains the voltage's extra fall by the two
states it can move, the charge and the capacity; on an r0 ramp to x4 over a minute (bad_cell) its
capacity ratio went from 0.59 through zero within 10 s, the filter diverged, and the cloud predicted a
pack that would run out (f_mfail 0.96 on a flight that ended with 63 % left).

A one-sided CUSUM (Page 1954) on the standardised innovation z = (V_measured - V_predicted) / sqrt(S)
watches for that fall:

    g <- max(0, g - z - drift)          flagged once g > threshold, until g is back at 0

While flagged, R0 walks at ``fault_r0_walk`` instead, and the rate it rises at may be up to about
``fault_r0_rate``: the filter then follows the resistance, whose change shows at once in how the voltage
answers the current, learns how fast it rises, and leaves the charge, which the current counts, and the
capacity to what they were. A healthy pack's innovations are white at unit variance, so
g drifts back to 0 at ``drift`` per reading; ``threshold`` / (|z| - drift) readings of a fall of |z|
standard deviations raise the flag.

A rise ends, and then the voltage stands above what a resistance still rising predicts: the filter, which
holds its rate as long as nothing contradicts it, would push the charge and the capacity up instead (SoC
0.04 over the truth 40 s after bad_cell's ramp ended). So while the filter believes R0 rises, a second
CUSUM watches for the voltage standing high, h <- max(0, h + z - drift), and flags the end of the rise
alike. Only then: a healthy pack, whose rate is nil, never runs it.
"""
from __future__ import annotations

from dataclasses import dataclass

from uav_model.parameters import parameter


@dataclass(frozen=True)
class BatteryChangeConfig:
    """The change test's parameters (the estimator node's ``battery_change_*``; config/estimator.yaml)."""

    drift: float = parameter(0.5, "CUSUM drift: the share of a standard deviation of voltage innovation a healthy "
                                  "pack may fall by per reading without adding to the test", low=0.0, high=100.0)
    threshold: float = parameter(15.0, "CUSUM threshold: the sum of those falls that flags a change of the pack's "
                                       "internal resistance", low=0.1, high=1e6)
    fault_r0_walk: float = parameter(1e-3, "random walk of R0 while a change is flagged", "ohm/sqrt(s)",
                                     low=0.0, high=1.0)
    fault_r0_rate: float = parameter(1e-3, "stationary standard deviation of the rate R0 rises at while a change is "
                                           "flagged", "ohm/s", low=0.0, high=1.0)


class BatteryChange:
    """The CUSUMs of the voltage innovations' falls and, while R0 rises, of their stands above; whether a
    change of R0 is flagged."""

    def __init__(self, config: BatteryChangeConfig = BatteryChangeConfig()):
        self.config = config
        self.sum = 0.0       # g, of the falls
        self.rise_sum = 0.0  # h, of the stands above while R0 rises
        self.flagged = False
        self.flags = 0  # changes flagged so far

    def update(self, z: float, rising: bool = False) -> bool:
        """Take one standardised innovation ``z``, and whether the filter believes R0 is rising; returns
        whether a change is flagged after it."""
        c = self.config
        self.sum = max(0.0, self.sum - z - c.drift)
        self.rise_sum = max(0.0, self.rise_sum + z - c.drift) if rising else 0.0
        if not self.flagged and max(self.sum, self.rise_sum) > c.threshold:
            self.flagged = True
            self.flags += 1
        elif self.flagged and self.sum == 0.0 and self.rise_sum == 0.0:
            self.flagged = False
        return self.flagged
