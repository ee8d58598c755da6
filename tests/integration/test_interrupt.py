"""Ctrl-C loses no message (issue 7): interrupted mid-flight, the runner stops stepping, drains what is in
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
