"""A change test on the motors' electrical relation: a winding fault reported within a fraction of a second.

The resistance regression of motor_health.py flags a fault once its estimate has moved ``fault_fraction``
away from the health record and ``fault_sigma`` standard deviations, for ``persistence`` seconds: about
2.2 s after a step (the fault study's median), most of it the regression's memory and the persistence.
The relation itself answers at once. Each ESC sample gives its motor's resistance (eq 6 in steady state,
the motor's inductance neglected as the model does)

    x = (v - K_e w) / i,   var x = ((K_e s_w)^2 + (x s_i)^2) / i^2 + s_model^2

with s_w and s_i the ESC's speed and current noise and s_model what the relation holds beyond them (the
ESC's samples of speed and current are not taken at one instant). Page's CUSUM (1954) on the log-likelihood
ratio, for normal samples, of a resistance half ``fault_fraction`` above the fault threshold against one
half below it, R_hi = R_0 (1 + 3 f / 2) and R_lo = R_0 (1 + f / 2), with R_0 the health record's:

    g <- max(0, g + (R_hi - R_lo) / var x * (x - R_0 (1 + f)))      a fault once g > threshold

so that a sample above the regression's own threshold R_0 (1 + f) adds to g and one below takes from it:
the test names the faults the regression names, sooner. A healthy motor's samples sit at R_0, and each
takes about f^2 R_0^2 / var x (some 60 at hover) from g, which stays at 0; a motor at x1.5 adds hundreds
a sample and crosses the threshold on its first (50 ms at the ESC's 20 Hz). The flag stands for the rest
of the flight, as the regression's does; motor_health.py reports it with the estimate that follows.
"""
from __future__ import annotations

import numpy as np

from uav_model.airframe import MotorParams


class MotorChange:
    """The CUSUM of each motor's resistance samples (module docstring), vectorised over the motors."""

    def __init__(self, motors: MotorParams, reference: np.ndarray, fault_fraction: float, current_noise: float,
                 speed_noise: float, model_sigma: float, threshold: float):
        self.back_emf = motors.back_emf
        self.reference = np.asarray(reference, dtype=float).copy()
        self.fault_resistance = self.reference * (1.0 + fault_fraction)  # the regression's threshold
        self.separation = self.reference * fault_fraction                # R_hi - R_lo
        self.current_noise, self.speed_noise, self.model_sigma = current_noise, speed_noise, model_sigma
        self.threshold = threshold
        self.sum = np.zeros_like(self.reference)
        self.flagged = np.zeros(self.reference.shape, dtype=bool)
        self.sample = self.reference.copy()  # the latest sample's resistance x

    def update(self, voltage: np.ndarray, current: np.ndarray, speed: np.ndarray, use: np.ndarray) -> np.ndarray:
        """Take one ESC sample per motor (``use``: where eq 6 holds); returns the motors flagged by it (none
        while the threshold is 0: the test is off)."""
        if self.threshold <= 0.0:
            return np.zeros(self.flagged.shape, dtype=bool)
        i = np.where(use, current, 1.0)
        x = self.sample = (voltage - self.back_emf * speed) / i
        var = ((self.back_emf * self.speed_noise) ** 2 + (x * self.current_noise) ** 2) / i**2 + self.model_sigma**2
        step = self.separation / var * (x - self.fault_resistance)
        self.sum = np.where(use, np.maximum(self.sum + step, 0.0), self.sum)
        newly = (self.sum > self.threshold) & ~self.flagged
        self.flagged |= newly
        return newly
