"""The flight controller's navigation solution: truth plus the error of a delayed onboard estimate."""
from __future__ import annotations

import numpy as np
import pytest

from uav_sim_node.navigation_solution import NavigationSolution

pytestmark = pytest.mark.fast


def test_the_error_is_taken_at_the_estimates_stamp_and_applied_after_the_delay():
    nav = NavigationSolution(dt=0.01, delay=0.1)
    for k in range(30):  # the truth moves east at 1 m/s
        nav.record(k, np.array([0.01 * k, 0.0, 10.0]), np.array([1.0, 0.0, 0.0]))
    # an estimate stamped 0.2 s, 0.5 m north and 0.3 m high of the truth there, 0.1 m/s slow
    assert nav.push(0.2, np.array([0.2, 0.5, 10.3]), np.array([0.9, 0.0, 0.0])) == ""
    assert nav.current_for(0.3) and not nav.current_for(0.31)
    nav.advance(29)
    assert np.allclose(nav.error, 0.0)  # due at step 30
    nav.advance(30)
    p, v = nav.solution(np.array([[0.3, 0.0, 10.0]]), np.array([[1.0, 0.0, 0.0]]))
    assert np.allclose(p, [[0.3, 0.5, 10.0]]) and np.allclose(v, [[0.9, 0.0, 0.0]])  # horizontal only


def test_bad_and_late_estimates_are_refused_and_counted():
    nav = NavigationSolution(dt=0.01, delay=0.1, history=0.5)
    assert "non-finite" in nav.push(0.1, np.array([np.nan, 0.0, 0.0]), np.zeros(3))
    assert nav.push(0.1, np.zeros(3), np.zeros(3)) == ""
    assert "not after" in nav.push(0.1, np.zeros(3), np.zeros(3))
    for k in range(200):  # the truth at 0.1 s has left the 0.5 s history when the estimate falls due
        nav.record(k, np.zeros(3), np.zeros(3))
    nav.advance(200)
    assert nav.stale == 1 and np.allclose(nav.error, 0.0)
    with pytest.raises(ValueError, match="navigation_delay"):
        NavigationSolution(dt=0.01, delay=3.0)
