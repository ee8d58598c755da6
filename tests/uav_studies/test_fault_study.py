"""The fault study (uav_studies/fault_study.py, scripts/fault_study.py): the faulted vehicle against its
prediction from the first fault report."""
import numpy as np
import pytest

from cloud_planner_node.assessor import AssessorConfig
from cloud_planner_node.prediction import MEASURED_HEIGHT_HOLD, TRIM_TIME
from uav_studies import fault_study

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def motor_2_tripled(params):
    return fault_study.run_case(fault_study.FaultCase(1, 3.0, "early"), params, samples=300)


def test_the_fault_is_reported_soon_after_its_onset_and_the_pass_is_measured(motor_2_tripled):
    r = motor_2_tripled
    assert fault_study.ONSETS["early"] < r.reported_at < fault_study.ONSETS["early"] + 5.0
    assert r.records > 100 and 0.0 <= r.coverage <= 1.0
    assert r.offset_flown < -0.5 and r.clearance_flown < 1.5  # drifted right of the north leg, towards b2


def test_the_flown_path_stays_inside_the_band_predicted_at_the_report(motor_2_tripled):
    """The resistance re-estimated from the change on (estimator_node/motor_health.py): 40 % of the drift
    predicted before, when the estimate lagged the fault."""
    r = motor_2_tripled
    assert r.coverage >= 0.9
    assert r.offset_predicted == pytest.approx(r.offset_flown, abs=0.25)


def test_a_weakened_left_motor_is_predicted_as_it_flies_over_six_flight_seeds(params):
    """Motor 5 at x3 from 45 s. On the mission's own seed (2) the flight drifts 1.35 m left at the pass,
    against 1.76 m predicted, and 68 % of its records lie in the band: at the report its navigation
    estimate stood 1.03 m west of the truth (1.7 sd), and the vehicle, flying on it, holds that much right
    of the reference. That is the flight's draw, not the model's bias: over six flight seeds the predicted
    offset is the flights' mean, and the pooled records lie in the band."""
    case = fault_study.FaultCase(4, 3.0, "late")
    runs = [fault_study.run_case(case, params, samples=300, seed=seed) for seed in range(1, 7)]
    pooled = sum(r.coverage * r.records for r in runs) / sum(r.records for r in runs)
    predicted, flown = np.mean([r.offset_predicted for r in runs]), np.mean([r.offset_flown for r in runs])
    print(f"pooled coverage {pooled:.2f}; offset at the pass {predicted:+.2f} predicted, {flown:+.2f} flown "
          f"({min(r.offset_flown for r in runs):+.2f} to {max(r.offset_flown for r in runs):+.2f})")
    assert pooled >= 0.9
    assert predicted == pytest.approx(flown, abs=0.25)


def test_a_weak_motors_drift_is_predicted_from_the_height_held_and_the_integrals_it_needs(params):
    """Motor 8 at x3.5 from 45 s, flight seed 4, the worst flight of the pooled study (coverage 0.35).
    Samples started at the GPS-only height climb back to the reference, and with empty attitude integrals
    tilt away while they fill: both spend thrust the weak motor lacks, and the samples drift 50 % faster
    than the vehicle. Started at the height the vehicle holds, trimmed to the integrals its motors need,
    they cover it."""
    case = fault_study.FaultCase(7, 3.5, "late")
    held_trimmed = fault_study.run_case(case, params, samples=300, seed=4, assessor=AssessorConfig(
        height_hold_sd=MEASURED_HEIGHT_HOLD, trim_time=TRIM_TIME))
    bare = fault_study.run_case(case, params, samples=300, seed=4)  # the defaults: both off
    print(f"coverage {bare.coverage:.2f} -> {held_trimmed.coverage:.2f}; offset at the pass "
          f"{bare.offset_predicted:+.2f} -> {held_trimmed.offset_predicted:+.2f} predicted, "
          f"{held_trimmed.offset_flown:+.2f} flown")
    assert bare.coverage < 0.6 and held_trimmed.coverage >= 0.9
    bare_error = abs(bare.offset_predicted - bare.offset_flown)
    assert abs(held_trimmed.offset_predicted - held_trimmed.offset_flown) < bare_error - 0.5
