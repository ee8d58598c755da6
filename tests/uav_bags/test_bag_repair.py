"""A bag whose recorder is killed (kill -9) is salvaged up to its last complete chunk."""
from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from uav_bags.bag import read_messages

pytestmark = pytest.mark.fast
ROOT = Path(__file__).resolve().parents[2]


def test_a_killed_recorder_leaves_a_bag_the_repair_command_makes_readable(tmp_path):
    bag = tmp_path / "bag"
    # a recorder process writing std_msgs/String and Clock messages, killed by SIGKILL mid-stream
    writer = textwrap.dedent(f"""
        import os, signal, sys
        sys.path.insert(0, {str(ROOT)!r})
        from rclpy.serialization import serialize_message
        from std_msgs.msg import String
        from uav_bags.bag import BagWriter
        w = BagWriter({str(bag)!r})
        for k in range(30000):
            w.write("/uav1/mission/scenario", "std_msgs/msg/String", serialize_message(String(data=f"message {{k}}")), k)
        os.kill(os.getpid(), signal.SIGKILL)
    """)
    proc = subprocess.run([sys.executable, "-m", "uav_setup.env", "--", sys.executable, "-c", writer], cwd=ROOT)
    assert proc.returncode != 0 and not (bag / "metadata.yaml").exists()
    with pytest.raises(Exception):
        read_messages(bag, ["/uav1/mission/scenario"])  # as left: unreadable
    out = tmp_path / "repaired"
    run = subprocess.run([sys.executable, str(ROOT / "scripts" / "repair_bag.py"), str(bag), "--out", str(out)],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    msgs = read_messages(out, ["/uav1/mission/scenario"])["/uav1/mission/scenario"]
    # every complete 1 MiB chunk (about 20000 of these 52-byte records) is back, in order; only the
    # pending chunk is lost
    assert 19000 < len(msgs) < 30000 and 30000 - len(msgs) < 21000
    assert all(m.data == f"message {k}" for k, m in enumerate(msgs))
    assert "complete chunks" in run.stdout


def test_repair_refuses_a_file_that_is_not_a_bag(tmp_path):
    (tmp_path / "bag").mkdir()
    (tmp_path / "bag" / "bag.mcap").write_bytes(b"not an mcap at all")
    run = subprocess.run([sys.executable, str(ROOT / "scripts" / "repair_bag.py"), str(tmp_path / "bag")],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 2 and "not an MCAP file" in run.stderr
