"""The cloud's prediction: the same vehicle as the simulator, what the coarse step costs, how the risk
estimate converges with the sample count, and whether the predicted distribution covers the truth."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pytest

from cloud_planner_node.assessor import AssessorConfig, MissionAssessor
from cloud_planner_node.prediction import (MEASURED_HEIGHT_HOLD, MEASURED_NAVIGATION_FLOOR, Belief, PlanReference,
                                           Predictor, WindBelief)
from cloud_planner_node.risk import assess, end_of_life
from uav_direct.flown import Trace, belief_of, flown_to, fly
from uav_studies.evaluation import navigation_errors
from uav_model.scenario import load_scenario


def truth_at(trace: Trace, times: np.ndarray) -> np.ndarray:
    """The true positions of ``trace`` at ``times``, held after its end."""
    truth = np.asarray(trace.truth_x)[:, :3]
    return truth[np.clip(np.searchsorted(np.asarray(trace.nav_t), times - 1e-6), 0, len(truth) - 1)]


def test_the_coarse_step_tracks_the_fine_one(params):
    """Predictor at 50 ms against the simulator's 5 ms step, same belief: mean paths within 15 cm (4 cm on
    average), an eighth of the SPKF's position spread, and the same landing time."""
    _, _, belief, wind, assessor, plan = flown_to(params, "nominal", 20.0)
    calm = dataclasses.replace(wind, w20=0.0)
    coarse = Predictor(params, 10.0, dt=0.05, record_every=0.2).predict(belief, calm, [plan], 20, seed=1)
    fine = Predictor(params, 10.0, dt=0.005, record_every=0.2).predict(belief, calm, [plan], 20, seed=1)
    n = min(coarse.position.shape[1], fine.position.shape[1])
    gap = np.linalg.norm(coarse.position[:, :n].mean(0) - fine.position[:, :n].mean(0), axis=1)
    print(f"coarse vs fine step: max {gap.max():.3f} m, mean {gap.mean():.3f} m; "
          f"end {coarse.end_index.mean() * 0.2:.1f} vs {fine.end_index.mean() * 0.2:.1f} s after t0")
    assert gap.max() < 0.15 and gap.mean() < 0.05
    assert abs(coarse.end_index.mean() - fine.end_index.mean()) <= 2  # the same landing time within 0.4 s


def test_prediction_matches_the_truth_flight(params):
    """From an estimate at 20 s the predicted landing time and path follow what the simulator then flies:
    the mean path within the samples' horizontal spread (the vehicle carries its estimation error)."""
    flight, estimator, belief, wind, assessor, plan = flown_to(params, "nominal", 20.0)
    pred = assessor.predictor.predict(belief, wind, [plan], 100, seed=3)
    true = truth_at(fly(flight, estimator), pred.times)
    t_end_pred = pred.t0 + pred.dt_record * pred.end_index.mean()
    assert t_end_pred == pytest.approx(flight.time, abs=1.0)
    err = np.linalg.norm(pred.position.mean(0)[:, :2] - true[:, :2], axis=1)
    spread = np.sqrt(pred.position[:, :, :2].var(axis=0).sum(axis=1))
    print(f"mean path off the truth by {np.median(err):.2f} m (median), spread {np.median(spread):.2f} m")
    assert np.median(err) < 1.5 * np.median(spread)


def test_the_samples_start_at_the_height_the_vehicle_holds_not_at_the_gps_estimate(params):
    """The altitude loop holds the reference height on the vehicle's own height sensors, within
    MEASURED_HEIGHT_HOLD (here measured on motor_fault, its motor 2 weakened at 25 s), while the GPS-only
    estimate of height errs by decimetres. The samples' start is the estimate's Gaussian conditioned on the
    held height, a Kalman update in closed form; with the hold off, the estimate's own."""
    flight, estimator, _, wind, assessor, plan = flown_to(params, "motor_fault", 10.0)
    hold, gps = [], []
    while flight.time < 60.0:
        trace = fly(flight, estimator, until=flight.time + 0.1)
        hold.append(flight.state.position[0, 2] - flight.reference()[0][2])
        gps += [x[2] - truth[2] for x, truth in zip(trace.nav_x, trace.truth_x)]
    hold_rms, gps_rms = np.sqrt(np.mean(np.square(hold))), np.sqrt(np.mean(np.square(gps)))
    print(f"height about the reference: {hold_rms:.3f} m RMS; GPS-only height estimate: {gps_rms:.2f} m RMS")
    assert hold_rms < MEASURED_HEIGHT_HOLD < gps_rms / 5
    belief = belief_of(estimator, flight.time, flight.onboard_soc)
    cov = np.array([[0.36, 0.0, 0.1], [0.0, 0.36, 0.0], [0.1, 0.0, 0.36]])
    b = dataclasses.replace(belief, position=belief.position + [0.0, 0.0, -1.2], position_cov=cov)
    held = float(plan.trajectory.sample(np.array([b.t - plan.t0]))[0][0, 2])
    predictor = Predictor(params, 10.0, height_hold_sd=MEASURED_HEIGHT_HOLD)
    mean, start_cov = predictor.start_position(b, plan)
    s2 = MEASURED_HEIGHT_HOLD**2
    gain = cov[:, 2] / (cov[2, 2] + s2)
    assert mean == pytest.approx(b.position + gain * (held - b.position[2]))
    assert mean[2] == pytest.approx(held, abs=0.02)
    assert mean[0] - b.position[0] == pytest.approx(0.1 / 0.36 * (held - b.position[2]), rel=0.01)  # x, correlated
    assert start_cov[2, 2] == pytest.approx(cov[2, 2] * s2 / (cov[2, 2] + s2))
    assert start_cov[1, 1] == pytest.approx(0.36)  # y: uncorrelated, nothing learnt
    pred = predictor.predict(b, dataclasses.replace(wind, w20=0.0), [plan], 400, seed=2)
    assert pred.position[:, 0, 2].mean() == pytest.approx(held, abs=0.02)
    assert pred.position[:, 0, 2].std() < 0.06
    mean, start_cov = Predictor(params, 10.0).start_position(b, plan)  # the default: off
    assert np.array_equal(mean, b.position) and np.array_equal(start_cov, cov)


def test_the_risk_estimates_standard_error_shrinks_as_one_over_sqrt_m(params):
    """Before the fault, where F_c^max is about 0.37: away from 0 and 1, where its estimate saturates."""
    _, _, belief, wind, assessor, plan = flown_to(params, "motor_fault", 20.0)
    spread = {}
    for m in (16, 64):
        values = [assessor.assess(belief, wind, plan, seed, samples=m)[0].fc_max for seed in range(12)]
        spread[m] = np.std(values, ddof=1)
    ratio = spread[16] / spread[64]
    print(f"std of fc_max: M=16 {spread[16]:.4f}, M=64 {spread[64]:.4f}, ratio {ratio:.2f} (1/sqrt(M): 2)")
    assert 1.3 < ratio < 3.2


@dataclass(frozen=True)
class SeededFlight:
    """nominal flown on one seed with its estimator: its state at 5 s (on the pad, five GPS fixes in) and at
    20 s (in flight), and what it flew from each of them to its end."""

    seed: int
    assessor: MissionAssessor
    wind: WindBelief
    plan: PlanReference
    pad: Belief
    cruise: Belief
    from_pad: Trace     # 5 s to the end
    from_cruise: Trace  # 20 s to the end


@pytest.fixture(scope="module")
def seeded_flights(params) -> list[SeededFlight]:
    """Seeds 1-8 of nominal, each flown once for both coverage tests below."""
    flights = []
    for seed in range(1, 9):
        flight, estimator, pad, wind, assessor, plan = flown_to(params, "nominal", 5.0, seed=seed)
        early = fly(flight, estimator, until=20.0)
        cruise = belief_of(estimator, flight.time, flight.onboard_soc)
        late = fly(flight, estimator)
        flights.append(SeededFlight(seed, assessor, wind, plan, pad, cruise, early.joined(late), late))
    return flights


def test_the_predicted_distribution_covers_the_true_position(seeded_flights):
    """Over repeated seeded flights the truth lies inside the predicted 95 % band (mean +- 1.96 sd of the
    samples, per horizontal axis) about 95 % of the horizon: the samples carry the estimator's error as the
    vehicle, flying on its estimate, does. The same flights measure the correlation time of that error,
    which the predictor's Gauss-Markov model takes as ``navigation_time_constant``."""
    inside, lagged, power, lag = [], 0.0, 0.0, 250  # 5 s at 50 Hz
    for f in seeded_flights:
        pred = f.assessor.predictor.predict(f.cruise, f.wind, [f.plan], 200, f.seed)
        errors = navigation_errors(f.from_cruise)[:, :2]
        lagged += np.sum(errors[lag:] * errors[:-lag])
        power += np.sum(errors[:-lag] ** 2)
        active = pred.active().all(axis=0)
        sd = pred.position.std(axis=0)
        inside.append((np.abs(truth_at(f.from_cruise, pred.times) - pred.position.mean(0)) < 1.96 * sd)[active, :2]
                      .ravel())
        print(f"seed {f.seed}: truth inside the 95 % band {inside[-1].mean():.1%} of the horizon")
    coverage = np.concatenate(inside).mean()
    predictor = seeded_flights[0].assessor.predictor
    tau = -lag * 0.02 / np.log(lagged / power)
    print(f"all seeds: {coverage:.1%}; navigation error correlation time {tau:.1f} s "
          f"(predictor: {predictor.navigation_time_constant:g} s)")
    assert 0.88 <= coverage <= 0.99
    assert 0.5 < tau / predictor.navigation_time_constant < 2.0


def test_from_the_pad_the_error_follows_the_filters_convergence(params, seeded_flights):
    """On the pad, five GPS fixes in, the SPKF holds 1.5 m of horizontal sd; in steady flight it holds 0.6 m,
    and its error shrinks with it. Held for the whole horizon, the variance of the moment puts the truth
    inside the 95 % band nearly all of the time (a band too wide: the risk of every narrow pass
    over-forecast); converging to the floor (``navigation_floor``) it covers the truth as a 95 % band
    should. The floor is the estimator's own sd in steady flight, measured on the same flights."""
    held, converging, steady = [], [], []
    floor = MissionAssessor(load_scenario("nominal").mission, params,
                            AssessorConfig(navigation_floor=MEASURED_NAVIGATION_FLOOR))
    for f in seeded_flights:
        preds = [a.predictor.predict(f.pad, f.wind, [f.plan], 200, f.seed) for a in (f.assessor, floor)]
        for pred, inside in zip(preds, (held, converging)):
            sd = pred.position.std(axis=0)
            active = pred.active().all(axis=0)
            inside.append((np.abs(truth_at(f.from_pad, pred.times) - pred.position.mean(0)) < 1.96 * sd)[active, :2]
                          .ravel())
        p = np.asarray(f.from_pad.nav_P)[np.asarray(f.from_pad.nav_t) > 60.0]
        steady.append(np.sqrt(p[:, [0, 1], [0, 1]].mean()))
    cover_held, cover_converging = np.concatenate(held).mean(), np.concatenate(converging).mean()
    print(f"from 5 s: truth inside the 95 % band {cover_held:.1%} with the variance held, {cover_converging:.1%} "
          f"converging to {MEASURED_NAVIGATION_FLOOR} m; the SPKF's sd after 60 s {np.mean(steady):.2f} m")
    assert cover_held > 0.99
    assert 0.88 <= cover_converging <= 0.99
    assert np.mean(steady) == pytest.approx(MEASURED_NAVIGATION_FLOOR, rel=0.15)


def test_the_convergence_scale_is_the_gps_information_down_to_the_floor(params):
    """sqrt(v / v0) with 1/v growing by rate / sigma^2 per second (1 Hz, 3 m: 1/9 m^-2 a second) until the
    floor; 1 everywhere when the belief is already under the floor or the floor is 0."""
    _, _, belief, _, assessor, _ = flown_to(params, "nominal", 5.0)
    predictor = MissionAssessor(assessor.mission, params,
                                AssessorConfig(navigation_floor=MEASURED_NAVIGATION_FLOOR)).predictor
    v0 = float(np.trace(belief.position_cov[:2, :2])) / 2
    scale = predictor.navigation_scale(belief, 1.0)
    assert scale[0] == 1.0
    assert scale[10] ** 2 * v0 == pytest.approx(1.0 / (1.0 / v0 + 10.0 / 9.0))
    assert scale[-1] ** 2 * v0 == pytest.approx(MEASURED_NAVIGATION_FLOOR**2)
    assert np.all(np.diff(scale) <= 0.0)
    assert np.array_equal(assessor.predictor.navigation_scale(belief, 1.0), [1.0])
    converged = dataclasses.replace(belief, position_cov=0.1 * np.eye(3))
    assert np.array_equal(predictor.navigation_scale(converged, 1.0), [1.0])


def test_hover_discharge_end_of_life_is_what_the_pack_gives(params):
    """A pack at 20 % hovering: the predicted EOL at the 10 % floor is (0.1 Q) / I_hover."""
    _, _, belief, wind, assessor, plan = flown_to(params, "nominal", 20.0)
    hover = assessor.reference(flight_plan_hover(belief.position), belief.t)
    low = dataclasses.replace(belief, soc=0.2, soc_var=1e-8, capacity_std=1e-6)
    pred = Predictor(params, 10.0, horizon=400.0, settle=400.0).predict(low, dataclasses.replace(wind, w20=0.0),
                                                                          [hover], 8, seed=1)
    eol = end_of_life(pred, 0.1, params.battery.cutoff_voltage) * pred.dt_record
    soc_rate = (pred.soc[:, 10] - pred.soc[:, 60]) / (50 * pred.dt_record)  # = I_hover / Q of the samples
    assert eol == pytest.approx(0.1 / soc_rate, rel=0.03)
    assert eol == pytest.approx(0.1 * low.capacity / (840.8 / 21.0), rel=0.1)  # the written hover power, 841 W
    a = assess(pred, assessor.mission.city, assessor.thresholds, params.battery.cutoff_voltage)
    assert a.frul_max == 1.0 and a.decision == 2


def test_the_samples_fly_a_rise_of_the_pack_resistance_on_for_an_exponential_time(params):
    """A belief whose R0 rises at rho (a cell going bad): hovering at a current I, each sample's terminal voltage
    stands below the same sample's without the rise (the rise's draws are a stream of their own, so the
    rest is drawn alike) by rho min(t, T_n) I, T_n exponential of mean r0_rise_time: on average
    rho T (1 - exp(-t / T)) I, within 10 % at t = 120 s."""
    _, _, belief, wind, assessor, plan = flown_to(params, "nominal", 20.0)
    hover = assessor.reference(flight_plan_hover(belief.position), belief.t)
    steady = dataclasses.replace(belief, soc=0.6, soc_var=1e-8, capacity_std=1e-6)
    rho, rise_time = 7.5e-4, params.battery.r0_rise_time  # [ohm/s]: bad_cell's ramp, x4 over 60 s
    calm = dataclasses.replace(wind, w20=0.0)
    predictor = Predictor(params, 10.0, horizon=150.0, settle=150.0)
    held, rising = (predictor.predict(dataclasses.replace(steady, r0_rate=r, r0_rate_std=0.0), calm, [hover], 200,
                                      seed=2) for r in (0.0, rho))
    assert np.array_equal(held.position[:, 0], rising.position[:, 0])  # the same draws
    k, t = 600, 600 * held.dt_record  # 120 s on
    current = (held.soc[:, k - 50] - held.soc[:, k + 50]).mean() / (100 * held.dt_record) * steady.capacity
    gap = (held.voltage[:, k] - rising.voltage[:, k]).mean()
    expected = rho * rise_time * -np.expm1(-t / rise_time) * current
    print(f"voltage below the held resistance's at {t:.0f} s: {gap:.3f} V, expected {expected:.3f} V "
          f"(I = {current:.1f} A)")
    assert gap == pytest.approx(expected, rel=0.1)
    assert (held.voltage[:, k] - rising.voltage[:, k]).min() >= 0.0


def flight_plan_hover(position):
    from uav_model.plan import REASON_COLLISION_RISK, Plan

    p = np.array([position[0], position[1], 10.0])
    return Plan(1, REASON_COLLISION_RISK, "test", np.array([p, p + [0.01, 0.0, 0.0]]), 1.0, False)


@pytest.mark.parametrize("scenario, t", [("motor_fault", 30.0), ("low_battery", 120.0)])
def test_a_prediction_is_the_same_on_any_number_of_threads(params, scenario, t):
    """The samples split over 1, 2 or 3 threads fly the same flights (their noise is keyed by the sample id),
    the failsafe plans of low_battery's samples included, so the records join to the same arrays."""
    _, _, belief, wind, assessor, plan = flown_to(params, scenario, t)
    predictions = []
    for threads in (1, 2, 3):
        assessor.predictor.threads = threads
        predictions.append(assessor.predictor.predict(belief, wind, [plan], 200, seed=4))
    one = predictions[0]
    assert scenario != "low_battery" or one.failsafe.any()
    for other in predictions[1:]:
        for field in ("position", "soc", "voltage", "status", "end_index", "end_time", "tier", "failsafe"):
            assert np.array_equal(getattr(one, field), getattr(other, field)), field
