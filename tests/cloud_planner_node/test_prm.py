"""The probabilistic roadmap and the emergency-landing replan it drives (paper 5.4.2, 6.2)."""
from __future__ import annotations

import numpy as np
import pytest
import yaml
from uav_direct.flown import flown_to

from cloud_planner_node.battery_replan import replan_battery
from cloud_planner_node.prm import Roadmap, RoadmapConfig, segment_clear, shortcut
from uav_direct.flown import fly
from uav_model.city import City
from uav_model.route_progress import ROUTE_CORRIDOR
from uav_sim_node.citygen import random_scenario
from uav_model.trajectory import bspline_path

BOUNDS = np.array([0.0, 100.0, 0.0, 100.0])
WALL = City(np.array([[45.0, 55.0, 0.0, 80.0]]), np.array([30.0]), ("wall",), BOUNDS)   # a gap to the north
SEALED = City(np.array([[45.0, 55.0, 0.0, 100.0]]), np.array([30.0]), ("wall",), BOUNDS)  # no way across


@pytest.mark.fast
def test_a_path_is_found_around_the_wall_and_keeps_the_clearance():
    roadmap = Roadmap.build(WALL, RoadmapConfig(nodes=600, clearance=2.0))
    path = roadmap.shortest_path(np.array([20.0, 20.0]), np.array([80.0, 20.0]))
    assert path is not None and path[:, 1].max() > 80.0  # over the wall's end
    for a, b in zip(path[:-1], path[1:]):
        assert segment_clear(WALL, a, b, 2.0, 0.05)
    for i, j in list(roadmap.graph.edges)[:500]:
        assert segment_clear(WALL, roadmap.nodes[i], roadmap.nodes[j], 2.0, 0.05)
    short = shortcut(WALL, path, 2.0)
    assert len(short) <= len(path)
    curve = bspline_path(np.column_stack([short, np.full(len(short), 10.0)]), 2.0)
    assert WALL.distance(curve[:, :2]).min() >= 1.0  # the smoothed curve keeps dsafe


@pytest.mark.fast
def test_no_path_is_reported_when_free_space_does_not_connect():
    roadmap = Roadmap.build(SEALED, RoadmapConfig(nodes=600, clearance=2.0))
    assert roadmap.shortest_path(np.array([20.0, 20.0]), np.array([80.0, 20.0])) is None
    assert roadmap.shortest_path(np.array([20.0, 20.0]), np.array([20.0, 80.0])) is not None


@pytest.mark.fast
def test_the_roadmap_is_cached_on_disk(tmp_path):
    config = RoadmapConfig(nodes=300)
    first = Roadmap.cached(WALL, config, tmp_path)
    assert len(list(tmp_path.glob("*.npz"))) == 1
    again = Roadmap.cached(WALL, config, tmp_path)
    assert np.array_equal(first.nodes, again.nodes) and set(first.graph.edges) == set(again.graph.edges)


def test_low_battery_replans_to_the_nearest_reachable_spot_and_lands_above_cutoff(params):
    flight, estimator, belief, wind, assessor, plan = flown_to(params, "low_battery", 5.0)
    risky, _, _ = assessor.assess(belief, wind, plan, 1)
    assert risky.decision == 2 and risky.frul_max > 0.8
    roadmap = Roadmap.build(assessor.mission.city, RoadmapConfig())
    replan = replan_battery(assessor, roadmap, belief, wind, plan, flight.time + 0.05, 1, seed=3, policy="nearest")
    assert replan.spot == "west_plaza" and not replan.fallback and replan.candidates >= 2 and not replan.waypoints_kept
    assert replan.assessment.fc_max < 0.8 and replan.assessment.frul_max < 0.8
    flight.step()
    assert flight.accept(replan.plan).kind == "plan_accepted"
    fly(flight, estimator)
    o = flight.outcome
    assert o.outcome == "emergency_landed" and o.landing_spot == "west_plaza" and not o.collided
    assert flight.state.terminal_voltage[0] > params.battery.cutoff_voltage and o.final_soc > 0.05


def test_the_route_policy_flies_on_along_the_route_while_the_landing_keeps_the_soc_floor(params, tmp_path):
    """Campaign mission 1002: its pack cannot finish the route above the floor. The paper's policy lands at
    once; the route policy flies on through the route's first street before it diverts."""
    path = tmp_path / "random_1002.yaml"
    path.write_text(yaml.safe_dump(random_scenario(1002), sort_keys=False))
    flight, estimator, belief, wind, assessor, plan = flown_to(params, str(path), 5.0)
    roadmap = Roadmap.build(assessor.mission.city, RoadmapConfig())
    t_apply = flight.time + 0.05
    nearest = replan_battery(assessor, roadmap, belief, wind, plan, t_apply, 1, seed=3, policy="nearest")
    route = replan_battery(assessor, roadmap, belief, wind, plan, t_apply, 1, seed=3, policy="route",
                           plan=flight.plan)
    kept = route.waypoints_kept
    assert not nearest.waypoints_kept and kept >= 1 and route.candidates > nearest.candidates and not route.fallback
    ahead = flight.plan.waypoints[plan.trajectory.waypoint_times > t_apply - plan.t0]
    assert np.array_equal(route.plan.waypoints[1:1 + kept], ahead[:kept])  # the route first, then the diversion
    assert np.linalg.norm(ahead[kept - 1, :2] - flight.state.position[0, :2]) > ROUTE_CORRIDOR
    th = assessor.thresholds  # judged against the mission's own SoC floor, not only the pack's cut-off
    assert route.floor_risk < th.tau_safe and route.assessment.fc_max < th.tau_fail
    prediction = assessor.predictor.predict(belief, wind, [route.reference], 200, 4)  # other samples agree
    again = assessor.judge(prediction, route.reference, 0, th).frul_max
    assert abs(again - route.floor_risk) < 3 * np.sqrt(th.tau_safe * (1 - th.tau_safe) / 200)
    with pytest.raises(ValueError, match="battery policy must be one of"):
        replan_battery(assessor, roadmap, belief, wind, plan, t_apply, 1, seed=3, policy="furthest")
