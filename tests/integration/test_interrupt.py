"""Ctrl-C loses no message: interrupted mid-flight, the runner stops stepping, drains what is in
flight, and closes the bag with every message the graph published."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_ctrl_c_mid_flight_records_every_published_message(tmp_path, domain_id):
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, str(ROOT / "scripts" / "run_mission.py"), "--scenario", "nominal",
                             "--out", str(out), "--in-process", "--domain-id", str(domain_id), "--no-plots"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 120
        while not list(out.glob("bag/*.mcap")) and time.monotonic() < deadline:  # the graph is up
            time.sleep(0.5)
        time.sleep(15.0)  # flying
        os.kill(proc.pid, signal.SIGINT)
        output, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["outcome"] == "interrupted" and 3.0 < summary["sim_time_s"] < summary["wall_time_s"] * 10
    published, recorded = summary["published_messages"], summary["recorded_messages"]
    assert published["/uav1/imu"] > 300 and published["/uav1/estimate/odometry"] > 100
    assert {t: recorded.get(t, 0) for t in published} == published


def test_a_run_past_its_wall_timeout_stops_with_one_line_and_keeps_what_was_flown(tmp_path, domain_id):
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_mission.py"), "--scenario", "fleet_crossing",
                           "--out", str(out), "--in-process", "--no-cloud", "--domain-id", str(domain_id),
                           "--wall-timeout", "10"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    lines = [line for line in proc.stderr.splitlines() if "run_mission" in line and "stopped" in line]
    assert proc.returncode == 1 and len(lines) == 1 and "no outcome after 10 s of wall time" in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stopped"] == "no outcome after 10 s of wall time" and summary["outcome"] == "interrupted"
    assert all(v["outcome"] == "interrupted" and v["sim_time_s"] > 0.1 for v in summary["vehicles"].values())
