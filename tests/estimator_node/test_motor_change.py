"""The motor change test (estimator_node/motor_change.py): a winding fault reported on its first ESC sample,
a healthy motor and one under the fault threshold never."""
from __future__ import annotations

import numpy as np
import pytest

from estimator_node.motor_change import MotorChange
from estimator_node.motor_health import MotorHealthConfig
from uav_studies.fault_report import report_delay
from uav_studies.fault_study import FaultCase

pytestmark = pytest.mark.fast
HOVER = (12.0, 8.74, 364.4)  # motor voltage [V], current [A], speed [rad/s] in hover (docs/vehicle.md)


def samples(params, factor: float, n: int, rng) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """n ESC samples of 8 motors in hover, motor 1's resistance times ``factor``, with the ESC's noise."""
    m, s = params.motors, params.sensors
    r = np.full(8, m.resistance)
    r[0] *= factor
    w = np.full((n, 8), HOVER[2])
    i = np.full((n, 8), HOVER[1])
    v = r * i + m.back_emf * w
    return v, i + rng.normal(0, s.esc_current_noise, i.shape), w + rng.normal(0, s.esc_speed_noise, w.shape)


def change(params) -> MotorChange:
    s = params.sensors
    return MotorChange(params.motors, np.full(8, params.motors.resistance), 0.2, s.esc_current_noise,
                       s.esc_speed_noise, 0.005, 20.0)


@pytest.mark.parametrize("factor, flagged", [(1.0, False), (1.15, False), (1.25, True), (1.5, True)])
def test_a_departure_over_the_fault_threshold_is_flagged_and_none_under_it(params, factor, flagged):
    test, rng = change(params), np.random.default_rng(3)
    v, i, w = samples(params, factor, 20000, rng)  # 1000 s at 20 Hz
    first = next((k for k in range(len(v)) if test.update(v[k], i[k], w[k], np.ones(8, dtype=bool)).any()), None)
    assert (first is not None) == flagged
    assert not test.flagged[1:].any()
    if factor >= 1.5:
        assert first == 0  # on its first sample


def test_samples_where_the_relation_does_not_hold_are_left_out(params):
    test, rng = change(params), np.random.default_rng(4)
    v, i, w = samples(params, 3.0, 10, rng)
    for k in range(10):
        test.update(v[k], i[k], w[k], np.zeros(8, dtype=bool))
    assert not test.flagged.any() and not test.sum.any()


def test_the_estimator_reports_a_fault_within_a_fraction_of_a_second_the_regression_in_two(params):
    case = FaultCase(1, 1.5, "early")
    fast = report_delay(case, params, 1, "change test")
    slow = report_delay(case, params, 1, "regression")
    assert fast.motor_right and fast.delay < 0.2  # the flag on the first sample, the estimate two later
    assert slow.motor_right and 1.5 < slow.delay < 3.0


def test_the_change_test_is_off_by_default_and_at_a_threshold_of_0(params):
    test, rng = change(params), np.random.default_rng(5)
    off = MotorChange(params.motors, test.reference, 0.2, test.current_noise, test.speed_noise, 0.005, 0.0)
    v, i, w = samples(params, 3.0, 5, rng)
    assert not any(off.update(v[k], i[k], w[k], np.ones(8, dtype=bool)).any() for k in range(5))
    assert MotorHealthConfig().change_threshold == 0.0
