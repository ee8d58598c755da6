"""The airframe's parameters: the Tarot T18 octocopter, read from ``airframes/tarot_t18.yaml`` (or a file of the same form)."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

DEFAULT_PARAMS = Path(__file__).with_name("airframes") / "tarot_t18.yaml"
RPM_PER_RAD_S = 60.0 / (2.0 * np.pi)


@dataclass(frozen=True)
class FrameParams:
    mass: float
    inertia: np.ndarray
    arm_length: float
    radius: float
    drag_coefficient: float
    drag_area: np.ndarray
    air_density: float
    gravity: float


@dataclass(frozen=True)
class MotorParams:
    count: int
    angle_deg: np.ndarray
    spin: np.ndarray
    resistance: float
    back_emf: float
    inertia: float
    viscous_friction: float
    static_friction: float
    thrust_coefficient: float
    load_torque_rpm: np.ndarray
    current_limit: float

    def load_torque(self, omega: np.ndarray) -> np.ndarray:
        """Propeller load torque T_load(omega) [N m] (eq 5), the static-test polynomial in rpm, >= 0."""
        rpm = omega * RPM_PER_RAD_S
        a, b = self.load_torque_rpm
        return np.maximum((a * rpm + b) * rpm, 0.0)

    def max_speed(self, voltage: float) -> float:
        """The fastest a nominal motor turns on ``voltage`` [V], within ``current_limit`` [rad/s].

        The steady state of eq 5-6, K_e i = T_load(w) + D_f w + T_f and v = R i + K_e w, is quadratic in w
        (T_load's polynomial in rpm); so is the speed at which the current reaches its limit.
        """
        a, b = self.load_torque_rpm
        quad, lin = a * RPM_PER_RAD_S**2, b * RPM_PER_RAD_S + self.viscous_friction
        r, k = self.resistance, self.back_emf

        def root(qa: float, qb: float, qc: float) -> float:
            return (-qb + np.sqrt(qb * qb - 4.0 * qa * qc)) / (2.0 * qa)

        by_voltage = root(r * quad / k, r * lin / k + k, r * self.static_friction / k - voltage)
        by_current = root(quad, lin, self.static_friction - k * self.current_limit)
        return float(min(by_voltage, by_current))

    def load_torque_slope(self, omega: np.ndarray) -> np.ndarray:
        """d T_load / d omega [N m s/rad]."""
        a, b = self.load_torque_rpm
        return np.maximum(2.0 * a * omega * RPM_PER_RAD_S + b, 0.0) * RPM_PER_RAD_S


@dataclass(frozen=True)
class BatteryParams:
    cells: int
    capacity_ah: float
    nominal_voltage: float
    cutoff_voltage: float
    r0: float
    rd: float
    cd: float
    r0_rise_time: float  # [s] how long a rise of r0 seen in flight lasts on, on average (a memoryless end)
    ocv_soc: np.ndarray
    ocv_voltage: np.ndarray
    ocv_degree: int
    ocv_coefficients: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        coeffs = np.polyfit(self.ocv_soc, self.ocv_voltage, self.ocv_degree)
        object.__setattr__(self, "ocv_coefficients", coeffs)

    @property
    def capacity(self) -> float:
        """Q of eq 7 [A s]."""
        return self.capacity_ah * 3600.0

    def ocv(self, soc: np.ndarray) -> np.ndarray:
        """Pack open-circuit voltage V_ocv(SoC) [V]: the cell polynomial times the cell count."""
        s = np.clip(soc, 0.0, 1.0)
        v = np.zeros_like(s, dtype=float) + self.ocv_coefficients[0]
        for c in self.ocv_coefficients[1:]:
            v = v * s + c
        return self.cells * v

    def docv_dsoc(self, soc: np.ndarray) -> np.ndarray:
        """d V_ocv / d SoC [V]."""
        return self.cells * np.polyval(np.polyder(self.ocv_coefficients), np.clip(soc, 0.0, 1.0))


@dataclass(frozen=True)
class ControlParams:
    position_kp: float
    position_kd: float
    position_ki: float
    altitude_kp: float
    altitude_kd: float
    altitude_ki: float
    max_tilt_deg: float
    tilt_thrust_share: float
    anti_windup: bool
    fault_reconfiguration: bool
    max_climb_accel: float
    attitude_kp: np.ndarray
    attitude_kd: np.ndarray
    attitude_ki: np.ndarray
    integrator_limit: np.ndarray
    navigation_delay: float


@dataclass(frozen=True)
class TrajectoryParams:
    accel: float
    climb_speed: float
    corner_radius: float
    sample_time: float
    arming_delay: float


@dataclass(frozen=True)
class SensorParams:
    imu_rate: float
    accel_noise: float
    accel_bias: float
    gyro_noise: float
    gyro_bias: float
    mag_rate: float
    mag_noise: float
    mag_field: np.ndarray
    gps_rate: float
    gps_position_noise: float
    gps_velocity_noise: float
    battery_rate: float
    battery_voltage_noise: float
    battery_current_noise: float
    esc_rate: float
    esc_current_noise: float
    esc_speed_noise: float


@dataclass(frozen=True)
class FailsafeParams:
    """The onboard battery failsafe's tiers (failsafe.py)."""

    warn_soc: float          # report [0-1]
    return_soc: float        # go to the nearest landing spot and land there [0-1]
    land_soc: float          # land in place [0-1]
    return_speed: float      # cruise speed of the return, if faster than the plan's [m/s]
    transit_margin: float    # height above the tallest building near the return line [m]
    clearance: float         # a return line passing closer than this to a building climbs over it [m]


@dataclass(frozen=True)
class VehicleParams:
    frame: FrameParams
    motors: MotorParams
    battery: BatteryParams
    control: ControlParams
    trajectory: TrajectoryParams
    sensors: SensorParams
    failsafe: FailsafeParams
    step: float

    @property
    def motor_xy(self) -> np.ndarray:
        """Motor positions in base_link, shape (count, 2) [m] (Fig. 1)."""
        a = np.deg2rad(self.motors.angle_deg)
        return self.frame.arm_length * np.stack([np.cos(a), np.sin(a)], axis=1)

    @property
    def hover_thrust_per_motor(self) -> float:
        return self.frame.mass * self.frame.gravity / self.motors.count


def _build(cls, raw: dict, section: str):
    fields = {f.name for f in cls.__dataclass_fields__.values() if f.init}
    missing = fields - raw.keys()
    unknown = raw.keys() - fields
    if missing or unknown:
        raise ValueError(f"vehicle parameters [{section}]: missing {sorted(missing)}, unknown {sorted(unknown)}")
    values = {k: (np.asarray(v, dtype=float) if isinstance(v, list) else v) for k, v in raw.items()}
    return cls(**values)


def read_airframe(path: str | Path) -> dict:
    """The sections of a vehicle parameter file. A file may start from another (``base``: a path relative
    to it) and set only what differs: each of its sections' keys replaces the base's."""
    path = Path(path)
    raw = yaml.safe_load(path.read_text())
    if not isinstance(raw, dict):
        raise ValueError(f"vehicle parameters {path}: expected a mapping of sections, got {type(raw).__name__}")
    if "base" not in raw:
        return raw
    base_path = path.parent / str(raw.pop("base"))
    if not base_path.is_file():
        raise ValueError(f"vehicle parameters {path}: base {base_path} is not a file")
    merged = read_airframe(base_path)
    for section, values in raw.items():
        if not isinstance(values, dict) or not isinstance(merged.get(section), dict):
            raise ValueError(f"vehicle parameters {path}: [{section}] is not a section of its base {base_path.name}")
        merged[section] = {**merged[section], **values}
    return merged


def load_params(path: str | Path = DEFAULT_PARAMS) -> VehicleParams:
    """Read a vehicle parameter file (:func:`read_airframe`); a missing or unknown key raises ValueError
    naming it."""
    raw = read_airframe(path)
    return VehicleParams(
        frame=_build(FrameParams, raw["frame"], "frame"),
        motors=_build(MotorParams, raw["motors"], "motors"),
        battery=_build(BatteryParams, raw["battery"], "battery"),
        control=_build(ControlParams, raw["control"], "control"),
        trajectory=_build(TrajectoryParams, raw["trajectory"], "trajectory"),
        sensors=_build(SensorParams, raw["sensors"], "sensors"),
        failsafe=_build(FailsafeParams, raw["failsafe"], "failsafe"),
        step=float(raw["simulation"]["step"]),
    )
