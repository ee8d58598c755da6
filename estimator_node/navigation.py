"""Navigation SPKF of paper 5.1.2: x = [x, y, z, vx, vy, vz, phi, theta, psi] in ENU / ZYX Euler angles,
augmented with the accelerometer and gyro biases b_a, b_g (15 states).

Inputs are the IMU's specific force a and body rates w, bias-corrected; the process model is eq 11-13,
integrated over each IMU interval:

    p+ = p + v dt + 1/2 acc dt^2,   v+ = v + acc dt,   acc = R_be (a - b_a) - g e_z,
    euler+ = euler + E(euler) (w - b_g) dt,            b+ = b + random walk

Measurements: GPS position and velocity (1 Hz) and the magnetometer, h(x) = R_be^T m_map, which keeps
yaw observable (and, with the velocity, roll and pitch).

Why the biases are states: a MEMS gyro bias of a few mrad/s (a 3-sigma draw of this IMU's 2 mrad/s)
tilts the 9-state filter by tenths of a degree, the tilt feeds gravity into the velocity, and the
position estimate drifts metres off while its covariance stays small (NEES far out of its band).

Noise from the sensor specification (``SensorParams``), per IMU interval dt:
- velocity (sigma_a dt)^2 and attitude (sigma_g dt)^2 from the white noise of each sample;
- position: the velocity noise integrated once more, plus a walk of ``position_walk`` per sqrt(s) for
  what the model leaves out (input held over the IMU interval, Euler integration); with it the NEES
  stays in its band on the shipped scenarios and on other seeds (tests/estimator_node);
- biases: the prior is the sensor's bias spread; they walk by ``accel_bias_walk``, ``gyro_bias_walk``
  per sqrt(s) (bias instability);
- R: the GPS's 3 m and 0.1 m/s per axis and the magnetometer's noise.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from uav_model.airframe import SensorParams
from uav_model.vehicle import FAST, euler_rate_entries, field_in_body, rotation_entries

from .spkf import Innovation, SigmaPointFilter

TESLA_TO_MICRO = 1e6  # the magnetometer update runs in microtesla for conditioning
# where each 3-vector of x begins (the compiled models index x with them)
POSITION, VELOCITY, ATTITUDE, ACCEL_BIAS, GYRO_BIAS = 0, 3, 6, 9, 12
NAV_STATES = 9  # the paper's state; the biases follow it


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
    accel_bias_walk: float = 1e-4  # [m/s^2 / sqrt(s)]
    gyro_bias_walk: float = 1e-5   # [rad/s / sqrt(s)]
    position_walk: float = 0.05    # [m / sqrt(s)]

    @classmethod
    def from_sensors(cls, s: SensorParams) -> "NavigationNoise":
        return cls(s.accel_noise, s.accel_bias, s.gyro_noise, s.gyro_bias, s.gps_position_noise,
                   s.gps_velocity_noise, s.mag_noise)

    def process(self, dt: float) -> np.ndarray:
        """Discrete Q for one IMU interval ``dt``, (15, 15)."""
        var_v = (self.accel * dt) ** 2
        var_e = (self.gyro * dt) ** 2
        var_p = var_v * dt**2 + self.position_walk**2 * dt
        return np.diag([var_p] * 3 + [var_v] * 3 + [var_e] * 3 + [self.accel_bias_walk**2 * dt] * 3
                       + [self.gyro_bias_walk**2 * dt] * 3)


@numba.njit(cache=True, fastmath=FAST)
def propagate(sigmas: np.ndarray, accel: np.ndarray, gyro: np.ndarray, dt: float, gravity: float) -> np.ndarray:
    """Eq 11-13 over ``dt`` for every row of ``sigmas`` (S, 15), IMU input held over the interval."""
    out = sigmas.copy()
    for j in range(sigmas.shape[0]):
        e = sigmas[j]
        cr, sr, cp, sp = np.cos(e[ATTITUDE]), np.sin(e[ATTITUDE]), np.cos(e[ATTITUDE + 1]), np.sin(e[ATTITUDE + 1])
        r = rotation_entries(cr, sr, cp, sp, np.cos(e[ATTITUDE + 2]), np.sin(e[ATTITUDE + 2]))
        f = (accel[0] - e[ACCEL_BIAS], accel[1] - e[ACCEL_BIAS + 1], accel[2] - e[ACCEL_BIAS + 2])
        acc = (r[0] * f[0] + r[1] * f[1] + r[2] * f[2], r[3] * f[0] + r[4] * f[1] + r[5] * f[2],
               r[6] * f[0] + r[7] * f[1] + r[8] * f[2] - gravity)
        rates = euler_rate_entries(cr, sr, cp, sp, gyro[0] - e[GYRO_BIAS], gyro[1] - e[GYRO_BIAS + 1],
                                   gyro[2] - e[GYRO_BIAS + 2])
        for c in range(3):
            out[j, POSITION + c] += e[VELOCITY + c] * dt + 0.5 * acc[c] * dt**2
            out[j, VELOCITY + c] += acc[c] * dt
            out[j, ATTITUDE + c] += rates[c] * dt
    return out


def gps_model(sigmas: np.ndarray) -> np.ndarray:
    return sigmas[:, :6]


@numba.njit(cache=True, fastmath=FAST)
def magnetometer_model(sigmas: np.ndarray, field_map: np.ndarray) -> np.ndarray:
    """Earth's field in base_link, R_be^T m, for each sigma point (S, 3): the simulator's magnetometer."""
    return field_in_body(sigmas[:, ATTITUDE:ATTITUDE + 3], field_map)


def yaw_from_magnetometer(field_body: np.ndarray, field_map: np.ndarray) -> float:
    """Heading of a level vehicle from its magnetometer: angle of m_map minus angle of m_body."""
    return float(np.arctan2(field_map[1], field_map[0]) - np.arctan2(field_body[1], field_body[0]))


class NavigationFilter:
    """The navigation SPKF; feed it IMU samples in time order and GPS / magnetometer samples between."""

    def __init__(self, position: np.ndarray, velocity: np.ndarray, yaw: float, noise: NavigationNoise,
                 field_map: np.ndarray, gravity: float, tilt_std: float = np.deg2rad(2.0),
                 yaw_std: float = np.deg2rad(5.0)):
        x0 = np.concatenate([position, velocity, [0.0, 0.0, yaw], np.zeros(6)])
        p0 = np.diag([noise.gps_position**2] * 3 + [noise.gps_velocity**2] * 3 + [tilt_std**2] * 2 + [yaw_std**2]
                     + [noise.accel_bias**2] * 3 + [noise.gyro_bias**2] * 3)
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
                          float(dt), float(self.gravity))

    def update_gps(self, position: np.ndarray, velocity: np.ndarray) -> Innovation:
        return self.spkf.update(np.concatenate([position, velocity]), gps_model, self.r_gps)

    def update_magnetometer(self, field_body: np.ndarray) -> Innovation:
        return self.spkf.update(np.asarray(field_body, float) * TESLA_TO_MICRO, magnetometer_model, self.r_mag,
                                self.field)
