"""Risk of paper 5.3 on predictions whose answer is known in closed form, and the decision logic."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.stats import norm

from cloud_planner_node.prediction import Belief, Prediction
from cloud_planner_node.risk import (CONTINUE, REPLAN_BATTERY, REPLAN_COLLISION, Thresholds, assess, battery_risk,
                                     collision_probability, end_of_life, predicted_path)
from uav_model.city import City

pytestmark = pytest.mark.fast
WALL = City(np.array([[0.0, 100.0, 10.0, 20.0]]), np.array([30.0]), ("b",), np.array([-50.0, 150.0, -50.0, 50.0]))


def belief(position_var: float = 0.0, soc: float = 0.9) -> Belief:
    """A belief at the origin, at rest, with position variance ``position_var`` [m^2] on each axis."""
    eye = np.eye(3)
    return Belief(0.0, np.zeros(3), eye * position_var, np.zeros(3), eye * 0.01, np.zeros(3), eye * 1e-4, soc, 1e-4,
                  0.0, 1.0, np.full(8, 0.27), np.full(8, 0.01), np.full(8, 2e-5), np.full(8, 1e-6), 79200.0, 100.0,
                  0.015, 0.001)


def ends(samples: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every sample's end time, failsafe tier, failsafe flag and tier times, for predictions whose statistics
    ignore them."""
    return np.zeros(samples), np.zeros(samples, dtype=int), np.zeros(samples, dtype=bool), np.full((samples, 2), np.inf)


def straight_pass(samples: int, lateral_sd: float, gap: float, records: int = 50):
    """Samples flying along x at y = 10 - gap (the wall is y = 10), each at its own lateral offset."""
    rng = np.random.default_rng(0)
    offset = rng.normal(0.0, lateral_sd, samples)
    pos = np.zeros((samples, records, 3))
    pos[:, :, 0] = np.linspace(0.0, 100.0, records)
    pos[:, :, 1] = (10.0 - gap + offset)[:, None]
    pos[:, :, 2] = 10.0
    soc = np.full((samples, records), 0.9)
    return Prediction(0.0, 1.0, pos, soc, np.full((samples, records), 24.0), np.ones(samples, dtype=int),
                      np.full(samples, records - 1), np.zeros(samples, dtype=int), *ends(samples)), offset


@pytest.mark.parametrize("gap, lateral_sd", [(1.5, 0.5), (1.2, 0.6), (0.8, 0.4)])
def test_a_straight_pass_by_one_building_gives_the_closed_form_probability(gap, lateral_sd):
    """The samples' spread is the position uncertainty (they carry the SPKF's error): f = Phi((dsafe - mu) / sd)."""
    prediction, offset = straight_pass(4000, lateral_sd, gap)
    f = collision_probability(prediction, WALL, dsafe=1.0).f[:, 0]
    d = np.maximum(gap - offset, 0.0)  # the distance of each sample to the wall (0 inside it)
    exact = norm.cdf((1.0 - d.mean()) / d.std(ddof=1))
    assert np.allclose(f, exact, atol=1e-12)
    closed = norm.cdf((1.0 - gap) / lateral_sd)  # the population's value
    assert f[0] == pytest.approx(closed, abs=0.02)


def test_a_building_below_the_flight_altitude_is_no_hazard():
    low = City(WALL.rectangles, np.array([5.0]), WALL.names, WALL.bounds)
    prediction, _ = straight_pass(100, 0.3, 0.5)
    assert collision_probability(prediction, low, 1.0).f.max() == 0.0
    assert collision_probability(prediction, WALL, 1.0).f.max() > 0.5


def test_the_vertex_distance_is_the_papers_option():
    prediction, _ = straight_pass(200, 0.3, 1.5)  # mid-wall, 1.5 m from the side, 50 m from any corner
    assert collision_probability(prediction, WALL, 1.0, vertex=True).f[25, 0] < 1e-6
    assert collision_probability(prediction, WALL, 1.0).f[25, 0] > 0.01


def test_the_paths_risk_is_the_share_of_samples_that_come_within_dsafe_anywhere():
    """Samples whose lateral offset is drawn afresh at each of R records: each step comes within dsafe with
    p = Phi((dsafe - gap) / sd), the path with 1 - (1 - p)^R; the worst step says p, the path far more."""
    samples, records, gap, sd = 20000, 50, 1.5, 0.3
    prediction, _ = straight_pass(samples, 0.0, gap, records)
    rng = np.random.default_rng(1)
    prediction.position[:, :, 1] += rng.normal(0.0, sd, (samples, records))
    p = norm.cdf((1.0 - gap) / sd)
    step, path = assess(prediction, WALL, Thresholds(), 17.0), assess(prediction, WALL, Thresholds(path=True), 17.0)
    assert step.fc_max == pytest.approx(p, abs=0.01) and step.decision == CONTINUE
    exact = 1.0 - (1.0 - p) ** np.arange(1, records + 1)  # F_path(n) rises along the pass
    assert np.allclose(path.fc, exact, atol=0.01) and path.fc_max == pytest.approx(exact[-1], abs=0.01)
    assert path.decision == REPLAN_COLLISION and path.fc_max_building == 0
    # its time is the samples' median first breach; T_avail the first record the path's risk exceeds tau_fail
    first = np.argmax(1.0 - (1.0 - p) ** np.arange(1, records + 1) >= 0.5 * exact[-1])
    assert abs(path.fc_max_time - prediction.times[first]) <= 1.0
    assert path.t_avail == pytest.approx(prediction.times[np.argmax(exact > 0.8)] - 0.5, abs=1.0)
    # where no sample comes within dsafe, the path adds nothing to eq 19's steps
    clear, _ = straight_pass(500, 0.1, 3.0)
    assert assess(clear, WALL, Thresholds(path=True), 17.0).fc.tolist() == assess(clear, WALL, Thresholds(), 17.0).fc.tolist()


def test_constant_current_discharge_gives_the_known_rul():
    """SoC falling linearly at I / Q from 0.3 crosses the 0.1 floor at t = 0.2 Q / I."""
    current, capacity, records, dt = 60.0, 79200.0, 400, 1.0
    t = np.arange(records) * dt
    soc = np.tile(0.3 - current * t / capacity, (5, 1))
    pred = Prediction(0.0, dt, np.zeros((5, records, 3)), soc, np.full((5, records), 22.0), np.ones(5, dtype=int),
                      np.full(5, records - 1), np.zeros(5, dtype=int), *ends(5))
    eol = end_of_life(pred, soc_floor=0.1, cutoff_voltage=17.0)
    assert eol * dt == pytest.approx(np.full(5, 0.2 * capacity / current), abs=dt)
    profile = battery_risk(pred, 0.1, 17.0)
    assert profile[int(0.2 * capacity / current) - 2] == 0.0 and profile[-1] == 1.0
    # a mission that ends before the floor is reached does not fail on the battery
    early = dataclasses.replace(pred, end_index=np.full(5, 200))
    assert battery_risk(early, 0.1, 17.0)[-1] == 0.0


def test_decision_cause_and_time_available():
    th = Thresholds(link_latency=0.5)
    risky, _ = straight_pass(500, 0.1, 0.3)  # hugging the wall from the start
    a = assess(risky, WALL, th, 17.0)
    assert a.decision == REPLAN_COLLISION and a.fc_max > 0.8 and a.fc_max_building == 0
    assert a.t_avail == pytest.approx(-0.5)  # already in the risky segment: nothing left net of latency
    safe, _ = straight_pass(500, 0.1, 5.0)
    assert assess(safe, WALL, th, 17.0).decision == CONTINUE
    soc = np.tile(np.linspace(0.3, 0.0, 50), (500, 1))
    empty = dataclasses.replace(safe, soc=soc)
    b = assess(empty, WALL, th, 17.0)
    assert b.decision == REPLAN_BATTERY and b.frul_max == 1.0
    assert b.t_avail == pytest.approx(np.argmax(soc[0] < 0.1) - 0.5)


def test_the_predicted_path_is_the_flying_samples_mean_with_their_95_percent_band():
    prediction, offset = straight_pass(4000, 0.5, 1.5)
    end = prediction.end_index.copy()
    end[:2000] = 9  # half the samples stop at record 9, the rest fly on
    prediction = dataclasses.replace(prediction, end_index=end)
    mean, band = predicted_path(prediction)
    assert mean.shape == band.shape == (50, 3)
    assert mean[0, 1] == pytest.approx(8.5 + offset.mean(), abs=1e-9)
    assert mean[30, 1] == pytest.approx(8.5 + offset[2000:].mean(), abs=1e-9)  # of those still flying
    assert band[0, 1] == pytest.approx(1.959964 * offset.std(ddof=1), rel=1e-9)
    assert band[0, 0] == pytest.approx(0.0, abs=1e-9) and band[0, 1] == pytest.approx(0.98, abs=0.05)
    assert np.allclose(assess(prediction, WALL, Thresholds(), 17.0).path_mean, mean, equal_nan=True)


def test_the_cloud_parameters_choose_where_d_is_measured_from_and_the_paths_risk():
    from cloud_planner_node.assessor import AssessorConfig, thresholds_of
    from uav_model.mission import THRESHOLD_DEFAULTS
    from uav_model.airframe import load_params

    params = load_params()
    paper = thresholds_of(THRESHOLD_DEFAULTS, params, AssessorConfig())
    assert (paper.radius, paper.path, paper.rule_losses) == (0.0, False, False)
    assert paper.dsafe == THRESHOLD_DEFAULTS["dsafe"]
    hull = thresholds_of(THRESHOLD_DEFAULTS, params, AssessorConfig(dsafe_from_hull=True, path_risk=True,
                                                                    rule_losses=True))
    assert (hull.radius, hull.path, hull.rule_losses) == (params.frame.radius, True, True)


def test_the_flight_rules_losses_count_from_where_they_end_the_samples():
    """A quarter of the samples hit the ground at record 20 and another at 30, far from the wall: the paper's
    F_c does not see them; with the rules' losses F_c is their share from those records on."""
    from uav_model.flight_rules import Outcome

    prediction, _ = straight_pass(400, 0.1, 8.0)  # 8 m off the wall: f ~ 0
    prediction.status[:100], prediction.end_index[:100] = Outcome.HARD_LANDING, 20
    prediction.status[100:200], prediction.end_index[100:200] = Outcome.LOST_CONTROL, 30
    paper = assess(prediction, WALL, Thresholds(), 17.0)
    assert paper.fc_max < 1e-6 and paper.decision == CONTINUE
    rules = assess(prediction, WALL, Thresholds(tau_fail=0.4, rule_losses=True), 17.0)
    assert rules.fc[19] < 1e-6 and rules.fc[20] == 0.25 and rules.fc[29] == 0.25 and rules.fc[30] == 0.5
    assert rules.fc_max == rules.f_mfail == 0.5 and rules.fc_max_building == -1
    assert rules.decision == REPLAN_COLLISION and rules.t_avail == pytest.approx(30.0 - 0.5)
