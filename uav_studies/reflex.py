"""Which reflex on its own motor fault report saves the flights that a fast fault loses before the cloud acts.

At the onboard estimator's first report (fault_report.DETECTORS: the regression, or the change test
beside it) the vehicle takes one of these reflexes at once, with no cloud:

- **none**: it flies on with the allocation on the nominal motor, as the paper's vehicle does;
- **hold**: it stops along track (at the trajectory's deceleration) and holds where it stopped;
- **land**: it stops so and lands beside where it stopped, clear of the buildings
  (uav_model.failsafe.clear_ground_point, as the battery failsafe's land tier does);
- **slow**: it flies the rest of its route at ``SLOW_SHARE`` of its cruise speed;
- **reconfigure**: its allocation takes the faulty motor's estimated resistance
  (uav_model.control.CascadedController.reconfigured, ``control.fault_reconfiguration``).

The cases are the fault study's (fault_study.py: motor_fault's mission, one motor's winding resistance
stepped by a factor at an onset). A flight is lost within the window when it ends crashed before
``LOSS_WINDOW`` after the onset: the losses the cloud, which takes 1.5 s or more to send a plan after the
report, cannot prevent. The flights before the report are the same for every reflex: each case and seed
is flown once to the report with the allocation left nominal, and each moving reflex flies a copy from
there; ``reconfigure`` flies the case again with the vehicle's parameter on (the same flight until the
report, since nothing reconfigures before it).
"""
from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass

import numpy as np

from uav_direct.flown import fly, new_estimator
from uav_model.airframe import DEFAULT_PARAMS, VehicleParams
from uav_model.events import EventKind, FlightResult
from uav_model.failsafe import clear_ground_point
from uav_model.plan import REASON_FAILSAFE, Plan
from uav_model.scenario import load_scenario
from uav_sim_node.flight import Flight

from .campaign import CampaignFlight, mission_file
from .campaign import fly as fly_campaign
from .fault_report import estimator_config
from .fault_study import ONSETS, FaultCase, scenario_of

REFLEX_PARAMS = DEFAULT_PARAMS.with_name("tarot_t18_reflex.yaml")  # the default vehicle, reconfiguring
LOSS_WINDOW = 4.0   # [s] after the onset
SLOW_SHARE = 0.5    # of the cruise speed, for ``slow``
MOVES = ("hold", "land", "slow")
REFLEXES = ("none", *MOVES, "reconfigure")


def with_reconfiguration(params: VehicleParams, on: bool) -> VehicleParams:
    """``params`` with the vehicle's reconfiguration on its own fault report switched ``on`` or off."""
    return dataclasses.replace(params, control=dataclasses.replace(params.control, fault_reconfiguration=on))


def move(flight: Flight, reflex: str) -> Plan:
    """The plan of a moving reflex (a name of MOVES) from where ``flight`` is now, issued onboard."""
    here, velocity = flight.state.position[0].copy(), flight.state.velocity[0].copy()
    speed, plan = float(np.linalg.norm(velocity[:2])), flight.plan
    if reflex == "slow":
        rest = plan.waypoints[min(flight.next_waypoint, len(plan.waypoints) - 1):]
        return Plan(plan.plan_id + 1, REASON_FAILSAFE, "reflex_slow", np.vstack([here, rest]),
                    SLOW_SHARE * plan.cruise_speed, plan.ends_with_landing, issuer="onboard")
    heading = velocity[:2] / max(speed, 1e-6)
    stop = here + np.array([*heading * (speed**2 / (2.0 * flight.params.trajectory.accel) + 0.05), 0.0])
    waypoints = np.array([here, stop])
    if reflex == "land":
        ground = clear_ground_point(flight.scenario.city, stop[:2], flight.params.failsafe.clearance)
        waypoints = np.vstack([waypoints, [*ground, here[2]]])
    return Plan(plan.plan_id + 1, REASON_FAILSAFE, f"reflex_{reflex}", waypoints, max(speed, 0.5),
                reflex == "land", issuer="onboard")


@dataclass(frozen=True)
class ReflexResult:
    case: FaultCase
    seed: int
    detector: str
    reflex: str
    reported: float      # [s] from the onset to the report; nan if none within the window
    lost: float          # [s] from the onset to the crash; nan if it still flew (or had landed) at the window's end
    detail: str          # how it was lost, or the reflex's plan refused by the vehicle's own route rules


def _to_window_end(flight: Flight, estimator, onset: float, refused: str = "") -> tuple[float, str]:
    """Fly to the window's end: the time from the onset to a crash (nan if none), and its detail."""
    fly(flight, estimator, until=onset + LOSS_WINDOW)
    if flight.done and flight.ended().outcome == FlightResult.CRASHED:
        return flight.time - onset, flight.events[-1].detail
    return float("nan"), refused


def _to_report(flight: Flight, estimator, onset: float) -> float:
    """Fly to the first health estimate that reports a fault, or the window's end; the report's delay."""
    while not flight.done and flight.time < onset + LOSS_WINDOW:
        for h in fly(flight, estimator, until=flight.time + 0.05).health:
            if h.motor_fault.any():
                return h.t - onset
    return float("nan")


def heldout_flight(mission_seed: int, folder, reflex: bool, detector: str) -> dict:
    """Campaign mission ``mission_seed`` (its file in ``folder``/missions) flown with the framework on as the
    held-out campaign flies it (500 samples, the route battery policy), by the default vehicle or
    (``reflex``) REFLEX_PARAMS with ``detector``: its outcome, and how long after its motor fault's onset
    a crash came (nan if none)."""
    path = mission_file(folder, mission_seed)
    row = fly_campaign(CampaignFlight(mission_seed, "on", str(path), 500, "route", scenario_text=path.read_text(),
                                      vehicle_params=str(REFLEX_PARAMS) if reflex else "", detector=detector))
    onset = min(f.time for f in load_scenario(str(path)).faults if f.component == "motor")
    lost = float(row["flight_time_s"]) - onset if row["crashed"] else float("nan")
    return {"mission_seed": mission_seed, "reflex": reflex, "detector": detector, "onset": onset,
            "outcome": row["outcome"], "lost": lost, "replans": row["replans"], "route_progress": row["route_progress"]}


def reflex_case(case: FaultCase, params: VehicleParams, seed: int, detector: str) -> list[ReflexResult]:
    """The case flown with every reflex of REFLEXES (module docstring), one result each."""
    onset, scenario = ONSETS[case.onset], scenario_of(case)
    results = []
    for reflex in ("none", "reconfigure"):
        flight = Flight(scenario, with_reconfiguration(params, reflex == "reconfigure"), seed)
        estimator = new_estimator(params, scenario, estimator_config(detector))
        reported = _to_report(flight, estimator, onset)
        moves = []
        for name in MOVES if reflex == "none" and np.isfinite(reported) and not flight.done else ():
            moved, moved_estimator = copy.deepcopy(flight), copy.deepcopy(estimator)
            event = moved.accept(move(moved, name))
            refused = event.detail if event.kind == EventKind.PLAN_REJECTED else ""
            moves.append(ReflexResult(case, seed, detector, name, reported,
                                      *_to_window_end(moved, moved_estimator, onset, refused)))
        result = ReflexResult(case, seed, detector, reflex, reported, *_to_window_end(flight, estimator, onset))
        # without a report in the window no reflex is taken: every moving one flies as ``none``
        results += [result, *(moves or [dataclasses.replace(result, reflex=name) for name in MOVES
                                         if reflex == "none"])]
    return results
