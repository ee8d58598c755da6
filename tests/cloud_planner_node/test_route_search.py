"""The route search: other ways to the goal through the city's free space, scored as every plan is, which a
risk budget may choose where the DE cannot leave its street (cloud_planner_node.route_search)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from cloud_planner_node.assessor import AssessorConfig, MissionAssessor
from cloud_planner_node.prm import Roadmap, RoadmapConfig, segment_clear
from cloud_planner_node.replanners import REPLANNERS, Replanned, ReplanRequest
from cloud_planner_node.risk import CONTINUE, REPLAN_COLLISION
from cloud_planner_node.route_search import search_routes
from uav_model.city import City
from uav_model.plan import REASON_ROUTE

TWO_STREETS = Path(__file__).parent / "scenarios" / "two_streets.yaml"
EAST_STREET = (66.0, 82.0)  # between b_mid and b_east
BOUNDS = np.array([0.0, 100.0, 0.0, 100.0])
GAPS = City(np.array([[45.0, 55.0, 20.0, 80.0]]), np.array([30.0]), ("wall",), BOUNDS)  # a way round each end


@pytest.mark.fast
def test_the_alternatives_are_distinct_and_the_first_is_the_shortest():
    roadmap = Roadmap.build(GAPS, RoadmapConfig(nodes=800))
    start, goal = np.array([20.0, 40.0]), np.array([80.0, 40.0])
    paths = roadmap.alternative_paths(start, goal, 3, penalty=2.0, width=4.0)
    assert len(paths) >= 2
    assert np.array_equal(paths[0], roadmap.shortest_path(start, goal))
    assert paths[0][:, 1].min() < 20.0  # the shortest goes round the nearer, southern end
    assert any(p[:, 1].max() > 80.0 for p in paths[1:])  # another goes round the northern one
    for path in paths:
        assert all(segment_clear(GAPS, a, b, 2.0, 0.05) for a, b in zip(path[:-1], path[1:]))


@pytest.fixture(scope="module")
def two_streets(params):
    """two_streets flown to 5 s, on the climb: the first assessment's belief."""
    from uav_direct.flown import flown_to

    flight, _, belief, wind, _, plan = flown_to(params, str(TWO_STREETS), 5.0)
    return flight, belief, wind, plan


def test_the_search_finds_the_wide_street_which_the_budget_prefers_and_the_paper_profile_does_not(params, two_streets):
    flight, belief, wind, plan = two_streets
    paper = MissionAssessor(flight.scenario.mission, params)
    budget = MissionAssessor(flight.scenario.mission, params, AssessorConfig(risk_budget=0.01))
    seen_by_paper, _, _ = paper.assess(belief, wind, plan, 1)
    risky, _, _ = budget.assess(belief, wind, plan, 1)
    assert 0.1 < risky.f_mfail < 0.8  # the 1.6 m pass: well over 0.01, far under tau_fail
    assert seen_by_paper.decision == CONTINUE and risky.decision == REPLAN_COLLISION
    roadmap = Roadmap.build(budget.mission.city, RoadmapConfig())
    t_apply = belief.t + 1.0
    routes = search_routes(budget, roadmap, belief, wind, plan, flight.plan, risky, t_apply, 1, seed=2)
    east = [r for r in routes if ((r.plan.waypoints[:, 0] > EAST_STREET[0]) & (r.plan.waypoints[:, 0] < EAST_STREET[1])).any()]
    assert east and min(r.assessment.f_mfail for r in east) <= 0.01
    for r in east:  # the detour: 29 m east and back, flown to its end
        assert r.cost.length > 150.0 and r.cost.flight_time > r.cost.length / flight.plan.cruise_speed
    for r in routes:
        assert budget.refusal(r.plan.waypoints, r.plan.cruise_speed) is None
        assert np.allclose(r.plan.waypoints[-1], flight.plan.waypoints[-1]) and r.plan.ends_with_landing
    request = ReplanRequest(budget, roadmap, belief, wind, plan, flight.plan, risky, t_apply, 1, 7)
    chosen = REPLANNERS["paper"](request)
    assert isinstance(chosen, Replanned) and chosen.plan.reason == REASON_ROUTE
    assert chosen.assessment.f_mfail <= 0.01 and {s["planner"] for s in chosen.scored} == {"route"}


def test_under_a_budget_of_001_the_vehicle_flies_the_other_street_to_its_goal(params):
    """End to end, in the direct loop: the paper's profile flies the pass (0.93 m from b_jut), the budget
    the wide street, and both complete; the summary holds the chosen plan's cost and what was scored."""
    from uav_direct.loop import DirectConfig, fly_direct
    from uav_model.scenario import load_scenario

    sc = load_scenario(str(TWO_STREETS))
    paper = fly_direct(sc, params, sc.seed)
    assert paper["outcome"] == "completed" and not paper["replans"] and paper["min_obstacle_distance_m"] < 1.5
    s = fly_direct(sc, params, sc.seed, DirectConfig(assessor=dataclasses.replace(AssessorConfig(), risk_budget=0.01)))
    (route,) = [r for r in s["replans"] if r["accepted"]]
    assert route["reason"] == "route" and route["risk_after"] <= 0.01 and route["time"] < 10.0
    assert route["cost"]["length_m"] > 150.0 and 0.0 < route["cost"]["final_soc"] < 1.0
    assert route["scored"] and all(x["planner"] == "route" for x in route["scored"])
    assert s["outcome"] == "completed" and s["min_obstacle_distance_m"] > 4.0
