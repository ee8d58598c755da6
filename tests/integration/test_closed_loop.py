"""The closed loop of paper 6: the cloud replans and the vehicle flies the new plan."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from uav_graph import hosts
from uav_bags.bag import read_messages
from uav_graph.hosts import HostPair
from uav_model.scenario import load_scenario

pytestmark = [pytest.mark.ros, pytest.mark.mission]
ROOT = Path(__file__).resolve().parents[2]


def run_as_processes(scenario: str, out: Path, domain_id: int, *extra: str) -> dict:
    """``scripts/run_mission.py`` (simulator, estimator and cloud as separate processes); its summary.json."""
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_mission.py"), "--scenario", scenario,
                           "--out", str(out), "--domain-id", str(domain_id), "--no-plots", *extra],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return json.loads((out / "summary.json").read_text())


def test_motor_fault_is_replanned_by_de_and_completes_as_separate_processes(tmp_path, domain_id):
    """Fig. 10-12: after the fault the DE replan brings the predicted risk under tau_safe, the vehicle flies
    it without collision to the goal, and every later assessment stays under tau_fail."""
    out = tmp_path / "motor_fault"
    summary = run_as_processes("motor_fault", out, domain_id)
    assert summary["outcome"] == "completed" and not summary["collided"]
    assert summary["min_obstacle_distance_m"] > 1.0 and summary["landing_spot"] == "north_park"
    (replan,) = summary["replans"]
    assert replan["accepted"] and replan["reason"] == "collision_risk" and replan["planner"] == "de"
    assert 25.0 < replan["time"] < 40.0 and replan["risk_before"] > 0.8 and replan["risk_after"] < 0.6
    risk = read_messages(out / "bag", ["/uav1/risk"])["/uav1/risk"]
    after = [m.f_mfail for m in risk if m.plan_id == 1]
    assert len(after) > 10 and max(after) < 0.8


def test_low_battery_lands_at_the_nearest_reachable_spot_above_cutoff(low_battery_in_process, tmp_path, domain_id):
    """Fig. 14: F_rul above tau_fail right after take-off; the PRM plan to west_plaza lands with charge left."""
    flown, summary = low_battery_in_process
    assert summary["outcome"] == "emergency_landed" and summary["landing_spot"] == "west_plaza"
    assert not summary["collided"] and summary["final_soc"] > 0.05
    first = summary["replan_decisions"][0]  # the first assessment already sees the battery fail
    assert first["cause"] == "battery" and first["time"] < 15.0 and first["frul_max"] > 0.8
    sc = load_scenario("low_battery")
    spot = min(np.linalg.norm(s.xy - sc.start) for s in sc.landing_spots)
    assert spot / sc.cruise_speed + 2 * sc.altitude < first["t_avail"]  # reachable before the 10 % floor
    (replan,) = summary["replans"]
    assert replan["accepted"] and replan["reason"] == "battery_risk" and replan["planner"] == "prm"
    assert replan["time"] < 15.0 and replan["risk_before"] > 0.8 and replan["risk_after"] < 0.8
    truth = read_messages(flown / "bag", ["/uav1/truth/state"])["/uav1/truth/state"]
    assert min(m.soc for m in truth) > 0.05
    volts = read_messages(flown / "bag", ["/uav1/battery"])["/uav1/battery"]
    assert np.min([m.voltage for m in volts]) > 17.01
    # the same closed loop with the vehicle and the cloud on two hosts joined by a link gives the same flight
    two_host = not hosts.available()  # (needs root; else as separate processes on one host)
    again = run_as_processes("low_battery", tmp_path / "processes", domain_id, *["--two-host"] * two_host)
    if two_host:
        link = again["two_host"]
        vehicle, cloud = (link[h.name] for h in HostPair.for_domain(domain_id).hosts)
        assert vehicle["tx_bytes"] == cloud["rx_bytes"] > 1e6 and cloud["tx_bytes"] > 1e5
    for run in (summary, again):
        for key in ("wall_time_s", "work_s", "recorded_messages", "published_messages", "taken_messages", "processes",
                    "two_host"):
            run.pop(key)
        for item in run["replans"] + run["replan_decisions"]:
            for key in ("compute_s", "over_budget"):  # wall time: the machine's, not the flight's
                item.pop(key, None)
    assert again == summary


def test_under_a_budget_the_graph_holds_on_the_pad_a_mission_no_plan_flies_within_it(tmp_path, domain_id):
    """The check before take-off over DDS: the simulator waits on the pad, the cloud's signed answer on
    mission/clearance holds the vehicle there, and the flight ends not flown, having never taken off."""
    from uav_graph.run_config import MissionConfig
    from uav_graph.runner import run_mission

    scenario = ROOT / "tests" / "cloud_planner_node" / "scenarios" / "dead_end.yaml"
    out = tmp_path / "dead_end"
    run_mission(MissionConfig(str(scenario), out, in_process=True, domain_id=domain_id, risk_budget=0.01))
    summary = json.loads((out / "summary.json").read_text())
    assert summary["outcome"] == "not_flown" and summary["route_progress"] == 0.0 and not summary["replans"]
    topics = read_messages(out / "bag", ["/uav1/mission/clearance", "/uav1/mission/status"])
    (clearance,) = topics["/uav1/mission/clearance"]
    assert not clearance.cleared and "over the risk budget 0.01" in clearance.reason and len(clearance.signature) == 32
    events = [m.event for m in topics["/uav1/mission/status"]]
    assert 10 in events and 0 not in events  # held_on_pad, and no take-off
