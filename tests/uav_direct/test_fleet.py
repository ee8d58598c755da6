"""A fleet in one city (uav_direct.loop.fly_fleet): without the cloud the crossing and the head-on flights
collide; with it the vehicle that gives way replans around the other, and no two come closer than dsafe."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from cloud_planner_node.assessor import AssessorConfig
from uav_direct.loop import DirectConfig, fly_fleet
from uav_model.fleet import load_fleet
from uav_sim_node.world import fleet_seeds

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


@pytest.mark.parametrize("name", ["fleet_crossing", "fleet_head_on"])
def test_two_vehicles_alone_collide(name, params):
    fleet = load_fleet(name)
    off = fly_fleet(fleet, params, fleet_seeds(fleet, None), DirectConfig(cloud=False))
    assert off["vehicle_collisions"] == 1 and off["min_separation_m"] < 0.0
    assert all(v["collided"] and v["outcome"] == "crashed" for v in off["vehicles"].values())


def test_with_the_cloud_the_head_on_pair_keeps_dsafe(params):
    """The vehicle without the right of way replans around the other (the crossing with the cloud flies
    through the node graph: tests/integration/test_fleet_graph.py)."""
    fleet = load_fleet("fleet_head_on")
    dsafe = fleet.scenarios[0].thresholds["dsafe"]
    on = fly_fleet(fleet, params, fleet_seeds(fleet, None), DirectConfig(assessor=AssessorConfig(samples=100)))
    assert on["vehicle_collisions"] == 0 and on["min_separation_m"] > dsafe
    first, second = on["vehicles"]["uav1"], on["vehicles"]["uav2"]
    assert not first["replans"]  # uav1 has the right of way and holds its course
    (replan,) = second["replans"]
    assert replan["planner"] == "de" and replan["accepted"] and replan["risk_before"] > 0.8 > 0.05 > replan["risk_after"]
    assert first["outcome"] == second["outcome"] == "completed"


def test_run_mission_direct_flies_a_fleet_and_writes_a_summary_per_vehicle(tmp_path):
    out = tmp_path / "run"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_mission.py"), "--scenario", "fleet_head_on",
                           "--out", str(out), "--no-cloud", "--direct"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    fleet = json.loads((out / "summary.json").read_text())
    assert fleet["vehicle_collisions"] == 1 and set(fleet["vehicles"]) == {"uav1", "uav2"}
    for name in ("uav1", "uav2"):
        assert json.loads((out / name / "summary.json").read_text()) == fleet["vehicles"][name]
    assert json.loads(done.stdout)["vehicles"]["uav2"]["outcome"] == "crashed"
    refused = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_mission.py"), "--scenario", "fleet_head_on",
                              "--out", str(out), "--direct", "--in-process"], capture_output=True, text=True,
                             timeout=600)
    assert refused.returncode == 2 and refused.stderr.count("\n") == 1 and "--in-process" in refused.stderr



def test_a_vehicle_at_rest_on_the_goal_sends_the_one_still_flying_to_a_landing_spot(params):
    fleet = load_fleet("fleet_goal_taken")
    off = fly_fleet(fleet, params, fleet_seeds(fleet, None), DirectConfig(cloud=False))
    assert off["vehicles"]["uav1"]["outcome"] == "completed" and off["vehicles"]["uav2"]["collided"]
    on = fly_fleet(fleet, params, fleet_seeds(fleet, None), DirectConfig(assessor=AssessorConfig(samples=100)))
    first, second = on["vehicles"]["uav1"], on["vehicles"]["uav2"]
    assert on["vehicle_collisions"] == 0 and on["min_separation_m"] > 10.0
    assert first["outcome"] == "completed" and not first["replans"]  # at rest on its goal, it holds
    (replan,) = second["replans"]  # no DE: no waypoint moves the vehicle at rest off the goal
    assert replan["planner"] == "prm" and replan["accepted"] and replan["risk_before"] > 0.8 > 0.05 > replan["risk_after"]
    assert second["outcome"] == "emergency_landed" and second["landing_spot"] is not None
