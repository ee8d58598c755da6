"""The wind sweep: does the vehicle hold its route in a steady crosswind?

Nominal's city and route (east along the y = 48 street, then south to the goal) flown in a steady wind
from the south, blowing across the east leg, at speeds from calm up, with nothing else changed:

- **steady**: no gusts, the flight controller on the true state, so that what is measured is the
  controller against the wind (eq 3's drag of the wind, the position loop of Fig. 2 against it);
- **turbulent**: moderate Dryden turbulence on top (MIL-F-8785C's W20 of 30 kt, uav_model.wind) and the
  onboard estimator in the loop, as a real vehicle flies (uav_direct.flown).

Measured on the true state at 20 Hz: the cross-track offset on the east leg away from its corners (its
mean, signed towards the north, and its largest magnitude), the landing's distance from the goal and the
flight's outcome, and how smooth the attitude is: the RMS and the largest roll and pitch rate, which the
attitude loops make follow the references the position controller saturates (paper 7).

With the estimator in the loop the cloud can also judge the flight from the pad: at ``PAD_TIME``, armed
before its take-off, the node's assessor predicts it from the estimator's belief (eq 14-24) and its
f_mfail is recorded beside how the flight went.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from cloud_planner_node.assessor import AssessorConfig, MissionAssessor
from uav_direct.flown import belief_of, fly, forecast_wind, new_estimator
from uav_model.airframe import VehicleParams
from uav_model.scenario import Scenario, load_scenario
from uav_model.wind import W20_PRESETS
from uav_sim_node.flight import Flight

MISSION = "nominal"
SPEEDS = (0.0, 2.0, 4.0, 6.0, 8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0, 16.0)  # [m/s], from the south
EAST_LEG = (10.0, 84.0)   # [m] the leg's x range measured: its street, clear of the start and the corner
SAMPLE_RATE = 20.0        # [Hz]
GUSTS = {"steady": "none", "turbulent": "moderate"}
PAD_TIME = 1.9            # [s] armed on the pad, before the take-off at the arming delay's end (2 s)


@dataclass(frozen=True)
class WindCase:
    speed: float   # [m/s] steady wind from the south (blowing towards +y, north)
    gusts: str     # a key of GUSTS
    seed: int = 1  # the flight's (nominal's own): its gusts and sensor noise

    @property
    def name(self) -> str:
        return f"{self.speed:g} m/s {self.gusts}"


@dataclass(frozen=True)
class WindResult:
    case: WindCase
    cross_track_mean: float   # [m] mean offset from the leg's line, positive downwind (north)
    cross_track_max: float    # [m] largest |offset|
    landing_error: float      # [m] horizontal distance from the goal where the flight ended
    outcome: str
    route_progress: float
    roll_rate_rms: float      # [rad/s] over the flight while airborne
    pitch_rate_rms: float
    tilt_rate_max: float      # [rad/s] largest |roll rate| or |pitch rate|
    tilt_max: float           # [deg] largest tilt from the vertical
    sim_time: float           # [s]
    pad_f_mfail: float        # eq 16 predicted on the pad; nan without the estimator or pad samples


def cases(speeds=SPEEDS, seeds=(1,)) -> list[WindCase]:
    """Each speed steady, then turbulent once per seed (without gusts or estimator the seed changes nothing)."""
    return [WindCase(s, "steady", seeds[0]) for s in speeds] + [WindCase(s, "turbulent", k) for k in seeds
                                                                 for s in speeds]


def scenario_of(case: WindCase) -> Scenario:
    """Nominal with the case's wind in place of its own."""
    base = load_scenario(MISSION)
    return dataclasses.replace(base, wind_nominal=np.array([0.0, case.speed, 0.0]),
                               turbulence_w20=W20_PRESETS[GUSTS[case.gusts]])


def run_case(case: WindCase, params: VehicleParams, pad_samples: int = 0,
             assessor: AssessorConfig = AssessorConfig()) -> WindResult:
    """Fly one case to its end and measure it (module docstring); with the estimator in the loop and
    ``pad_samples``, the f_mfail of the cloud's ``assessor`` on the pad from that many samples too."""
    scenario = scenario_of(case)
    flight = Flight(scenario, params, case.seed)
    estimator = new_estimator(params, scenario) if case.gusts == "turbulent" else None
    pad_f_mfail = float("nan")
    if estimator is not None and pad_samples:
        fly(flight, estimator, PAD_TIME)
        cloud = MissionAssessor(scenario.mission, params, dataclasses.replace(assessor, samples=pad_samples))
        assessment, _, _ = cloud.assess(belief_of(estimator, flight.time, flight.onboard_soc),
                                        forecast_wind(scenario, flight), cloud.reference(flight.plan, flight.plan_start),
                                        case.seed)
        pad_f_mfail = assessment.f_mfail
    line_y = float(scenario.mission_waypoints()[0, 1])
    offsets, rates, tilts = [], [], []
    period = 1.0 / SAMPLE_RATE
    while not flight.done:
        until = flight.time + period
        if estimator is None:
            while not flight.done and flight.time < until - 1e-9:
                flight.step()
                flight.readings()
        else:
            fly(flight, estimator, until)
        s = flight.state
        x, y, z = s.position[0]
        if EAST_LEG[0] <= x <= EAST_LEG[1] and z > 1.0 and abs(y - line_y) < 20.0:
            offsets.append(y - line_y)
        if z > 0.5:
            rates.append(s.rates[0, :2].copy())
            roll, pitch = s.euler[0, :2]
            tilts.append(np.degrees(np.arccos(np.cos(roll) * np.cos(pitch))))
    o = flight.ended()
    goal = scenario.waypoints[-1]
    r = np.asarray(rates) if rates else np.zeros((1, 2))
    nan = float("nan")
    return WindResult(case, float(np.mean(offsets)) if offsets else nan,
                      float(np.max(np.abs(offsets))) if offsets else nan,
                      float(np.linalg.norm(flight.state.position[0, :2] - goal)), str(o.outcome), o.route_progress,
                      float(np.sqrt(np.mean(r[:, 0] ** 2))), float(np.sqrt(np.mean(r[:, 1] ** 2))),
                      float(np.abs(r).max()), float(max(tilts, default=0.0)), o.sim_time, pad_f_mfail)
