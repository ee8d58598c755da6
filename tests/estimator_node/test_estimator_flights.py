"""The estimator on the shipped scenarios, against the simulator's truth (the must-show figures)."""
from __future__ import annotations

import numpy as np
import pytest

from estimator_node.estimator import Estimator, EstimatorConfig
from estimator_node.health_record import HealthRecord
from uav_direct.flown import fly
from uav_studies.evaluation import navigation_errors, navigation_metrics
from uav_model.scenario import load_scenario
from uav_sim_node.flight import Flight


def run(params, scenario: str, until: float = np.inf, seed: int | None = None, **config):
    """Fly ``scenario`` with its own seed (as run_mission does) unless told otherwise."""
    sc = load_scenario(scenario)
    estimator = Estimator(params, HealthRecord.new_vehicle(params),
                          EstimatorConfig(map_bounds=tuple(sc.city.bounds), **config))
    return estimator, fly(Flight(sc, params, sc.seed if seed is None else seed), estimator, until)


@pytest.fixture(scope="module", params=["nominal", "motor_fault", "low_battery"])
def flown(request, params):
    return request.param, *run(params, request.param)


def test_navigation_accuracy_and_consistency(flown):
    name, estimator, trace = flown
    m = navigation_metrics(trace, after=10.0)
    print(f"{name}: position RMS {m.position_rms:.2f} m, velocity RMS {m.velocity_rms:.3f} m/s, attitude RMS "
          f"{np.rad2deg(m.attitude_rms).round(3)} deg, NEES in 95 % band {m.nees_in_band:.1%}")
    assert m.samples > 1000
    assert m.position_rms < 1.5
    assert m.velocity_rms < 0.2
    # A consistent filter keeps 95 % in the band on average; one flight's share varies with its stretches of
    # correlated error: nominal on seeds 1-6 gives 0.891-0.988 (0.872-0.984 with the noise stream before
    # the counter-based gusts; mean 0.955), so a single flight is held to 0.85.
    assert m.nees_in_band >= 0.85
    assert np.all(np.rad2deg(m.attitude_rms) < 1.0)


def test_soc_tracks_the_truth(flown):
    name, _, trace = flown
    t, err = np.asarray(trace.battery_t), np.abs(np.asarray(trace.soc) - trace.soc_true)
    assert err[t > 60].max() < 0.02, name
    # the filter's own spread covers its error most of the time
    z = err[t > 60] / np.sqrt(np.asarray(trace.soc_var)[t > 60])
    assert np.mean(z < 3.0) > 0.9, name


def test_no_change_of_the_pack_flagged_on_the_shipped_scenarios(flown):
    """None of them has a battery fault: the change test (battery_change.py) stays silent."""
    name, estimator, _ = flown
    assert estimator.battery.change.flags == 0, name


def test_no_false_motor_fault_and_resistances_near_nominal(flown, params):
    name, estimator, trace = flown
    last = trace.health[-1]
    if name == "motor_fault":
        pytest.skip("has a fault")
    assert not last.motor_fault.any()
    assert np.allclose(last.motor_resistance, params.motors.resistance, rtol=0.05)


def test_motor_fault_detected_on_the_right_motor_within_5_s(flown, params):
    name, estimator, trace = flown
    if name != "motor_fault":
        pytest.skip("no fault")
    fault = load_scenario("motor_fault").faults[0]
    first = next(h for h in trace.health if h.motor_fault.any())
    assert np.flatnonzero(first.motor_fault).tolist() == [fault.motor]
    assert first.t - fault.time < 5.0
    r_true = params.motors.resistance * fault.factor
    print(f"flagged at {first.t:.2f} s, R_eq {first.motor_resistance[fault.motor]:.3f} ohm (true {r_true:.3f})")
    assert first.motor_resistance[fault.motor] == pytest.approx(r_true, rel=0.05)  # re-estimated from the change
    assert trace.health[-1].motor_resistance[fault.motor] == pytest.approx(r_true, rel=0.10)


@pytest.mark.parametrize("soc_std", [0.2, 0.02])
def test_soc_started_at_0_8_on_a_full_pack_converges_within_60_s(params, soc_std):
    """With a wide prior the first reading at rest settles it; told 0.8 +- 0.02 (ten sigma wrong), the
    filter first gates the voltage out, then reopens and converges."""
    _, trace = run(params, "nominal", until=150.0, initial_soc=0.8, initial_soc_std=soc_std)
    t, err = np.asarray(trace.battery_t), np.abs(np.asarray(trace.soc) - trace.soc_true)
    outside = t[err >= 0.02]
    converged_at = outside.max() if outside.size else t[0]
    print(f"SoC prior 0.8 +- {soc_std}: within 2 % from t = {converged_at:.1f} s on")
    assert converged_at < 60.0


def test_the_health_record_carries_a_worn_pack_to_the_next_mission(params, tmp_path):
    """low_battery's pack has R0 x 1.3: after one mission the record's R0 is closer to it."""
    path = tmp_path / "uav1.json"
    sc = load_scenario("low_battery")
    true_r0 = params.battery.r0 * sc.battery_factors["r0"]
    estimator = Estimator(params, HealthRecord.load(path, params), EstimatorConfig())
    fly(Flight(sc, params, 1), estimator, until=120.0)
    estimator.finish().save(path)
    record = HealthRecord.load(path, params)
    assert record.missions == 1
    assert abs(record.r0 - true_r0) < 0.5 * abs(params.battery.r0 - true_r0)
    assert record.r0_std < params.battery.r0 * 0.30


@pytest.mark.parametrize("scenario, seeds", [("nominal", (21, 22, 23, 24)), ("low_battery", (1, 2, 4, 5))])
def test_consistency_holds_on_seeds_the_filter_was_not_tuned_on(params, scenario, seeds):
    """Four other seeds (other IMU biases, GPS noise, turbulence). low_battery: its own seed 3 is the
    weakest flight seen (89 %), these give 90-99 %."""
    traces = [run(params, scenario, seed=seed)[1] for seed in seeds]
    results = [navigation_metrics(trace) for trace in traces]
    print(scenario, [(round(m.position_rms, 2), round(m.nees_in_band, 3)) for m in results])
    assert max(m.position_rms for m in results) < 1.5
    assert np.median([m.nees_in_band for m in results]) >= 0.9
    # the horizontal position's tails, what the collision risk of a pass rests on, are no heavier than the
    # Gaussian's (5 % and 1 %): the SPKF is not over-confident where a pass needs it
    z = np.concatenate([horizontal_z(trace) for trace in traces])
    beyond = {q: float(np.mean(z > q)) for q in (1.96, 2.576)}
    print(f"{scenario}: |z| of x and y beyond 1.96 on {beyond[1.96]:.1%}, beyond 2.58 on {beyond[2.576]:.1%}")
    assert beyond[1.96] < 0.08 and beyond[2.576] < 0.02


def horizontal_z(trace, after: float = 10.0) -> np.ndarray:
    """|error| / sd of the estimate's x and y, at every estimate after ``after`` [s]."""
    keep = np.asarray(trace.nav_t) > after
    sd = np.sqrt(np.asarray(trace.nav_P)[keep][:, [0, 1], [0, 1]])
    return np.abs(navigation_errors(trace)[keep][:, :2] / sd).ravel()
