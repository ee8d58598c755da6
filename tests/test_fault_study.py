"""The fault study (uav_graph/fault_study.py, scripts/fault_study.py): the faulted vehicle against its
prediction from the first fault report."""
import pytest

from uav_graph import fault_study

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def motor_2_tripled(params):
    return fault_study.run_case(fault_study.FaultCase(1, 3.0, "early"), params, samples=300)


def test_the_fault_is_reported_soon_after_its_onset_and_the_pass_is_measured(motor_2_tripled):
    r = motor_2_tripled
    assert fault_study.ONSETS["early"] < r.reported_at < fault_study.ONSETS["early"] + 5.0
    assert r.records > 100 and 0.0 <= r.coverage <= 1.0
    assert r.offset_flown < -0.5 and r.offset_predicted < 0.0  # drifted right of the north leg, towards b2
    assert r.clearance_flown < r.clearance_predicted


@pytest.mark.xfail(strict=True, reason="the motor-fault drift is under-predicted (issue 17): motor 2 x3 from "
                                       "25 s, 67 % of the records inside the 95 % band, flown offset at b2 "
                                       "-1.22 m against -0.49 m predicted (300 samples)")
def test_the_flown_path_stays_inside_the_predicted_band(motor_2_tripled):
    assert motor_2_tripled.coverage >= 0.9
