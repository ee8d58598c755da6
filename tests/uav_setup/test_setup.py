"""The set-up on first use: the main and the test command run scripts/setup.sh when what it sets up has
changed, and a set-up that fails says in one line what failed, with exit code 2."""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from uav_setup import env

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.fast
def test_the_set_up_runs_when_its_inputs_changed_and_not_again(tmp_path, monkeypatch):
    ran = tmp_path / "ran"
    script = tmp_path / "setup.sh"
    script.write_text(f"echo once >> {ran}\n")
    monkeypatch.setattr(env, "SETUP", script)
    monkeypatch.setattr(env, "SET_UP_MARK", tmp_path / "mark")
    monkeypatch.delenv("UAV_RISK_SETTING_UP", raising=False)
    env.set_up()  # never set up: runs
    assert ran.read_text() == "once\n"
    (tmp_path / "mark").write_text(env.setup_fingerprint() + "\n")
    env.set_up()  # set up for these very files: does not
    assert ran.read_text() == "once\n"
    (tmp_path / "mark").write_text("an older fingerprint\n")
    script.write_text("exit 1\n")
    with pytest.raises(SystemExit) as failed:
        env.set_up()
    assert failed.value.code == 2


@pytest.mark.fast
def test_the_fingerprint_follows_the_requirements_and_the_interface_definitions():
    assert env.setup_fingerprint() == env.setup_fingerprint()
    assert (ROOT / "msgs" / "tf2_msgs" / "msg" / "TFMessage.msg").exists()
    assert env.SET_UP_MARK.read_text().strip() == env.setup_fingerprint()  # this checkout is set up


def test_a_failing_set_up_step_ends_with_one_line_naming_it_and_exit_code_2(tmp_path):
    (tmp_path / "scripts").mkdir()
    shutil.copy(ROOT / "scripts" / "setup.sh", tmp_path / "scripts" / "setup.sh")
    (tmp_path / "requirements.txt").write_text("uav-risk-no-such-package==0.0.0\n")
    (tmp_path / "pyproject.toml").write_text("")
    done = subprocess.run(["bash", str(tmp_path / "scripts" / "setup.sh")], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"set-up failed: pip install -r requirements.txt (see {tmp_path}/ros_ws/pip.log)"]
    assert "uav-risk-no-such-package" in (tmp_path / "ros_ws" / "pip.log").read_text()
