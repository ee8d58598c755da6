"""The simulator and the cloud fly one vehicle under one set of rules (uav_model/batch_flight.py).

The simulated flight is split at a time t: from there it flies on in the simulator (uav_sim_node.flight,
N = 1, its step called once per physics step around its sensors), and a copy of its state (vehicle,
degradation, gusts, navigation error, rule state) flies on in the cloud's predictor (cloud_planner_node.
prediction.Predictor.fly, which gives a sample the failsafe's plan at a return or land tier). The flight's
navigation error is the predictor's Gauss-Markov process, with the same seed, so both see the same gusts
and the same navigation-error draws; the predictor runs at the simulator's step, so its step error is
zero and the paths must agree to rounding. They must end with the same outcome at the same step, and
reach the same failsafe tier.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cloud_planner_node.prediction import PlanReference, Predictor
from uav_model.batch_flight import NavigationError
from uav_model.events import EventKind
from uav_model.flight_rules import TIER_LAND, TIER_NONE, TIER_RETURN, Outcome
from uav_model.plan import emergency_landing
from uav_model.scenario import Fault, load_scenario
from uav_model.wind import DrydenTurbulence
from uav_sim_node.flight import Flight

pytestmark = pytest.mark.slow


def _split(params, scenario: str, t_split: float, seed: int = 4):
    sc = load_scenario(scenario)
    flight = Flight(sc, params, seed)
    decay = float(np.exp(-flight.dt / 30.0))
    drive = np.diag([0.5, 0.5, 0.1, 0.1]) * np.sqrt(1.0 - decay**2)  # a navigation error of 0.5 m, 0.1 m/s
    flight.batch.navigation = NavigationError(np.array([[0.3, -0.2, 0.0, 0.0]]), decay, drive, seed=11, stride=1)
    while flight.time < t_split and not flight.done:
        flight.readings()
        flight.step()
    assert not flight.done
    predictor = Predictor(params, sc.altitude, dt=flight.dt, record_every=flight.dt, city=sc.city,
                          landing_spots=sc.landing_spots, timeout=sc.timeout, heading=sc.start_yaw)
    plan = PlanReference(flight.plan.plan_id, flight.trajectory, flight.plan_start, flight.plan.ends_with_landing,
                         emergency_landing(flight.plan), flight.plan.cruise_speed)
    # three copies of the vehicle, all sample 0: the same draws, so each must fly as the flight does
    prediction = predictor.fly(flight.batch.take(np.zeros(3, dtype=int)), [plan], np.zeros(3, dtype=np.int64), 0.0)
    k0, path, latched = flight.steps, [], np.full(2, np.inf)
    while not flight.done:
        flight.readings()
        for event in flight.step():
            if event.kind == EventKind.FAILSAFE and flight.failsafe_tier >= TIER_RETURN:
                latched[flight.failsafe_tier - TIER_RETURN] = event.time
        path.append(flight.state.position[0].copy())
    return flight, prediction, k0, np.array(path), latched


@pytest.mark.parametrize("scenario, t_split, ended, tier", [
    ("nominal", 20.0, Outcome.LANDED, TIER_NONE),
    ("motor_fault", 30.0, None, TIER_NONE),        # after motor 2's fault at 25 s
    ("low_battery", 60.0, Outcome.LANDED, TIER_LAND),  # warn, return to a spot, then land in place
])
def test_flight_and_prediction_end_alike(params, scenario, t_split, ended, tier):
    flight, prediction, k0, path, latched = _split(params, scenario, t_split)
    flown = Outcome(flight.batch.outcome[0])
    assert ended is None or flown == ended
    assert np.all(prediction.status == flown)
    assert np.all(prediction.end_time == flight.time)  # the same step
    assert np.all(prediction.tier == flight.failsafe_tier) and flight.failsafe_tier == tier
    assert np.all(prediction.failsafe == (tier >= TIER_RETURN))
    assert np.all(prediction.latched_at == latched)  # the same steps: what the cloud's refusal check reads
    n = len(path)
    assert np.abs(prediction.position[:, 1:n + 1] - path).max() < 1e-6


def test_a_flight_the_failsafe_returns_lands_on_the_predicted_spot(params):
    flight, prediction, _, _, _ = _split(params, "low_battery", 120.0)
    spots = {s.name: s.xy for s in flight.scenario.landing_spots}
    end = prediction.position[0, prediction.end_index[0], :2]
    assert flight.outcome.outcome == "emergency_landed"
    assert np.linalg.norm(end - spots[flight.outcome.landing_spot]) < 5.0
    assert np.allclose(end, flight.state.position[0, :2], atol=1e-6)


def test_a_runaway_flown_on_lies_in_the_band_of_samples_started_from_its_state(params):
    """Motor 5 at x3.5 from 25 s: the vehicle cannot hold its route and runs away west at about 2 m/s. A
    hundred copies of its true state at 27 s, each with its own gusts (the Dryden filters discretised at
    the predictor's 50 ms step) and no navigation error, are flown by the predictor. On each of six
    flight seeds the flight at 67 s lies inside the samples' 95 % interval along the leg, and across the
    seeds the flights fall on both sides of the samples' mean: the kernel's runaway is the flight's."""
    sc = load_scenario("motor_fault")
    sc = dataclasses.replace(sc, faults=(Fault(25.0, "motor", 4, "resistance", 3.5, 0.0),))
    predictor = Predictor(params, sc.altitude, city=sc.city, landing_spots=sc.landing_spots, timeout=sc.timeout,
                          heading=sc.start_yaw)
    n = 100
    z = []
    for seed in range(1, 7):
        flight = Flight(sc, params, seed)
        while flight.time < 27.0:
            flight.readings()
            flight.step()
        plan = PlanReference(flight.plan.plan_id, flight.trajectory, flight.plan_start, flight.plan.ends_with_landing,
                             emergency_landing(flight.plan), flight.plan.cruise_speed)
        batch = flight.batch.take(np.zeros(n, dtype=int))
        batch.samples[:], batch.step[:] = np.arange(1, n + 1), 0
        batch.navigation = NavigationError(np.zeros((n, 4)), stride=1)
        batch.turbulence = DrydenTurbulence.of_wind(sc.altitude, sc.turbulence_w20, sc.wind_nominal,
                                                    flight.reference_airspeed, predictor.dt, n,
                                                    np.random.default_rng(seed))
        batch.turbulence.state[:] = flight.batch.turbulence.state[0]
        prediction = predictor.fly(batch, [plan], np.zeros(n, dtype=np.int64), flight.time)
        while flight.time < 67.0 - 1e-9:
            flight.readings()
            flight.step()
        x = prediction.position[:, np.argmin(abs(prediction.times - flight.time)), 0]
        z.append((flight.state.position[0, 0] - x.mean()) / x.std())
        print(f"seed {seed}: flown {flight.state.position[0, 0]:.1f} m, samples {x.mean():.1f} +- {x.std():.1f} m")
    z = np.array(z)
    assert np.all(np.abs(z) < 1.96) and np.any(z > 0) and np.any(z < 0)
    assert abs(z.mean()) < 2.0 / np.sqrt(len(z))
