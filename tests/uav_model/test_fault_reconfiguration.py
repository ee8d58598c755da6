"""The vehicle's reflex on its own motor fault report: the allocation takes the faulty motor's estimated
resistance (uav_model/control.py), in the simulator (uav_sim_node.flight.Flight.report_health) and in the
cloud's samples (cloud_planner_node.prediction), and a healthy flight is not touched by it."""
from __future__ import annotations

import numpy as np
import pytest

from cloud_planner_node.assessor import AssessorConfig, MissionAssessor
from uav_direct.flown import belief_of, fly, forecast_wind, new_estimator
from uav_model.airframe import load_params
from uav_model.control import CascadedController
from uav_model.events import EventKind
from uav_model.flight_rules import Outcome
from uav_model.scenario import load_scenario
from uav_sim_node.flight import Flight
from uav_studies.fault_report import estimator_config
from uav_studies.fault_study import ONSETS, FaultCase, scenario_of
from uav_studies.reflex import with_reconfiguration

PARAMS = with_reconfiguration(load_params(), True)
CASE = FaultCase(2, 3.5, "early")  # motor 3 stepped to 3.5 times its resistance: lost 2.1 s after the onset


@pytest.mark.fast
def test_the_allocation_takes_the_estimate_of_the_reported_motors_only():
    fault = np.zeros(8, dtype=bool)
    fault[2] = True
    estimate = np.full(8, 0.3)
    r = CascadedController(PARAMS).reconfigured(estimate, fault)
    assert r[2] == 0.3 and np.all(np.delete(r, 2) == PARAMS.motors.resistance)
    off = CascadedController(load_params()).reconfigured(estimate, fault)  # the paper's vehicle does not
    assert np.all(off == PARAMS.motors.resistance)


@pytest.mark.fast
def test_the_flight_reports_a_reconfiguration_once_and_its_end():
    flight = Flight(load_scenario("nominal"), PARAMS, 1)
    resistance, fault = np.full(8, PARAMS.motors.resistance), np.zeros(8, dtype=bool)
    assert flight.report_health(resistance, fault) is None  # nothing reported faulty: nothing changes
    resistance[4], fault[4] = 0.9, True
    event = flight.report_health(resistance, fault)
    assert event.kind == EventKind.RECONFIGURED and "motor 5 0.900 ohm" in event.detail
    assert flight.batch.feedforward[0, 4] == 0.9
    resistance[4] = 0.95  # the estimate moves on: the allocation follows, with no new event
    assert flight.report_health(resistance, fault) is None and flight.batch.feedforward[0, 4] == 0.95
    event = flight.report_health(resistance, np.zeros(8, dtype=bool))
    assert "all motors nominal" in event.detail and np.all(flight.batch.feedforward[0] == PARAMS.motors.resistance)


def test_a_healthy_flight_flies_the_same_with_and_without_the_reflex():
    scenario = load_scenario("nominal")
    flown = []
    for on in (True, False):
        flight = Flight(scenario, with_reconfiguration(PARAMS, on), 3)
        fly(flight, new_estimator(PARAMS, scenario), until=40.0)
        flown.append(flight.state.position.copy())
    assert np.array_equal(*flown)


@pytest.mark.parametrize("on", [True, False])
def test_the_reflex_keeps_a_vehicle_that_a_fast_fault_flies_into_the_building(on):
    scenario, onset = scenario_of(CASE), ONSETS[CASE.onset]
    flight = Flight(scenario, with_reconfiguration(PARAMS, on), 1)
    fly(flight, new_estimator(PARAMS, scenario, estimator_config("change test")), until=onset + 4.0)
    assert flight.done != on
    if on:
        assert flight.min_obstacle_distance > 2.0
        assert flight.batch.feedforward[0, 2] == pytest.approx(3.5 * PARAMS.motors.resistance, rel=0.05)


def test_the_cloud_predicts_the_reconfigured_vehicle_as_it_flies():
    """Just after the report, the prediction with the vehicle's reported motor (its allocation reconfigured,
    as the vehicle's is) keeps the samples off the building beside it; the same belief without the flag, the
    vehicle that flies on, puts them all into it within 4 s of the onset, as the vehicle without the reflex
    flies. (The mission's pass by b2, 45 s on, is the cloud's to replan.)"""
    scenario, onset = scenario_of(CASE), ONSETS[CASE.onset]
    flight = Flight(scenario, PARAMS, 1)
    estimator = new_estimator(PARAMS, scenario, estimator_config("change test"))
    fly(flight, estimator, until=onset + 0.3)
    belief = belief_of(estimator, flight.time, flight.onboard_soc)
    assert belief.motor_fault[2] and belief.motor_fault.sum() == 1
    cloud = MissionAssessor(scenario.mission, PARAMS, AssessorConfig(samples=40))
    plan = cloud.reference(flight.plan, flight.plan_start)
    wind = forecast_wind(scenario, flight)
    collided = {}
    for flagged in (True, False):
        b = belief if flagged else type(belief)(**{**vars(belief), "motor_fault": np.zeros(8, dtype=bool)})
        _, prediction, _ = cloud.assess(b, wind, plan, 5)
        soon = (prediction.status == Outcome.COLLIDED) & (prediction.end_time < onset + 4.0)
        collided[flagged] = float(np.mean(soon))
    assert collided[True] < 0.05 and collided[False] > 0.9
