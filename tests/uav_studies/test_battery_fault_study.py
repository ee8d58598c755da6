"""The battery fault study (uav_studies.battery_fault_study): the estimator's track, the health record a
previous mission writes, and a case predicted from it."""
from __future__ import annotations

import numpy as np

from estimator_node.estimator import EstimatorConfig
from uav_studies.battery_fault_study import (ONSETS, BatteryCase, healthy_pack, previous_mission_record, run_case,
                                             track)


def test_the_track_reads_the_estimator_against_the_truth_after_the_onset(params):
    """A late step of r0 to x2: 10 s on, the change test has reopened R0, which is within 10 % of the truth,
    the charge within 0.02, and the OCV gap is the OCV of the estimated charge less the true one's."""
    (point,) = track(BatteryCase("r0", "step", 2.0, "late"), params, after=(10.0,))
    assert point.after == 10.0
    assert abs(point.r0_ratio - 1.0) < 0.1 and abs(point.soc - point.soc_true) < 0.02
    ocv = params.battery.ocv
    assert point.ocv_gap == float(ocv(np.array(point.soc)) - ocv(np.array(point.soc_true)))
    assert 0.0 < point.capacity_sd < 0.2 and abs(point.capacity_ratio - 1.0) < 0.2


def test_the_held_out_sets_worst_healthy_pack_raises_no_flag(params):
    """Mission 1039, the held-out set's pack with the largest sum of falls (10.8 of the threshold's 15 over
    its 284 s; docs/battery_fault_study/healthy_1001-1200.csv): no flag, and the stands above are never
    watched, since its resistance never rises."""
    from estimator_node.battery_change import BatteryChangeConfig

    pack = healthy_pack(1039, params)
    assert pack.flags == 0 and pack.largest_rise_sum == 0.0
    assert 5.0 < pack.largest_sum < BatteryChangeConfig().threshold and pack.flight_time > 250.0


def test_the_held_out_sets_most_contradicted_record_is_not_set_aside(params):
    """Mission 1200, a pack at 73 % of its rating on a new vehicle's record (the rating, sd 10 %): of the
    held-out set's packs, the data contradict their record most on it (3.52 sds;
    docs/battery_fault_study/healthy_1001-1200.csv), and under the estimator's threshold the record stands."""
    pack = healthy_pack(1200, params)
    assert not pack.record_set_aside
    assert 3.0 < pack.largest_record_conflict < EstimatorConfig().record_conflict


def test_an_early_step_is_predicted_from_a_record_the_pack_contradicts_set_aside(params):
    """bad_cell's pack holds 55 % of its rating. A new vehicle's record (the rating, sd 10 %) trusted to the
    end still holds the capacity 9 % over it ten seconds after an early r0 step (flight seed 3): the samples'
    SoC band misses the flown charge. Set aside once the flight contradicts it, before the onset, the record
    no longer holds the estimate, and the flight is covered as it is from the record the pack's previous
    mission wrote."""
    record = previous_mission_record(params, 3)
    assert record.missions == 1 and abs(record.capacity / (0.55 * params.battery.capacity) - 1.0) < 0.02
    assert record.capacity_std < 0.03 * record.capacity
    case = BatteryCase("r0", "step", 2.0, "early")
    trusted = run_case(case, params, samples=200, seed=3, config=EstimatorConfig(record_conflict=0.0))
    assert np.isnan(trusted.record_set_aside_at)
    assert trusted.capacity_ratio > 1.05 and trusted.soc_coverage < 0.5
    aside = run_case(case, params, samples=200, seed=3)
    assert aside.record_set_aside_at < ONSETS["early"]
    previous = run_case(case, params, samples=200, seed=3, record=record)
    assert np.isnan(previous.record_set_aside_at)
    for result in (aside, previous):
        assert abs(result.capacity_ratio - 1.0) < 0.03 and result.soc_coverage > 0.9
        assert result.end_soc_low <= result.end_soc_flown <= result.end_soc_high
