"""Sensor models of section 4.3 and 7: IMU (accelerometer, gyro, magnetometer), GPS, pack and ESC.

The IMU averages over its sample interval; each measurement is truth plus a constant bias drawn once per flight (IMU) and white Gaussian noise with
the standard deviations of the vehicle parameters; all draws come from one seeded generator, so a
scenario and a seed give the same measurements.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uav_model.airframe import SensorParams
from uav_model.vehicle import StepOutput, VehicleState, field_in_body


@dataclass(frozen=True)
class ImuSample:
    accel: np.ndarray  # (N, 3) specific force in base_link [m/s^2]
    gyro: np.ndarray   # (N, 3) body rates [rad/s]


class SensorSuite:
    def __init__(self, params: SensorParams, n: int, rng: np.random.Generator):
        self.p = params
        self.rng = rng
        self.accel_bias = rng.normal(0.0, params.accel_bias, (n, 3))
        self.gyro_bias = rng.normal(0.0, params.gyro_bias, (n, 3))
        self._force_sum, self._rate_sum, self._steps = np.zeros((n, 3)), np.zeros((n, 3)), 0

    def _noise(self, sigma: float, shape) -> np.ndarray:
        return self.rng.normal(0.0, sigma, shape)

    def accumulate(self, state: VehicleState, out: StepOutput) -> None:
        """Every physics step: the IMU reports the mean specific force and rate over its sample interval
        (the delta-velocity / delta-angle output of a real IMU), not a single aliased step."""
        self._force_sum += out.specific_force
        self._rate_sum += state.rates
        self._steps += 1

    def imu(self) -> ImuSample:
        """The IMU sample over the steps accumulated since the last one."""
        k = max(self._steps, 1)
        force, rates = self._force_sum / k, self._rate_sum / k
        self._force_sum, self._rate_sum, self._steps = np.zeros_like(force), np.zeros_like(rates), 0
        accel = force + self.accel_bias + self._noise(self.p.accel_noise, force.shape)
        gyro = rates + self.gyro_bias + self._noise(self.p.gyro_noise, rates.shape)
        return ImuSample(accel, gyro)

    def magnetometer(self, state: VehicleState) -> np.ndarray:
        """Earth's field in base_link [T], (N, 3)."""
        field = field_in_body(state.euler, self.p.mag_field)
        return field + self._noise(self.p.mag_noise, field.shape)

    def gps(self, state: VehicleState) -> tuple[np.ndarray, np.ndarray]:
        """ENU position [m] and velocity [m/s], each (N, 3)."""
        pos = state.position + self._noise(self.p.gps_position_noise, state.position.shape)
        vel = state.velocity + self._noise(self.p.gps_velocity_noise, state.velocity.shape)
        return pos, vel

    def battery(self, state: VehicleState) -> tuple[np.ndarray, np.ndarray]:
        """Terminal voltage [V] and pack current [A] (positive discharging), each (N,)."""
        n = len(state)
        return (state.terminal_voltage + self._noise(self.p.battery_voltage_noise, n),
                state.pack_current + self._noise(self.p.battery_current_noise, n))

    def esc(self, state: VehicleState, out: StepOutput) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per motor voltage command [V], current [A] and speed [rad/s], each (N, 8)."""
        shape = out.motor_current.shape
        return (out.motor_voltage.copy(), out.motor_current + self._noise(self.p.esc_current_noise, shape),
                state.motor_speed + self._noise(self.p.esc_speed_noise, shape))
