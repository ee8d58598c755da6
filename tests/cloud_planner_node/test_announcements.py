"""The vehicle repeats the announcement of its active plan (uav_interfaces.contract.ANNOUNCE_RATE), so that a
lossy link cannot leave the cloud assessing a plan no longer flown: to the planner a repeat is no news, and
a plan taken over under the same id (the onboard failsafe's) is."""
from __future__ import annotations

import dataclasses

import pytest

from cloud_planner_node.assessor import AssessorConfig, MissionAssessor
from cloud_planner_node.planner import CloudPlanner, PlannerConfig
from cloud_planner_node.prm import Roadmap, RoadmapConfig
from uav_model.plan import REASON_FAILSAFE, REASON_INITIAL, Plan
from uav_model.scenario import load_scenario

pytestmark = pytest.mark.fast


@pytest.fixture(scope="module")
def planner(params):
    sc = load_scenario("nominal")
    roadmap = Roadmap.build(sc.city, RoadmapConfig(clearance=sc.thresholds["min_clearance"]))
    return sc, CloudPlanner(MissionAssessor(sc.mission, params, AssessorConfig(samples=10)), roadmap,
                            PlannerConfig(period=5.0))


def test_a_repeated_announcement_changes_nothing_and_a_new_plan_under_the_same_id_does(planner):
    sc, p = planner
    plan = Plan(0, REASON_INITIAL, "scenario", sc.mission_waypoints(), sc.cruise_speed, True)
    p.activate(plan, 0.0, 0.0)
    assert p.due(p.config.input_delay) == 0.0 and p.next_due == 5.0  # the first assessment, the next 5 s on
    reference = p.plan
    assert not p.activate(plan, 0.0, 3.0)  # the repeat at 3 s: the assessment stays due at 5 s
    assert p.plan is reference and p.next_due == 5.0
    failsafe = dataclasses.replace(plan, reason=REASON_FAILSAFE, waypoints=plan.waypoints[:2])
    assert p.activate(failsafe, 3.0, 3.0)  # the onboard failsafe took over under plan 0's id: assessed at once
    assert p.active_plan is failsafe and p.plan.t0 == 3.0 and p.next_due == 3.0
