"""A belief taken from the onboard estimator part-way through a shipped scenario, for the cloud's tests."""
from __future__ import annotations

import numpy as np

from cloud_planner_node.assessor import MissionAssessor
from cloud_planner_node.prediction import Belief, WindBelief
from estimator_node.estimator import Estimator, EstimatorConfig
from estimator_node.health_record import HealthRecord
from uav_graph.evaluation import fly
from uav_model.scenario import load_scenario
from uav_sim_node.flight import Flight


def belief_of(estimator: Estimator, t: float) -> Belief:
    x, p = estimator.nav.x, estimator.nav.P
    bx, bp = estimator.battery.spkf.x, estimator.battery.spkf.P
    h = estimator.health(t)
    return Belief(t, x[:3], p[:3, :3], x[3:6], p[3:6, 3:6], x[6:9], p[6:9, 6:9], bx[0], bp[0, 0], bx[1], bp[1, 1],
                  h.motor_resistance, h.motor_resistance_std, h.motor_friction, h.motor_friction_std, h.capacity,
                  h.capacity_std, h.r0, h.r0_std)


def flown_to(params, scenario: str, t: float, seed: int | None = None):
    """(flight, estimator, belief, wind, assessor, plan reference) at sim time ``t`` of ``scenario``."""
    sc = load_scenario(scenario)
    flight = Flight(sc, params, sc.seed if seed is None else seed)
    estimator = Estimator(params, HealthRecord.new_vehicle(params), EstimatorConfig(map_bounds=tuple(sc.city.bounds)))
    fly(flight, estimator, until=t)
    assessor = MissionAssessor(sc, params)
    plan = assessor.reference(flight.plan, flight.plan_start)
    wind = WindBelief(np.asarray(sc.wind_nominal, float), sc.turbulence_w20, flight.reference_airspeed)
    return flight, estimator, belief_of(estimator, flight.time), wind, assessor, plan
