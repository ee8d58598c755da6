"""Link and process faults on the node graph: a slow, lossy link through the relay, and the
cloud and the estimator processes killed mid-mission, in one flight (the vehicle alone: test_mission_graph.py; the link cut for good and
motor_fault through a lossy link, on the cores: tests/uav_direct/test_link_loop.py)."""
from __future__ import annotations

from uav_model.link import LinkConfig
from uav_graph.run_config import MissionConfig
from uav_graph.runner import run_mission


def test_through_a_slow_lossy_relay_a_killed_cloud_and_estimator_restart_and_the_vehicle_still_lands(tmp_path,
                                                                                                 domain_id):
    """The relay on the graph, 1 s each way and 20 % of the messages lost, and SIGKILL of the cloud at 4 s,
    before its first diversion (5.5 s over a perfect link, undisturbed): the restarted cloud assesses from
    the live estimates, sends the PRM plan across the link, and the vehicle lands at west_plaza; the link's
    counts add up. SIGKILL of the estimator at 30 s, on the way there: the restarted one warm-starts from
    its checkpoint and the flight goes on as if nothing happened (the estimates stay on the truth).
    (motor_fault through the same link: tests/uav_direct/test_link_loop.py, and the README's fault table.)"""
    summary = run_mission(MissionConfig("low_battery", tmp_path, domain_id=domain_id,
                                        link=LinkConfig(latency=1.0, drop=0.2, seed=3),
                                        kill=(("cloud", 4.0), ("estimator", 30.0))))
    cloud, estimator = summary["processes"]["cloud"], summary["processes"]["estimator"]
    assert 4.0 <= cloud["killed_at"] < 4.5 and cloud["restarts"] == 1
    assert 30.0 <= estimator["killed_at"] < 30.5 and estimator["restarts"] == 1
    accepted = [r for r in summary["replans"] if r["accepted"]]
    assert accepted and all(r["planner"] == "prm" and r["time"] > cloud["killed_at"] + 1.0 for r in accepted)
    assert summary["outcome"] == "emergency_landed" and summary["landing_spot"] == "west_plaza"
    assert not summary["collided"] and summary["final_soc"] > 0.08
    for direction in ("up", "down"):
        c = summary["link"][direction]
        assert c["sent"] > 0 and c["delivered"] + c["lost"] <= c["sent"]
    up = summary["link"]["up"]
    assert 0.17 < up["lost"] / up["sent"] < 0.23
    # every process that stopped cleanly reported; the killed instances could not
    assert summary["unreported_processes"] == 2
    published, recorded = summary["published_messages"], summary["recorded_messages"]
    assert published["/uav1/imu"] == recorded["/uav1/imu"]
    assert 0 < published["/uav1/estimate/odometry"] < recorded["/uav1/estimate/odometry"]
    # the estimate across the restart: no jump, no re-initialisation
    from uav_studies.evaluation import navigation_metrics, trace_from_bag

    m = navigation_metrics(trace_from_bag(tmp_path / "bag"), after=estimator["killed_at"] + 0.5)
    assert m.samples > 1500 and m.position_rms < 1.5 and m.nees_in_band > 0.85
