"""Shared fixtures: vehicle parameters, and a fresh ROS domain id for every test that spins nodes."""
from __future__ import annotations

import itertools
import os

import pytest

from uav_sim_node.params import load_params

_DOMAINS = itertools.count(10 + (os.getpid() % 20) * 4)


@pytest.fixture(scope="session")
def params():
    return load_params()


@pytest.fixture
def domain_id() -> int:
    """A ROS domain id no other test of this run uses."""
    return next(_DOMAINS) % 230
