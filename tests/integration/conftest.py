"""Flights more than one integration test file reads."""
from __future__ import annotations

import copy

import pytest


@pytest.fixture(scope="session")
def _low_battery_flight(tmp_path_factory, new_domain_id):
    from uav_graph.mission import MissionConfig, run_mission

    out = tmp_path_factory.mktemp("low_battery_in_process")
    return out, run_mission(MissionConfig("low_battery", out, in_process=True, domain_id=new_domain_id()))


@pytest.fixture
def low_battery_in_process(_low_battery_flight):
    """low_battery flown in-process and undisturbed, the whole mission: the paper's battery experiment
    (test_closed_loop.py) and the flight a rogue node's attack is compared with (test_rogue_node.py), as
    (its folder, a copy of its summary). Flown once: both files are in one xdist_group, on one worker."""
    out, summary = _low_battery_flight
    return out, copy.deepcopy(summary)
