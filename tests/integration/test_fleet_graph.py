"""A fleet through the node graph: one simulator for both vehicles, an estimator per vehicle, one cloud for
both, one bag with each vehicle's topics under its namespace and its frames under its name, and a live view
that shows each vehicle under its name."""
from __future__ import annotations

import asyncio
import json
import socket
import threading

import numpy as np
import pytest
import yaml

from uav_model.link import LinkConfig
from uav_graph.run_config import MissionConfig
from uav_graph.runner import run_mission

from .foxglove_client import protobuf_class, watch

pytestmark = [pytest.mark.ros, pytest.mark.mission, pytest.mark.slow]


WATCHED = ("/foxglove/scene", "/foxglove/events", "/uav1/risk", "/uav2/risk", "/uav2/estimate/odometry")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def crossing(tmp_path_factory, new_domain_id):
    """fleet_crossing with the cloud (100 samples) in separate processes, each vehicle's link to the cloud
    slow and lossy (a relay each), watched from start to end by a Foxglove client, the cloud killed after
    uav2 gave way and uav1's estimator after it (alone it collides: tests/uav_direct/test_fleet.py, in the
    direct loop, which steps the same world)."""
    root = tmp_path_factory.mktemp("fleet_crossing")
    params = root / "params.yaml"
    params.write_text(yaml.safe_dump({"/**/cloud_planner": {"ros__parameters": {"samples": 100}}}))
    port, watched = _free_port(), {}

    def client() -> None:
        try:
            watched["channels"], watched["got"] = asyncio.run(watch(port, dict.fromkeys(WATCHED, 0), to_the_end=True,
                                                                    timeout=1200.0))
        except Exception as e:  # told by the test, not lost in the thread
            watched["error"] = repr(e)
    viewer = threading.Thread(target=client, daemon=True)
    viewer.start()
    on = run_mission(MissionConfig("fleet_crossing", root / "on", params_files=(str(params),),
                                   health_record=root / "records", domain_id=new_domain_id(), view=port,
                                   kill=(("cloud", 20.0), ("estimator_uav1", 25.0)),
                                   link=LinkConfig(latency=0.3, drop=0.05, seed=3)))
    viewer.join(timeout=120.0)
    return root, on, watched


def test_with_the_cloud_uav2_gives_way_at_the_crossing(crossing):
    root, on, _ = crossing
    assert on["vehicle_collisions"] == 0 and on["min_separation_m"] > 1.0  # the static dsafe
    first, second = on["vehicles"]["uav1"], on["vehicles"]["uav2"]
    assert first["replans"] == []  # the right of way: uav1 holds its course
    (replan,) = second["replans"]
    assert replan["planner"] == "de" and replan["accepted"] and replan["risk_before"] > 0.8 > replan["risk_after"]
    assert first["outcome"] == second["outcome"] == "completed"
    for name in ("uav1", "uav2"):  # each vehicle's summary, as a single flight writes it, beside the fleet's
        assert json.loads((root / "on" / name / "summary.json").read_text()) == on["vehicles"][name]
        assert on["vehicles"][name]["plans"]["rejected_total"] == 0
    for name in ("uav1", "uav2"):  # each vehicle's own link, its counts adding up each way
        up, down = on["link"][name]["up"], on["link"][name]["down"]
        assert up["sent"] > 1000 and 0.03 < up["lost"] / up["sent"] < 0.07, (name, up)
        assert down["delivered"] + down["lost"] <= down["sent"], (name, down)
    assert on["link"]["uav2"]["down"]["delivered"] >= 1  # uav2's replan came down its link
    processes = on["processes"]
    assert set(processes) == {"onboard", "estimator_uav1", "estimator_uav2", "cloud"}
    # the supervisor restarted the cloud for both vehicles, and uav1's estimator from its own checkpoint
    assert 20.0 <= processes["cloud"]["killed_at"] < 20.5 and processes["cloud"]["restarts"] == 1
    assert 25.0 <= processes["estimator_uav1"]["killed_at"] < 25.5 and processes["estimator_uav1"]["restarts"] == 1
    assert processes["estimator_uav2"]["restarts"] == 0
    from uav_bags.bag import read_messages

    risk = read_messages(root / "on" / "bag", ["/uav1/risk", "/uav2/risk"])
    for topic, msgs in risk.items():  # the cloud went on assessing each vehicle after its restart
        assert any(m.header.stamp.sec > processes["cloud"]["killed_at"] + 1.0 for m in msgs), topic
    for name in ("uav1", "uav2"):  # each estimator wrote its own vehicle's health record back
        record = json.loads((root / "records" / f"{name}.json").read_text())
        assert record["missions"] == 1 and len(record["motor_resistance"]) == 8


def test_one_bag_holds_each_vehicle_under_its_namespace_and_its_frames_under_its_name(crossing):
    from rosbags.highlevel import AnyReader

    root, on, _ = crossing
    published, recorded = on["published_messages"], on["recorded_messages"]
    # every process that stopped cleanly reported what it published, and all of it is in the bag; the two
    # killed instances (the cloud, uav1's estimator) could not
    assert on["unreported_processes"] == 2
    short = {t: (n, recorded.get(t, 0)) for t, n in published.items() if recorded.get(t, 0) < n}
    assert not short, short  # (published, recorded)
    kept = [t for t in published if t.startswith("/uav2/estimate/") or t.endswith(("/imu", "/truth/odometry"))]
    assert len(kept) == 8 and {t: recorded[t] for t in kept} == {t: published[t] for t in kept}
    assert 0 < published["/uav1/estimate/odometry"] < recorded["/uav1/estimate/odometry"]
    with AnyReader([root / "on" / "bag"]) as reader:
        topics = {c.topic for c in reader.connections}
        for name in ("uav1", "uav2"):
            assert {f"/{name}/imu", f"/{name}/estimate/odometry", f"/{name}/risk", f"/{name}/truth/outcome"} <= topics
        frames, outcomes = set(), {}
        wanted = [c for c in reader.connections if c.topic in ("/tf", "/tf_static") or c.topic.endswith("/outcome")]
        for conn, _, raw in reader.messages(connections=wanted):
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic.endswith("/outcome"):
                outcomes[conn.topic] = msg
            else:
                frames |= {(t.header.frame_id, t.child_frame_id) for t in msg.transforms}
    for name in ("uav1", "uav2"):
        assert {("map", f"{name}/base_link_truth"), (f"{name}/odom", f"{name}/base_link"),
                ("map", f"{name}/odom"), (f"{name}/base_link", f"{name}/imu_link")} <= frames
    # each outcome holds the closest its hull came to the other, the pair's figure in the fleet's summary
    a, b = outcomes["/uav1/truth/outcome"], outcomes["/uav2/truth/outcome"]
    assert list(a.vehicles) == ["uav2"] and list(b.vehicles) == ["uav1"]
    assert np.isclose(a.vehicle_separation[0], b.vehicle_separation[0])
    assert on["pairs"] == [{"a": "uav1", "b": "uav2", "min_separation_m": round(float(a.vehicle_separation[0]), 4)}]


def test_a_foxglove_client_sees_each_vehicle_under_its_name_and_uav2s_replan(crossing):
    from rclpy.serialization import deserialize_message
    from uav_msgs.msg import RiskAssessment

    root, on, watched = crossing
    assert "error" not in watched, watched.get("error")
    channels, got = watched["channels"], watched["got"]
    assert {"/foxglove/uav1/predicted_poses", "/foxglove/uav2/predicted_poses", "/uav1/truth/odometry",
            "/uav2/truth/odometry", *WATCHED} <= set(channels)
    scene = protobuf_class(channels["/foxglove/scene"]["schema"], "foxglove.SceneUpdate")
    entities = {e.id: e for raw in got["/foxglove/scene"] for e in scene.FromString(raw).entities}
    assert {"uav1/viz/plan", "uav2/viz/plan", "uav1/viz/flown_path", "uav2/viz/flown_path"} <= set(entities)
    assert any(i.startswith("buildings/") for i in entities)  # the city, once for both
    (replan,) = [i for i in entities if "replan/" in i]
    assert replan == "uav2/replan/1" and entities[replan].texts[0].text.startswith("uav2: plan 1: de")
    risk = {name: [deserialize_message(raw, RiskAssessment) for raw in got[f"/{name}/risk"]] for name in ("uav1", "uav2")}
    assert all(r.samples == 100 for rs in risk.values() for r in rs)
    assert max(r.fc_max for r in risk["uav2"]) > 0.8  # the crossing the cloud saw coming
    log = protobuf_class(channels["/foxglove/events"]["schema"], "foxglove.Log")
    assert {"uav1/cloud_planner", "uav2/cloud_planner", "uav2/uav_sim"} <= {log.FromString(raw).name
                                                                          for raw in got["/foxglove/events"]}
    panels = json.loads((root / "on" / "foxglove_layout.json").read_text())["configById"]
    plotted = {p["value"].split(".")[0] for c in panels.values() for p in c.get("paths", [])}
    assert {"/uav1/risk", "/uav2/risk", "/uav1/estimate/battery", "/uav2/estimate/battery"} <= plotted


def test_on_two_hosts_the_one_cloud_serves_both_vehicles_across_the_link(tmp_path, domain_id):
    """The vehicles' host (the simulator, both estimators) and the cloud's, joined by a veth link
    (uav_graph/hosts.py): uav2 gives way as it does on one host, and every byte between them crossed the link."""
    from uav_graph import hosts
    from uav_graph.hosts import HostPair

    reason = hosts.available()
    if reason:
        pytest.skip(reason)
    params = tmp_path / "params.yaml"
    params.write_text(yaml.safe_dump({"/**/cloud_planner": {"ros__parameters": {"samples": 100}}}))
    on = run_mission(MissionConfig("fleet_crossing", tmp_path / "on", params_files=(str(params),),
                                   domain_id=domain_id, two_host=True))
    assert on["vehicle_collisions"] == 0 and on["min_separation_m"] > 1.0
    first, second = on["vehicles"]["uav1"], on["vehicles"]["uav2"]
    assert first["replans"] == [] and first["outcome"] == second["outcome"] == "completed"
    (replan,) = second["replans"]
    assert replan["planner"] == "de" and replan["accepted"] and replan["risk_before"] > 0.8 > replan["risk_after"]
    vehicles, cloud = (on["two_host"][h.name] for h in HostPair.for_domain(domain_id).hosts)
    assert vehicles["tx_bytes"] == cloud["rx_bytes"] > 1e6 and cloud["tx_bytes"] > 1e5
