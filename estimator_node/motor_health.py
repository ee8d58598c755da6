"""Motor health from ESC telemetry: winding resistance and viscous friction per motor, with fault flags.

The paper assumes a detection module exists (4.5); this is one. In steady state the BLDC equations
(eq 5-6) give two regressions per motor, each linear in one parameter:

    electrical (eq 6):  v - K_e w              = R_eq i
    mechanical (eq 5):  K_e i - T_load(w) - T_f - J_m dw/dt = D_f w

Each is solved by recursive least squares with exponential forgetting (memory ``window`` seconds), so
the estimate follows a fault within a fraction of the window; its standard deviation is the residual
variance over the forgetting-weighted information. Samples where the relation does not hold are left
out: motor stopped or nearly unloaded (i < ``min_current``) and the ESC at its current limit.

A motor is flagged faulty when its resistance departs from the reference (the health record's value at
start-up) by more than ``fault_fraction`` of it and by more than ``fault_sigma`` standard deviations,
for ``persistence`` seconds in a row.

A departure that large is a change, not noise: the resistance regression of that motor restarts from its
current estimate with no memory, and re-estimates from the samples after the change alone. Forgetting
alone follows a step with the window as its time constant: 3 s after the motor_fault mission's winding
resistance triples, at its flag, it estimates 0.64 ohm for the true 0.81, 4 standard deviations off (the
standard deviation of a regression that lags does not hold its lag), and the cloud's prediction from it
gives 40 % of the drift the vehicle flies (scripts/fault_study.py). The departure's ``persistence`` runs on
through the restart, so the flag comes as soon as without it, on the fresh estimate.

Beside the regression a change test can watch the relation's every sample (motor_change.py, off by
default: ``change_threshold``) and flag a winding fault on its first sample. Its flag restarts the
regression as a departure does, from that sample on, and the fault is reported as soon as the fresh
regression has a standard deviation (its third sample, 0.1 s later at 20 Hz): a report that carried the
estimate from before the change would have the cloud predict a healthy motor.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uav_model.parameters import parameter
from uav_model.airframe import MotorParams

from .motor_change import MotorChange


class ScalarRls:
    """y = theta phi per channel (vectorised over channels), forgetting factor ``lam`` per sample."""

    def __init__(self, theta0: np.ndarray, lam: float):
        self.theta = np.asarray(theta0, dtype=float).copy()
        self.lam = lam
        self.info = np.zeros_like(self.theta)      # sum lam^k phi^2
        self.weight = np.zeros_like(self.theta)    # sum lam^k
        self.sq_res = np.zeros_like(self.theta)    # sum lam^k residual^2

    def restart(self, channels: np.ndarray) -> None:
        """Forget everything seen on ``channels`` (a mask): the next samples estimate theta afresh."""
        for memory in (self.info, self.weight, self.sq_res):
            memory[channels] = 0.0

    def update(self, y: np.ndarray, phi: np.ndarray, use: np.ndarray) -> None:
        lam = np.where(use, self.lam, 1.0)
        self.info = lam * self.info + np.where(use, phi**2, 0.0)
        self.weight = lam * self.weight + use
        gain = np.divide(phi, self.info, out=np.zeros_like(phi), where=use & (self.info > 0))
        residual = y - self.theta * phi
        self.theta = self.theta + np.where(use, gain * residual, 0.0)
        self.sq_res = lam * self.sq_res + np.where(use, residual**2, 0.0)

    @property
    def std(self) -> np.ndarray:
        """Standard deviation of theta; infinite until two samples have been seen."""
        var = np.divide(self.sq_res, np.maximum(self.weight - 1.0, 1e-9) * self.info,
                        out=np.full_like(self.info, np.inf), where=(self.info > 0) & (self.weight > 2))
        return np.sqrt(var)


@dataclass(frozen=True)
class MotorHealthConfig:
    """The fault detector's parameters (the estimator node's ``motor_health_*``; config/estimator.yaml)."""

    window: float = parameter(2.0, "memory of the resistance and friction regressions (exponential forgetting)",
                              "s", low=0.05, high=600.0)
    min_current: float = parameter(2.0, "ESC samples under this current are left out (motor stopped or nearly "
                                        "unloaded)", "A", low=0.0, high=1000.0)
    limit_margin: float = parameter(1.0, "ESC samples within this of the current limit are left out", "A",
                                    low=0.0, high=1000.0)
    fault_fraction: float = parameter(0.2, "a motor is faulty when its resistance departs from the health "
                                           "record's by more than this share of it", low=0.0, high=100.0)
    fault_sigma: float = parameter(4.0, "and by more than this many standard deviations of its estimate",
                                   low=0.0, high=100.0)
    persistence: float = parameter(1.0, "a departure that large must last this long in a row before the motor is "
                                        "flagged faulty", "s", low=0.0, high=600.0)
    change_threshold: float = parameter(0.0, "the change test's CUSUM threshold on the log-likelihood ratio of a "
                                             "resistance fault_fraction above the health record's (motor_change.py; "
                                             "20 reports a step on its first sample); 0: the test is off",
                                        low=0.0, high=1e9)
    change_sigma: float = parameter(0.005, "spread of the change test's resistance samples beyond the ESC's noise "
                                           "(its speed and current not sampled at one instant)", "ohm",
                                    low=0.0, high=10.0)


class MotorHealthEstimator:
    def __init__(self, motors: MotorParams, resistance: np.ndarray, friction: np.ndarray, rate_hz: float,
                 esc_noise: tuple[float, float], config: MotorHealthConfig = MotorHealthConfig()):
        """``esc_noise``: the ESC's current [A] and speed [rad/s] noise, what the change test expects."""
        self.m = motors
        self.config = config
        lam = 1.0 - 1.0 / (config.window * rate_hz)
        self.reference = np.asarray(resistance, dtype=float).copy()
        self.resistance = ScalarRls(self.reference, lam)
        self.friction = ScalarRls(friction, lam)
        self.fault = np.zeros(motors.count, dtype=bool)
        self.fault_time = np.full(motors.count, np.nan)
        self._over_since = np.full(motors.count, np.nan)
        self._restarted = np.zeros(motors.count, dtype=bool)  # a change seen and re-estimated since
        self._awaiting = np.zeros(motors.count, dtype=bool)   # flagged by the change test, not yet re-estimated
        self._last: tuple[float, np.ndarray] | None = None
        self.change = MotorChange(motors, self.reference, config.fault_fraction, *esc_noise, config.change_sigma,
                                  config.change_threshold)

    def update(self, t: float, voltage: np.ndarray, current: np.ndarray, speed: np.ndarray) -> None:
        m, c = self.m, self.config
        use = (current > c.min_current) & (current < m.current_limit - c.limit_margin)
        changed = self.change.update(voltage, current, speed, use) & ~self.fault & ~self._awaiting
        if changed.any():  # the regression starts afresh from this sample, its own resistance
            self.resistance.restart(changed)
            self.resistance.theta = np.where(changed, self.change.sample, self.resistance.theta)
            self._restarted |= changed
            self._awaiting |= changed
        self.resistance.update(voltage - m.back_emf * speed, current, use)
        ready = self._awaiting & np.isfinite(self.resistance.std)
        if ready.any():  # reported with an estimate from the samples after the change
            self.fault_time = np.where(ready, t, self.fault_time)
            self.fault |= ready
            self._awaiting &= ~ready
        if self._last is not None and t > self._last[0]:
            accel = (speed - self._last[1]) / (t - self._last[0])
            torque = m.back_emf * current - m.load_torque(speed) - m.static_friction - m.inertia * accel
            self.friction.update(torque, speed, use)
        self._last = (t, speed.copy())
        self._detect(t)

    def _detect(self, t: float) -> None:
        c = self.config
        departure = np.abs(self.resistance.theta - self.reference)
        departed = departure > c.fault_fraction * self.reference
        change = departed & ~self._restarted & (departure > c.fault_sigma * self.resistance.std)
        if change.any():
            self.resistance.restart(change)
        self._restarted = departed & (self._restarted | change)
        # after a restart the few fresh samples' spread is wide: a departure confirmed once stands on its size
        over = departed & ((departure > c.fault_sigma * self.resistance.std) | self._restarted)
        self._over_since = np.where(over, np.where(np.isnan(self._over_since), t, self._over_since), np.nan)
        newly = over & ~self.fault & (t - self._over_since >= c.persistence - 1e-9)
        self.fault_time = np.where(newly, t, self.fault_time)
        self.fault |= newly
