"""The start script's supervision (uav_graph/supervisor.py) on stand-in processes: kills at a sim time,
restarts within a budget, an error once it is spent."""
from __future__ import annotations

import os
import sys
import time

import pytest

from uav_graph.supervisor import Supervisor

pytestmark = pytest.mark.fast
SLEEPER = [sys.executable, "-c", "import time; time.sleep(60)"]


def wait_dead(supervisor: Supervisor, name: str) -> None:
    deadline = time.monotonic() + 10
    while supervisor.processes[name].popen.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)


def test_a_kill_is_injected_once_and_the_process_restarted_within_its_budget():
    supervisor = Supervisor(dict(os.environ))
    supervisor.start("cloud", SLEEPER, restarts=1, kill_at=4.0)
    supervisor.start("onboard", SLEEPER)
    try:
        supervisor.check(3.9)
        assert supervisor.processes["cloud"].killed_at is None
        supervisor.check(4.05)  # kills it
        first = supervisor.processes["cloud"].popen
        wait_dead(supervisor, "cloud")
        supervisor.check(4.1)  # sees it dead, restarts it; the kill is not repeated
        cloud = supervisor.processes["cloud"]
        assert cloud.popen is not first and cloud.popen.poll() is None and cloud.exits == [-9]
        supervisor.check(5.0)
        assert supervisor.report() == {"cloud": {"restarts": 1, "killed_at": 4.05},
                                       "onboard": {"restarts": 0, "killed_at": None}}
        assert supervisor.instances == 3
        cloud.popen.kill()  # a second death: the budget is spent
        wait_dead(supervisor, "cloud")
        with pytest.raises(RuntimeError, match="the cloud process exited with -9, restarted 1 times already"):
            supervisor.check(6.0)
    finally:
        supervisor.stop(timeout=5)
    assert all(p.popen.poll() is not None for p in supervisor.processes.values())


def test_a_process_without_restarts_ends_the_run():
    supervisor = Supervisor(dict(os.environ))
    supervisor.start("onboard", [sys.executable, "-c", "raise SystemExit(3)"])
    wait_dead(supervisor, "onboard")
    with pytest.raises(RuntimeError, match="the onboard process exited with 3$"):
        supervisor.check(1.0)
