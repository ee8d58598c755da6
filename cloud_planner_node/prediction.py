"""Prediction of paper 5.2 (eq 14-15): the rest of the mission, M times, from what the cloud knows.

From the estimate (mean and covariance), the health estimate, the wind forecast and the active plan,
each sample draws its initial state (position, velocity and attitude from the SPKF's Gaussian, SoC and
diffusion current from the battery SPKF), its degradation parameters (motor resistances and friction,
pack capacity and R0, each from the health estimate's mean and standard deviation) and its turbulence
realisation, and is flown by the simulator's own vehicle model and controller (cloud_planner_node.rollout)
to the end of the plan, to the pack's cut-off, or to the horizon.

The vehicle flies on its estimate (uav_sim_node.navigation_solution), so every sample starts with the
navigation error e = estimate - sample (each sample's controller sees the one estimate the vehicle has)
and carries it on as a first-order Gauss-Markov process whose stationary covariance is the SPKF's
horizontal position and velocity covariance and whose time constant ``navigation_time_constant`` is the
estimator's error correlation time (measured in tests/cloud_planner_node). The samples' spread then is the
position uncertainty of 5.3.1: the SPKF's variance, carried along the horizon, plus the flight's own.

The predictor steps at ``dt`` (default 0.05 s, ten times the simulator's 5 ms; the motors are integrated
by exponential Euler, exact for their 13 ms time constant at any step, and the Dryden filters are
discretised exactly; tests/cloud_planner_node shows what the coarser step costs in accuracy).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uav_model.control import CascadedController
from uav_model.flight_rules import CRASH_TILT, CUTOFF_HOLD
from uav_model.params import VehicleParams
from uav_model.trajectory import ReferenceBank, Trajectory
from uav_model.vehicle import OctocopterModel
from uav_model.wind import DrydenTurbulence, low_altitude_scales

from .rollout import COMPLETED, FLYING, HORIZON, LOST_CONTROL, POWER_LOST, rollout

STATUS_NAMES = {FLYING: "flying", COMPLETED: "completed", POWER_LOST: "power_lost", LOST_CONTROL: "lost_control",
                HORIZON: "horizon"}


@dataclass(frozen=True)
class Belief:
    """What the cloud knows of the vehicle at time ``t``: estimates with their uncertainty (SI, ENU)."""

    t: float
    position: np.ndarray           # (3,)
    position_cov: np.ndarray       # (3, 3)
    velocity: np.ndarray           # (3,)
    velocity_cov: np.ndarray       # (3, 3)
    euler: np.ndarray              # (3,) roll, pitch, yaw
    euler_cov: np.ndarray          # (3, 3)
    soc: float
    soc_var: float
    diffusion_current: float
    diffusion_current_var: float
    motor_resistance: np.ndarray   # (8,) [ohm]
    motor_resistance_std: np.ndarray
    motor_friction: np.ndarray     # (8,) D_f [N m s/rad]
    motor_friction_std: np.ndarray
    capacity: float                # [A s]
    capacity_std: float
    r0: float                      # [ohm]
    r0_std: float


@dataclass(frozen=True)
class WindBelief:
    nominal: np.ndarray            # (3,) ENU [m/s]
    w20: float                     # [m/s]
    airspeed: float                # Dryden reference airspeed [m/s]


@dataclass(frozen=True)
class PlanReference:
    """A plan as the vehicle flies it: its reference trajectory, started at sim time ``t0``."""

    plan_id: int
    trajectory: Trajectory
    t0: float
    ends_with_landing: bool
    emergency: bool = False  # an emergency landing: the battery must last to the cut-off, not the SoC floor


@dataclass(frozen=True)
class Prediction:
    """M predicted flights per plan, recorded every ``dt_record`` from ``t0``."""

    t0: float
    dt_record: float
    position: np.ndarray      # (S, R, 3), S = plans x samples
    soc: np.ndarray           # (S, R)
    voltage: np.ndarray       # (S, R) terminal voltage [V]
    status: np.ndarray        # (S,) rollout status codes
    end_index: np.ndarray     # (S,) record index of each sample's end (R - 1 if it ran to the horizon)
    plan_index: np.ndarray    # (S,) which plan of the call each sample flew
    belief: Belief

    @property
    def times(self) -> np.ndarray:
        return self.t0 + self.dt_record * np.arange(self.position.shape[1])

    def active(self) -> np.ndarray:
        """(S, R): the sample is still flying at that record."""
        return np.arange(self.position.shape[1])[None, :] <= self.end_index[:, None]


class Predictor:
    def __init__(self, params: VehicleParams, altitude: float, dt: float = 0.05, record_every: float = 0.2,
                 horizon: float = 900.0, settle: float = 30.0,
                 navigation_time_constant: float = 30.0):
        self.params = params
        self.altitude = altitude
        self.dt = dt
        self.stride = max(int(round(record_every / dt)), 1)
        self.horizon = horizon
        self.settle = settle  # flown past the end of the reference, for the landing to finish [s]
        if not navigation_time_constant > 0.0:
            raise ValueError(f"navigation_time_constant must be > 0 s, got {navigation_time_constant}")
        self.navigation_time_constant = navigation_time_constant
        self.model = OctocopterModel(params)
        self.controller = CascadedController(params)

    def predict(self, belief: Belief, wind: WindBelief, plans: list[PlanReference], samples: int,
                seed: int) -> Prediction:
        """``samples`` predicted flights of each plan in ``plans`` (one batched rollout)."""
        p, m = self.params, self.params.motors.count
        rng = np.random.default_rng(seed)
        n = samples * len(plans)
        b = belief
        pos = rng.multivariate_normal(b.position, b.position_cov, n)
        vel = rng.multivariate_normal(b.velocity, b.velocity_cov, n)
        eul = rng.multivariate_normal(b.euler, b.euler_cov, n)
        on_ground = b.position[2] < 0.1 and np.linalg.norm(b.velocity) < 0.2
        pos[:, 2] = np.maximum(pos[:, 2], 0.0) if not on_ground else 0.0
        if on_ground:
            vel[:] = 0.0
        omega = np.full((n, m), 0.0 if on_ground else self.controller.hover_speed)
        soc = np.clip(rng.normal(b.soc, np.sqrt(b.soc_var), n), 0.0, 1.0)
        i_d = rng.normal(b.diffusion_current, np.sqrt(b.diffusion_current_var), n)
        v_term = p.battery.ocv(soc) - p.battery.rd * i_d
        r_eq = np.maximum(rng.normal(b.motor_resistance, b.motor_resistance_std, (n, m)), 0.2 * p.motors.resistance)
        d_f = np.maximum(rng.normal(b.motor_friction, b.motor_friction_std, (n, m)), 0.1 * p.motors.viscous_friction)
        t_f = np.full((n, m), p.motors.static_friction)
        capacity = np.maximum(rng.normal(b.capacity, b.capacity_std, n), 0.2 * p.battery.capacity)
        r0 = np.maximum(rng.normal(b.r0, b.r0_std, n), 0.2 * p.battery.r0)
        nav_err = np.concatenate([b.position[:2] - pos[:, :2], b.velocity[:2] - vel[:, :2]], axis=1)
        decay, drive = self._navigation_process(b)

        bank = ReferenceBank([plan.trajectory for plan in plans])
        plan_index = np.repeat(np.arange(len(plans)), samples)
        t_start = np.array([b.t - plans[i].t0 for i in plan_index])
        remaining = max(plan.trajectory.duration - (b.t - plan.t0) for plan in plans)
        steps = int(np.ceil(min(max(remaining, 0.0) + self.settle, self.horizon) / self.dt))
        records = steps // self.stride + 1

        turbulence = DrydenTurbulence(low_altitude_scales(self.altitude, wind.w20), wind.airspeed, self.dt, n, rng,
                                      float(np.arctan2(wind.nominal[1], wind.nominal[0])))
        rec_pos, rec_soc, rec_v = np.empty((n, records, 3)), np.empty((n, records)), np.empty((n, records))
        status, end_step = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
        rollout(pos, vel, eul, np.zeros((n, 3)), omega, soc, i_d, v_term, np.zeros(n), np.zeros(n), np.zeros((n, 6)),
                r_eq, d_f, t_f, capacity, r0,
                bank.table, bank.dt, plan_index, bank.length, t_start, np.full(n, b.euler[2]),
                np.array([plan.ends_with_landing for plan in plans]),
                turbulence.state, turbulence.ad, turbulence.noise, turbulence.to_enu,
                np.asarray(wind.nominal, dtype=float), int(rng.integers(2**62)),
                nav_err, decay, drive, int(rng.integers(2**62)),
                self.dt, steps, self.stride, p.battery.cutoff_voltage, CUTOFF_HOLD, CRASH_TILT,
                self.model.constants, self.controller.constants,
                rec_pos, rec_soc, rec_v, status, end_step)
        end_index = np.minimum(end_step // self.stride, records - 1)
        return Prediction(b.t, self.dt * self.stride, rec_pos, rec_soc, rec_v, status, end_index, plan_index, b)

    def _navigation_process(self, b: Belief) -> tuple[float, np.ndarray]:
        """Decay a and drive L sqrt(1 - a^2) of the error's Gauss-Markov step (one record interval)."""
        decay = float(np.exp(-self.dt * self.stride / self.navigation_time_constant))
        stationary = np.zeros((4, 4))
        stationary[:2, :2], stationary[2:, 2:] = b.position_cov[:2, :2], b.velocity_cov[:2, :2]
        lower = np.linalg.cholesky(stationary + 1e-12 * np.eye(4))
        return decay, np.ascontiguousarray(lower * np.sqrt(1.0 - decay**2))
