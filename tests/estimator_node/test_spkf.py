"""The sigma-point filter core: exact on linear models, gating, angles on the circle."""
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
