"""Navigation SPKF of paper 5.1.2: x = [x, y, z, vx, vy, vz, phi, theta, psi] in ENU / ZYX Euler angles.

Inputs are the IMU's specific force a and body rates (p, q, r); the process model is eq 11-13,
integrated over each IMU interval:

    p+ = p + v dt + 1/2 (R_be a - g e_z) dt^2,   v+ = v + (R_be a - g e_z) dt,   euler+ = euler + E(euler) w dt

Measurements: GPS position and velocity (1 Hz) and the magnetometer, h(x) = R_be^T m_map, which keeps
yaw observable (and, with the velocity, roll and pitch).

Noise from the sensor specification (``SensorParams``), per IMU interval dt:
- velocity: white accelerometer noise integrates to (sigma_a dt)^2; the constant accelerometer bias
  (not a state) is treated as a random walk that reaches sigma_b after ``bias_horizon`` seconds, i.e.
  sigma_b^2 T dt per step, the drift a bias builds up between the GPS corrections it is seen by;
- attitude: (sigma_g dt)^2 plus the gyro bias in the same way;
- position: the velocity noise integrated once more, (sigma_v dt)^2 with the step's velocity spread.
- R: the GPS's 3 m and 0.1 m/s per axis and the magnetometer's noise.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uav_sim_node.params import SensorParams
from uav_sim_node.vehicle import euler_rates, rotation_matrix

from .spkf import Innovation, SigmaPointFilter

TESLA_TO_MICRO = 1e6  # the magnetometer update runs in microtesla for conditioning
POSITION, VELOCITY, ATTITUDE = slice(0, 3), slice(3, 6), slice(6, 9)


@dataclass(frozen=True)
class NavigationNoise:
    """Process noise densities and measurement standard deviations (SI units)."""

    accel: float
    accel_bias: float
    gyro: float
    gyro_bias: float
    gps_position: float
    gps_velocity: float
    mag: float  # [T]
    bias_horizon: float = 1.0  # [s], the GPS interval

    @classmethod
    def from_sensors(cls, s: SensorParams, bias_horizon: float = 1.0) -> "NavigationNoise":
        return cls(s.accel_noise, s.accel_bias, s.gyro_noise, s.gyro_bias, s.gps_position_noise,
                   s.gps_velocity_noise, s.mag_noise, bias_horizon)

    def process(self, dt: float) -> np.ndarray:
        """Discrete Q for one IMU interval ``dt``, (9, 9)."""
        var_v = (self.accel * dt) ** 2 + self.accel_bias**2 * self.bias_horizon * dt
        var_e = (self.gyro * dt) ** 2 + self.gyro_bias**2 * self.bias_horizon * dt
        var_p = var_v * dt**2
        return np.diag([var_p] * 3 + [var_v] * 3 + [var_e] * 3)


def propagate(sigmas: np.ndarray, accel: np.ndarray, gyro: np.ndarray, dt: float, gravity: float) -> np.ndarray:
    """Eq 11-13 over ``dt`` for every row of ``sigmas`` (S, 9), IMU input held over the interval."""
    rot = rotation_matrix(sigmas[:, ATTITUDE])
    acc = rot @ accel
    acc[:, 2] -= gravity
    out = np.empty_like(sigmas)
    v = sigmas[:, VELOCITY]
    out[:, POSITION] = sigmas[:, POSITION] + v * dt + 0.5 * acc * dt**2
    out[:, VELOCITY] = v + acc * dt
    out[:, ATTITUDE] = sigmas[:, ATTITUDE] + euler_rates(sigmas[:, ATTITUDE], np.tile(gyro, (len(sigmas), 1))) * dt
    return out


def gps_model(sigmas: np.ndarray) -> np.ndarray:
    return sigmas[:, :6]


def magnetometer_model(sigmas: np.ndarray, field_map: np.ndarray) -> np.ndarray:
    """Earth's field in base_link, R_be^T m, for each sigma point (S, 3)."""
    return np.einsum("nji,j->ni", rotation_matrix(sigmas[:, ATTITUDE]), field_map)


def yaw_from_magnetometer(field_body: np.ndarray, field_map: np.ndarray) -> float:
    """Heading of a level vehicle from its magnetometer: angle of m_map minus angle of m_body."""
    return float(np.arctan2(field_map[1], field_map[0]) - np.arctan2(field_body[1], field_body[0]))


class NavigationFilter:
    """The navigation SPKF; feed it IMU samples in time order and GPS / magnetometer samples between."""

    def __init__(self, position: np.ndarray, velocity: np.ndarray, yaw: float, noise: NavigationNoise,
                 field_map: np.ndarray, gravity: float, tilt_std: float = np.deg2rad(2.0),
                 yaw_std: float = np.deg2rad(5.0)):
        x0 = np.concatenate([position, velocity, [0.0, 0.0, yaw]])
        p0 = np.diag([noise.gps_position**2] * 3 + [noise.gps_velocity**2] * 3 + [tilt_std**2] * 2 + [yaw_std**2])
        self.spkf = SigmaPointFilter(x0, p0, angles=(8,))
        self.noise = noise
        self.field = np.asarray(field_map, dtype=float) * TESLA_TO_MICRO
        self.gravity = gravity
        self.r_gps = np.diag([noise.gps_position**2] * 3 + [noise.gps_velocity**2] * 3)
        self.r_mag = np.eye(3) * (noise.mag * TESLA_TO_MICRO) ** 2

    @property
    def x(self) -> np.ndarray:
        return self.spkf.x

    @property
    def P(self) -> np.ndarray:
        return self.spkf.P

    def predict(self, accel: np.ndarray, gyro: np.ndarray, dt: float) -> None:
        self.spkf.predict(propagate, self.noise.process(dt), np.asarray(accel, float), np.asarray(gyro, float),
                          dt, self.gravity)

    def update_gps(self, position: np.ndarray, velocity: np.ndarray) -> Innovation:
        return self.spkf.update(np.concatenate([position, velocity]), gps_model, self.r_gps)

    def update_magnetometer(self, field_body: np.ndarray) -> Innovation:
        return self.spkf.update(np.asarray(field_body, float) * TESLA_TO_MICRO, magnetometer_model, self.r_mag,
                                self.field)
