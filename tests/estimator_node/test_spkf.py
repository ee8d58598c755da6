"""The sigma-point filter core: exact on linear models, filterpy's on the navigation model, gating, angles on
the circle."""
from __future__ import annotations

import numpy as np
import pytest

from estimator_node.spkf import SigmaPointFilter, wrap

pytestmark = pytest.mark.fast


def test_on_a_linear_model_the_spkf_is_the_kalman_filter():
    rng = np.random.default_rng(0)
    f_mat = np.array([[1.0, 0.1], [0.0, 1.0]])
    h_mat = np.array([[1.0, 0.0]])
    q, r = np.diag([1e-3, 1e-2]), np.array([[0.5]])
    x, p = np.array([0.0, 1.0]), np.eye(2)
    ukf = SigmaPointFilter(x, p)
    for _ in range(20):
        x, p = f_mat @ x, f_mat @ p @ f_mat.T + q
        ukf.predict(lambda s: s @ f_mat.T, q)
        z = np.array([rng.normal()])
        s = h_mat @ p @ h_mat.T + r
        k = p @ h_mat.T @ np.linalg.inv(s)
        x, p = x + k @ (z - h_mat @ x), p - k @ s @ k.T
        ukf.update(z, lambda sig: sig @ h_mat.T, r)
        assert np.allclose(ukf.x, x, atol=1e-9) and np.allclose(ukf.P, p, atol=1e-9)


def test_an_outlier_is_gated_and_changes_nothing():
    ukf = SigmaPointFilter(np.zeros(2), np.eye(2))
    x, p = ukf.x.copy(), ukf.P.copy()
    result = ukf.update(np.array([100.0]), lambda s: s[:, :1], np.array([[1.0]]))
    assert not result.accepted and result.nis > 1000
    assert np.array_equal(ukf.x, x) and np.array_equal(ukf.P, p)
    assert ukf.update(np.array([1.0]), lambda s: s[:, :1], np.array([[1.0]])).accepted


def test_angles_average_on_the_circle():
    """A heading spread across +-pi has its mean at pi, not at 0."""
    ukf = SigmaPointFilter(np.array([np.pi - 0.05]), np.array([[0.1**2]]), angles=(0,))
    ukf.predict(lambda s: s + 0.1, np.array([[1e-6]]))
    assert abs(wrap(ukf.x[0] - (np.pi + 0.05))) < 1e-6
    assert ukf.P[0, 0] == pytest.approx(0.1**2 + 1e-6, rel=1e-3)


def test_a_confidently_wrong_filter_reopens_after_repeated_rejections():
    ukf = SigmaPointFilter(np.zeros(1), np.eye(1) * 1e-4, max_rejections=5)
    h, r = (lambda s: s), np.eye(1) * 0.01
    results = [ukf.update(np.array([1.0]), h, r) for _ in range(5)]
    assert [x.accepted for x in results] == [False] * 4 + [True]
    assert ukf.reopened == 1 and ukf.x[0] > 0.4


def test_a_covariance_that_lost_positive_definiteness_is_repaired_and_the_filter_goes_on():
    """A negative eigenvalue (rounding in a tumbling vehicle's transform) has no Cholesky factor: the filter
    raises it to a floor, keeps the rest of P, counts the repair and predicts on."""
    ukf = SigmaPointFilter(np.zeros(2), np.array([[1.0, 0.0], [0.0, -1e-6]]))
    ukf.predict(lambda s: s, np.eye(2) * 1e-4)
    assert ukf.repaired == 1
    assert np.all(np.linalg.eigvalsh(ukf.P) > 0) and ukf.P[0, 0] == pytest.approx(1.0 + 1e-4)


def test_a_filter_may_reopen_only_the_states_it_knows_can_jump():
    """The battery's way (battery.py): the reopening ``reopen`` returns is the covariance the update uses."""
    seen = []

    def reopen_second(p, residual, s, *args):
        seen.append(args)
        out = p.copy()
        out[1, 1] += float(residual[0]) ** 2
        return out

    ukf = SigmaPointFilter(np.zeros(2), np.eye(2) * 1e-4, max_rejections=3)
    h, r = (lambda sig, k: sig[:, 1:] * k), np.eye(1) * 0.01
    for _ in range(3):
        ukf.update(np.array([1.0]), h, r, 1.0, reopen=reopen_second)
    assert ukf.reopened == 1 and seen == [(1.0,)]
    assert ukf.x[1] > 0.4 and ukf.x[0] == 0.0 and ukf.P[0, 0] == pytest.approx(1e-4)


def test_the_compiled_transform_is_filterpys_on_the_navigation_model(params):
    """The compiled sigma points and moments (eq 10) give filterpy's UKF to rounding, on the nonlinear
    model of eq 11-13 and the magnetometer's: one predict and one update from a tilted, biased state."""
    from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter

    from estimator_node.navigation import magnetometer_model, propagate

    g, field = params.frame.gravity, np.array([20.0, 5.0, -40.0])
    x0 = np.array([1.0, 2.0, 20.0, 1.0, -0.5, 0.1, 0.05, -0.03, 0.7, 0.02, -0.01, 0.03, 1e-3, -2e-3, 5e-4])
    p0 = np.diag(np.linspace(0.5, 1e-4, 15) ** 2) + 1e-6
    accel, gyro, dt = np.array([0.3, -0.2, 9.7]), np.array([0.02, -0.01, 0.05]), 0.01
    q, r, z = np.eye(15) * 1e-6, np.eye(3) * 0.25, np.array([19.0, 6.0, -40.5])
    ours = SigmaPointFilter(x0, p0)
    ours.predict(propagate, q, accel, gyro, dt, g)
    theirs = UnscentedKalmanFilter(15, 3, dt, lambda s: magnetometer_model(s[None], field)[0],
                                   lambda s, dt: propagate(s[None], accel, gyro, dt, g)[0],
                                   MerweScaledSigmaPoints(15, 0.5, 2.0, 0.0))
    theirs.x, theirs.P, theirs.Q, theirs.R = x0.copy(), p0.copy(), q, r
    theirs.predict()
    assert np.allclose(ours.x, theirs.x, rtol=1e-12, atol=1e-12)
    assert np.allclose(ours.P, theirs.P, rtol=1e-9, atol=1e-15)
    assert ours.update(z, magnetometer_model, r, field).accepted
    theirs.update(z)
    assert np.allclose(ours.x, theirs.x, rtol=1e-9, atol=1e-12)
    assert np.allclose(ours.P, theirs.P, rtol=1e-8, atol=1e-15)
