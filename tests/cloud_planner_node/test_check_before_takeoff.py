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


def test_nothing_is_predicted_on_the_pad_until_the_estimate_has_converged(params):
    """Each round predicts the vehicles it judges before it judges them (cloud_planner_node.fleet_planner): on
    the pad, retried every PAD_RETRY until the filter has converged, those predictions were thrown away (about
    40 of M = 500 per held-out flight, most of its compute). Now a round predicts none until then."""
    from cloud_planner_node.cloud import assemble
    from cloud_planner_node.fleet_planner import predict_here
    from cloud_planner_node.planner import PlannerConfig
    from cloud_planner_node.prm import Roadmap, RoadmapConfig
    from uav_direct.flown import flown_to

    sc = load_scenario("nominal")
    flight, _, early, wind, _, _ = flown_to(params, sc, 1.0)
    rounds: list[int] = []

    def counted(planners, requests):
        rounds.append(len(requests))
        return predict_here(planners, requests)

    roadmap = Roadmap.build(sc.city, RoadmapConfig(clearance=sc.thresholds["min_clearance"]))
    cloud = assemble(("uav1",), [sc.mission], params, dataclasses.replace(AssessorConfig(samples=20), risk_budget=0.05),
                     PlannerConfig(), roadmap, [1], predict_round=counted)
    (planner,) = cloud.planners
    planner.activate(flight.plan, flight.plan_start, 0.0)
    assert planner.unconverged_on_pad(early) > planner.config.pad_position_sd  # 1 s in: about 3 m
    (d,) = (f.decision for f in cloud.decide(1.0 + planner.config.input_delay, lambda i, t: early, [wind], [True]))
    assert d.assessment is None and "not yet assessed" in d.note and rounds == [0]
    converged = dataclasses.replace(early, position_cov=early.position_cov / 100.0)
    (d,) = (f.decision for f in cloud.decide(2.0, lambda i, t: converged, [wind], [True]))
    assert d.assessment is not None and d.clearance is not None and rounds == [0, 1]
