"""The cloud's mission-failure assessment of one plan (paper 5.2-5.3), free of ROS.

:class:`MissionAssessor` holds what is fixed for a mission (vehicle, city map, thresholds, predictor)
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

from uav_model.params import VehicleParams
from uav_model.plan import REASON_BATTERY_RISK, REASON_FAILSAFE, REASON_INITIAL, Plan
from uav_model.scenario import Scenario
from uav_model.trajectory import plan_trajectory

from .prediction import Belief, PlanReference, Prediction, Predictor, WindBelief
from .risk import Assessment, Thresholds, assess


@dataclass(frozen=True)
class AssessorConfig:
    samples: int = 500
    dt: float = 0.05              # predictor step [s]
    record_every: float = 0.2     # risk profile resolution [s]
    link_latency: float = 0.5     # [s]
    vertex_distance: bool = False  # the paper's closest-vertex distance instead of the true one
    navigation_time_constant: float = 30.0  # correlation time of the estimator's error [s] (prediction.py)


class MissionAssessor:
    def __init__(self, scenario: Scenario, params: VehicleParams, config: AssessorConfig = AssessorConfig()):
        self.scenario = scenario
        self.params = params
        self.config = config
        th = scenario.thresholds
        self.thresholds = Thresholds(th["dsafe"], th["tau_fail"], th["tau_safe"], th["soc_floor"], config.link_latency)
        self.predictor = Predictor(params, scenario.altitude, config.dt, config.record_every,
                                   navigation_time_constant=config.navigation_time_constant)

    def reference(self, plan: Plan, start: float, v_start: float = 0.0) -> PlanReference:
        """The plan's reference trajectory as the vehicle flies it from sim time ``start``."""
        w = np.asarray(plan.waypoints, dtype=float)
        takeoff = np.array([w[0, 0], w[0, 1], 0.0]) if plan.reason == REASON_INITIAL else None
        trajectory = plan_trajectory(w, plan.cruise_speed, self.params.trajectory, takeoff_from=takeoff,
                                     land=plan.ends_with_landing, v_start=v_start)
        return PlanReference(plan.plan_id, trajectory, start, plan.ends_with_landing,
                             plan.reason in (REASON_BATTERY_RISK, REASON_FAILSAFE))

    def thresholds_for(self, plan: PlanReference) -> Thresholds:
        """An emergency landing is judged against the pack's cut-off; any other plan against the SoC floor."""
        return dataclasses.replace(self.thresholds, soc_floor=0.0) if plan.emergency else self.thresholds

    def assess(self, belief: Belief, wind: WindBelief, plan: PlanReference, seed: int,
               samples: int | None = None) -> tuple[Assessment, Prediction, float]:
        """Predict ``samples`` flights of ``plan`` and assess them; returns (assessment, prediction, seconds)."""
        t0 = time.perf_counter()
        prediction = self.predictor.predict(belief, wind, [plan], samples or self.config.samples, seed)
        result = assess(prediction, self.scenario.city, self.thresholds_for(plan), self.params.battery.cutoff_voltage,
                        self.config.vertex_distance)
        return result, prediction, time.perf_counter() - t0
