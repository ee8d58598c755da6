"""Bags hold what was published: in real time from the first estimate on, with each topic's QoS
in the metadata, and a recorder killed with SIGKILL once 6 s of flight are on disk leaves a bag that
repair_bag.py reads."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from uav_bags.bag import read_messages
from uav_bags.repair import salvage
from uav_model.mission import SHIPPED

pytestmark = [pytest.mark.ros, pytest.mark.mission]

ROOT = Path(__file__).resolve().parents[2]
ESTIMATES = ("/uav1/estimate/odometry", "/uav1/estimate/battery", "/uav1/estimate/health")


@pytest.fixture(scope="module")
def hop(tmp_path_factory) -> Path:
    """nominal's city, a 12 m hop east of the pad: about 25 s of flight."""
    data = yaml.safe_load((SHIPPED / "nominal.yaml").read_text())
    data["name"], data["mission"]["waypoints"] = "hop", [[12.0, 48.0]]
    path = tmp_path_factory.mktemp("hop") / "hop.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _run(hop: Path, out: Path, domain_id: int, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, str(ROOT / "scripts" / "run_mission.py"), "--scenario", str(hop),
                             "--out", str(out), "--domain-id", str(domain_id), "--no-plots", "--no-cloud", *extra],
                            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _flushed_clocks(bag: Path, scratch: Path) -> int:
    """How many /clock messages the complete chunks of the bag being written hold now."""
    mcaps = list(bag.glob("*.mcap"))
    if not mcaps or mcaps[0].stat().st_size < 1024:  # not yet past the header
        return 0
    return salvage(mcaps[0], scratch).messages.get("/clock", 0)


def test_a_realtime_bag_holds_every_estimate_and_each_topics_qos(hop, tmp_path, domain_id):
    out = tmp_path / "run"
    proc = _run(hop, out, domain_id, "--realtime", "1")
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err[-3000:]
    summary = json.loads((out / "summary.json").read_text())
    published, recorded = summary["published_messages"], summary["recorded_messages"]
    assert summary["mode"] == "realtime" and published["/uav1/estimate/odometry"] > 500
    assert {t: recorded.get(t, 0) for t in ESTIMATES} == {t: published[t] for t in ESTIMATES}
    odometry = read_messages(out / "bag", ["/uav1/estimate/odometry"])["/uav1/estimate/odometry"]
    first = odometry[0].header.stamp.sec + odometry[0].header.stamp.nanosec * 1e-9
    assert first < 1.5  # from the first GPS fix on, not a second or more later
    topics = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"]
              for t in yaml.safe_load((out / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
              ["topics_with_message_count"]}
    assert all(topics.values()), [t for t, q in topics.items() if not q]
    durability = {t: q[0]["durability"] for t, q in topics.items()}
    assert durability["/uav1/mission/active_plan"] == durability["/uav1/weather/wind"] == "transient_local"
    assert durability["/uav1/imu"] == durability["/uav1/estimate/odometry"] == "volatile"


def test_a_recorder_killed_5_s_into_a_flight_leaves_a_bag_repair_recovers(hop, tmp_path, domain_id):
    out = tmp_path / "run"
    proc = _run(hop, out, domain_id, "--realtime", "1", "--in-process")
    try:
        deadline, probe = time.monotonic() + 180, 0
        while _flushed_clocks(out / "bag", tmp_path / f"probe{probe}") < 300 and time.monotonic() < deadline:
            time.sleep(0.5)  # until the bag on disk holds 6 s of flight (at 1x, but slower on a loaded machine)
            probe += 1
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert not (out / "bag" / "metadata.yaml").exists() and not (out / "summary.json").exists()
    repaired = tmp_path / "repaired"
    run = subprocess.run([sys.executable, str(ROOT / "scripts" / "repair_bag.py"), str(out / "bag"), "--out",
                          str(repaired)], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    msgs = read_messages(repaired, ["/clock", "/uav1/imu", "/uav1/estimate/odometry"])
    assert len(msgs["/clock"]) >= 300 and len(msgs["/uav1/imu"]) >= 300 and msgs["/uav1/estimate/odometry"]
