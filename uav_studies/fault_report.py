"""How soon the onboard estimator reports a motor fault, and whether it reports one that is not there.

Two detectors of the estimator's motor health (estimator_node/motor_health.py), with the estimator in the
loop:

- **regression**: the resistance regression alone, its departure held for ``persistence``, as the node runs
  by default;
- **change test**: the regression and the CUSUM on every ESC sample beside it (motor_change.py, the node's
  ``motor_health_change_threshold`` at ``CHANGE_THRESHOLD``).

The delay is measured on the fault study's cases (fault_study.py: motor_fault's mission, each motor's
winding resistance raised by a factor as a step at an onset, nothing replanning): the time from the onset
to the first health estimate that flags the motor, within ``REPORT_WINDOW``. The false flags are counted on
healthy campaign missions: the random missions of the campaign (uav_sim_node.citygen) without their motor
fault, each with its own worn pack, its wind and its turbulence, flown to their end.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from estimator_node.estimator import EstimatorConfig
from estimator_node.motor_health import MotorHealthConfig
from uav_direct.flown import fly, new_estimator
from uav_model.airframe import VehicleParams
from uav_model.scenario import parse_scenario
from uav_sim_node.citygen import random_scenario
from uav_sim_node.flight import Flight

from .fault_study import ONSETS, FaultCase, scenario_of

REPORT_WINDOW = 10.0  # [s] after the onset
CHANGE_THRESHOLD = 20.0  # the change test's, where it is on
DETECTORS = {"regression": 0.0, "change test": CHANGE_THRESHOLD}  # motor_health's change_threshold


def estimator_config(detector: str) -> EstimatorConfig:
    """The node's estimator with the named detector (a key of DETECTORS)."""
    health = dataclasses.replace(MotorHealthConfig(), change_threshold=DETECTORS[detector])
    return EstimatorConfig(motor_health=health)


@dataclass(frozen=True)
class ReportResult:
    case: FaultCase
    seed: int
    detector: str
    delay: float       # [s] from the onset to the report; nan if none within REPORT_WINDOW
    motor_right: bool  # the flag named the faulted motor, and no other


def report_delay(case: FaultCase, params: VehicleParams, seed: int, detector: str) -> ReportResult:
    """Fly one fault case with ``detector`` until its report, or REPORT_WINDOW after the onset."""
    onset, scenario = ONSETS[case.onset], scenario_of(case)
    flight = Flight(scenario, params, seed)
    estimator = new_estimator(params, scenario, estimator_config(detector))
    while not flight.done and flight.time < onset + REPORT_WINDOW:
        for h in fly(flight, estimator, until=min(flight.time + 0.5, onset + REPORT_WINDOW)).health:
            if h.motor_fault.any():
                right = bool(h.motor_fault[case.motor]) and int(h.motor_fault.sum()) == 1
                return ReportResult(case, seed, detector, h.t - onset, right)
    return ReportResult(case, seed, detector, float("nan"), False)


@dataclass(frozen=True)
class HealthyResult:
    seed: int
    detector: str
    flagged: int       # motors flagged during the flight
    flagged_at: float  # [s] the first flag; nan if none
    outcome: str
    sim_time: float    # [s]


def healthy_flight(seed: int, params: VehicleParams, detector: str) -> HealthyResult:
    """Campaign mission ``seed`` without its motor fault, flown to its end with ``detector``."""
    scenario = parse_scenario(random_scenario(seed, faults=False), f"random_{seed}")
    flight = Flight(scenario, params, scenario.seed)
    estimator = new_estimator(params, scenario, estimator_config(detector))
    first = float("nan")
    while not flight.done:
        trace = fly(flight, estimator, until=flight.time + 10.0)
        if np.isnan(first):
            first = next((h.t for h in trace.health if h.motor_fault.any()), first)
    return HealthyResult(seed, detector, int(estimator.motors.fault.sum()), first, str(flight.ended().outcome),
                         flight.time)
