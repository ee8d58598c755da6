"""The cloud's mission-failure assessment of one plan (paper 5.2-5.3), free of ROS.

:class:`MissionAssessor` holds what is fixed for a mission (vehicle, the Mission: city map, landing
spots, thresholds; the predictor)
and turns a belief, a wind forecast and the active plan into an :class:`~cloud_planner_node.risk.Assessment`.
The active plan's reference is rebuilt exactly as the vehicle builds it (uav_model.trajectory.
plan_trajectory): the scenario's own plan starts with the vertical take-off from the ground below its
first waypoint.
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from uav_model.airframe import VehicleParams
from uav_model.plan import REASON_INITIAL, Plan, emergency_landing
from uav_model.mission import Mission
from uav_model.parameters import parameter
from uav_model.route_rules import route_error
from uav_model.trajectory import plan_trajectory

from .prediction import (MEASURED_HEIGHT_HOLD, NAVIGATION_TIME_CONSTANT, RECORD_EVERY, STEP, TRIM_TIME, Belief,
                         PlanReference, Prediction, Predictor, WindBelief, predicted_end)
from .risk import Assessment, Thresholds
from .risk_metrics import RISK_METRICS
from .traffic import Traffic


@dataclass(frozen=True)
class AssessorConfig:
    samples: int = parameter(500, "Monte Carlo samples M of each assessment (paper 5.2)", low=1, high=100000)
    dt: float = parameter(STEP, "predictor step", "s", low=0.001, high=0.5)
    record_every: float = parameter(RECORD_EVERY, "resolution of the predicted paths and risk profiles", "s",
                                    low=0.001, high=10.0)
    link_latency: float = parameter(0.5, "link latency, taken off T_avail (eq 28)", "s", low=0.0, high=60.0)
    dsafe_from_hull: bool = parameter(False, "measure D of eq 19 from the vehicle's hull (the centre distance less "
                                             "the frame radius, as a collision is); false: from its centre")
    path_risk: bool = parameter(False, "F_c is also the share of the samples whose path comes within dsafe of a "
                                       "building anywhere, where that exceeds the worst step's eq 19-20 "
                                       "probability (risk.py); false: the paper's per-step F_c^max")
    rule_losses: bool = parameter(False, "F_c is also the share of the samples the flight rules end lost by then, a "
                                         "hard landing or lost control, which eq 16-24 do not name (risk.py); "
                                         "false: the paper's collision and battery terms alone")
    vertex_distance: bool = parameter(False, "the paper's closest-vertex distance to a building instead of the "
                                             "true point-to-rectangle distance (5.3.1)")
    navigation_time_constant: float = parameter(NAVIGATION_TIME_CONSTANT,
                                                "correlation time of the estimator's error (prediction.py)", "s",
                                                low=0.01, high=1e4)
    navigation_floor: float = parameter(0.0, "horizontal position sd the estimator converges to in steady flight: "
                                             "the predicted error's variance follows the filter's convergence "
                                             "to it (prediction.py); 0: the variance of the moment, held", "m",
                                        low=0.0, high=100.0)
    height_hold_sd: float = parameter(0.0,
                                      "sd of the vehicle's height about its reference, which its altitude loop "
                                      "holds on its own height sensors: the samples start at the estimate "
                                      f"conditioned on it (prediction.py; measured {MEASURED_HEIGHT_HOLD:g}); 0: at the estimate's "
                                      "GPS-only height",
                                      "m", low=0.0, high=100.0)
    trim_time: float = parameter(0.0,
                                 "each sample first flies its plan this long up to the belief, and starts with "
                                 "the attitude integrals that leave it, which make up for its motors' "
                                 f"degradation (prediction.py; {TRIM_TIME:g} matches the flights); 0: the integrals "
                                 "start empty", "s",
                                 low=0.0, high=60.0)
    risk_budget: float = parameter(0.0, "the acceptable probability of losing the vehicle over the rest of the "
                                        "flight, f_mfail (eq 16): above it the cloud replans, and it searches for "
                                        "plans predicted at or under it (tau_fail = tau_safe = the budget); 0: the "
                                        "scenario's risk_budget, or without one the paper's tau_fail and tau_safe",
                                   low=0.0, high=1.0)
    risk_metric: str = parameter("paper", "how a prediction becomes the risks decided on, by name (cloud_planner_node/"
                                          "risk_metrics): paper, eq 16-24", choices=tuple(sorted(RISK_METRICS)))
    threads: int = parameter(0, "threads the samples are flown on (the same prediction for any number); 0: one "
                                "per core", low=0, high=256)


def budget_of(mission_thresholds: dict, config: AssessorConfig) -> float:
    """The risk budget a mission is flown under: the cloud's ``config.risk_budget``, else the scenario's; 0:
    none, the paper's profile."""
    return config.risk_budget or mission_thresholds.get("risk_budget", 0.0)


def thresholds_of(mission_thresholds: dict, params: VehicleParams, config: AssessorConfig) -> Thresholds:
    """The thresholds a mission is judged by: its scenario's (uav_model.mission), D from the hull or not, the
    path's risk or not. Under a risk budget (``config.risk_budget``, else the scenario's), the budget is both
    tau_fail and tau_safe: the cloud replans once f_mfail exceeds it and searches for plans at or under it."""
    th = mission_thresholds
    budget = budget_of(th, config)
    tau_fail, tau_safe = (budget, budget) if budget else (th["tau_fail"], th["tau_safe"])
    return Thresholds(th["dsafe"], tau_fail, tau_safe, th["soc_floor"], config.link_latency,
                      params.frame.radius if config.dsafe_from_hull else 0.0, config.path_risk, config.rule_losses)


class MissionAssessor:
    def __init__(self, mission: Mission, params: VehicleParams, config: AssessorConfig = AssessorConfig()):
        if type(mission) is not Mission:  # a whole Scenario carries the world's truth, which the cloud never has
            raise TypeError(f"the cloud takes the Mission (Scenario.mission), not a {type(mission).__name__}")
        self.mission = mission
        self.params = params
        self.config = config
        self.thresholds = thresholds_of(mission.thresholds, params, config)
        self.budget = budget_of(mission.thresholds, config)  # 0: the paper's profile
        self.predictor = Predictor(params, mission.altitude, config.dt, config.record_every,
                                   navigation_time_constant=config.navigation_time_constant,
                                   navigation_floor=config.navigation_floor,
                                   height_hold_sd=config.height_hold_sd, trim_time=config.trim_time,
                                   city=mission.city,
                                   landing_spots=mission.landing_spots, timeout=mission.timeout,
                                   heading=mission.start_yaw, threads=config.threads)

    def reference(self, plan: Plan, start: float, v_start: float = 0.0) -> PlanReference:
        """The plan's reference trajectory as the vehicle flies it from sim time ``start``."""
        w = np.asarray(plan.waypoints, dtype=float)
        takeoff = np.array([w[0, 0], w[0, 1], 0.0]) if plan.reason == REASON_INITIAL else None
        trajectory = plan_trajectory(w, plan.cruise_speed, self.params.trajectory, takeoff_from=takeoff,
                                     land=plan.ends_with_landing, v_start=v_start)
        return PlanReference(plan.plan_id, trajectory, start, plan.ends_with_landing, emergency_landing(plan),
                             plan.cruise_speed)

    def refusal(self, waypoints, cruise_speed: float) -> tuple[str, str] | None:
        """Why the vehicle would refuse a plan of ``waypoints`` at ``cruise_speed``, or None: the route rules
        of its onboard check (uav_model.route_rules.route_error, as uav_sim_node.flight.Flight.validate
        calls it), with the vehicle's radius."""
        return route_error(waypoints, cruise_speed, self.mission.city, self.params.frame.radius)

    def thresholds_for(self, plan: PlanReference) -> Thresholds:
        """An emergency landing is judged against the pack's cut-off; any other plan against the SoC floor."""
        return dataclasses.replace(self.thresholds, soc_floor=0.0) if plan.emergency else self.thresholds

    def assess(self, belief: Belief, wind: WindBelief, plan: PlanReference, seed: int,
               samples: int | None = None, traffic: Traffic | None = None) -> tuple[Assessment, Prediction, float]:
        """Predict ``samples`` flights of ``plan`` and assess them, among ``traffic`` in a fleet; returns
        (assessment, prediction, seconds)."""
        t0 = time.perf_counter()
        prediction = self.predictor.predict(belief, wind, [plan], samples or self.config.samples, seed)
        return self.judge(prediction, plan, traffic=traffic), prediction, time.perf_counter() - t0

    def judge(self, prediction: Prediction, plan: PlanReference, index: int | None = None,
              thresholds: Thresholds | None = None, traffic: Traffic | None = None) -> Assessment:
        """Eq 16-24 and 28 on the samples of ``prediction`` that flew plan ``index`` (all: None), judged as
        ``plan`` is (thresholds_for) or by ``thresholds``, with the other vehicles of ``traffic`` as moving
        obstacles, and how the samples end (prediction.predicted_end)."""
        f_traffic = traffic.probability(prediction, index) if traffic else None
        metric = RISK_METRICS[self.config.risk_metric]
        result = metric(prediction, self.mission.city, thresholds or self.thresholds_for(plan),
                        self.params.battery.cutoff_voltage, self.config.vertex_distance, index, f_traffic)
        return dataclasses.replace(result, end=predicted_end(prediction, self.mission.landing_spots, index))
