"""The onboard estimator, free of ROS: validates each reading, runs the filters, says what to publish.

Readings (uav_sim_node.sensors) go in one at a time in time order; :meth:`Estimator.ingest` returns the
estimates due after it. A reading that is non-finite, outside the sensor's range or the map, or not
newer than the last one of its stream is rejected: it changes nothing, and its stream and reason are
counted in :attr:`Estimator.rejected` (the node logs them). The navigation filter starts at the first
GPS fix after a magnetometer sample (level attitude, heading from the field); the battery filter at the
first battery reading.
"""
from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

import numpy as np

from uav_model.parameters import parameter
from uav_model.airframe import VehicleParams
from uav_model.readings import BatteryReading, EscReading, GpsReading, ImuReading, MagReading, Reading

from .battery import BatteryFilter, BatteryNoise, ocv_inverse
from .battery_change import BatteryChangeConfig
from .health_record import HealthRecord
from .motor_health import MotorHealthConfig, MotorHealthEstimator
from .navigation import NavigationFilter, NavigationNoise, yaw_from_magnetometer

ACCEL_RANGE = 16 * 9.81   # [m/s^2], a 16 g accelerometer
GYRO_RANGE = 35.0         # [rad/s], 2000 deg/s
MAG_RANGE = 8e-4          # [T], an 8 gauss magnetometer
GPS_SPEED_RANGE = 100.0   # [m/s], far beyond what the vehicle can fly
CURRENT_MARGIN = 2.0      # battery and motor currents beyond this times the limits are not measurements
SPEED_RANGE = 2000.0      # [rad/s] motor speed (19000 rpm)
MAX_GAP = 0.5             # an IMU gap longer than this [s] is bridged but counted
MAX_STAMP_JUMP = 60.0  # a reading this far ahead of every other is a bad clock, not a gap [s]
MAP_MARGIN = 50.0         # GPS fixes this far outside the map bounds are rejected [m]


@dataclass(frozen=True)
class EstimatorConfig:
    odometry_rate: float = parameter(50.0, "rate of the navigation estimates", "Hz", low=0.1, high=1000.0)
    health_rate: float = parameter(1.0, "rate of the health estimates", "Hz", low=0.01, high=100.0)
    initial_soc: float = parameter(-1.0, "initial state of charge; below 0: from the first voltage reading "
                                         "through the OCV curve", low=-1.0, high=1.0)
    initial_soc_std: float = parameter(0.2, "its standard deviation, when initial_soc is given", low=1e-6, high=1.0)
    record_conflict: float = parameter(4.0, "the battery filter sets the health record's capacity aside for the "
                                            "flight once the flight's data contradict it by more than this many "
                                            "standard deviations of the two (record_conflict.py); 0: never",
                                       low=0.0, high=100.0)
    map_bounds: tuple[float, float, float, float] | None = None  # x_min, x_max, y_min, y_max [m]
    motor_health: MotorHealthConfig = MotorHealthConfig()          # the fault detector (motor_health.py)
    battery_change: BatteryChangeConfig = BatteryChangeConfig()    # the pack's change test (battery_change.py)
    max_altitude: float = 500.0     # [m]


@dataclass(frozen=True)
class NavigationEstimate:
    t: float
    x: np.ndarray  # (15,) position, velocity (ENU), roll, pitch, yaw, accelerometer and gyro biases
    P: np.ndarray  # (15, 15)


@dataclass(frozen=True)
class BatteryEstimateOut:
    t: float
    soc: float
    soc_variance: float
    diffusion_current: float
    diffusion_current_variance: float
    voltage: float   # filtered terminal voltage [V]
    current: float   # measured [A]
    onboard_soc: float = float("nan")  # the autopilot's own charge, passed on from the reading


@dataclass(frozen=True)
class HealthEstimateOut:
    t: float
    motor_resistance: np.ndarray
    motor_resistance_std: np.ndarray
    motor_friction: np.ndarray
    motor_friction_std: np.ndarray
    motor_fault: np.ndarray
    capacity: float
    capacity_std: float
    r0: float
    r0_std: float
    r0_rate: float = 0.0      # [ohm/s] the rate R0 rises at (battery.py's rho)
    r0_rate_std: float = 0.0  # [ohm/s]


Output = NavigationEstimate | BatteryEstimateOut | HealthEstimateOut


class Estimator:
    def __init__(self, params: VehicleParams, record: HealthRecord, config: EstimatorConfig = EstimatorConfig()):
        self.params = params
        self.record = record
        self.config = config
        s = params.sensors
        self.nav_noise = NavigationNoise.from_sensors(s)
        self.battery_noise = BatteryNoise(s.battery_voltage_noise, s.battery_current_noise)
        self.nav: NavigationFilter | None = None
        self.battery: BatteryFilter | None = None
        self.motors = MotorHealthEstimator(params.motors, np.array(record.motor_resistance),
                                           np.array(record.motor_friction), s.esc_rate,
                                           (s.esc_current_noise, s.esc_speed_noise), config.motor_health)
        self.rejected: Counter[tuple[str, str]] = Counter()
        self.accepted: Counter[str] = Counter()
        self.gaps = 0
        self._last: dict[str, float] = {}
        self._last_mag: np.ndarray | None = None
        self._last_imu = -np.inf
        self._next_odometry = -np.inf
        self._next_health = -np.inf
        self._faults_published = np.zeros(params.motors.count, dtype=bool)
        self._battery_t = -np.inf

    # -- input ---------------------------------------------------------------------------------------
    def ingest(self, r: Reading) -> list[Output]:
        stream = type(r).__name__.removesuffix("Reading").lower()
        reason = self._invalid(r, stream)
        if reason:
            self.rejected[(stream, reason)] += 1
            return []
        self._last[stream] = r.t
        self.accepted[stream] += 1
        return getattr(self, f"_on_{stream}")(r)

    @property
    def _max_current(self) -> float:
        """The largest current one motor can draw, with margin [A]."""
        return CURRENT_MARGIN * self.params.motors.current_limit

    def _invalid(self, r: Reading, stream: str) -> str:
        m = self.params.motors
        vector = (m.count,) if stream == "esc" else (3,)
        peak: dict[str, float] = {}  # the largest magnitude of each field, read once as Python floats
        for name, value in vars(r).items():
            shape = np.shape(value)
            want = () if name == "t" or stream == "battery" else vector
            if shape != want:
                return f"{name} has shape {shape}, expected {want}"
            values = value.tolist() if shape else (value,)
            if name != "onboard_soc" and not all(math.isfinite(v) for v in values):  # nan: no charge yet
                return f"non-finite {name}"
            peak[name] = max(abs(v) for v in values)
        if r.t <= self._last.get(stream, -np.inf):
            return f"stamp {r.t:.3f} s not after the last {self._last[stream]:.3f} s"
        newest = max(self._last.values(), default=0.0)
        if r.t > newest + MAX_STAMP_JUMP:
            return f"stamp {r.t:.3g} s more than {MAX_STAMP_JUMP:g} s after the newest reading ({newest:.3f} s)"
        if isinstance(r, ImuReading):
            if peak["accel"] > ACCEL_RANGE or peak["gyro"] > GYRO_RANGE:
                return "outside the IMU's range"
        elif isinstance(r, MagReading):
            if peak["field"] > MAG_RANGE:
                return f"field {peak['field']:.3g} T outside the magnetometer's {MAG_RANGE:g} T"
        elif isinstance(r, GpsReading):
            if np.linalg.norm(r.velocity) > GPS_SPEED_RANGE:
                return f"velocity {np.linalg.norm(r.velocity):.3g} m/s beyond {GPS_SPEED_RANGE:g} m/s"
            b = self.config.map_bounds
            x, y, z = r.position
            if b is not None and not (b[0] - MAP_MARGIN <= x <= b[1] + MAP_MARGIN
                                      and b[2] - MAP_MARGIN <= y <= b[3] + MAP_MARGIN):
                return f"position ({x:.1f}, {y:.1f}) m outside the map"
            if not -MAP_MARGIN <= z <= self.config.max_altitude:
                return f"altitude {z:.1f} m outside [-{MAP_MARGIN:g}, {self.config.max_altitude:g}]"
        elif isinstance(r, BatteryReading):
            if not 0.0 < r.voltage < 2.0 * self.params.battery.nominal_voltage:
                return f"voltage {r.voltage:.2f} V implausible"
            if abs(r.current) > self._max_current * m.count:
                return f"current {r.current:.3g} A beyond {self._max_current * m.count:g} A"
            if abs(r.onboard_soc - 0.5) > 1.5:  # a coulomb counter may run a little past empty, not further
                return f"onboard_soc {r.onboard_soc:.3g} outside [-1, 2]"
        elif isinstance(r, EscReading):
            if peak["voltage"] > 2.0 * self.params.battery.nominal_voltage:
                return f"voltage {peak['voltage']:.3g} V beyond twice the pack's"
            if peak["current"] > self._max_current:
                return f"current {peak['current']:.3g} A beyond {self._max_current:g} A"
            if peak["speed"] > SPEED_RANGE:
                return f"speed {peak['speed']:.3g} rad/s beyond {SPEED_RANGE:g} rad/s"
        return ""

    # -- streams -------------------------------------------------------------------------------------
    def _on_imu(self, r: ImuReading) -> list[Output]:
        if self.nav is None:
            return []
        dt = r.t - self._last_imu
        if dt > MAX_GAP:
            self.gaps += 1
        self.nav.predict(r.accel, r.gyro, dt)
        self._last_imu = r.t
        out: list[Output] = []
        if r.t >= self._next_odometry - 1e-9:
            out.append(NavigationEstimate(r.t, self.nav.x.copy(), self.nav.P.copy()))
            self._next_odometry = _next_on_schedule(self._next_odometry, r.t, 1.0 / self.config.odometry_rate)
        return out

    def _on_mag(self, r: MagReading) -> list[Output]:
        self._last_mag = r.field
        if self.nav is not None:
            self._gated("mag", self.nav.update_magnetometer(r.field).accepted)
        return []

    def _on_gps(self, r: GpsReading) -> list[Output]:
        if self.nav is None:
            if self._last_mag is None:
                return []
            s = self.params.sensors
            self.nav = NavigationFilter(r.position, r.velocity, yaw_from_magnetometer(self._last_mag, s.mag_field),
                                        self.nav_noise, s.mag_field, self.params.frame.gravity)
            self._last_imu = r.t
            self._next_odometry = r.t + 1.0 / self.config.odometry_rate
            return [NavigationEstimate(r.t, self.nav.x.copy(), self.nav.P.copy())]
        self._gated("gps", self.nav.update_gps(r.position, r.velocity).accepted)
        return []

    def _on_battery(self, r: BatteryReading) -> list[Output]:
        b, c, rec = self.params.battery, self.config, self.record
        if self.battery is None:
            if c.initial_soc >= 0:
                soc, std = c.initial_soc, c.initial_soc_std
            else:  # the voltage with the R0 drop added back is the open-circuit voltage
                soc, std = ocv_inverse(b, r.voltage + rec.r0 * r.current), 0.05
            self.battery = BatteryFilter(b, soc, std, rec.capacity, rec.capacity_std, rec.r0, rec.r0_std,
                                         self.battery_noise, c.battery_change, c.record_conflict)
            self._battery_t = r.t
        self._gated("battery", self.battery.step(r.voltage, r.current, r.t - self._battery_t).accepted)
        self._battery_t = r.t
        x, p = self.battery.spkf.x, self.battery.spkf.P
        voltage = float(self.battery.ocv(x[0]) - b.rd * x[1] - x[2] * r.current)
        return [BatteryEstimateOut(r.t, float(x[0]), float(p[0, 0]), float(x[1]), float(p[1, 1]), voltage, r.current,
                                   r.onboard_soc)]

    def _on_esc(self, r: EscReading) -> list[Output]:
        self.motors.update(r.t, r.voltage, r.current, r.speed)
        changed = not np.array_equal(self.motors.fault, self._faults_published)
        if r.t >= self._next_health - 1e-9 or changed:
            self._next_health = r.t + 1.0 / self.config.health_rate
            self._faults_published = self.motors.fault.copy()
            return [self.health(r.t)]
        return []

    def _gated(self, stream: str, accepted: bool) -> None:
        """A reading that passed the checks but failed the innovation gate counts as rejected only."""
        if not accepted:
            self.accepted[stream] -= 1
            self.rejected[(stream, "innovation outside the gate")] += 1

    # -- output --------------------------------------------------------------------------------------
    def health(self, t: float) -> HealthEstimateOut:
        m, rec = self.motors, self.record
        r_std = np.where(np.isfinite(m.resistance.std), m.resistance.std, rec.motor_resistance_std)
        f_std = np.where(np.isfinite(m.friction.std), m.friction.std, rec.motor_friction_std)
        if self.battery is None:  # no battery reading yet: the record's, and a healthy pack's rate of rise
            (q, q_std), (r0, r0_std), rate = (rec.capacity, rec.capacity_std), (rec.r0, rec.r0_std), \
                (0.0, self.battery_noise.r0_rate)
        else:
            b = self.battery
            (q, q_std), (r0, r0_std), rate = b.capacity_estimate, b.r0_estimate, b.r0_rate_estimate
        return HealthEstimateOut(t, m.resistance.theta.copy(), r_std, m.friction.theta.copy(), f_std,
                                 m.fault.copy(), q, q_std, r0, r0_std, *rate)

    def finish(self) -> HealthRecord:
        """Fold what this mission learned into the health record (the caller saves it)."""
        rec = self.record
        h = self.health(self._battery_t)
        seen = np.isfinite(self.motors.resistance.std)
        rec.motor_resistance = np.where(seen, h.motor_resistance, rec.motor_resistance).tolist()
        rec.motor_resistance_std = np.where(seen, h.motor_resistance_std, rec.motor_resistance_std).tolist()
        seen = np.isfinite(self.motors.friction.std)
        rec.motor_friction = np.where(seen, h.motor_friction, rec.motor_friction).tolist()
        rec.motor_friction_std = np.where(seen, h.motor_friction_std, rec.motor_friction_std).tolist()
        if self.battery is not None:
            rec.capacity, rec.capacity_std, rec.r0, rec.r0_std = h.capacity, h.capacity_std, h.r0, h.r0_std
        rec.missions += 1
        return rec


def _next_on_schedule(due: float, t: float, period: float) -> float:
    """The next output time after one due at ``due`` and made at ``t``: ``t + period`` when on time, else
    the schedule's next slot after ``t``, so that after a gap (lost readings, a warm restart) the outputs
    fall on the same stamps as before it (and as the simulator's truth)."""
    late = t - due
    if late < period / 2:
        return t + period
    return due + period * math.ceil(late / period + 1e-9)
