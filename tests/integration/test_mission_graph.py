"""End to end: the node graph flies ``nominal``, records every topic, keeps DDS on loopback, and shows itself
live to a Foxglove client."""
from __future__ import annotations

import asyncio
import json
import os
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from uav_graph.run_config import MissionConfig
from uav_graph.runner import run_mission
from uav_interfaces.contract import GPS_FIX, IMU, TOPICS

from .foxglove_client import protobuf_class, watch
from .idle_nodes import idle_nodes

pytestmark = [pytest.mark.ros, pytest.mark.mission]
ROOT = Path(__file__).resolve().parents[2]
LOOPBACK = {"0100007F", "00000000000000000000000001000000"}  # 127.0.0.1, ::1 as /proc/net prints them


@pytest.fixture(scope="module")
def in_process_run(tmp_path_factory, new_domain_id):
    out = tmp_path_factory.mktemp("nominal_in_process")
    return out, run_mission(MissionConfig("nominal", out, in_process=True, domain_id=new_domain_id()))


def test_nominal_completes_without_collision(in_process_run):
    _, summary = in_process_run
    assert summary["outcome"] == "completed"
    assert not summary["collided"]
    assert summary["min_obstacle_distance_m"] > 2.0
    assert 0.85 < summary["final_soc"] < 1.0
    # the cloud assessed the flight all along and never saw a reason to replan (paper Fig. 7)
    assert summary["risk_assessments"] >= 30 and summary["replan_decisions"] == [] and summary["replans"] == []
    assert summary["max_risk"]["fc_max"] < 0.4 and summary["max_risk"]["frul_max"] == 0.0
    for key in ("scenario", "seed", "sim_time_s", "wall_time_s", "landing_spot"):
        assert key in summary
    # the bag holds every message the graph published (in-process, every publisher is counted)
    published, recorded = summary["published_messages"], summary["recorded_messages"]
    assert len(published) >= 15 and {t: recorded.get(t, 0) for t in published} == published
    # every Imu reached both of its subscribers, the estimator and the recorder
    assert summary["taken_messages"]["/uav1/imu"] == 2 * published["/uav1/imu"]


def test_bag_opens_with_anyreader_with_every_topic_and_custom_types(in_process_run):
    from rosbags.highlevel import AnyReader

    out, summary = in_process_run
    with AnyReader([out / "bag"]) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        for name in ("imu", "mag", "gps/fix", "gps/vel", "battery", "esc", "weather/wind", "mission/status",
                     "mission/active_plan", "truth/odometry", "truth/state", "truth/outcome"):
            assert topics[f"/uav1/{name}"] == TOPICS[name].type
        assert topics["/clock"] == "rosgraph_msgs/msg/Clock"
        esc = [c for c in reader.connections if c.topic == "/uav1/esc"]
        conn, _, raw = next(m for m in reader.messages(connections=esc) if m[1] > 30e9)
        msg = reader.deserialize(raw, conn.msgtype)  # a custom uav_msgs type, from the bag's definitions
        assert len(msg.speed) == 8 and min(msg.speed) > 300.0  # cruising rotors near the hover speed
        counts = {c.topic: c.msgcount for c in reader.connections}
    sim_time = summary["sim_time_s"]
    assert counts["/uav1/imu"] == pytest.approx(100 * sim_time, abs=2)  # nothing lost at 100 Hz
    assert counts["/uav1/gps/fix"] == pytest.approx(sim_time, abs=1)


def test_the_figures_are_drawn_from_the_bag_alone(in_process_run, tmp_path):
    import shutil

    sys.path.insert(0, str(ROOT / "scripts"))
    from plot_mission import plot_run

    out, _ = in_process_run
    shutil.copytree(out / "bag", tmp_path / "bag")  # nothing else of the run
    written = plot_run(tmp_path)
    assert {p.name for p in written} == {"map.png", "risk.png", "fig5_position.png", "fig13_battery.png"}
    assert all(p.stat().st_size > 20_000 for p in written)


def test_imu_in_bag_matches_hover_gravity(in_process_run):
    from rosbags.highlevel import AnyReader

    out, _ = in_process_run
    with AnyReader([out / "bag"]) as reader:
        conns = [c for c in reader.connections if c.topic == "/uav1/imu"]
        az = [reader.deserialize(raw, c.msgtype).linear_acceleration.z
              for c, t, raw in reader.messages(connections=conns) if 30e9 < t < 60e9]
    assert np.mean(az) == pytest.approx(9.81, abs=0.1)



def _stamp_ns(header) -> int:
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def test_tf_in_the_bag_chains_map_odom_base_link_at_every_odometry_stamp(in_process_run):
    """REP-105 on /tf and /tf_static: the estimate as map -> odom -> base_link, the truth as its own frame,
    the sensors' frames under base_link, and every sensor stamped in its own frame."""
    from uav_bags.bag import read_messages

    out, _ = in_process_run
    m = read_messages(out / "bag", ["/tf", "/tf_static", "/uav1/estimate/odometry", "/uav1/truth/odometry",
                                    "/uav1/imu", "/uav1/gps/fix", "/uav1/mag", "/uav1/battery"])
    static = {(tf.header.frame_id, tf.child_frame_id): tf for msg in m["/tf_static"] for tf in msg.transforms}
    assert set(static) == {("map", "odom"), ("base_link", "imu_link"), ("base_link", "mag_link"),
                           ("base_link", "gps_link")}
    assert static["map", "odom"].transform.rotation.w == 1.0 and static["map", "odom"].transform.translation.x == 0.0
    dynamic: dict[tuple[str, str], dict[int, object]] = {}
    for msg in m["/tf"]:
        for tf in msg.transforms:
            dynamic.setdefault((tf.header.frame_id, tf.child_frame_id), {})[_stamp_ns(tf.header)] = tf.transform
    assert set(dynamic) == {("odom", "base_link"), ("map", "base_link_truth")}
    for frames, topic in ((("odom", "base_link"), "/uav1/estimate/odometry"),
                          (("map", "base_link_truth"), "/uav1/truth/odometry")):
        odometry = m[topic]
        assert len(odometry) > 1000 and len(dynamic[frames]) == len(odometry)
        for o in odometry:
            tf = dynamic[frames][_stamp_ns(o.header)]
            assert (tf.translation.x, tf.translation.y, tf.translation.z) == (
                o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z)
            assert tf.rotation.w == o.pose.pose.orientation.w
        assert {(o.header.frame_id, o.child_frame_id) for o in odometry} == {("map", frames[1])}
    assert {msg.header.frame_id for msg in m["/uav1/imu"]} == {"imu_link"}
    assert {msg.header.frame_id for msg in m["/uav1/mag"]} == {"mag_link"}
    assert {msg.header.frame_id for msg in m["/uav1/gps/fix"]} == {"gps_link"}
    assert all(np.isnan(msg.temperature) for msg in m["/uav1/battery"])  # not measured


def test_diagnostics_are_on_the_aggregators_topic_with_the_vehicle_as_hardware_id(in_process_run):
    from uav_bags.bag import read_messages

    out, summary = in_process_run
    assert "/uav1/diagnostics" not in summary["recorded_messages"]
    statuses = [s for msg in read_messages(out / "bag", ["/diagnostics"])["/diagnostics"] for s in msg.status]
    assert {s.name.split(":")[0] for s in statuses} == {"/uav1/uav_sim", "/uav1/estimator", "/uav1/cloud_planner"}
    cloud = [s for s in statuses if s.name == "/uav1/cloud_planner"]
    last = int({kv.key: kv.value for kv in cloud[-1].values}["assessments"])
    assert summary["risk_assessments"] - 1 <= last <= summary["risk_assessments"]  # reported every second
    assert {s.hardware_id for s in statuses} == {"uav1"}
    assert len(cloud) >= summary["sim_time_s"] - 1  # 1 Hz from each node

def _socket_addresses(pids: set[int]) -> set[str]:
    inodes = set()
    for pid in pids:
        try:
            for fd in Path(f"/proc/{pid}/fd").iterdir():
                target = os.readlink(fd)
                if target.startswith("socket:["):
                    inodes.add(target[8:-1])
        except OSError:
            continue
    found = set()
    for table in ("udp", "tcp", "udp6", "tcp6"):
        path = Path(f"/proc/net/{table}")
        if not path.exists():
            continue
        for line in path.read_text().splitlines()[1:]:
            cols = line.split()
            if cols[9] in inodes:
                found.add(cols[1].split(":")[0])
    return found


def _descendants(root: int) -> set[int]:
    parents = {}
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                parents[int(p.name)] = int((p / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                pass
    family, grew = {root}, True
    while grew:
        kids = {pid for pid, ppid in parents.items() if ppid in family} - family
        family |= kids
        grew = bool(kids)
    return family


VIEWED = {"/foxglove/scene": 2, "/uav1/estimate/odometry": 20, "/uav1/risk": 2, "/foxglove/transforms": 5}


@pytest.fixture(scope="module")
def processes_run(tmp_path_factory, new_domain_id):
    """nominal as a user runs it (scripts/run_mission.py: separate processes), served live (``--view 0``) to
    a Foxglove client in a thread while the test samples the sockets of every process of the run."""
    root = tmp_path_factory.mktemp("nominal_processes")
    out, log = root / "run", root / "runner.log"
    with log.open("w") as output:
        proc = subprocess.Popen([sys.executable, str(ROOT / "scripts" / "run_mission.py"), "--scenario", "nominal",
                                 "--out", str(out), "--domain-id", str(new_domain_id()), "--no-plots", "--view", "0"],
                                stdout=output, stderr=subprocess.STDOUT)
        viewed: dict = {}

        def client() -> None:
            try:
                viewed["channels"], viewed["got"] = asyncio.run(watch(_announced_port(log, proc), VIEWED))
            except Exception as e:  # told by the test, not lost in the thread
                viewed["error"] = repr(e)
        viewer = threading.Thread(target=client, daemon=True)
        viewer.start()
        addresses, inspected = set(), set()
        while proc.poll() is None:
            family = _descendants(proc.pid)
            inspected |= family
            addresses |= _socket_addresses(family)
            time.sleep(0.5)
        viewer.join(timeout=60.0)
    return out, proc.returncode, log.read_text(), addresses, inspected, viewed


def test_separate_processes_give_the_same_summary_and_bind_only_loopback(in_process_run, processes_run):
    out, returncode, output, addresses, inspected, _ = processes_run
    assert returncode == 0, output[-3000:]
    assert len(inspected) >= 4  # the runner, the simulator, the estimator and the cloud were all inspected
    assert addresses and addresses <= LOOPBACK, addresses
    _, first = in_process_run
    second = json.loads((out / "summary.json").read_text())
    assert second.pop("processes") == {name: {"restarts": 0, "killed_at": None}
                                       for name in ("onboard", "estimator", "cloud")}
    # what each process took depends on how often the clock re-announced a tick while it waited
    for key in ("wall_time_s", "work_s", "scenario_file", "processes", "taken_messages"):
        first.pop(key, None)
        second.pop(key, None)
    assert second == first  # the published counts too: every process reported its own as it stopped
    # and the onboard estimator computed exactly the same estimates in the other process layout (sealed to
    # another flight: the same fields but the nonce and the seal)
    from uav_bags.bag import read_ros_messages
    from uav_interfaces.plan_auth import canonical

    def content(msg) -> bytes:
        if hasattr(msg, "flight_nonce"):
            msg.flight_nonce = []
        return canonical(msg)

    topics = ["/uav1/estimate/odometry", "/uav1/estimate/sealed_odometry", "/uav1/estimate/battery",
              "/uav1/estimate/health"]
    a, b = read_ros_messages(in_process_run[0] / "bag", topics), read_ros_messages(out / "bag", topics)
    for topic in topics:
        assert a[topic] and [content(m) for m in a[topic]] == [content(m) for m in b[topic]], topic


def test_three_ros_tools_open_before_the_run_change_nothing(in_process_run, tmp_path, domain_id):
    """Three idle rclpy nodes on the run's domain, with the project's profile, started before it (what a
    user's ros2 topic echo or bridge is): the graph's processes take the participant slots after them, and
    still find each other; the flight is the one flown without them."""
    from uav_setup import env

    tools = idle_nodes(3, env.ros_environment(domain_id=domain_id))
    try:
        summary = run_mission(MissionConfig("nominal", tmp_path, domain_id=domain_id))
    finally:
        for tool in tools:
            tool.kill()
            tool.wait()
    volatile = {"wall_time_s", "work_s", "scenario_file", "processes", "taken_messages"}  # as the test above
    alone = {key: value for key, value in in_process_run[1].items() if key not in volatile}
    assert {key: value for key, value in summary.items() if key not in volatile} == alone


def test_estimates_in_the_bag_track_the_recorded_truth(in_process_run):
    from uav_studies.evaluation import navigation_metrics, trace_from_bag

    out, _ = in_process_run
    trace = trace_from_bag(out / "bag")
    m = navigation_metrics(trace)
    assert m.samples > 5000
    assert m.position_rms < 1.5 and m.velocity_rms < 0.2 and m.nees_in_band > 0.85  # one flight: see test_estimator_flights
    t = np.asarray(trace.battery_t)
    assert np.abs(np.asarray(trace.soc) - trace.soc_true)[t > 60].max() < 0.02


def test_rerunning_the_estimator_on_the_bag_reproduces_its_recorded_outputs(in_process_run, tmp_path, domain_id):
    from uav_bags.rerun import rerun_estimator

    out, _ = in_process_run
    result = rerun_estimator(out, tmp_path, domain_id)
    for topic, r in result.items():
        assert r["recorded"] > 0 and r["recorded"] == r["rerun"] == r["identical"], (topic, r)


def test_replay_republishes_every_recorded_sensor_message(in_process_run, tmp_path, domain_id):
    """Replay the flight into a fresh recorder in lock-step: every sensor message arrives again."""
    import rclpy
    from rosbags.highlevel import AnyReader

    from uav_bags.recorder import RecorderNode
    from uav_bags.replay import ReplayNode, drive
    from uav_interfaces.executor import StaticSingleThreadedExecutor

    out, _ = in_process_run
    sensors = [t for t in TOPICS.values() if t.sensor] + [TOPICS["mission/active_plan"]]  # and the announcements
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    try:
        executor = StaticSingleThreadedExecutor(context=context)
        recorder = RecorderNode(str(tmp_path / "rebag"), "/uav1", sensors, expect=(IMU, GPS_FIX),
                                context=context)
        replay = ReplayNode(out / "bag", "/uav1", peers=("/uav1/recorder",), context=context)
        executor.add_node(recorder)
        executor.add_node(replay)
        drive(executor, replay)
        for _ in range(200):
            executor.spin_once(timeout_sec=0.01)
        recorder.close()
        replay.close()
    finally:
        rclpy.try_shutdown(context=context)
    with AnyReader([out / "bag"]) as original, AnyReader([tmp_path / "rebag"]) as again:
        want = {c.topic: c.msgcount for c in original.connections if c.topic in replay.published}
        got = {c.topic: c.msgcount for c in again.connections}
        first_imu = [c for c in again.connections if c.topic == "/uav1/imu"]
        stamps = [t for _, t, _ in again.messages(connections=first_imu)]
    assert want and all(replay.published[t] == n for t, n in want.items())
    for topic, n in want.items():
        if topic not in ("/clock", "/uav1/sync/tick"):  # the clock: the recorder's own
            assert got[topic] == n, topic
    assert stamps == sorted(stamps) and stamps[-1] > 100e9  # recorded on the replayed sim time


def test_low_battery_alone_lands_at_a_spot_by_its_onboard_failsafe(tmp_path, domain_id):
    """The vehicle alone (no cloud): it flies its plan until its own charge estimate reaches the
    failsafe tiers, reports each in mission/status, returns to the nearest landing spot and lands there,
    with far less charge left than the cloud's diversion leaves (0.10)."""
    from rosbags.highlevel import AnyReader
    from uav_msgs.msg import MissionStatus

    summary = run_mission(MissionConfig("low_battery", tmp_path, in_process=True, domain_id=domain_id, cloud=False))
    assert summary["outcome"] == "emergency_landed" and not summary["collided"]
    assert summary["landing_spot"] == "mid_street"
    assert summary["final_soc"] < 0.05 and summary["risk_assessments"] == 0 and summary["replanning"] is None
    with AnyReader([tmp_path / "bag"]) as reader:
        conns = [c for c in reader.connections if c.topic == "/uav1/mission/status"]
        events = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections=conns)]
    tiers = [e.detail.split(":")[0] for e in events if e.event == MissionStatus.FAILSAFE]
    assert tiers == ["battery warn", "battery return", "battery land"]
    assert MissionStatus.LANDED in [e.event for e in events] and MissionStatus.CRASHED not in [e.event for e in events]


def test_motor_fault_without_replanning_shows_the_risk_before_the_collision(tmp_path, domain_id):
    """Paper Fig. 9: after the fault the predicted risk near b2 rises above tau_fail = 0.8, well before
    the degraded vehicle, left on its plan, hits b2."""
    from uav_bags.bag import read_messages

    summary = run_mission(MissionConfig("motor_fault", tmp_path, in_process=True, domain_id=domain_id,
                                        replan=False))
    assert summary["collided"] and summary["outcome"] == "crashed"
    risk = read_messages(tmp_path / "bag", ["/uav1/risk"])["/uav1/risk"]
    t = np.array([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in risk])
    fc = np.array([m.fc_max for m in risk])
    assert fc[t < 25.0].max() < 0.8  # before the fault: a tight but acceptable pass
    warned = [m for m, ti in zip(risk, t) if ti > 25.0 and m.fc_max > 0.8]
    assert warned, fc
    first = warned[0]
    assert first.fc_max_building == 2  # b2, the block the vehicle then hits
    assert first.header.stamp.sec + first.t_avail > 25.0 and first.t_avail > 20.0
    profile_t, profile_fc = np.array(first.profile_time), np.array(first.profile_fc)
    risky_from = profile_t[profile_fc > 0.8][0]  # the predicted risky segment begins where the truth collides
    assert risky_from == pytest.approx(summary["sim_time_s"], abs=10.0)


# -- the live view: a client of the Foxglove WebSocket protocol watches the flight --------------------------
def _announced_port(log: Path, runner: subprocess.Popen, timeout: float = 120.0) -> int:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and runner.poll() is None:
        found = re.search(r"live view: ws://127\.0\.0\.1:(\d+)", log.read_text())
        if found:
            return int(found.group(1))
        time.sleep(0.2)
    raise AssertionError(f"the runner did not announce the live view: {log.read_text()[-2000:]}")


def test_a_foxglove_client_sees_the_scene_the_pose_and_the_risk_while_nominal_flies(processes_run):
    """The client watched the run above, whose summary is the in-process one without the view: the view only
    listens."""
    from nav_msgs.msg import Odometry
    from rclpy.serialization import deserialize_message
    from uav_msgs.msg import RiskAssessment

    *_, viewed = processes_run
    assert "error" not in viewed, viewed.get("error")
    channels, got = viewed["channels"], viewed["got"]
    assert {"/foxglove/scene", "/foxglove/transforms", "/foxglove/predicted_poses", "/foxglove/events",
            "/uav1/estimate/odometry", "/uav1/truth/odometry", "/uav1/risk"} <= set(channels)
    scene = channels["/foxglove/scene"]
    assert (scene["encoding"], scene["schemaName"]) == ("protobuf", "foxglove.SceneUpdate")
    update = protobuf_class(scene["schema"], "foxglove.SceneUpdate")
    entities = [e for raw in got["/foxglove/scene"] for e in update.FromString(raw).entities]
    boxes = [e for e in entities if e.id.startswith("buildings/")]
    assert boxes and all(e.frame_id == "map" and len(e.cubes) == 1 for e in boxes)
    assert min(e.cubes[0].size.z for e in boxes) > 5.0  # buildings to their heights
    odometry = channels["/uav1/estimate/odometry"]
    assert (odometry["encoding"], odometry["schemaName"], odometry["schemaEncoding"]) == (
        "cdr", "nav_msgs/msg/Odometry", "ros2msg")
    poses = [deserialize_message(raw, Odometry) for raw in got["/uav1/estimate/odometry"]]
    assert all(p.header.frame_id == "map" and p.child_frame_id == "base_link" for p in poses)
    assert any(abs(p.pose.pose.position.x) + abs(p.pose.pose.position.y) > 0.0 for p in poses)
    risk = [deserialize_message(raw, RiskAssessment) for raw in got["/uav1/risk"]]
    assert all(0.0 <= r.fc_max <= 1.0 and r.samples == 500 for r in risk)
    transforms = protobuf_class(channels["/foxglove/transforms"]["schema"], "foxglove.FrameTransforms")
    frames = {(t.parent_frame_id, t.child_frame_id) for raw in got["/foxglove/transforms"]
              for t in transforms.FromString(raw).transforms}
    assert ("odom", "base_link") in frames or ("map", "base_link_truth") in frames
