"""The battery fault study's estimator track (uav_studies.battery_fault_study.track)."""
from __future__ import annotations

import numpy as np

from uav_studies.battery_fault_study import BatteryCase, track


def test_the_track_reads_the_estimator_against_the_truth_after_the_onset(params):
    """A late step of r0 to x2: 10 s on, the change test has reopened R0, which is within 10 % of the truth,
    the charge within 0.02, and the OCV gap is the OCV of the estimated charge less the true one's."""
    (point,) = track(BatteryCase("r0", "step", 2.0, "late"), params, after=(10.0,))
    assert point.after == 10.0
    assert abs(point.r0_ratio - 1.0) < 0.1 and abs(point.soc - point.soc_true) < 0.02
    ocv = params.battery.ocv
    assert point.ocv_gap == float(ocv(np.array(point.soc)) - ocv(np.array(point.soc_true)))
    assert 0.0 < point.capacity_sd < 0.2 and abs(point.capacity_ratio - 1.0) < 0.2
