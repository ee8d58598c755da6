"""The prediction's width against the flights (uav_studies.navigation_spread): from the pad the variance of
the moment, held, is more than twice what the filter holds half a minute later, which the converging law
follows; the filter's sd is its error's spread."""
from __future__ import annotations

import numpy as np
import pytest

from cloud_planner_node.prediction import MEASURED_NAVIGATION_FLOOR
from uav_studies.navigation_spread import spread, table
from uav_model.scenario import load_scenario

pytestmark = pytest.mark.slow


def test_from_the_pad_the_held_variance_is_too_wide_and_the_converging_one_is_not(params):
    floor = MEASURED_NAVIGATION_FLOOR
    rows = spread(load_scenario("nominal"), params, [1, 2, 3, 4], 5.0, np.array([30.0, 60.0]), 100, floor)
    print(table(rows, floor))
    assert [r.t for r in rows] == [30.0, 60.0] and all(r.flights == 4 for r in rows)
    for r in rows:
        assert r.held_sd > 2.0 * r.floor_sd          # 1.5 m held against 0.6 m
        assert 0.5 < r.filter_sd < 0.8 and r.floor_sd == pytest.approx(floor, abs=0.1)
        assert 0.5 < r.error_sd / r.filter_sd < 1.5  # the filter is consistent with its error
