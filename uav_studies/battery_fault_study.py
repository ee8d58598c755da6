"""The battery fault study: is a pack that fails in flight predicted as it flies?

The motor fault study's counterpart for the pack (fault_study.py). One flight per case: the ``bad_cell``
mission (a 418 m loop, a pack at 55 % of its rated capacity, charged full) with one battery fault in
place of its own: the internal resistance r0 raised by a factor as a step or as a ramp over
``RAMP_DURATION``, or the capacity cut by a factor as a step, at an onset early or late in the loop. The
vehicle flies its mission plan to the end with the onboard estimator in the loop, and nothing replans.
``PREDICT_AFTER`` after the onset the cloud predicts the rest of the flight from the estimator's belief
(M samples, the node's assessor), and the flight goes on. Measured against the flown truth:

- **the estimator**: its largest SoC error from the onset on, and its R0 and capacity at the prediction
  against the truth's; the change test's first flag after the onset (battery_change.py);
- **coverage**: the share of the records, while the vehicle still flies, at which the true SoC and the
  true terminal voltage lie inside the samples' central 95 % (their 2.5 and 97.5 percentiles);
- **the end**: the samples' median landing SoC and its 95 % band against the flown one, and the samples'
  median end time against the flown;
- **the onboard failsafe and the cloud**: the autopilot's coulomb-counted charge against the estimator's at
  the prediction (failsafe.py counts against the rated capacity, so a worn pack reads fuller onboard).

The vehicle starts from a new vehicle's health record (the rated capacity, sd 10 %: 82 % over this pack, and
4.5 of its sds), as the estimator node does without one, or from the record the pack's previous mission wrote
(:func:`previous_mission_record`), as a fleet's vehicle does: the first measures the fault from what the
flight taught the estimator once it set the record aside (estimator_node/record_conflict.py), the second the
fault alone.

:func:`track` reads the estimator alone at ``TRACK_AFTER`` past the onset: how soon, if ever, it learns
what the fault did.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from cloud_planner_node.assessor import AssessorConfig, MissionAssessor
from estimator_node.battery import BatteryFilter
from estimator_node.estimator import Estimator, EstimatorConfig
from estimator_node.health_record import HealthRecord
from uav_direct.flown import belief_of, fly, forecast_wind, new_estimator
from uav_model.airframe import VehicleParams
from uav_model.scenario import Fault, Scenario, load_scenario
from uav_sim_node.flight import Flight

MISSION = "bad_cell"
R0_FACTORS = (1.5, 2.0, 3.0, 4.0)
CAPACITY_FACTORS = (0.8, 0.6)
ONSETS = {"early": 60.0, "late": 200.0}   # [s]: on the first leg, and half way round the loop
RAMP_DURATION = 60.0                      # [s]
PREDICT_AFTER = 10.0                      # [s] after the onset: where the cloud once diverted bad_cell
PREVIOUS_SEED = 1000                      # the previous mission flies the case's flight seed plus this


@dataclass(frozen=True)
class BatteryCase:
    parameter: str  # r0 | capacity
    kind: str       # step | ramp
    factor: float
    onset: str      # a key of ONSETS

    @property
    def name(self) -> str:
        return f"{self.parameter} {self.kind} x{self.factor:g} {self.onset}"

    def fault(self) -> Fault:
        return Fault(ONSETS[self.onset], "battery", -1, self.parameter, self.factor,
                     RAMP_DURATION if self.kind == "ramp" else 0.0)


@dataclass(frozen=True)
class BatteryResult:
    case: BatteryCase
    flagged_at: float           # [s] the change test's first flag after the onset; nan if none
    record_set_aside_at: float  # [s] when the estimator set the record's capacity aside; nan if never
    soc_error_max: float        # the estimator's largest |SoC - true| from the onset to the end
    r0_ratio: float             # estimated / true R0 at the prediction
    capacity_ratio: float       # estimated / true capacity at the prediction
    onboard_minus_soc: float    # the autopilot's charge minus the estimator's, at the prediction
    soc_coverage: float         # share of the records with the true SoC inside the samples' 95 %
    voltage_coverage: float     # the same for the terminal voltage
    records: int                # records compared (the vehicle still flying)
    end_soc_flown: float
    end_soc_predicted: float    # the samples' median SoC at their end
    end_soc_low: float          # their 2.5 percentile
    end_soc_high: float         # their 97.5 percentile
    end_time_flown: float       # [s]
    end_time_predicted: float   # [s] the samples' median
    outcome: str


def cases(factors=R0_FACTORS, capacity_factors=CAPACITY_FACTORS, onsets=tuple(ONSETS)) -> list[BatteryCase]:
    """The study's cases: r0 steps and ramps by factor, then capacity steps, each early and late."""
    return ([BatteryCase("r0", kind, f, o) for o in onsets for kind in ("step", "ramp") for f in factors]
            + [BatteryCase("capacity", "step", f, o) for o in onsets for f in capacity_factors])


def previous_mission_record(params: VehicleParams, seed: int | None = None) -> HealthRecord:
    """The health record the pack's previous mission wrote: MISSION flown to its end without a fault (flight
    seed ``seed`` plus PREVIOUS_SEED, the mission's own for None) from a new vehicle's record, and folded in
    at its end as the estimator node does (Estimator.finish; paper 3, 4.5)."""
    base = load_scenario(MISSION)
    flight = Flight(dataclasses.replace(base, faults=()), params, (base.seed if seed is None else seed) + PREVIOUS_SEED)
    estimator = new_estimator(params, flight.scenario)
    fly(flight, estimator, np.inf)
    return estimator.finish()


def run_case(case: BatteryCase, params: VehicleParams, samples: int = AssessorConfig().samples,
             seed: int | None = None, assessor: AssessorConfig = AssessorConfig(),
             record: HealthRecord | None = None, config: EstimatorConfig = EstimatorConfig()) -> BatteryResult:
    """Fly one case from the health ``record`` (None: a new vehicle's) with the estimator ``config``, and
    measure the estimator and the prediction against the truth (module docstring)."""
    scenario, seed, flight, estimator = _on_the_pad(case, params, seed, record, config)
    onset = ONSETS[case.onset]
    soc_error, flagged, set_aside = 0.0, np.nan, np.nan

    def watch(until: float) -> None:
        nonlocal soc_error, flagged, set_aside
        trace = fly(flight, estimator, until)
        t = np.asarray(trace.battery_t)
        after = t >= onset
        if after.any():
            soc_error = max(soc_error, float(np.abs(np.asarray(trace.soc) - trace.soc_true)[after].max()))
        if np.isnan(flagged) and flight.time >= onset and _battery(estimator).change.flagged:
            flagged = flight.time
        if np.isnan(set_aside) and _battery(estimator).record_set_aside is not None:
            set_aside = flight.time

    while not flight.done and flight.time < onset + PREDICT_AFTER - 1e-9:
        watch(min(flight.time + 0.1, onset + PREDICT_AFTER))
    nan = float("nan")
    if flight.done:
        return BatteryResult(case, flagged, set_aside, soc_error, nan, nan, nan, nan, nan, 0, float(flight.ended().final_soc),
                             nan, nan, nan, flight.time, nan, flight.ended().outcome)
    b, d = _battery(estimator), flight.degradation
    r0_ratio = b.r0_estimate[0] / float(d.r0[0])
    capacity_ratio = b.capacity_estimate[0] / float(d.capacity[0])
    onboard_minus = flight.onboard_soc - b.soc
    cloud = MissionAssessor(scenario.mission, params, dataclasses.replace(assessor, samples=samples))
    plan = cloud.reference(flight.plan, flight.plan_start)
    wind = forecast_wind(scenario, flight)
    _, prediction, _ = cloud.assess(belief_of(estimator, flight.time, flight.onboard_soc), wind, plan, seed)
    times, active = prediction.times, prediction.active()
    soc_in, volt_in = [], []
    for k, t in enumerate(times):
        watch(t)
        if flight.done:
            break
        flying = active[:, k]
        if flying.sum() < 10:
            continue
        soc_in.append(_inside(prediction.soc[flying, k], float(flight.state.soc[0])))
        volt_in.append(_inside(prediction.voltage[flying, k], float(flight.state.terminal_voltage[0])))
    watch(np.inf)  # to its end
    end_index = prediction.end_index
    end_soc = prediction.soc[np.arange(len(end_index)), end_index]
    o = flight.ended()
    return BatteryResult(case, flagged, set_aside, soc_error, r0_ratio, capacity_ratio, onboard_minus,
                         float(np.mean(soc_in)) if soc_in else nan, float(np.mean(volt_in)) if volt_in else nan,
                         len(soc_in), float(o.final_soc), float(np.median(end_soc)),
                         float(np.percentile(end_soc, 2.5)), float(np.percentile(end_soc, 97.5)), float(o.sim_time),
                         float(np.median(prediction.end_time)), o.outcome)


TRACK_AFTER = (10.0, 60.0, 120.0)  # [s] after the onset: the prediction's moment, and how the estimator goes on


@dataclass(frozen=True)
class TrackPoint:
    """The estimator against the truth at ``after`` seconds past a case's onset (nothing predicted)."""

    case: BatteryCase
    after: float
    soc: float
    soc_true: float
    ocv_gap: float          # V_ocv(estimated SoC) - V_ocv(true SoC) [V]: what the voltage shows of the error
    capacity_ratio: float   # estimated / true capacity
    capacity_sd: float      # the estimate's sd, relative to it
    r0_ratio: float         # estimated / true R0
    flagged: bool           # the change test's flag at that moment


def track(case: BatteryCase, params: VehicleParams, seed: int | None = None,
          after: tuple[float, ...] = TRACK_AFTER, record: HealthRecord | None = None,
          config: EstimatorConfig = EstimatorConfig()) -> list[TrackPoint]:
    """Fly one case from the health ``record`` (None: a new vehicle's) with the estimator ``config`` in the
    loop and nothing replanning, and read the estimator against the truth ``after`` each of those times past
    the onset (fewer if the flight ends first)."""
    _, _, flight, estimator = _on_the_pad(case, params, seed, record, config)
    points = []
    for a in after:
        fly(flight, estimator, ONSETS[case.onset] + a)
        if flight.done:
            break
        b, d, ocv = _battery(estimator), flight.degradation, params.battery.ocv
        q, q_sd = b.capacity_estimate
        soc_true = float(flight.state.soc[0])
        points.append(TrackPoint(case, a, b.soc, soc_true, float(ocv(np.array(b.soc)) - ocv(np.array(soc_true))),
                                 q / float(d.capacity[0]), q_sd / q, b.r0_estimate[0] / float(d.r0[0]),
                                 b.change.flagged))
    return points


@dataclass(frozen=True)
class HealthyPack:
    """One random mission's pack, no battery fault in flight, flown alone to its end: the change test's flags."""

    mission_seed: int
    flags: int          # changes flagged over the flight (falls, and ends of a rise)
    largest_sum: float  # the largest CUSUM of the falls, read every READ_EVERY
    largest_rise_sum: float  # the same of the stands above while R0 was believed rising
    largest_record_conflict: float  # the largest |z| of the data against the record's capacity while tested
    record_set_aside: bool   # whether the estimator set the record aside (battery.BatteryFilter._check_record)
    flight_time: float  # [s]


READ_EVERY = 0.1  # [s]: the battery's reading interval, so that no sum between readings is missed


def healthy_pack(mission_seed: int, params: VehicleParams) -> HealthyPack:
    """Fly the campaign's random mission ``mission_seed`` (uav_sim_node.citygen.random_scenario, without a battery
    fault in flight: worn packs, short charges and motor faults as the campaign's) with the estimator and no
    cloud, and count the change test's flags: a healthy pack must raise none. The campaign's packs hold 70-100 %
    of their rating on a new vehicle's record (the rating, sd 10 %), so the record's conflict with the data
    is read too: none may set the record aside."""
    from uav_model.scenario import parse_scenario
    from uav_sim_node.citygen import random_scenario

    scenario = parse_scenario(random_scenario(mission_seed), f"mission_{mission_seed}")
    flight = Flight(scenario, params, scenario.seed)
    estimator = new_estimator(params, scenario)
    largest, largest_rise, largest_conflict = 0.0, 0.0, 0.0
    while not flight.done:
        fly(flight, estimator, flight.time + READ_EVERY)
        if estimator.battery is not None:
            change, against = estimator.battery.change, estimator.battery.data_against_record()
            largest, largest_rise = max(largest, change.sum), max(largest_rise, change.rise_sum)
            largest_conflict = max(largest_conflict, 0.0 if against is None else abs(against[2]))
    b = estimator.battery
    return HealthyPack(mission_seed, 0 if b is None else b.change.flags, largest, largest_rise, largest_conflict,
                       b is not None and b.record_set_aside is not None, flight.time)


def _on_the_pad(case: BatteryCase, params: VehicleParams, seed: int | None, record: HealthRecord | None,
                config: EstimatorConfig) -> tuple[Scenario, int, Flight, Estimator]:
    """MISSION with ``case``'s fault in place of its own, its flight seed (the mission's own for None), and the
    flight and its estimator (``config``, from ``record``) on the pad."""
    base = load_scenario(MISSION)
    scenario = dataclasses.replace(base, faults=(case.fault(),))
    seed = base.seed if seed is None else seed
    return scenario, seed, Flight(scenario, params, seed), new_estimator(params, scenario, config, record)


def _battery(estimator: Estimator) -> BatteryFilter:
    """The estimator's battery filter, which its first battery reading (before take-off) starts."""
    if estimator.battery is None:
        raise ValueError("no battery reading yet: the battery filter has not started")
    return estimator.battery


def _inside(samples: np.ndarray, truth: float) -> bool:
    """Whether ``truth`` lies within the samples' central 95 %."""
    low, high = np.percentile(samples, [2.5, 97.5])
    return bool(low <= truth <= high)
