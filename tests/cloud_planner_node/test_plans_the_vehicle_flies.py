"""Every plan the cloud sends passes the vehicle's own validation (uav_model.route_rules and the battery
failsafe's uav_model.failsafe.failsafe_refusal): the DE keeps the route rules as a constraint of its search,
the roadmap drops a diversion that breaks them, and the planner holds back whatever plan, of any replanner,
the vehicle would refuse."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cloud_planner_node.assessor import AssessorConfig, MissionAssessor
from cloud_planner_node.planner import CloudPlanner, PlannerConfig
from cloud_planner_node.prm import Roadmap, RoadmapConfig
from uav_direct.flown import flown_to
from uav_direct.loop import DirectConfig, fly_direct
from uav_model.city import City
from uav_model.failsafe import failsafe_refusal, latched_tier
from uav_model.flight_rules import TIER_LAND, TIER_RETURN
from uav_model.plan import emergency_landing
from uav_model.route_rules import clearance_shortfall, route_error
from uav_model.scenario import load_scenario, parse_scenario
from uav_sim_node.citygen import random_scenario
from uav_studies.campaign import with_tau_fail

NARROW_STREET = Path(__file__).parent / "scenarios" / "narrow_street.yaml"


@pytest.mark.fast
def test_the_shortfall_grades_what_the_clearance_rules_refuse():
    city = City(np.array([[0.0, 10.0, 0.0, 10.0]]), np.array([20.0]), ("b",), np.array([-50.0, 50.0, -50.0, 50.0]))
    clear = [[-5.0, -5.0, 5.0], [-5.0, 15.0, 5.0]]
    corner = [[-5.0, 5.0, 5.0], [5.0, 15.0, 5.0]]  # the leg cuts the block's corner at (0, 10)
    deep = [[-5.0, 5.0, 5.0], [5.0, 5.0, 5.0]]     # the leg runs through the block
    assert route_error(clear, 1.0, city, 0.9) is None and clearance_shortfall(clear, city, 0.9) == 0.0
    assert route_error(corner, 1.0, city, 0.9)[0] == "legs[0]"
    assert 0.0 < clearance_shortfall(corner, city, 0.9) < clearance_shortfall(deep, city, 0.9)
    assert clearance_shortfall([[5.0, 5.0, 5.0]], city, 0.9) == pytest.approx(0.9)  # a waypoint inside: all of it


def test_the_narrow_streets_de_plans_are_flown_and_save_the_vehicle(params):
    """The DE's plans once cut b_mid's corner and were refused until the crash; now each is taken over."""
    scenario = load_scenario(NARROW_STREET)
    off = fly_direct(scenario, params, 1, DirectConfig(cloud=False))
    on = fly_direct(scenario, params, 1, DirectConfig(cloud=True))
    assert off["outcome"] == "crashed"
    assert on["replans"] and all(r["planner"] == "de" and r["accepted"] for r in on["replans"])
    assert on["outcome"] == "completed" and not on["collided"] and on["unflyable_replans"] == 0


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 10**6), motor=st.integers(1, 8), factor=st.floats(2.0, 3.5),
       onset=st.floats(5.0, 40.0), after=st.floats(2.0, 15.0), tau_fail=st.sampled_from([0.01, 0.03, 0.1, 0.3]),
       healthy=st.booleans())
def test_no_plan_the_cloud_sends_is_refused_in_generated_cities(params, seed, motor, factor, onset, after, tau_fail,
                                                                healthy):
    """A generated city and route (uav_sim_node.citygen: a narrow pass in half of them; a worn, short pack
    unless ``healthy``, which asks for the roadmap more than the DE), a motor fault of any size, motor and
    onset, flown ``after`` seconds past it, and thresholds low enough that the cloud replans: whatever it
    sends there, the vehicle's own check (Flight.validate) accepts."""
    data = random_scenario(seed, healthy=healthy) | {"faults": [
        {"time": onset, "component": "motor", "motor": motor, "parameter": "resistance", "factor": factor,
         "kind": "step"}]}
    scenario = with_tau_fail(parse_scenario(data, f"random_{seed}"), tau_fail)
    flight, _, belief, wind, _, _ = flown_to(params, scenario, onset + after, seed)
    if flight.outcome is not None:
        return  # it came down before
    roadmap = Roadmap.build(scenario.city, RoadmapConfig(clearance=scenario.thresholds["min_clearance"]))
    planner = CloudPlanner(MissionAssessor(scenario.mission, params, AssessorConfig(samples=100)), roadmap,
                           PlannerConfig(seed=seed))
    planner.activate(flight.plan, flight.plan_start, flight.time)
    decision = planner.decide(belief, wind, flight.time)
    if decision.replanned is not None:
        assert flight.validate(decision.replanned.plan) == ("", "")


@pytest.mark.parametrize("tier, latched", [(TIER_RETURN, True), (TIER_LAND, True), (TIER_LAND, False)])
def test_no_plan_is_sent_that_the_latched_battery_failsafe_refuses(params, tier, latched):
    """Held-out mission 1180 once had a landing plan refused: the cloud decided on an estimate whose onboard
    charge had reached the land tier, and later on one whose charge reached it before the plan's take-over.
    At the return tier the cloud sends only an emergency landing; at the land tier, latched or latched by the
    take-over (``latched`` False: the charge, onboard and estimated, 1e-4 above it, under a second of
    hover), nothing, since the vehicle lands where it is."""
    fs = params.failsafe
    soc = {TIER_RETURN: (fs.return_soc + fs.land_soc) / 2, TIER_LAND: fs.land_soc / 2}[tier] if latched \
        else fs.land_soc + 1e-4
    scenario = with_tau_fail(load_scenario("low_battery"), 0.1)
    flight, _, belief, wind, _, _ = flown_to(params, scenario, 30.0, 1)
    assert latched_tier(soc, fs) == (tier if latched else TIER_RETURN)
    roadmap = Roadmap.build(scenario.city, RoadmapConfig(clearance=scenario.thresholds["min_clearance"]))
    planner = CloudPlanner(MissionAssessor(scenario.mission, params, AssessorConfig(samples=100)), roadmap)
    planner.activate(flight.plan, flight.plan_start, flight.time)
    belief = dataclasses.replace(belief, onboard_soc=soc) if latched else \
        dataclasses.replace(belief, onboard_soc=soc, soc=soc)  # landing in place below the floor: a battery risk
    decision = planner.decide(belief, wind, flight.time)
    assert decision.assessment.decision  # the low charge asks for a replan
    if tier == TIER_LAND:
        assert decision.replanned is None and "failsafe lands" in decision.note
    else:
        plan = decision.replanned.plan
        assert emergency_landing(plan) and failsafe_refusal(tier, plan) is None
    assert planner.unflyable == 0
