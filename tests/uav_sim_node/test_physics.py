"""Physics of the octocopter model (paper 4.1-4.5) against hand calculations and finer integration."""
from __future__ import annotations

import dataclasses

import numba
import numpy as np
import pytest

from uav_model.control import CascadedController
from uav_model.scenario import load_scenario
from uav_model.vehicle import Degradation, OctocopterModel, VehicleState, one_minus_exp
from uav_model.wind import DrydenTurbulence, low_altitude_scales
from uav_sim_node.flight import Flight

pytestmark = pytest.mark.fast
ZERO = np.zeros((1, 3))


def hover(params, seconds: float, dt: float | None = None, state=None, degradation=None, n: int = 1,
          wind=None, record=None):
    """Hold the reference point (0, 0, 10) for ``seconds``; returns the final state."""
    dt = dt or params.step
    model, ctrl = OctocopterModel(params), CascadedController(params)
    s = state or VehicleState.at_rest(params, np.tile([0.0, 0.0, 10.0], (n, 1)))
    d = degradation or Degradation.nominal(params, n)
    ref, zero = np.tile([0.0, 0.0, 10.0], (n, 1)), np.zeros((n, 3))
    for _ in range(int(round(seconds / dt))):
        out = model.step(s, d, ctrl(s, ref, zero, zero, 0.0, dt), zero if wind is None else wind, dt)
        if record is not None:
            record(s, out)
    return s


def test_hover_holds_altitude_within_20cm_in_still_air(params):
    z = []
    hover(params, 40.0, record=lambda s, out: z.append(s.position[0, 2]))
    settled = np.array(z[int(10.0 / params.step):])
    assert np.max(np.abs(settled - 10.0)) < 0.2


def test_hover_operating_point_matches_hand_calculation(params):
    """The figures of the vehicle page's hover check (docs/vehicle.md), computed by hand from the airframe's published figures."""
    m = params.motors
    s = hover(params, 30.0)
    speed = s.motor_speed[0]
    thrust = params.frame.mass * params.frame.gravity / 8            # 13.072 N per rotor
    w_hand = np.sqrt(thrust / m.thrust_coefficient)                  # 364.44 rad/s = 3480 rpm
    rpm = w_hand * 60 / (2 * np.pi)
    t_load = 2.138e-8 * rpm**2 - 1.279e-5 * rpm                      # 0.2144 N m
    i_hand = (t_load + m.viscous_friction * w_hand + m.static_friction) / m.back_emf  # 8.744 A
    v_hand = m.resistance * i_hand + m.back_emf * w_hand             # 12.02 V
    p_hand = 8 * v_hand * i_hand                                     # 840.7 W
    assert w_hand == pytest.approx(364.44, abs=0.01)
    assert i_hand == pytest.approx(8.744, abs=0.001)
    assert p_hand == pytest.approx(840.7, abs=0.1)
    assert speed == pytest.approx(np.full(8, w_hand), rel=2e-3)
    model_power = s.pack_current[0] * s.terminal_voltage[0]
    assert model_power == pytest.approx(p_hand, rel=5e-3)


@pytest.mark.slow
def test_hover_endurance_from_full_charge_is_20_to_35_minutes(params):
    s = VehicleState.at_rest(params, np.array([[0.0, 0.0, 10.0]]))
    times = {}

    def watch(state, out, t=[0.0]):
        t[0] += 0.01
        if "floor" not in times and state.soc[0] <= 0.10:
            times["floor"] = t[0]

    hover(params, 34 * 60.0, dt=0.01, state=s, record=watch)
    minutes = times["floor"] / 60.0
    assert 20.0 <= minutes <= 35.0, minutes


def test_coil_resistance_fault_lowers_that_motors_top_speed(params):
    model = OctocopterModel(params)
    s = VehicleState.at_rest(params, np.array([[0.0, 0.0, 50.0]]))
    d = Degradation.nominal(params, 1)
    d.motor_resistance[0, 1] *= 3.0
    full = np.full((1, 8), 1e3)  # ask for more than the pack gives: every motor at full voltage
    for _ in range(200):  # 1 s: motors settle (time constant ~13 ms); the airframe state does not matter
        model.step(s, d, full, ZERO, params.step)
    top = s.motor_speed[0]
    assert top[1] < 0.85 * np.delete(top, 1).min()
    assert np.allclose(np.delete(top, 1), top[0], rtol=1e-9)


def _tracking_rms(scenario, params, seconds):
    flight = Flight(scenario, params, seed=5)
    err = []
    while flight.time < seconds and not flight.done:
        flight.step()
        if flight.steps % 20 == 0 and flight.time > 30.0:
            err.append(np.linalg.norm(flight.state.position[0] - flight.reference()[0]))
    return float(np.sqrt(np.mean(np.square(err))))


def test_coil_resistance_fault_worsens_tracking(params):
    faulty = load_scenario("motor_fault")
    healthy = dataclasses.replace(faulty, faults=())
    assert _tracking_rms(faulty, params, 80.0) > 5.0 * _tracking_rms(healthy, params, 80.0)


def test_dryden_has_the_set_variance_and_correlation_length():
    scales = low_altitude_scales(20.0, 10.0)
    airspeed, dt = 10.0, 0.05
    turb = DrydenTurbulence(scales, airspeed, dt, 3000, np.random.default_rng(1))
    steps = 1200
    samples = np.empty((steps, 3000, 3))
    for k in range(steps):
        samples[k] = turb.advance()
    var = samples.reshape(-1, 3).var(axis=0)
    assert var == pytest.approx(scales.sigma**2, rel=0.05)
    # u: exponential autocorrelation exp(-V tau / L_u); its e-folding distance is the scale length
    u = samples[:, :, 0]
    lags = np.arange(0, 400)
    rho = np.array([np.mean(u[: steps - k] * u[k:]) for k in lags]) / var[0]
    efold = lags[np.argmax(rho < np.exp(-1.0))] * dt * airspeed
    assert efold == pytest.approx(scales.length[0], rel=0.1)


def test_charge_drawn_equals_integral_of_current(params):
    currents = []
    s = VehicleState.at_rest(params, np.array([[0.0, 0.0, 10.0]]))
    hover(params, 20.0, state=s, record=lambda st, out: currents.append(st.pack_current[0]))
    integral = np.sum(currents) * params.step
    assert s.charge_drawn[0] == pytest.approx(integral, rel=1e-9)
    assert (1.0 - s.soc[0]) * params.battery.capacity == pytest.approx(integral, rel=1e-9)
    assert 20.0 * 30.0 < integral < 20.0 * 45.0  # hover draws 30-45 A


def test_integration_step_is_accurate_against_a_finer_step(params):
    def fly(dt):
        model, ctrl = OctocopterModel(params), CascadedController(params)
        s = VehicleState.at_rest(params, np.array([[0.0, 0.0, 10.0]]))
        d = Degradation.nominal(params, 1)
        track = []
        for k in range(int(round(20.0 / dt))):
            t = k * dt
            ref = np.array([[min(t, 10.0), 0.5 * min(t, 10.0), 10.0]])
            vel = np.array([[1.0, 0.5, 0.0]]) if t < 10.0 else ZERO
            model.step(s, d, ctrl(s, ref, vel, ZERO, 0.0, dt), ZERO, dt)
            if abs((t + dt) % 1.0) < dt / 2 or abs((t + dt) % 1.0 - 1.0) < dt / 2:
                track.append(s.position[0].copy())
        return np.array(track)

    coarse, fine = fly(params.step), fly(params.step / 5)
    assert len(coarse) == len(fine) == 20
    assert np.max(np.linalg.norm(coarse - fine, axis=1)) < 0.02


def test_batched_equals_single(params):
    n = 5
    rng = np.random.default_rng(3)
    start = np.column_stack([rng.uniform(-5, 5, (n, 2)), rng.uniform(5, 15, n)])
    d = Degradation.nominal(params, n)
    d.motor_resistance *= rng.uniform(1.0, 2.0, (n, 8))
    d.capacity *= rng.uniform(0.8, 1.0, n)
    wind = rng.normal(0, 1, (n, 3))
    batch = VehicleState.at_rest(params, start, soc=rng.uniform(0.5, 1.0, n))
    singles = [batch.take(np.array([i])) for i in range(n)]
    model, ctrl = OctocopterModel(params), CascadedController(params)
    ref, zero = np.zeros((n, 3)) + [0.0, 0.0, 10.0], np.zeros((n, 3))
    for _ in range(400):
        model.step(batch, d, ctrl(batch, ref, zero, zero, 0.0, params.step), wind, params.step)
        for i, s in enumerate(singles):
            di = Degradation(*(getattr(d, f.name)[i:i + 1] for f in dataclasses.fields(d)))
            model.step(s, di, ctrl(s, ref[i:i + 1], zero[:1], zero[:1], 0.0, params.step), wind[i:i + 1],
                       params.step)
    for i, s in enumerate(singles):
        for f in dataclasses.fields(s):
            np.testing.assert_allclose(getattr(batch, f.name)[i], getattr(s, f.name)[0], rtol=1e-12, atol=1e-12)


def test_the_motors_exponential_euler_factor_is_expm1_to_an_ulp():
    """vehicle.one_minus_exp, which the model's motor step inlines, against numpy's expm1 from 1e-12 to
    past the point where e^-x vanishes."""
    x = np.concatenate([np.geomspace(1e-12, 60.0, 20001), np.linspace(0.0, 50.0, 5001)])
    got = _one_minus_exp_all(x)
    ref = -np.expm1(-x)
    assert np.all(np.abs(got - ref) <= np.spacing(ref))
    assert got[0] > 0.0 and np.all(got[x > 40.0] == 1.0)
    assert np.isnan(_one_minus_exp_all(np.array([np.nan]))[0])  # a diverged sample stays visible


@numba.njit
def _one_minus_exp_all(x):
    out = np.empty_like(x)
    for i in range(x.shape[0]):
        out[i] = one_minus_exp(x[i])
    return out


def test_the_magnetometer_sees_the_earths_field_turned_into_base_link_as_the_estimator_models_it(params):
    from estimator_node.navigation import ATTITUDE, magnetometer_model
    from uav_sim_node.sensors import SensorSuite

    sensors = SensorSuite(dataclasses.replace(params.sensors, mag_noise=0.0), 2, np.random.default_rng(0))
    state = VehicleState.at_rest(params, np.zeros((2, 3)), np.array([0.0, np.pi / 2]), 1.0)
    state.euler[1, :2] = [0.2, -0.1]
    m = params.sensors.mag_field
    field = sensors.magnetometer(state)
    assert np.allclose(field[0], m, rtol=0, atol=1e-15 * np.abs(m).max())  # level, facing east: the map's axes
    roll, pitch, yaw = state.euler[1]
    rz = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
    ry = np.array([[np.cos(pitch), 0, np.sin(pitch)], [0, 1, 0], [-np.sin(pitch), 0, np.cos(pitch)]])
    rx = np.array([[1, 0, 0], [0, np.cos(roll), -np.sin(roll)], [0, np.sin(roll), np.cos(roll)]])
    assert np.allclose(field[1], (rz @ ry @ rx).T @ m, rtol=1e-12, atol=0)
    sigmas = np.zeros((2, 15))
    sigmas[:, ATTITUDE:ATTITUDE + 3] = state.euler
    assert np.array_equal(magnetometer_model(sigmas, m), field)  # the estimator's h(x) is the sensor's truth
