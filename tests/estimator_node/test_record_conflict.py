"""The prior divided out of a posterior (estimator_node.record_conflict), and the battery filter that sets a
health record aside when a flight contradicts it."""
from __future__ import annotations

import numpy as np
import pytest

from estimator_node.record_conflict import conflict, without_prior


def posterior(prior_mean, prior_information, h, y, r):
    """The linear Gaussian posterior of a constant state from readings ``y = h x + noise(r)``, in information
    form (zero information on a state: no prior on it)."""
    information = prior_information + h.T @ h / r
    p = np.linalg.inv(information)
    return p @ (prior_information @ prior_mean + h.T @ y / r), p


@pytest.mark.fast
def test_the_prior_divided_out_is_the_posterior_of_the_data_alone():
    """A constant two-state system read through a varying gain: the posterior with a prior on state 1, that
    prior divided out, equals the posterior with no prior on state 1, to rounding."""
    rng = np.random.default_rng(0)
    truth = np.array([0.3, 0.55])
    h = np.column_stack([np.ones(200), rng.uniform(0.5, 2.0, 200)])
    y = h @ truth + rng.normal(0.0, 0.1, 200)
    mean, variance = np.array([0.0, 1.0]), np.array([1.0, 0.01])
    x, p = posterior(mean, np.diag(1.0 / variance), h, y, 0.01)
    x_data, p_data = without_prior(x, p, 1, mean[1], variance[1])
    x_none, p_none = posterior(mean, np.diag([1.0 / variance[0], 0.0]), h, y, 0.01)
    np.testing.assert_allclose(x_data, x_none, rtol=1e-9)
    np.testing.assert_allclose(p_data, p_none, rtol=1e-9)
    assert x[1] > x_data[1] + 0.01  # the prior at 1.0 had held the estimate towards it
    z = conflict(x_data, p_data, 1, mean[1], variance[1])
    assert z == pytest.approx((x_none[1] - 1.0) / np.sqrt(variance[1] + p_none[1, 1]))
    assert z < -4.0  # 0.55 against a prior of 1.0 +- 0.1


@pytest.mark.fast
def test_a_posterior_that_is_still_the_prior_leaves_no_data_to_divide_out():
    p = np.diag([0.5, 0.01])  # state 1 holds its prior's variance: nothing was learnt of it
    assert without_prior(np.array([0.0, 1.0]), p, 1, 1.0, 0.01) is None


def fly_alone(params, mission_seed):
    """The campaign's random mission ``mission_seed`` with its battery faults, flown by the estimator alone."""
    from uav_direct.flown import fly, new_estimator
    from uav_model.scenario import parse_scenario
    from uav_sim_node.citygen import random_scenario
    from uav_sim_node.flight import Flight

    scenario = parse_scenario(random_scenario(mission_seed, battery_faults=True), f"mission_{mission_seed}")
    flight, estimator = Flight(scenario, params, scenario.seed), new_estimator(params, scenario)
    fly(flight, estimator, float("inf"))
    return estimator.battery


def test_a_capacity_that_moves_is_a_change_of_the_pack_not_a_record_to_set_aside(params, monkeypatch):
    """Held-out mission 1061: a pack at 98 % of its rating charged to 23 %, whose r0 ramps to x1.5 from 138 s,
    too gently for the change test. The filter puts the fall into the charge and the capacity, and the data's
    capacity, which agreed with the record (z 0.4 at 130 s), moves away from it: a change of the pack, so the
    record stands. Without that guard the record was set aside at 167 s (z -4.0), and the cloud landed a
    flight that completes alone (docs/campaign_heldout_battery)."""
    import estimator_node.battery as battery

    assert fly_alone(params, 1061).record_set_aside is None
    monkeypatch.setattr(battery, "CHANGE_SIGMAS", np.inf)
    assert fly_alone(params, 1061).record_set_aside < -4.0
