"""The risk budget: the acceptable probability of losing the vehicle over the rest of the flight (f_mfail,
eq 16), set by the cloud's risk_budget parameter or the scenario's threshold of that name; under it the
cloud replans above the budget and searches for plans at or under it, in place of the paper's tau_fail and
tau_safe."""
from __future__ import annotations

import dataclasses

import pytest
import yaml

from cloud_planner_node.assessor import AssessorConfig, thresholds_of
from uav_model.mission import SHIPPED, ScenarioError, parse_mission


def _mission(**thresholds):
    data = yaml.safe_load((SHIPPED / "motor_fault.yaml").read_text())
    data["thresholds"] = thresholds
    return parse_mission(data, "motor_fault")


@pytest.mark.fast
def test_the_budget_takes_the_place_of_the_papers_thresholds(params):
    paper = thresholds_of(_mission().thresholds, params, AssessorConfig())
    assert (paper.tau_fail, paper.tau_safe) == (0.8, 0.6)  # no budget: the paper's profile
    scenario = thresholds_of(_mission(risk_budget=0.05).thresholds, params, AssessorConfig())
    assert (scenario.tau_fail, scenario.tau_safe) == (0.05, 0.05)
    cloud = thresholds_of(_mission(risk_budget=0.05).thresholds, params, AssessorConfig(risk_budget=0.01))
    assert (cloud.tau_fail, cloud.tau_safe) == (0.01, 0.01)  # the cloud's parameter before the scenario's
    assert cloud.soc_floor == paper.soc_floor and cloud.dsafe == paper.dsafe


@pytest.mark.fast
def test_a_budget_that_is_no_probability_names_the_field():
    with pytest.raises(ScenarioError, match=r"thresholds.risk_budget' must be in \[0.0, 1.0\], got 1.5"):
        _mission(risk_budget=1.5)


def test_under_a_budget_of_005_motor_fault_is_replanned_before_its_fault(params):
    """The tight pass by b2 is predicted at 0.36 from the first assessment on, before the fault (25 s): under
    the paper's tau_fail 0.8 the cloud waits for the fault; under a budget of 0.05 it takes, on the pad, a way
    to the goal west of b1 (the route search), and after the fault a DE replan keeps that way within the budget."""
    from uav_direct.loop import DirectConfig, fly_direct
    from uav_model.scenario import load_scenario

    sc = load_scenario("motor_fault")
    s = fly_direct(sc, params, sc.seed, DirectConfig(assessor=dataclasses.replace(AssessorConfig(), risk_budget=0.05)))
    first, *after = s["replans"]
    assert first["time"] < 10.0 and first["risk_before"] > 0.3 and first["risk_after"] <= 0.05 and first["accepted"]
    assert first["planner"] == "route" and s["clearance"] is None  # the route is the answer on the pad
    assert after and all(r["time"] > 25.0 and r["risk_after"] <= 0.05 and r["accepted"] for r in after)
    assert s["outcome"] == "completed" and not s["collided"] and s["min_obstacle_distance_m"] > 3.0
