"""Other vehicles as moving obstacles (cloud_planner_node.traffic): eq 19 between two uncertain positions
against its closed form, both uncertainties counted, a vehicle at rest an obstacle where it ended, records
paired in time, the dynamic bound, and F_c as the maximum over buildings and vehicles."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.special import ndtr

from cloud_planner_node.prediction import NO_CITY, Prediction
from cloud_planner_node.risk import Thresholds, assess
from cloud_planner_node.traffic import SafetyBound, Traffic, pair_probability

pytestmark = pytest.mark.fast
RADII = 1.8


def _prediction(x: np.ndarray, t0: float = 0.0, dt: float = 0.2, end: np.ndarray | None = None) -> Prediction:
    """Samples (S, R) of x positions on the line y = 0 at 10 m."""
    s, r = x.shape
    position = np.stack([x, np.zeros_like(x), np.full_like(x, 10.0)], axis=2)
    end_index = np.full(s, r - 1) if end is None else end
    return Prediction(t0, dt, position, np.ones((s, r)), np.full((s, r), 24.0), np.zeros(s, dtype=int), end_index,
                      np.zeros(s, dtype=int), np.zeros(s), np.zeros(s, dtype=int), np.zeros(s, dtype=bool),
                      np.full((s, 2), np.inf))


def _pair(m: int, gap: float, sd_a: float, sd_b: float, records: int = 5, seed: int = 1):
    rng = np.random.default_rng(seed)
    a = rng.normal(0.0, sd_a, (m, 1)) + np.zeros((1, records))
    b = gap + rng.normal(0.0, sd_b, (m, 1)) + np.zeros((1, records))
    return _prediction(a), _prediction(b)


def test_the_risk_between_two_vehicles_is_the_normal_law_of_their_hull_distance():
    a, b = _pair(4000, 5.0, 1.0, 1.0)
    f = pair_probability(a, b, RADII, SafetyBound(1.0))
    expected = ndtr((1.0 - (5.0 - RADII)) / np.sqrt(2.0))  # D = x_b - x_a - 1.8, sd sqrt(1 + 1)
    assert f == pytest.approx(np.full(5, expected), abs=0.006)
    assert pair_probability(b, a, RADII, SafetyBound(1.0)) == pytest.approx(f, abs=1e-12)  # symmetric


def test_both_vehicles_uncertainties_count():
    one = pair_probability(*_pair(4000, 4.0, 1.0, 0.0), RADII, SafetyBound(1.0))[0]
    both = pair_probability(*_pair(4000, 4.0, 1.0, 1.0), RADII, SafetyBound(1.0))[0]
    assert one == pytest.approx(ndtr((1.0 - 2.2) / 1.0), abs=0.01)
    assert both == pytest.approx(ndtr((1.0 - 2.2) / np.sqrt(2.0)), abs=0.01) and both > one + 0.05


def test_a_vehicle_at_rest_stays_an_obstacle_where_it_ended_and_records_pair_by_time():
    a, b = _pair(400, 2.5, 0.3, 0.3, records=10)
    x = b.position[:, :, 0].copy()
    x[:, 5:] = 500.0  # after its end the record says nothing: the sample stays at its end
    landed = _prediction(x, end=np.full(400, 4))
    f = pair_probability(a, landed, RADII, SafetyBound(1.0))
    assert (f > 0.5).all() and f == pytest.approx(np.full(10, f[0]), abs=1e-12)
    assert pair_probability(landed, a, RADII, SafetyBound(1.0)) == pytest.approx(f, abs=1e-12)  # one quantity
    short = _prediction(b.position[:, :3, 0])  # a prediction of 3 records: held past its last
    assert pair_probability(a, short, RADII, SafetyBound(1.0)) == pytest.approx(f, abs=1e-12)
    both = pair_probability(_prediction(a.position[:, :, 0], end=np.full(400, 4)), landed, RADII, SafetyBound(1.0))
    assert (both[:5] > 0.5).all() and (both[5:] == 0.0).all()  # two vehicles at rest cannot come closer
    x = np.concatenate([np.full((400, 3), 100.0), b.position[:, :, 0]], axis=1)  # b from 3 records earlier
    early = _prediction(x, t0=-0.6)
    assert pair_probability(a, early, RADII, SafetyBound(1.0)) == pytest.approx(
        pair_probability(a, b, RADII, SafetyBound(1.0)), abs=1e-12)
    late = _prediction(b.position[:, 2:, 0], t0=0.4)  # b from 2 records later: a's first two meet nothing
    f_late = pair_probability(a, late, RADII, SafetyBound(1.0))
    full = pair_probability(a, b, RADII, SafetyBound(1.0))
    assert (f_late[:2] == 0.0).all() and f_late[2:] == pytest.approx(full[2:], abs=1e-12)
    with pytest.raises(ValueError, match="recorded every"):
        pair_probability(a, _prediction(b.position[:, :, 0], dt=0.1), RADII, SafetyBound(1.0))


def test_the_dynamic_bound_widens_dsafe_by_what_the_pair_closes_before_it_can_act():
    t = 0.2 * np.arange(20)
    a = np.tile(1.0 * t, (2000, 1)) + np.random.default_rng(2).normal(0.0, 0.5, (2000, 1))
    b = np.tile(30.0 - 1.0 * t, (2000, 1)) + np.random.default_rng(3).normal(0.0, 0.5, (2000, 1))
    pa, pb = _prediction(a), _prediction(b)
    bound = SafetyBound(1.0, True, reaction_time=1.5, gust_sigma=0.4)
    dynamic, static = pair_probability(pa, pb, RADII, bound), pair_probability(pa, pb, RADII, SafetyBound(1.0))
    mu = 30.0 - 2.0 * t - RADII
    widened = 1.0 + (2.0 + 0.4) * 1.5  # closing at 2 m/s
    assert dynamic == pytest.approx(ndtr((widened - mu) / np.sqrt(0.5)), abs=0.02)
    assert static == pytest.approx(ndtr((1.0 - mu) / np.sqrt(0.5)), abs=0.02)
    assert (dynamic >= static - 1e-12).all()


def test_f_c_is_the_maximum_over_buildings_and_vehicles():
    a, b = _pair(1000, 3.0, 0.5, 0.5)
    traffic = Traffic(("uav2",), (b,), 0.9, SafetyBound(1.0))
    alone = assess(a, NO_CITY, Thresholds(), 17.0)
    among = assess(a, NO_CITY, Thresholds(), 17.0, traffic=traffic.probability(a))
    assert alone.fc_max == 0.0 and alone.fc_max_vehicle == -1
    assert among.fc_max == pytest.approx(pair_probability(a, b, RADII, SafetyBound(1.0)).max())
    assert among.fc_max_vehicle == 0 and (among.fc_building == -1).all() and among.f_mfail == among.fc_max
    assert len(traffic.without("uav2")) == 0


def test_a_pair_risk_is_found_once_for_both_vehicles_of_a_round():
    a, b = _pair(1000, 3.0, 0.5, 0.5)
    everyone = Traffic(("uav1", "uav2"), (a, b), 0.9, SafetyBound(1.0))
    f_ab = everyone.without("uav1").probability(a)[:, 0]
    f_ba = everyone.without("uav2").probability(b)[:, 0]
    assert np.array_equal(f_ab, f_ba) and np.array_equal(f_ab, pair_probability(a, b, RADII, SafetyBound(1.0)))
    alone = Traffic(("uav1",), (a,), 0.9, SafetyBound(1.0)).probability(b)[:, 0]  # not shared: found anew
    assert not np.array_equal(alone, f_ab) and alone == pytest.approx(f_ab, abs=0.02)
    moved = everyone.replaced("uav2", a)
    assert moved.names == everyone.names and moved.predictions[1] is a and moved.pairs is everyone.pairs


def test_a_landed_vehicle_is_its_belief_at_rest_and_an_obstacle_to_one_landing_on_it(params):
    import dataclasses

    from cloud_planner_node.prediction import Predictor
    from tests.cloud_planner_node.test_risk import belief

    landed = dataclasses.replace(belief(position_var=0.04), position=np.array([3.0, 0.0, 0.0]))
    rest = Predictor(params, 10.0).at_rest(landed, 400, seed=1)
    assert rest.position.shape == (400, 1, 3) and (rest.end_index == 0).all() and (rest.position[:, 0, 2] >= 0).all()
    assert np.allclose(rest.position[:, 0, :2].mean(axis=0), [3.0, 0.0], atol=0.05)  # on the ground, z >= 0
    x = np.full((400, 10), 3.0)
    descending = _prediction(x)  # overhead at 10 m, then down onto it
    descending.position[:, :, 2] = np.linspace(10.0, 0.0, 10)
    f = pair_probability(descending, rest, RADII, SafetyBound(1.0))
    assert f[0] < 0.01 and f[-1] > 0.99  # far above it nothing; on it, certain
