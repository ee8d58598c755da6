"""The pack's change test (estimator_node.battery_change): silent on white innovations, quick on a fall, and
in flight a filter that follows a cell going bad instead of pushing its voltage into the capacity."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from estimator_node.battery import BatteryFilter
from estimator_node.battery_change import BatteryChange, BatteryChangeConfig
from estimator_node.estimator import Estimator, EstimatorConfig
from estimator_node.health_record import HealthRecord
from uav_direct.flown import fly, new_estimator
from uav_direct.loop import DirectConfig, fly_direct
from uav_model.scenario import Fault, load_scenario, parse_scenario
from uav_sim_node.citygen import random_scenario
from uav_sim_node.flight import Flight



@pytest.mark.fast
def test_white_innovations_raise_no_flag_and_a_fall_raises_one_at_once():
    rng = np.random.default_rng(0)
    test = BatteryChange()
    assert not any(test.update(z) for z in rng.normal(size=20_000))  # over half an hour of readings at 10 Hz
    config = test.config
    fall = 2.0  # standard deviations
    readings = next(k for k in range(1, 100) if test.update(-fall))
    assert readings <= int(np.ceil(config.threshold / (fall - config.drift))) + 1
    assert test.flags == 1
    while test.update(0.0):  # back to white: the sum drains at the drift and the flag drops
        pass
    assert test.sum == 0.0 and not test.flagged


@pytest.mark.fast
def test_a_rise_is_no_change_of_the_resistance_unless_the_resistance_is_rising():
    """A healthy pack's voltage standing high raises no flag; while R0 rises, it flags the end of the rise."""
    test = BatteryChange(BatteryChangeConfig(threshold=5.0))
    assert not any(test.update(3.0) for _ in range(100))
    config = test.config
    readings = next(k for k in range(1, 100) if test.update(3.0, rising=True))
    assert readings <= int(np.ceil(config.threshold / (3.0 - config.drift))) + 1
    while test.update(0.0, rising=True):
        pass
    assert test.rise_sum == 0.0 and test.flags == 1


def fly_bad_cell(params, **change):
    scenario = load_scenario("bad_cell")
    estimator = Estimator(params, HealthRecord.new_vehicle(params),
                          EstimatorConfig(map_bounds=tuple(scenario.city.bounds),
                                          battery_change=BatteryChangeConfig(**change)))
    flight = Flight(scenario, params, scenario.seed)
    states = {}
    for t in (60.0, 90.0, 120.0, 200.0, 400.0):
        fly(flight, estimator, until=t)
        b = estimator.battery
        states[t] = (b.soc, flight.state.soc[0], b.r0_estimate[0], flight.degradation.r0[0],
                     b.capacity_estimate[0] / flight.degradation.capacity[0], b.r0_rate_estimate[0])
    return estimator, states


def test_the_filter_follows_a_cell_going_bad(params):
    """bad_cell: r0 to x4 from 60 s to 120 s on a pack at 55 % of its capacity. The test flags it, R0 follows
    within 10 %, the charge within 0.01 and the capacity within 10 %; with the test off (an unreachable
    threshold) the capacity ratio leaves [0.2, 5] and the charge is off by more than 0.05. The rate R0 rises at
    is learnt within a third in the ramp (0.045 ohm over 60 s; the filter, which expects a rise to end, reads it
    low), and back to nil after it: the end of the rise
    flagged, the charge stays within 0.01 (it went 0.04 over with a rate held on)."""
    estimator, states = fly_bad_cell(params)
    assert estimator.battery.change.flags >= 2  # the ramp, and its end
    for t, (soc, soc_true, r0, r0_true, capacity_ratio, rate) in states.items():
        assert abs(soc - soc_true) < 0.01, t
        assert abs(r0 / r0_true - 1.0) < 0.1, t
        assert abs(capacity_ratio - 1.0) < 0.1, t
        assert abs(rate - (0.045 / 60.0 if 60.0 < t <= 120.0 else 0.0)) < 0.045 / 60.0 / 3.0, t
    _, blind = fly_bad_cell(params, threshold=1e6)
    assert any(not 0.2 < ratio < 5.0 or abs(soc - soc_true) > 0.05 for soc, soc_true, _, _, ratio, _ in blind.values())


def test_with_the_framework_the_bad_cell_flight_completes_without_a_diversion(params):
    """The false alarm this test was built against: the cloud predicted a hard landing in 99.8 % of its samples
    ten seconds into the ramp and diverted a flight that alone completes with more than 40 % left."""
    scenario = load_scenario("bad_cell")
    alone = fly_direct(scenario, params, scenario.seed, DirectConfig(cloud=False))
    assert alone["outcome"] == "completed" and alone["final_soc"] > 0.4
    framed = fly_direct(scenario, params, scenario.seed, DirectConfig(cloud=True))
    assert framed["outcome"] == "completed" and not framed["replans"]
    assert framed["final_soc"] == pytest.approx(alone["final_soc"], abs=1e-6)
    assert framed["max_risk"]["f_mfail"] < scenario.thresholds["tau_fail"]


def test_a_step_of_the_resistance_reopens_r0_alone(params):
    """r0 to x4 in one step at 60 s: its readings are gated out, and the filter reopens R0 alone, not the
    charge (reopening every state put the SoC 0.44 off the truth)."""
    scenario = dataclasses.replace(load_scenario("bad_cell"),
                                   faults=(Fault(60.0, "battery", -1, "r0", 4.0, 0.0),))
    estimator = Estimator(params, HealthRecord.new_vehicle(params),
                          EstimatorConfig(map_bounds=tuple(scenario.city.bounds)))
    flight = Flight(scenario, params, scenario.seed)
    trace = fly(flight, estimator, until=90.0)
    t = np.asarray(trace.battery_t)
    assert np.abs(np.asarray(trace.soc) - trace.soc_true)[t >= 60.0].max() < 0.02
    assert estimator.battery.spkf.reopened >= 1 and estimator.battery.change.flags >= 1
    assert abs(estimator.battery.r0_estimate[0] / flight.degradation.r0[0] - 1.0) < 0.1


def mission_1018():
    """Held-out mission 1018 of the campaign with its battery faults (uav_sim_node.citygen): a pack at 80 % of
    its rating charged to 17 %, its r0 ramping to x3.1 from 11 s over 52 s."""
    return parse_scenario(random_scenario(1018, battery_faults=True), "mission_1018")


def fly_mission_1018(params):
    """Mission 1018 flown alone: the estimator's SoC error at every battery reading from 10 s after the onset
    on (the change test flags at 4 s)."""
    scenario = mission_1018()
    flight = Flight(scenario, params, scenario.seed)
    trace = fly(flight, new_estimator(params, scenario))
    (fault,) = scenario.faults
    return (np.asarray(trace.soc) - np.asarray(trace.soc_true))[np.asarray(trace.battery_t) >= fault.time + 10.0]


def test_at_the_flag_the_fall_the_charge_took_goes_back_to_the_resistance(params, monkeypatch):
    """On 1018's ramp the charge took 0.019 of SoC in the 4 s before the flag (the OCV is steep near 15 %);
    filtered again from the change point at each flag, the estimate stays within 0.015 of the truth for the
    rest of the flight (0.011 as the rate falls behind before the next flag), where without it it ends 0.04
    under."""
    assert np.abs(fly_mission_1018(params)).max() < 0.015
    monkeypatch.setattr(BatteryFilter, "_refilter", lambda self, *reading: None)
    assert np.abs(fly_mission_1018(params)).max() > 0.03


def test_held_out_mission_1018_completes_with_the_framework(params):
    """The campaign's false alarm: the cloud predicted the landing under the floor (F_rul 0.83) and flew the
    roadmap to a landing spot, for a flight that alone completes above it."""
    scenario = mission_1018()
    alone = fly_direct(scenario, params, scenario.seed, DirectConfig(cloud=False))
    assert alone["outcome"] == "completed"
    framed = fly_direct(scenario, params, scenario.seed, DirectConfig(cloud=True))
    assert framed["outcome"] == "completed" and not framed["replans"]
    assert framed["max_risk"]["f_mfail"] < scenario.thresholds["tau_fail"]
