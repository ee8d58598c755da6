"""A flight with its onboard estimator in the loop, flown directly (no DDS) to a time or to its end.

The tests, the benchmarks and the kernels' warm-up (uav_direct.warm) start here: :func:`fly` feeds every
reading of a :class:`uav_sim_node.flight.Flight` to the onboard :class:`estimator_node.estimator.Estimator`
and each navigation estimate back to the flight controller, as ``estimate/odometry`` does on the graph,
recording the estimates against the truth in a :class:`Trace`; :func:`flown_to` stops at a time and hands
the cloud's view of that moment (its Belief, wind and assessor) to whoever assesses it.
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field, fields

import numpy as np

from cloud_planner_node.assessor import MissionAssessor
from cloud_planner_node.prediction import Belief, WindBelief
from estimator_node.estimator import BatteryEstimateOut, Estimator, EstimatorConfig, HealthEstimateOut, NavigationEstimate
from estimator_node.health_record import HealthRecord
from estimator_node.navigation import NAV_STATES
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
    estimate and health estimate back to the vehicle (as estimate/odometry and estimate/health do); record
    against truth."""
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
                    flight.report_health(o.motor_resistance, o.motor_fault)  # the vehicle's own fault report
                    trace.health.append(o)
    trace.sim_time = flight.time
    return trace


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
                  h.capacity_std, h.r0, h.r0_std, onboard_soc, np.asarray(h.motor_fault, dtype=bool), h.r0_rate,
                  h.r0_rate_std)


def new_estimator(params, scenario: Scenario, config: EstimatorConfig = EstimatorConfig(),
                  record: HealthRecord | None = None) -> Estimator:
    """The onboard estimator in ``scenario``'s map, configured by ``config`` (its map bounds replaced by the
    scenario's), starting from the health ``record`` (None: a new vehicle's, as the estimator node without one)."""
    return Estimator(params, HealthRecord.new_vehicle(params) if record is None else record,
                     dataclasses.replace(config, map_bounds=tuple(scenario.city.bounds)))


def forecast_wind(scenario: Scenario, flight: Flight) -> WindBelief:
    """The cloud's wind: ``scenario``'s forecast, with the Dryden reference airspeed ``flight`` flies."""
    return WindBelief(np.asarray(scenario.wind_nominal, dtype=float), scenario.turbulence_w20,
                      flight.reference_airspeed)


def flown_to(params, scenario: str | Scenario, t: float, seed: int | None = None):
    """A scenario (shipped name or one vehicle's of a fleet) flown with its onboard estimator to sim time
    ``t``, for the cloud's tests and benchmarks: (flight, estimator, belief, wind, assessor, plan reference)."""
    sc = load_scenario(scenario) if isinstance(scenario, str) else scenario
    flight = Flight(sc, params, sc.seed if seed is None else seed)
    estimator = new_estimator(params, sc)
    fly(flight, estimator, until=t)
    assessor = MissionAssessor(sc.mission, params)
    plan = assessor.reference(flight.plan, flight.plan_start)
    return flight, estimator, belief_of(estimator, flight.time, flight.onboard_soc), forecast_wind(sc, flight), \
        assessor, plan
