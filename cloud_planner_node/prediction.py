"""Prediction of paper 5.2 (eq 14-15): the rest of the mission, M times, from what the cloud knows.

From the estimate (mean and covariance), the health estimate, the wind forecast and the active plan,
each sample draws its initial state (position, velocity and attitude from the SPKF's Gaussian, SoC and
diffusion current from the battery SPKF), its degradation parameters (motor resistances and friction,
pack capacity and R0, each from the health estimate's mean and standard deviation) and its turbulence
realisation, and is flown by the simulator's own vehicle, controller and flight rules
(uav_model.batch_flight, the kernel the simulator runs with N = 1) to its end or the horizon. The onboard
battery failsafe is part of those rules: each sample counts the autopilot's charge on from the one the
vehicle reports (``Belief.onboard_soc``), and at a return or land tier flies the failsafe's own plan
(uav_model.failsafe.failsafe_action) from where it is, as the vehicle would. So is the vehicle's reflex
on its own fault report: every sample's allocation takes the estimated resistance of the motors the
vehicle reports faulty (``Belief.motor_fault``; uav_model.control.CascadedController.reconfigured), as the
vehicle's own took it on the report.

The vehicle flies on its estimate (uav_sim_node.navigation_solution), so every sample starts with the
navigation error e = estimate - sample (each sample's controller sees the one estimate the vehicle has)
and carries it on as a first-order Gauss-Markov process whose stationary covariance is the SPKF's
horizontal position and velocity covariance and whose time constant ``navigation_time_constant`` is the
estimator's error correlation time (measured in tests/cloud_planner_node). The samples' spread then is the
position uncertainty of 5.3.1: the SPKF's variance, carried along the horizon, plus the flight's own.

That holds the SPKF's variance of the moment for the whole horizon. A filter that has not converged yet
(on the pad, a few GPS fixes in) holds 1.5 m where, a minute later, it holds 0.6 m, and the flight's
error shrinks with it. With ``navigation_floor`` > 0 the error's variance follows the filter's
convergence instead: each GPS fix adds its information, 1/v <- 1/v + rate dt / sigma_gps^2 (the fixes'
rate and noise, VehicleParams.sensors), until v meets the floor, the variance the filter holds in steady
flight (``navigation_floor`` squared, measured as MEASURED_NAVIGATION_FLOOR; never above the variance of the
moment). The error, position and velocity, is flown as the process scaled by sqrt(v(t) / v(t0))
(uav_model.batch_flight.NavigationError.scale). 0: the variance of the moment, held.

The vehicle holds its height on its barometer and rangefinder, not on the estimate: only its horizontal
loops fly on the navigation solution (uav_sim_node.navigation_solution), and it keeps within a few
centimetres of its reference height while the GPS-only estimate of height errs by 0.4-1.1 m RMS. So the
samples do not start at the estimate's height, which would have each of them climb or sink back to the
reference at the start, spending the thrust a weak motor lacks. With ``height_hold_sd`` > 0 the position
they are drawn from is the SPKF's, conditioned on the height the vehicle holds: a Kalman update by the
height of the sample's plan at the moment of the belief, with the hold's sd as its noise (measured as
MEASURED_HEIGHT_HOLD). 0: the estimate's position as it is.

A weakened motor takes torque away, which the vehicle's attitude integrators make up for: under a motor
at 3.5 times its winding resistance they reach their limit within two seconds of the onset. Samples that
start with empty integrators first tilt away while theirs fill, and drift faster than the vehicle does.
The cloud does not see the vehicle's integrators, but they are what the samples' own motors need: with
``trim_time`` > 0 each airborne sample first flies a copy of itself for that long on its plan, up to the
moment of the belief, from the reference's state without gusts or navigation error, and starts with the
attitude integrals that left it (the position integrals, which hold the history of the navigation error,
start empty). 0: every integral starts empty.

A pack failing in flight raises its internal resistance R0 for a while. The estimator learns the rate it rises
at (estimator_node.battery's rho) and the samples fly that rise on: each draws a rate from the belief's
(negative draws cut to no rise) and keeps rising for an exponential time of mean ``r0_rise_time`` (the pack's
parameter, the one the estimator's rate decays by), since nobody knows how long a cell goes on failing.
Holding R0 where it is put the predicted terminal voltage a volt above the flown one once a ramp to x4 had
run its course (docs/studies/battery-fault-study.md).

The predictor steps at ``dt`` (default 0.05 s, ten times the simulator's 5 ms; the motors are integrated
by exponential Euler, exact for their 13 ms time constant at any step, and the Dryden filters are
discretised exactly; tests/cloud_planner_node shows what the coarser step costs in accuracy).
"""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from uav_model.batch_flight import BatchFlight, NavigationError, Recording, held
from uav_model.city import City
from uav_model.control import CascadedController
from uav_model.failsafe import failsafe_action
from uav_model.flight_rules import LANDED_SPOT_RADIUS, TIER_LAND, TIER_NONE, TIER_RETURN, FlightRules, Outcome
from uav_model.noise import draw_seed
from uav_model.airframe import VehicleParams
from uav_model.route_rules import MAX_ALTITUDE
from uav_model.mission import LandingSpot
from uav_model.trajectory import ReferenceBank, Trajectory, plan_trajectory
from uav_model.vehicle import Degradation, OctocopterModel, VehicleState
from uav_model.wind import DrydenTurbulence

MEASURED_NAVIGATION_FLOOR = 0.6  # [m] the SPKF's horizontal sd in steady flight (tests/cloud_planner_node)
MEASURED_HEIGHT_HOLD = 0.05  # [m] the altitude loop's sd about its reference height: over its RMS under a fault
TRIM_TIME = 5.0  # [s] the trim that matches the flight: past the 2 s a weak motor's integrals take to saturate
# The predictor's defaults, which the cloud node's parameters (AssessorConfig) take as theirs:
STEP = 0.05                      # [s]
RECORD_EVERY = 0.2               # [s]
NAVIGATION_TIME_CONSTANT = 30.0  # [s] the estimator's error correlation time (measured in tests/cloud_planner_node)
RISE_STREAM = 1  # the r0 rise's draws come from a stream of their own: a healthy pack's prediction keeps its others
NO_CITY = City(np.zeros((0, 4)), np.zeros(0), (), np.array([-np.inf, np.inf, -np.inf, np.inf]))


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
    onboard_soc: float = float("nan")  # the autopilot's own charge (failsafe.py); nan: unknown, no failsafe
    motor_fault: np.ndarray = field(default_factory=lambda: np.zeros(8, dtype=bool))  # (8,) reported faulty onboard
    r0_rate: float = 0.0           # [ohm/s] the rate R0 rises at: a cell going bad in the air
    r0_rate_std: float = 0.0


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
    cruise_speed: float = 0.0  # [m/s]; the failsafe's return flies at least this fast


@dataclass(frozen=True)
class Prediction:
    """M predicted flights per plan, recorded every ``dt_record`` from ``t0``."""

    t0: float
    dt_record: float
    position: np.ndarray      # (S, R, 3), S = plans x samples
    soc: np.ndarray           # (S, R)
    voltage: np.ndarray       # (S, R) terminal voltage [V]
    status: np.ndarray        # (S,) uav_model.flight_rules.Outcome of each sample (COLLIDED at its first hit)
    end_index: np.ndarray     # (S,) record index of the end of each sample's path (R - 1 at the horizon);
    #                           a sample that hit a building flies on through it to there (FlightRules.of)
    plan_index: np.ndarray    # (S,) which plan of the call each sample flew
    end_time: np.ndarray      # (S,) sim time of each sample's end, or of its hitting a building [s]
    tier: np.ndarray          # (S,) the failsafe tier each sample reached (flight_rules.TIER_*)
    failsafe: np.ndarray      # (S,) whether the failsafe's plan took over the sample
    latched_at: np.ndarray    # (S, 2) sim time each sample latched the return and the land tier [s] (inf: not
    #                           within the prediction; a tier latched before t0 is the belief's, not here)

    @property
    def times(self) -> np.ndarray:
        return self.t0 + self.dt_record * np.arange(self.position.shape[1])

    def kept(self, plan: int | None = None) -> np.ndarray:
        """(S,): the samples that flew plan ``plan`` of the call (all: None)."""
        return np.ones(len(self.status), dtype=np.bool_) if plan is None else self.plan_index == plan

    def active(self) -> np.ndarray:
        """(S, R): the sample is still flying at that record."""
        return np.arange(self.position.shape[1])[None, :] <= self.end_index[:, None]

    def tier_by(self, t: float, plan: int | None = None) -> int:
        """The failsafe tier that most samples (of plan ``plan``) have latched by sim time ``t``, of those it
        latches within the prediction (TIER_NONE: neither the return nor the land tier)."""
        latched = self.latched_at[self.kept(plan)] <= t
        return TIER_LAND if latched[:, 1].mean() > 0.5 else TIER_RETURN if latched.any(axis=1).mean() > 0.5 \
            else TIER_NONE


@dataclass(frozen=True)
class PredictedEnd:
    """How most predicted samples of a plan end: outcome, failsafe tier, landing spot, time and charge."""

    outcome: Outcome        # the outcome most samples end with
    share: float            # the share of samples that end so
    tier: int               # the failsafe tier most samples reach (flight_rules.TIER_*)
    spot: str               # the landing spot most landed samples end on (within LANDED_SPOT_RADIUS), "" none
    spot_share: float       # the share of all samples landed on it
    time: float             # median sim time of the samples' ends [s]
    soc: float              # median state of charge at the samples' ends


def predicted_end(prediction: Prediction, landing_spots: tuple[LandingSpot, ...],
                  plan: int | None = None) -> PredictedEnd:
    """The :class:`PredictedEnd` of the samples of ``prediction`` that flew plan ``plan`` (all: None)."""
    keep = np.flatnonzero(prediction.kept(plan))
    s = len(keep)
    status, end_time = prediction.status[keep], prediction.end_time[keep]
    outcomes, counts = np.unique(status, return_counts=True)
    tiers, tier_counts = np.unique(prediction.tier[keep], return_counts=True)
    landed = status == Outcome.LANDED
    spot, spot_share = "", 0.0
    if landed.any() and landing_spots:
        end = prediction.position[keep, prediction.end_index[keep], :2][landed]
        xy = np.array([sp.xy for sp in landing_spots])
        d = np.linalg.norm(end[:, None, :] - xy[None], axis=2)
        on = np.where(d.min(axis=1) <= LANDED_SPOT_RADIUS, d.argmin(axis=1), -1)
        names, name_counts = np.unique(on, return_counts=True)
        best = int(names[np.argmax(np.where(names >= 0, name_counts, -1))])
        if best >= 0:
            spot, spot_share = landing_spots[best].name, float((on == best).sum()) / s
    return PredictedEnd(Outcome(int(outcomes[counts.argmax()])), float(counts.max()) / s,
                        int(tiers[tier_counts.argmax()]), spot, spot_share, float(np.median(end_time)),
                        float(np.median(prediction.soc[keep, prediction.end_index[keep]])))


MIN_SAMPLES_PER_THREAD = 64  # fewer are not worth a thread's start


def joined(parts: list[Prediction]) -> Prediction:
    """Predictions of consecutive sample ranges as one; a shorter recording holds each sample's last record."""
    records = max(p.position.shape[1] for p in parts)
    def each(name: str) -> np.ndarray:
        return np.concatenate([getattr(p, name) for p in parts])
    return Prediction(parts[0].t0, parts[0].dt_record, np.concatenate([held(p.position, records) for p in parts]),
                      np.concatenate([held(p.soc, records) for p in parts]),
                      np.concatenate([held(p.voltage, records) for p in parts]),
                      *(each(name) for name in ("status", "end_index", "plan_index", "end_time", "tier", "failsafe",
                                                  "latched_at")))


class Predictor:
    """M sampled flights of the vehicle from what the cloud knows, by the simulator's kernel and rules.

    The samples are split over ``threads`` threads (the kernel releases the GIL), at least
    MIN_SAMPLES_PER_THREAD each; the prediction is the same for any split.
    """

    def __init__(self, params: VehicleParams, altitude: float, dt: float = STEP, record_every: float = RECORD_EVERY,
                 horizon: float = 900.0, settle: float = 30.0,
                 navigation_time_constant: float = NAVIGATION_TIME_CONSTANT, navigation_floor: float = 0.0,
                 height_hold_sd: float = 0.0, trim_time: float = 0.0, *,
                 city: City = NO_CITY, landing_spots: tuple[LandingSpot, ...] = (), timeout: float = np.inf,
                 heading: float | None = None, threads: int = 0):
        self.params = params
        self.threads = threads or os.cpu_count() or 1
        self.altitude = altitude
        self.dt = dt
        self.stride = max(int(round(record_every / dt)), 1)
        self.horizon = horizon
        self.settle = settle  # flown past the end of the reference, for the landing to finish [s]
        if not navigation_time_constant > 0.0:
            raise ValueError(f"navigation_time_constant must be > 0 s, got {navigation_time_constant}")
        self.navigation_time_constant = navigation_time_constant
        if not navigation_floor >= 0.0:
            raise ValueError(f"navigation_floor must be >= 0 m, got {navigation_floor}")
        self.navigation_floor = navigation_floor
        if not height_hold_sd >= 0.0:
            raise ValueError(f"height_hold_sd must be >= 0 m, got {height_hold_sd}")
        self.height_hold_sd = height_hold_sd
        if not trim_time >= 0.0:
            raise ValueError(f"trim_time must be >= 0 s, got {trim_time}")
        self.trim_time = trim_time
        self.city, self.landing_spots, self.timeout = city, tuple(landing_spots), timeout
        self.heading = heading  # the yaw every plan holds (the mission's start yaw); None: the belief's
        self.rules = FlightRules.of(params, city, dt, collision_ends=False)
        self.model = OctocopterModel(params)
        self.controller = CascadedController(params)

    def predict(self, belief: Belief, wind: WindBelief, plans: list[PlanReference], samples: int,
                seed: int) -> Prediction:
        """``samples`` predicted flights of each plan in ``plans`` (one batched flight, uav_model.batch_flight)."""
        p, m = self.params, self.params.motors.count
        rng = np.random.default_rng(seed)
        n = samples * len(plans)
        b = belief
        pos = np.concatenate([rng.multivariate_normal(*self.start_position(b, plan), samples) for plan in plans])
        vel = rng.multivariate_normal(b.velocity, b.velocity_cov, n)
        eul = rng.multivariate_normal(b.euler, b.euler_cov, n)
        on_ground = b.position[2] < 0.1 and np.linalg.norm(b.velocity) < 0.2
        pos[:, 2] = np.maximum(pos[:, 2], 0.0) if not on_ground else 0.0
        if on_ground:
            vel[:] = 0.0
        omega = np.full((n, m), 0.0 if on_ground else self.controller.hover_speed)
        soc = np.clip(rng.normal(b.soc, np.sqrt(b.soc_var), n), 0.0, 1.0)
        i_d = rng.normal(b.diffusion_current, np.sqrt(b.diffusion_current_var), n)
        state = VehicleState(pos, vel, eul, np.zeros((n, 3)), omega, soc, i_d, p.battery.ocv(soc) - p.battery.rd * i_d,
                             np.zeros(n), np.zeros(n), np.zeros((n, 6)))
        degradation = Degradation(
            np.maximum(rng.normal(b.motor_resistance, b.motor_resistance_std, (n, m)), 0.2 * p.motors.resistance),
            np.maximum(rng.normal(b.motor_friction, b.motor_friction_std, (n, m)), 0.1 * p.motors.viscous_friction),
            np.full((n, m), p.motors.static_friction),
            np.maximum(rng.normal(b.capacity, b.capacity_std, n), 0.2 * p.battery.capacity),
            np.maximum(rng.normal(b.r0, b.r0_std, n), 0.2 * p.battery.r0), *self.r0_rise(b, n, seed))
        nav_err = np.concatenate([b.position[:2] - pos[:, :2], b.velocity[:2] - vel[:, :2]], axis=1)
        decay, drive, scale = self._navigation_process(b)
        turbulence = DrydenTurbulence.of_wind(self.altitude, wind.w20, wind.nominal, wind.airspeed, self.dt, n, rng)
        navigation = NavigationError(nav_err, decay, drive, draw_seed(rng), self.stride, scale)
        batch = BatchFlight(p, self.rules, state, degradation, turbulence, wind.nominal, navigation, np.arange(n),
                            np.full(n, b.onboard_soc), np.full(n, not on_ground), self.timeout - b.t,
                            self.model, self.controller)
        batch.yaw = np.full(n, b.euler[2] if self.heading is None else self.heading)
        batch.feedforward[:] = self.controller.reconfigured(b.motor_resistance, b.motor_fault)  # as the vehicle's
        plan_index = np.repeat(np.arange(len(plans)), samples)
        if self.trim_time > 0.0 and not on_ground:
            self._trim(batch, plans, plan_index, b.t)
        parts = np.array_split(np.arange(n), min(self.threads, max(n // MIN_SAMPLES_PER_THREAD, 1)))
        if len(parts) == 1:
            return self.fly(batch, plans, plan_index, b.t)
        # the samples' noise is keyed by their sample id, so the split does not change any sample's flight
        with ThreadPoolExecutor(len(parts)) as pool:
            flown = list(pool.map(lambda idx: self.fly(batch.take(idx), plans, plan_index[idx], b.t), parts))
        return joined(flown)

    def r0_rise(self, b: Belief, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
        """Each sample's rate of rise of R0 (the belief's, drawn and cut at 0) and the kernel time it stops
        at (an exponential of mean ``r0_rise_time``), from a stream of their own (module docstring)."""
        rng = np.random.default_rng([seed, RISE_STREAM])
        rate = np.maximum(rng.normal(b.r0_rate, b.r0_rate_std, n), 0.0)
        return rate, rng.exponential(self.params.battery.r0_rise_time, n)

    def start_position(self, b: Belief, plan: PlanReference) -> tuple[np.ndarray, np.ndarray]:
        """Mean and covariance of the position the samples of ``plan`` start from: the SPKF's, conditioned on
        the vehicle holding the plan's reference height at ``b.t`` within ``height_hold_sd`` (module
        docstring); the SPKF's own when that is 0."""
        if self.height_hold_sd == 0.0:
            return b.position, b.position_cov
        height = plan.trajectory.sample(np.array([b.t - plan.t0]))[0][0, 2]
        gain = b.position_cov[:, 2] / (b.position_cov[2, 2] + self.height_hold_sd**2)
        cov = b.position_cov - np.outer(gain, b.position_cov[2])
        return b.position + gain * (height - b.position[2]), 0.5 * (cov + cov.T)

    def at_rest(self, belief: Belief, samples: int, seed: int) -> Prediction:
        """``samples`` draws of a vehicle at rest where ``belief`` has it (landed, or down): one record, each
        sample ended there. Never flown: what a fleet's landed vehicle is to the others' risk
        (cloud_planner_node.traffic), an obstacle that stays."""
        rng = np.random.default_rng(seed)
        position = rng.multivariate_normal(belief.position, belief.position_cov, samples)
        position[:, 2] = np.maximum(position[:, 2], 0.0)
        zero = np.zeros(samples, dtype=int)
        return Prediction(belief.t, self.dt * self.stride, position[:, None, :], np.full((samples, 1), belief.soc),
                          np.zeros((samples, 1)), np.full(samples, Outcome.LANDED), zero, zero,
                          np.full(samples, belief.t), zero.copy(), np.zeros(samples, dtype=bool),
                          np.full((samples, 2), np.inf))

    def fly(self, batch: BatchFlight, plans: list[PlanReference], plan_index: np.ndarray, t0: float) -> Prediction:
        """Fly ``batch`` (kernel step 0 at sim time ``t0``) on from its step, sample n on ``plans[plan_index[n]]``.

        :meth:`predict` flies the samples it draws; a batch copied from the simulator's flight (N = 1)
        flies the vehicle itself on, which is how tests/test_one_vehicle.py holds the two to one rule set.
        """
        batch.rules = self.rules
        k0 = int(batch.step.min())
        t_now = t0 + k0 * self.dt
        remaining = max(plan.trajectory.duration - (t_now - plan.t0) for plan in plans)
        steps = k0 + int(np.ceil(min(max(remaining, 0.0) + self.settle, self.horizon) / self.dt))
        recording = Recording.empty(len(plan_index), (steps - k0) // self.stride + 1, k0, self.stride)
        failsafe, latched_at, recording = self._fly(batch, plans, plan_index, t0, k0, steps, recording)
        hit = batch.collided_at >= 0
        status = np.where(hit, Outcome.COLLIDED, np.where(batch.outcome == Outcome.FLYING, Outcome.HORIZON,
                                                          batch.outcome))
        end_index = np.minimum((batch.step - k0) // self.stride, recording.soc.shape[1] - 1)
        end_time = t0 + np.where(hit, batch.collided_at, batch.step) * self.dt
        return Prediction(t_now, self.dt * self.stride, recording.position, recording.soc, recording.voltage, status,
                          end_index, plan_index, end_time, batch.tier.copy(), failsafe, latched_at)

    def _trim(self, batch: BatchFlight, plans: list[PlanReference], plan_index: np.ndarray, t0: float) -> None:
        """Set the samples' attitude integrals to those a copy of each leaves after flying its plan for
        ``trim_time`` up to ``t0``, from the reference's position and velocity, without gusts or navigation
        error (module docstring)."""
        bank = ReferenceBank([plan.trajectory for plan in plans])
        t_start = np.array([t0 - self.trim_time - plans[i].t0 for i in plan_index])
        p_ref, v_ref, _ = bank.sample(plan_index, t_start)
        trim = batch.take(np.arange(len(plan_index)))
        trim.state.position[:], trim.state.velocity[:] = p_ref, v_ref
        trim.state.integrator[:] = 0.0
        trim.turbulence.state[:] = 0.0
        trim.turbulence.noise = np.zeros_like(trim.turbulence.noise)
        trim.navigation = NavigationError(np.zeros_like(batch.navigation.error), stride=self.stride)
        trim.fly_references(bank, plan_index, t_start, np.array([plans[i].ends_with_landing for i in plan_index]),
                            batch.yaw)
        trim.run(int(round(self.trim_time / self.dt)))
        batch.state.integrator[:, 3:] = trim.state.integrator[:, 3:]

    def _fly(self, batch: BatchFlight, plans: list[PlanReference], plan_index: np.ndarray, t0: float, k0: int,
             steps: int, recording: Recording) -> tuple[np.ndarray, np.ndarray, Recording]:
        """Fly ``batch`` to ``steps``, giving each sample that reaches a return or land tier the failsafe's plan.

        A failsafe plan that lasts beyond ``steps`` lengthens the prediction to its end (within the horizon).
        Returns which samples flew a failsafe plan, when each latched the return and the land tier
        (Prediction.latched_at), and the recording.
        """
        bank = ReferenceBank([plan.trajectory for plan in plans])
        index, t_start = plan_index.copy(), np.array([t0 - plans[i].t0 for i in plan_index])
        lands = np.array([plans[i].ends_with_landing for i in plan_index])
        landing = np.array([plans[i].emergency for i in plan_index])
        cruise = np.array([plans[i].cruise_speed for i in plan_index])
        failsafe = np.zeros(len(index), dtype=bool)
        latched_at = np.full((len(index), 2), np.inf)
        yaw = batch.yaw
        limit = k0 + int(np.ceil(self.horizon / self.dt))
        while True:
            batch.fly_references(bank, index, t_start, lands, yaw)
            batch.run(steps, pause_on_tier=True, recording=recording)
            pending = [n for n in batch.paused() if batch.step[n] < steps]
            if not pending:
                return failsafe, latched_at, recording
            added: list[Trajectory] = []
            for n in pending:
                latched_at[n, int(batch.tier[n]) - TIER_RETURN] = t0 + batch.step[n] * self.dt
                here = batch.state.position[n].copy()
                action = failsafe_action(int(batch.tier[n]), float(batch.onboard_soc[n]), bool(batch.airborne[n]),
                                         bool(batch.powered[n]), bool(landing[n]), float(cruise[n]), here, self.city,
                                         self.landing_spots, self.params.failsafe, MAX_ALTITUDE)
                if action.waypoints is None:
                    continue  # it flies on with its plan
                v_start = float(np.linalg.norm(bank.sample(index[n], t_start[n] + batch.step[n] * self.dt)[1]))
                trajectory = plan_trajectory(action.waypoints, action.speed, self.params.trajectory, land=True,
                                             v_start=v_start)
                added.append(trajectory)
                index[n] = len(bank.length) + len(added) - 1
                t_start[n] = -batch.step[n] * self.dt
                lands[n] = landing[n] = failsafe[n] = True
                cruise[n] = action.speed
                steps = max(steps, min(batch.step[n] + int(np.ceil((trajectory.duration + self.settle) / self.dt)),
                                       limit))
            if added:
                bank = bank.extended(added)
                recording = recording.extended((steps - k0) // self.stride + 1)

    def _navigation_process(self, b: Belief) -> tuple[float, np.ndarray, np.ndarray]:
        """Decay a and drive L sqrt(1 - a^2) of the error's Gauss-Markov step (one record interval), and its
        scale per step (:meth:`navigation_scale`)."""
        step = self.dt * self.stride
        decay = float(np.exp(-step / self.navigation_time_constant))
        stationary = np.zeros((4, 4))
        stationary[:2, :2], stationary[2:, 2:] = b.position_cov[:2, :2], b.velocity_cov[:2, :2]
        lower = np.linalg.cholesky(stationary + 1e-12 * np.eye(4))
        return decay, np.ascontiguousarray(lower * np.sqrt(1.0 - decay**2)), self.navigation_scale(b, step)

    def navigation_scale(self, b: Belief, step: float) -> np.ndarray:
        """sqrt(v(t) / v(t0)) at each step of the error's process over the horizon: the filter's horizontal
        position variance v converging from the belief's by the GPS fixes' information to the floor (module
        docstring); ones(1), the variance held, when ``navigation_floor`` is 0."""
        v0 = float(np.trace(b.position_cov[:2, :2])) / 2.0
        if self.navigation_floor == 0.0 or v0 <= self.navigation_floor**2:
            return np.ones(1)
        gps = self.params.sensors
        information = gps.gps_rate / gps.gps_position_noise**2  # [1/m^2 per s]
        tau = step * np.arange(int(np.ceil(self.horizon / step)) + 1)
        ratio = np.maximum(1.0 / (1.0 + v0 * information * tau), self.navigation_floor**2 / v0)  # v / v0, 1 at t0
        return np.sqrt(ratio)
