"""Shared fixtures: vehicle parameters, and a fresh ROS domain id for every test that spins nodes."""
from __future__ import annotations

import itertools
import os

import pytest
from hypothesis import settings

from uav_model.airframe import load_params

# Property tests (tests/test_properties.py) draw the same examples on every run of the test command, so a
# run's verdict depends on the code only; HYPOTHESIS_PROFILE=explore draws new ones each time, to hunt.
settings.register_profile("repeatable", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "repeatable"))

# 100 domain ids per pytest-xdist worker (gw0, gw1), and within them an offset per test session
_WORKER = int(os.environ.get("PYTEST_XDIST_WORKER", "gw0").removeprefix("gw") or 0)
_DOMAINS = itertools.count(10 + _WORKER * 100 + (os.getpid() % 10) * 7)


@pytest.fixture(scope="session")
def params():
    return load_params()


@pytest.fixture(scope="session")
def new_domain_id():
    """Hands out ROS domain ids no other test of this run uses (for module-scoped fixtures)."""
    return lambda: next(_DOMAINS) % 230


@pytest.fixture
def domain_id(new_domain_id) -> int:
    """A ROS domain id no other test of this run uses."""
    return new_domain_id()
