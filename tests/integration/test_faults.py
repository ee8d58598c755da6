"""Link and process faults on the node graph (issue 7): a slow, lossy link through the relay, and the
cloud process killed mid-mission (the vehicle alone: test_mission_graph.py; the link cut for good and
motor_fault through a lossy link, on the cores: tests/uav_graph/test_link.py)."""
from __future__ import annotations

from uav_graph.link import LinkConfig
from uav_graph.mission import MissionConfig, run_mission


def test_low_battery_lands_through_a_slow_lossy_relay(tmp_path, domain_id):
    """The relay on the graph, 1 s each way and 20 % of the messages lost: the cloud still diverts the
    vehicle to west_plaza, later than over a perfect link (5.5 s); the counts add up. (motor_fault
    through the same link: tests/uav_graph/test_link.py, and the README's fault table.)"""
    link = LinkConfig(latency=1.0, drop=0.2, seed=3)
    summary = run_mission(MissionConfig("low_battery", tmp_path, in_process=True, domain_id=domain_id, link=link))
    assert summary["outcome"] == "emergency_landed" and summary["landing_spot"] == "west_plaza"
    assert any(r["planner"] == "prm" and r["accepted"] and r["time"] > 5.5 for r in summary["replans"])
    for direction in ("up", "down"):
        c = summary["link"][direction]
        assert c["sent"] > 0 and c["delivered"] + c["lost"] <= c["sent"]
    up = summary["link"]["up"]
    assert 0.17 < up["lost"] / up["sent"] < 0.23


def test_a_killed_cloud_is_restarted_and_still_lands_the_low_battery_vehicle(tmp_path, domain_id):
    """SIGKILL at 4 s, before the cloud's first diversion (5.5 s undisturbed): the restarted cloud
    assesses from the live estimates, sends the PRM plan, and the vehicle lands at west_plaza."""
    summary = run_mission(MissionConfig("low_battery", tmp_path, domain_id=domain_id, kill_cloud_at=4.0))
    assert summary["cloud_killed_at"] is not None and 4.0 <= summary["cloud_killed_at"] < 4.5
    assert summary["cloud_restarts"] == 1
    (replan,) = summary["replans"]
    assert replan["planner"] == "prm" and replan["accepted"] and replan["time"] > summary["cloud_killed_at"]
    assert summary["outcome"] == "emergency_landed" and summary["landing_spot"] == "west_plaza"
    assert not summary["collided"] and summary["final_soc"] > 0.08
