"""The campaign (issue 6): the direct loop reproduces the graph's closed-loop outcomes, a campaign writes
a row per flight that reruns it, resumes where it stopped, and reports intervals that are right."""
from __future__ import annotations

import csv

import numpy as np
import pytest
from scipy import stats

from cloud_planner_node.assessor import AssessorConfig
from cloud_planner_node.planner import PlannerConfig
from uav_graph import campaign
from uav_graph.direct import DirectConfig, fly_direct
from uav_model.scenario import load_scenario


def test_wilson_interval_matches_its_closed_form():
    assert campaign.wilson(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    lo, hi = campaign.wilson(50, 100)
    assert lo == pytest.approx(0.4038, abs=1e-4) and hi == pytest.approx(0.5962, abs=1e-4)
    m, lo, hi = campaign.mean_interval(np.array([1.0, 2.0, 3.0, 4.0]))
    assert m == 2.5 and hi - m == pytest.approx(stats.t.ppf(0.975, 3) * np.std([1, 2, 3, 4], ddof=1) / 2)


def test_the_direct_loop_lands_the_low_battery_vehicle_early_and_without_the_cloud_late(params):
    """As the node graph does (tests/integration): PRM to west_plaza at 10 % charge (the paper's nearest
    spot), or, the vehicle alone, its onboard failsafe's return to mid_street with a few per cent left. The
    route policy flies the same: no waypoint beyond the climb is in reach above the floor."""
    sc = load_scenario("low_battery")
    on = fly_direct(sc, params, sc.seed, DirectConfig(assessor=AssessorConfig(samples=200),
                                                      planner=PlannerConfig(battery_policy="nearest")))
    off = fly_direct(sc, params, sc.seed, DirectConfig(cloud=False))
    assert on["outcome"] == "emergency_landed" and on["landing_spot"] == "west_plaza"
    (replan,) = on["replans"]
    assert replan["planner"] == "prm" and replan["accepted"] and replan["time"] < 10.0
    assert off["outcome"] == "emergency_landed" and off["landing_spot"] == "mid_street" and not off["replans"]
    assert off["final_soc"] < 0.05 < 0.1 < on["final_soc"] and off["sim_time_s"] > 2 * on["sim_time_s"]
    route = fly_direct(sc, params, sc.seed, DirectConfig(assessor=AssessorConfig(samples=200),
                                                         planner=PlannerConfig(battery_policy="route")))
    for key in ("outcome", "landing_spot", "final_soc", "route_progress", "min_obstacle_distance_m", "sim_time_s"):
        assert route[key] == on[key]


def test_a_campaign_writes_a_row_per_flight_and_resumes(tmp_path):
    rows = campaign.run(1, 7, tmp_path, workers=1, samples=30)
    assert sorted(r["framework"] for r in rows) == ["off", "on"]
    for r in rows:  # the row holds what reruns the flight alone
        assert load_scenario(r["scenario_file"]).name == "random_7" and int(r["mission_seed"]) == 7
        assert r["outcome"] in ("completed", "emergency_landed", "crashed", "timeout")
    # interrupted after the first flight: the second is flown again, the first is not
    table = tmp_path / "flights.csv"
    lines = table.read_text().splitlines()
    table.write_text("\n".join(lines[:2]) + "\n")
    again = campaign.run(1, 7, tmp_path, workers=1, samples=30)
    assert len(again) == 2 and {r["framework"] for r in again} == {"on", "off"}
    assert again[0] == next(csv.DictReader(lines[:2]))
    text = campaign.summarise(again)
    assert "collision or crash" in text and "(n = 1)" in text


def test_paired_losses_count_the_discordant_missions_and_test_them_exactly():
    rows = [{"mission_seed": s, "framework": fw, "crashed": int(c)}
            for s, (on, off) in enumerate([(0, 1)] * 6 + [(1, 0)] + [(1, 1)] * 3 + [(0, 0)] * 10)
            for fw, c in (("on", on), ("off", off))]
    only_on, only_off, p = campaign.paired_losses(rows)
    assert (only_on, only_off) == (1, 6)
    assert p == pytest.approx(2 * sum(stats.binom.pmf(k, 7, 0.5) for k in range(2)))  # two-sided, 1 of 7
