"""The fault study: is the faulted vehicle predicted as it flies? (the detector issue, 17)

One flight per fault: the ``motor_fault`` mission (its north leg passes b2 at 1.3 m) with one motor's
winding resistance raised by a factor, as a step at an onset. The vehicle flies its mission plan to the
end with the onboard estimator in the loop, and nothing replans. At the first health estimate that
reports the fault, the cloud predicts the rest of the flight from the estimator's belief (M samples, the
assessor of the node), and the flight goes on. Measured against the flown truth, at every record of the
prediction while the vehicle still flies:

- **coverage**: the share of records at which the true horizontal position lies inside the predicted
  95 % band, the ellipse of the samples' mean and covariance (chi-square, 2 degrees of freedom);
- **at the pass**: the record where the reference passes closest to a building after the report; the
  predicted (the samples' mean) and the flown lateral offset from the reference there, positive to the
  left of the direction of flight, and the predicted and flown clearance.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2

from cloud_planner_node.assessor import AssessorConfig, MissionAssessor
from uav_direct.flown import belief_of, fly, forecast_wind, new_estimator
from uav_model.airframe import VehicleParams
from uav_model.scenario import Fault, Scenario, load_scenario
from uav_sim_node.flight import Flight

MOTORS = tuple(range(8))                   # 0-based; reported 1-8
FACTORS = (1.5, 2.0, 3.0, 3.5)
ONSETS = {"early": 25.0, "late": 45.0}     # [s]: before the first turn, and on the north leg before b2
BAND = chi2.ppf(0.95, 2)                   # squared Mahalanobis radius of the 95 % ellipse


@dataclass(frozen=True)
class FaultCase:
    motor: int      # 0-based
    factor: float
    onset: str      # a key of ONSETS


@dataclass(frozen=True)
class FaultResult:
    case: FaultCase
    reported_at: float          # [s] the first health estimate with the fault flag; nan if none
    coverage: float             # share of the records inside the 95 % band
    records: int                # records compared (the vehicle still flying)
    pass_time: float            # [s]
    offset_predicted: float     # [m] lateral, at the pass
    offset_flown: float
    clearance_predicted: float  # [m] mean of the samples, at the pass
    clearance_flown: float
    outcome: str


def cases(motors=MOTORS, factors=FACTORS, onsets=tuple(ONSETS)) -> list[FaultCase]:
    """The study's cases (0-based motors), by onset, then factor, then motor."""
    return [FaultCase(m, f, o) for o in onsets for f in factors for m in motors]


def scenario_of(case: FaultCase) -> Scenario:
    """motor_fault's mission with the case's fault in place of its own."""
    fault = Fault(ONSETS[case.onset], "motor", case.motor, "resistance", case.factor, 0.0)
    return dataclasses.replace(load_scenario("motor_fault"), faults=(fault,))


def run_case(case: FaultCase, params: VehicleParams, samples: int = AssessorConfig().samples, seed: int | None = None,
             delay: float = 0.0, assessor: AssessorConfig = AssessorConfig()) -> FaultResult:
    """Fly one fault case and measure its prediction (module docstring), made ``delay`` after the report by
    the cloud's ``assessor`` (its ``samples`` replaced by ``samples``)."""
    scenario = scenario_of(case)
    seed = scenario.seed if seed is None else seed
    flight = Flight(scenario, params, seed)
    estimator = new_estimator(params, scenario)
    reported = np.nan
    while not flight.done:
        trace = fly(flight, estimator, until=flight.time + 0.1)
        if any(h.motor_fault.any() for h in trace.health):
            reported = flight.time
            break
    fly(flight, estimator, until=flight.time + delay)
    if flight.done:
        return FaultResult(case, reported, np.nan, 0, np.nan, np.nan, np.nan, np.nan, np.nan,
                           flight.ended().outcome)
    cloud = MissionAssessor(scenario.mission, params, dataclasses.replace(assessor, samples=samples))
    plan = cloud.reference(flight.plan, flight.plan_start)
    wind = forecast_wind(scenario, flight)
    belief = belief_of(estimator, flight.time, flight.onboard_soc)
    _, prediction, _ = cloud.assess(belief, wind, plan, seed)
    times = prediction.times
    truth = np.full((len(times), 2), np.nan)
    k = 0
    while k < len(times) and not flight.done:
        fly(flight, estimator, until=times[k])
        if not flight.done:
            truth[k] = flight.state.position[0, :2]
        k += 1
    fly(flight, estimator)  # to its end: its outcome
    flown = np.isfinite(truth[:, 0])
    active = prediction.active()
    inside = np.zeros(len(times), dtype=bool)
    for n in np.flatnonzero(flown):
        xy = prediction.position[active[:, n], n, :2]
        if len(xy) < 3:
            flown[n] = False
            continue
        e = truth[n] - xy.mean(axis=0)
        cov = np.cov(xy.T) + 1e-9 * np.eye(2)
        inside[n] = e @ np.linalg.solve(cov, e) <= BAND
    ref, ref_v, _ = plan.trajectory.sample(times - plan.t0)
    clearance_ref = scenario.city.distance(ref[:, :2]).min(axis=1) if len(scenario.city.rectangles) else \
        np.full(len(times), np.inf)
    candidates = np.flatnonzero(flown)
    at_pass = int(candidates[np.argmin(clearance_ref[candidates])]) if candidates.size else 0
    heading = ref_v[at_pass, :2] / max(np.linalg.norm(ref_v[at_pass, :2]), 1e-9)
    left = np.array([-heading[1], heading[0]])
    xy_n = prediction.position[active[:, at_pass], at_pass, :2]
    return FaultResult(
        case, reported, float(inside[flown].mean()) if flown.any() else np.nan, int(flown.sum()), float(times[at_pass]),
        float((xy_n.mean(axis=0) - ref[at_pass, :2]) @ left), float((truth[at_pass] - ref[at_pass, :2]) @ left),
        float(scenario.city.distance(xy_n).min(axis=1).mean()), float(scenario.city.distance(truth[at_pass:at_pass + 1]).min()),
        flight.ended().outcome)


def coverage_table(rows: list[dict]) -> str:
    """The study's rows (its CSV) as a markdown table, a case a cell: the share of all its seeds' records
    inside the 95 % band and, in brackets, its worst single flight; a flight that ended before the fault's
    report (no records) counts in neither."""
    cells: dict[tuple[int, str], tuple[float, float]] = {}
    for motor in sorted({int(r["motor"]) for r in rows}):
        for factor in FACTORS:
            for onset in ONSETS:
                mine = [r for r in rows if int(r["motor"]) == motor and float(r["factor"]) == factor
                        and r["onset"] == onset and int(r["records"]) > 0]
                if mine:
                    inside = sum(float(r["coverage"]) * int(r["records"]) for r in mine)
                    cells[motor, f"x{factor:g} {onset}"] = (inside / sum(int(r["records"]) for r in mine),
                                                           min(float(r["coverage"]) for r in mine))
    columns = [f"x{f:g} {o}" for o in ONSETS for f in FACTORS]
    lines = ["| motor | " + " | ".join(columns) + " |", "|---|" + "---:|" * len(columns)]
    for motor in sorted({m for m, _ in cells}):
        lines.append(f"| {motor} | " + " | ".join(
            f"{cells[motor, c][0]:.2f} ({cells[motor, c][1]:.2f})" if (motor, c) in cells else "-" for c in columns)
            + " |")
    return "\n".join(lines) + "\n"
