"""Estimator accuracy against truth: one flight with the estimator in the loop, and the must-show metrics.

Used by the tests, the benchmark and the plot script (which fills a :class:`Trace` from a bag instead).
Consistency is the normalised estimation error squared, NEES = e^T P^-1 e with e = truth - estimate over
the 9 navigation states, which for a consistent filter is chi-square with 9 degrees of freedom.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, fields

import numpy as np
from scipy.stats import chi2

from cloud_planner_node.assessor import MissionAssessor
from cloud_planner_node.prediction import Belief, WindBelief
from estimator_node.estimator import BatteryEstimateOut, Estimator, EstimatorConfig, HealthEstimateOut, NavigationEstimate
from estimator_node.health_record import HealthRecord
from estimator_node.navigation import NAV_STATES
from estimator_node.spkf import wrap
from uav_interfaces.contract import NAMESPACE
from uav_interfaces.odometry import state_from_odometry
from uav_model.scenario import Scenario, load_scenario
from uav_sim_node.flight import Flight


@dataclass
class Trace:
    nav_t: list[float] = field(default_factory=list)
    nav_x: list[np.ndarray] = field(default_factory=list)
    nav_P: list[np.ndarray] = field(default_factory=list)
    truth_x: list[np.ndarray] = field(default_factory=list)    # at nav_t
    battery_t: list[float] = field(default_factory=list)
    soc: list[float] = field(default_factory=list)
    soc_var: list[float] = field(default_factory=list)
    soc_true: list[float] = field(default_factory=list)
    voltage_est: list[float] = field(default_factory=list)
    voltage_true: list[float] = field(default_factory=list)  # truth in a flight, the measurement in a bag
    health: list[HealthEstimateOut] = field(default_factory=list)
    estimator_seconds: float = 0.0   # wall time spent inside the estimator
    sim_time: float = 0.0

    def joined(self, later: "Trace") -> "Trace":
        """This trace followed by ``later``, the same flight flown on from where this one stopped."""
        lists = {f.name: getattr(self, f.name) + getattr(later, f.name) for f in fields(self)
                 if isinstance(getattr(self, f.name), list)}
        return Trace(**lists, estimator_seconds=self.estimator_seconds + later.estimator_seconds,
                     sim_time=later.sim_time)


def fly(flight: Flight, estimator: Estimator, until: float = np.inf) -> Trace:
    """Fly ``flight`` to its end (or ``until``), feeding every reading to ``estimator`` and every navigation
    estimate back to the vehicle's flight controller (as estimate/odometry does); record against truth."""
    trace = Trace()
    while not flight.done and flight.time < until:
        flight.step()
        s = flight.state
        for reading in flight.readings():
            t0 = time.perf_counter()
            outputs = estimator.ingest(reading)
            trace.estimator_seconds += time.perf_counter() - t0
            for o in outputs:
                if isinstance(o, NavigationEstimate):
                    flight.navigation.push(o.t, o.x[:3], o.x[3:6])
                    trace.nav_t.append(o.t)
                    trace.nav_x.append(o.x[:NAV_STATES])
                    trace.nav_P.append(o.P[:NAV_STATES, :NAV_STATES])
                    trace.truth_x.append(np.concatenate([s.position[0], s.velocity[0], s.euler[0]]))
                elif isinstance(o, BatteryEstimateOut):
                    trace.battery_t.append(o.t)
                    trace.soc.append(o.soc)
                    trace.soc_var.append(o.soc_variance)
                    trace.soc_true.append(float(s.soc[0]))
                    trace.voltage_est.append(o.voltage)
                    trace.voltage_true.append(float(s.terminal_voltage[0]))
                elif isinstance(o, HealthEstimateOut):
                    trace.health.append(o)
    trace.sim_time = flight.time
    return trace


@dataclass(frozen=True)
class NavigationMetrics:
    position_rms: float   # [m], 3-D
    velocity_rms: float   # [m/s], 3-D
    attitude_rms: np.ndarray  # (3,) roll, pitch, yaw [rad]
    nees_in_band: float   # fraction of samples with NEES inside the two-sided 95 % chi-square band
    samples: int


def _t(header) -> float:
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def trace_from_bag(path, namespace: str = NAMESPACE) -> Trace:
    """The estimates of a recorded run against its recorded truth (stamps matched exactly)."""
    from uav_graph.bag import read_messages

    names = {k: f"{namespace}/{k}" for k in ("estimate/odometry", "truth/odometry", "estimate/battery",
                                             "truth/state", "battery", "estimate/health")}
    msgs = read_messages(path, list(names.values()))
    truth = {_t(m.header): state_from_odometry(m)[0] for m in msgs[names["truth/odometry"]]}
    trace = Trace()
    for m in msgs[names["estimate/odometry"]]:
        t = _t(m.header)
        if t not in truth:
            continue
        x, p = state_from_odometry(m)
        trace.nav_t.append(t)
        trace.nav_x.append(x)
        trace.nav_P.append(p)
        trace.truth_x.append(truth[t])
    state = {_t(m.header): m for m in msgs[names["truth/state"]]}
    measured = {_t(m.header): m.voltage for m in msgs[names["battery"]]}
    for m in msgs[names["estimate/battery"]]:
        t = _t(m.header)
        if t in state:
            trace.battery_t.append(t)
            trace.soc.append(m.soc)
            trace.soc_var.append(m.soc_variance)
            trace.soc_true.append(state[t].soc)
            trace.voltage_est.append(m.voltage)
            trace.voltage_true.append(measured.get(t, np.nan))
    trace.sim_time = max(trace.nav_t, default=0.0)
    return trace


def navigation_errors(trace: Trace) -> np.ndarray:
    e = np.asarray(trace.truth_x) - np.asarray(trace.nav_x)
    e[:, 6:] = wrap(e[:, 6:])
    return e


def navigation_metrics(trace: Trace, after: float = 10.0) -> NavigationMetrics:
    t = np.asarray(trace.nav_t)
    keep = t > after
    e = navigation_errors(trace)[keep]
    p = np.asarray(trace.nav_P)[keep]
    nees = np.einsum("ni,ni->n", e, np.linalg.solve(p, e[..., None])[..., 0])
    lo, hi = chi2.ppf([0.025, 0.975], e.shape[1])
    return NavigationMetrics(float(np.sqrt((e[:, :3] ** 2).sum(1).mean())), float(np.sqrt((e[:, 3:6] ** 2).sum(1).mean())),
                             np.sqrt((e[:, 6:] ** 2).mean(0)), float(((nees > lo) & (nees < hi)).mean()), int(keep.sum()))


def belief_of(estimator: Estimator, t: float, onboard_soc: float = float("nan")) -> Belief:
    """The cloud's Belief from the onboard estimator's state at ``t`` (what its messages would carry), with
    the autopilot's charge ``onboard_soc``."""
    if estimator.nav is None or estimator.battery is None:
        raise ValueError(f"no belief at {t:.2f} s: the estimator has not initialised its filters yet")
    x, p = estimator.nav.x, estimator.nav.P
    bx, bp = estimator.battery.spkf.x, estimator.battery.spkf.P
    h = estimator.health(t)
    return Belief(t, x[:3], p[:3, :3], x[3:6], p[3:6, 3:6], x[6:9], p[6:9, 6:9], bx[0], bp[0, 0], bx[1], bp[1, 1],
                  h.motor_resistance, h.motor_resistance_std, h.motor_friction, h.motor_friction_std, h.capacity,
                  h.capacity_std, h.r0, h.r0_std, onboard_soc)


def flown_to(params, scenario: str | Scenario, t: float, seed: int | None = None):
    """A scenario (shipped name or one vehicle's of a fleet) flown with its onboard estimator to sim time
    ``t``, for the cloud's tests and benchmarks: (flight, estimator, belief, wind, assessor, plan reference)."""
    sc = load_scenario(scenario) if isinstance(scenario, str) else scenario
    flight = Flight(sc, params, sc.seed if seed is None else seed)
    estimator = Estimator(params, HealthRecord.new_vehicle(params), EstimatorConfig(map_bounds=tuple(sc.city.bounds)))
    fly(flight, estimator, until=t)
    assessor = MissionAssessor(sc.mission, params)
    plan = assessor.reference(flight.plan, flight.plan_start)
    wind = WindBelief(np.asarray(sc.wind_nominal, float), sc.turbulence_w20, flight.reference_airspeed)
    return flight, estimator, belief_of(estimator, flight.time, flight.onboard_soc), wind, assessor, plan
