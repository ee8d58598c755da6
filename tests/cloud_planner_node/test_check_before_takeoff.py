"""The check before take-off: under a risk budget the cloud assesses the mission on the pad, once the estimate
has converged, and clears it, sends a safer route (tests/cloud_planner_node/test_route_search.py), or holds the
vehicle on the pad: the flight is not flown (cloud_planner_node.planner.CloudPlanner)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

from cloud_planner_node.assessor import AssessorConfig
from uav_direct.loop import DirectConfig, fly_direct
from uav_model.scenario import load_scenario

DEAD_END = Path(__file__).parent / "scenarios" / "dead_end.yaml"


def budget(p: float) -> DirectConfig:
    return DirectConfig(assessor=dataclasses.replace(AssessorConfig(), risk_budget=p))


def test_a_mission_no_plan_flies_within_the_budget_is_held_on_the_pad_with_the_reason(params):
    sc = load_scenario(str(DEAD_END))
    s = fly_direct(sc, params, sc.seed, budget(0.01))
    assert s["outcome"] == "not_flown" and s["route_progress"] == 0.0 and s["final_soc"] > 0.99
    c = s["clearance"]
    assert not c["cleared"] and c["f_mfail"] > 0.1 and "over the risk budget 0.01" in c["reason"]
    assert c["time"] < 12.0 and not s["replans"]  # within the vehicle's wait, and no plan sent


def test_a_mission_within_the_budget_is_cleared_and_the_papers_profile_checks_nothing(params):
    sc = load_scenario("nominal")
    cleared = fly_direct(sc, params, sc.seed, budget(0.05))
    c = cleared["clearance"]
    assert c["cleared"] and c["f_mfail"] <= 0.05 and c["reason"] is None
    assert cleared["outcome"] == "completed" and not cleared["replans"]
    paper = fly_direct(sc, params, sc.seed)
    assert paper["clearance"] is None and paper["outcome"] == "completed"
    assert paper["first_assessment"]["time"] >= 5.0  # no assessment on the pad
