"""The wind sweep (uav_studies/wind_sweep.py): the route held in a steady crosswind by the wind airframe, and
the standing offset the paper's tuning leaves."""
from __future__ import annotations

import pytest

from uav_model.airframe import DEFAULT_PARAMS, load_params
from uav_studies.wind_sweep import WindCase, run_case

pytestmark = pytest.mark.fast


def test_the_wind_airframe_holds_its_route_in_a_steady_crosswind_the_papers_tuning_does_not():
    wind = run_case(WindCase(8.0, "steady"), load_params(DEFAULT_PARAMS.with_name("tarot_t18_wind.yaml")))
    assert wind.cross_track_max < 0.3 and wind.landing_error < 1.0 and wind.outcome == "completed"
    paper = run_case(WindCase(8.0, "steady"), load_params())
    assert paper.cross_track_mean > 1.0  # the wind carried as a standing error
