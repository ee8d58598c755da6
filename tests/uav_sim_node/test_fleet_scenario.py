"""Fleet files (uav_model.fleet): the shipped fleets load, a single-vehicle scenario is a fleet of one, and a
malformed fleet names the vehicle, the field and the value; the world's rule between vehicles."""
from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from uav_model.fleet import DEFAULT_NAME, hull_separation, load_fleet, parse_fleet
from uav_model.mission import SHIPPED
from uav_model.scenario import ScenarioError, load_scenario
from uav_sim_node.world import World, fleet_seeds

pytestmark = pytest.mark.fast
ROOT = Path(__file__).resolve().parents[2]
FLEETS = ("fleet_crossing", "fleet_head_on", "fleet_overtaking", "fleet10_random_7")


@pytest.mark.parametrize("name", FLEETS)
def test_shipped_fleets_load_with_every_route_clear_of_the_buildings(name):
    fleet = load_fleet(name)
    assert fleet.name == name and len(fleet) >= 2 and len(set(fleet.names)) == len(fleet)
    for scenario in fleet.scenarios:
        assert np.array_equal(scenario.city.rectangles, fleet.scenarios[0].city.rectangles)
        assert scenario.city.clearance(scenario.mission_waypoints()).min() > 2.0


def test_a_single_vehicle_scenario_is_a_fleet_of_one():
    fleet = load_fleet("motor_fault")
    assert fleet.names == (DEFAULT_NAME,) and fleet.single
    alone, single = fleet.scenarios[0], load_scenario("motor_fault")
    assert (alone.name, alone.seed, alone.faults, alone.source) == (single.name, single.seed, single.faults, single.source)
    assert np.array_equal(alone.waypoints, single.waypoints)
    assert fleet_seeds(fleet, None) == (2,) and fleet_seeds(fleet, 7) == (7,)


def test_each_vehicle_reads_the_shared_city_and_its_own_world():
    fleet = load_fleet("fleet_overtaking")
    slow, fast = fleet.scenarios
    assert slow.name == "fleet_overtaking/uav1" and slow.cruise_speed == 0.5 and fast.cruise_speed == 1.0
    assert len(slow.faults) == 1 and not fast.faults and slow.thresholds == fast.thresholds
    assert fleet_seeds(fleet, None) == (31, 32) and fleet_seeds(fleet, 100) == (100, 101)


def _crossing():
    return yaml.safe_load((SHIPPED / "fleet_crossing.yaml").read_text())


@pytest.mark.parametrize("mutate, where, value", [
    (lambda d: d["vehicles"][1].update(name="uav1"), "vehicles[1].name", "uav1"),
    (lambda d: d["vehicles"][0].update(name="UAV-1"), "vehicles[0].name", "UAV-1"),
    (lambda d: d["vehicles"][1]["mission"].update(cruise_speed=-1), "vehicles[1] (uav2)", "mission.cruise_speed"),
    (lambda d: d["vehicles"][1]["start"].update(xy=[20, 20]), "vehicles[1] (uav2)", "building 'sw'"),
    (lambda d: d["vehicles"][1].update(start={"xy": [5.5, 50.5]}, mission={"altitude": 10, "waypoints": [[95, 51]]}),
     "vehicles[1].start.xy", "overlaps uav1"),
    (lambda d: d["vehicles"][0].update(map={}), "vehicles[0]", "map"),
    (lambda d: d.update(seed=3), "'seed'", "belongs to each vehicle"),
    (lambda d: d.update(vehicles=[]), "vehicles", "0 vehicles"),
])
def test_a_malformed_fleet_names_the_vehicle_the_field_and_the_value(mutate, where, value):
    data = copy.deepcopy(_crossing())
    mutate(data)
    with pytest.raises(ScenarioError) as err:
        parse_fleet(data, "crossing.yaml")
    assert where in str(err.value) and value in str(err.value)


def test_make_scenario_writes_a_fleet_that_reads_back(tmp_path):
    out = tmp_path / "fleet.yaml"
    subprocess.run([sys.executable, str(ROOT / "scripts" / "make_scenario.py"), "--seed", "3", "--fleet", "4",
                    "--out", str(out)], check=True, capture_output=True)
    fleet = load_fleet(out)
    assert len(fleet) == 4 and len({tuple(s.start) for s in fleet.scenarios}) == 4
    assert len({tuple(s.waypoints[-1]) for s in fleet.scenarios}) == 4  # no two land on one goal
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "make_scenario.py"), "--seed", "3", "--fleet", "2",
                          "--healthy", "--out", str(out)], capture_output=True, text=True)
    assert bad.returncode == 2


def test_hulls_touch_at_twice_the_radius():
    a, b = np.array([0.0, 0.0, 10.0]), np.array([[1.7, 0.0, 10.0], [1.9, 0.0, 10.0]])
    assert np.allclose(hull_separation(a, b, 0.9, 0.9), [-0.1, 0.1])


def test_the_world_ends_both_flights_when_two_hulls_touch(params):
    fleet = load_fleet("fleet_head_on")
    world = World(fleet, params, fleet_seeds(fleet, None))
    for _ in range(200):
        for f in world.flights:
            f.step()
        assert world.separate() == []
    assert world.min_separation[0, 1] == pytest.approx(130.0 - 1.8, abs=0.5)
    world.flights[1].state.position[0] = world.flights[0].state.position[0] + [1.0, 0.0, 0.0]
    assert world.separate() == [(0, 1)]
    for f in world.flights:
        assert f.done and f.outcome.outcome == "crashed" and f.collided
        assert f.events[-1].kind == "collided" and "hulls -0.80 m apart" in f.events[-1].detail
    assert world.min_separation[0, 1] == pytest.approx(-0.8)


def test_a_fleet_read_from_the_text_a_job_carries_is_the_one_its_file_holds(tmp_path):
    text = (SHIPPED / "fleet_overtaking.yaml").read_text()
    carried = load_fleet("/elsewhere/fleet_overtaking.yaml", text=text)  # the path only names it
    read = load_fleet("fleet_overtaking")
    assert carried.names == read.names and carried.source == "/elsewhere/fleet_overtaking.yaml"
    assert [s.faults for s in carried.scenarios] == [s.faults for s in read.scenarios]
    with pytest.raises(ScenarioError, match="not valid YAML"):
        load_fleet("bad.yaml", text="name: [unclosed")
