"""The B-spline reference flown at cruise speed."""
from __future__ import annotations

import numpy as np
import pytest

from uav_model.trajectory import ReferenceBank, plan_trajectory

pytestmark = pytest.mark.fast
ROUTE = np.array([[0.0, 0.0, 10.0], [50.0, 0.0, 10.0], [50.0, 40.0, 10.0]])


def test_speed_never_exceeds_cruise_and_legs_stay_straight(params):
    tr = plan_trajectory(ROUTE, 1.0, params.trajectory, takeoff_from=np.zeros(3), land=True)
    speed = np.linalg.norm(tr.velocity, axis=1)
    assert speed.max() <= 1.0 + 1e-9
    assert np.median(speed) == pytest.approx(1.0, abs=1e-6)
    p = tr.position
    first_leg = (p[:, 0] < 50.0 - params.trajectory.corner_radius) & (p[:, 2] > 9.99)
    assert np.abs(p[first_leg, 1]).max() < 1e-3
    corner_gap = np.linalg.norm(p - ROUTE[1], axis=1).min()
    assert 0.05 < corner_gap < params.trajectory.corner_radius  # rounded, but close to the corner
    assert p[0] == pytest.approx([0, 0, 0]) and p[-1] == pytest.approx([50, 40, 0])


def test_waypoint_times_follow_arc_length(params):
    tr = plan_trajectory(ROUTE, 2.0, params.trajectory)
    legs = np.diff(tr.waypoint_times)
    ramp = 2.0 / (2 * params.trajectory.accel)  # time lost accelerating from rest (or stopping)
    assert legs[0] == pytest.approx(50.0 / 2.0 + ramp, abs=0.5)
    assert legs[1] == pytest.approx(40.0 / 2.0 + ramp, abs=0.5)


def test_bank_samples_each_trajectory_as_alone(params):
    a = plan_trajectory(ROUTE, 1.0, params.trajectory)
    b = plan_trajectory(ROUTE[::-1], 1.5, params.trajectory)
    bank = ReferenceBank([a, b])
    t = np.array([0.0, 3.3, 40.0, 1e4])
    for k, tr in enumerate((a, b)):
        got = bank.sample(np.full(len(t), k), t)
        want = tr.sample(t)
        for g, w in zip(got, want):
            np.testing.assert_allclose(g, w)
    assert np.allclose(bank.sample(np.array([0]), np.array([1e4]))[0], a.position[-1])
