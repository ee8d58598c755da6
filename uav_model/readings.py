"""The measurements of one vehicle as its onboard estimator receives them (sensor models: uav_sim_node/sensors.py)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


# One vehicle's measurements as the estimator receives them, stamped with sim time t [s].
@dataclass(frozen=True)
class ImuReading:
    t: float
    accel: np.ndarray  # (3,) specific force in base_link [m/s^2]
    gyro: np.ndarray   # (3,) body rates [rad/s]


@dataclass(frozen=True)
class MagReading:
    t: float
    field: np.ndarray  # (3,) in base_link [T]


@dataclass(frozen=True)
class GpsReading:
    t: float
    position: np.ndarray  # (3,) ENU in map [m]
    velocity: np.ndarray  # (3,) ENU [m/s]


@dataclass(frozen=True)
class BatteryReading:
    t: float
    voltage: float  # terminal voltage [V]
    current: float  # pack current, positive discharging [A]
    onboard_soc: float = float("nan")  # the autopilot's own charge, its failsafe's (sensor_msgs/BatteryState percentage)


@dataclass(frozen=True)
class EscReading:
    t: float
    voltage: np.ndarray  # (8,) averaged voltage applied [V]
    current: np.ndarray  # (8,) [A]
    speed: np.ndarray    # (8,) [rad/s]


Reading = ImuReading | MagReading | GpsReading | BatteryReading | EscReading
