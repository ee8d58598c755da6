"""Where a fleet's vehicles and nodes sit on the graph (uav_graph.run_config.Layout), and what the cloud reads of
a fleet file (uav_model.mission.load_fleet_missions: the missions, not the world)."""
from __future__ import annotations

from pathlib import Path

import pytest

from uav_graph.run_config import MissionConfig, node_parameters
from uav_model.fleet import load_fleet
from uav_model.mission import load_fleet_missions, load_mission

pytestmark = pytest.mark.fast


def test_a_fleet_puts_each_vehicle_in_its_namespace_and_one_simulator_and_cloud_in_the_root(tmp_path):
    fleet = load_fleet("fleet_crossing")
    params = node_parameters(MissionConfig("fleet_crossing", tmp_path), fleet, None)
    assert list(params) == ["/uav_sim", "/uav1/estimator", "/uav2/estimator", "/cloud_planner"]
    sim = params["/uav_sim"]["ros__parameters"]
    assert sim["lockstep_peers"] == ["/recorder", "/uav1/estimator", "/uav2/estimator", "/cloud_planner"]
    assert sim["seed"] == -1  # each vehicle's scenario seed
    for name in ("uav1", "uav2"):
        estimator = params[f"/{name}/estimator"]["ros__parameters"]
        assert estimator["frame_prefix"] == f"{name}/"
        assert Path(estimator["checkpoint"]) == tmp_path.resolve() / name / "estimator_checkpoint.json"
        assert estimator["health_record"] == ""  # a new vehicle
    records = node_parameters(MissionConfig("fleet_crossing", tmp_path, health_record=tmp_path / "fleet"), fleet, None)
    assert [records[f"/{n}/estimator"]["ros__parameters"]["health_record"] for n in ("uav1", "uav2")] == [
        str(tmp_path / "fleet" / "uav1.json"), str(tmp_path / "fleet" / "uav2.json")]  # one record per vehicle


def test_a_single_vehicle_keeps_its_namespace_and_the_contract_frames(tmp_path):
    params = node_parameters(MissionConfig("nominal", tmp_path, seed=4), load_fleet("nominal"), 4)
    assert list(params) == ["/uav1/uav_sim", "/uav1/estimator", "/uav1/cloud_planner"]
    assert params["/uav1/uav_sim"]["ros__parameters"]["seed"] == params["/uav1/cloud_planner"]["ros__parameters"]["seed"] == 4
    assert "frame_prefix" not in params["/uav1/estimator"]["ros__parameters"]
    assert Path(params["/uav1/estimator"]["ros__parameters"]["checkpoint"]).parent == tmp_path.resolve()


def test_the_cloud_reads_each_vehicles_mission_of_a_fleet_and_a_single_scenario_as_a_fleet_of_one():
    names, missions = load_fleet_missions("fleet_overtaking")
    fleet = load_fleet("fleet_overtaking")
    assert names == fleet.names and [m.waypoints.tolist() for m in missions] == [
        s.mission.waypoints.tolist() for s in fleet.scenarios]
    (name,), (mission,) = load_fleet_missions("motor_fault")
    assert name == "uav1" and mission.waypoints.tolist() == load_mission("motor_fault").waypoints.tolist()
