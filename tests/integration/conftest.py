"""Flights more than one integration test file reads."""
from __future__ import annotations

import copy
import fcntl
import json

import pytest


@pytest.fixture(scope="session")
def _low_battery_flight(tmp_path_factory, new_domain_id):
    """Flown once per test run: the first pytest-xdist worker to ask flies it into the run's shared
    temporary folder, under a file lock; a worker that asks later, or meanwhile, reads that flight."""
    from uav_graph.run_config import MissionConfig
    from uav_graph.runner import run_mission

    shared = tmp_path_factory.getbasetemp().parent  # the run's folder above every worker's own
    out = shared / "low_battery_in_process"
    with open(shared / "low_battery_in_process.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (out / "summary.json").is_file():
            run_mission(MissionConfig("low_battery", out, in_process=True, domain_id=new_domain_id()))
    return out, json.loads((out / "summary.json").read_text())


@pytest.fixture
def low_battery_in_process(_low_battery_flight):
    """low_battery flown in-process and undisturbed, the whole mission: the paper's battery experiment
    (test_closed_loop.py) and the flight a rogue node's attack is compared with (test_rogue_node.py), as
    (its folder, a copy of its summary)."""
    out, summary = _low_battery_flight
    return out, copy.deepcopy(summary)
