#!/usr/bin/env python3
"""Benchmark the onboard estimator: cost per filter update and real-time factor over a flight.

The navigation predict (eq 11-13 at 100 Hz) is also timed through filterpy's UnscentedKalmanFilter with
the same sigma points and the same process model called once per sigma point: the baseline that the
vectorised SPKF is measured against, in the same run and on the same input. Prints a markdown table.
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import sys
import time

import numpy as np


from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter

from estimator_node.battery import BatteryFilter, BatteryNoise
from estimator_node.motor_health import MotorHealthEstimator
from estimator_node.navigation import NavigationFilter, NavigationNoise, gps_model, propagate
from uav_direct.flown import fly, new_estimator
from uav_model.airframe import load_params
from uav_model.scenario import load_scenario
from uav_sim_node.flight import Flight
from uav_setup.cli import OneLineParser


def per_call(fn, calls: int, repeat: int = 5) -> float:
    """Best of ``repeat`` mean wall time of ``fn()`` [s]."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - t0) / calls)
    return best


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=500)
    parser.add_argument("--flight", type=float, default=60.0, help="sim seconds of the nominal flight")
    args = parser.parse_args()
    params = load_params()
    s, g = params.sensors, params.frame.gravity
    noise = NavigationNoise.from_sensors(s)
    accel, gyro, dt = np.array([0.1, -0.05, 9.8]), np.array([0.01, 0.02, -0.01]), 1.0 / s.imu_rate
    nav = NavigationFilter(np.array([1.0, 2.0, 20.0]), np.array([1.0, 0.0, 0.0]), 0.3, noise, s.mag_field, g)
    n = len(nav.x)
    ukf = UnscentedKalmanFilter(n, 6, dt, lambda z: gps_model(z[None])[0],
                                lambda x, dt, accel, gyro: propagate(x[None], accel, gyro, dt, g)[0],
                                MerweScaledSigmaPoints(n, 0.5, 2.0, 0.0))
    ukf.x, ukf.P, ukf.Q = nav.x.copy(), nav.P.copy(), noise.process(dt)
    b = params.battery
    battery = BatteryFilter(b, 0.9, 0.05, b.capacity, 0.1 * b.capacity, b.r0, 0.3 * b.r0,
                            BatteryNoise(s.battery_voltage_noise, s.battery_current_noise))
    motors = MotorHealthEstimator(params.motors, np.full(8, params.motors.resistance),
                                  np.full(8, params.motors.viscous_friction), s.esc_rate,
                                  (s.esc_current_noise, s.esc_speed_noise))
    esc = (np.full(8, 12.0), np.full(8, 9.0), np.full(8, 360.0))
    clock = iter(range(10**9))
    field = np.array(s.mag_field)
    rows = [
        ("navigation predict (100 Hz)", per_call(lambda: nav.predict(accel, gyro, dt), args.calls), s.imu_rate),
        ("  same, filterpy UKF baseline", per_call(lambda: ukf.predict(accel=accel, gyro=gyro), args.calls), None),
        ("magnetometer update (50 Hz)", per_call(lambda: nav.update_magnetometer(field), args.calls), s.mag_rate),
        ("GPS update (1 Hz)", per_call(lambda: nav.update_gps(nav.x[:3], nav.x[3:6]), args.calls), s.gps_rate),
        ("battery predict + update (10 Hz)", per_call(lambda: battery.step(24.0, 40.0, 0.1), args.calls),
         s.battery_rate),
        ("motor health, 8 motors (20 Hz)", per_call(lambda: motors.update(next(clock) * 0.05, *esc), args.calls),
         s.esc_rate),
    ]
    print("| update | cost [us] | share of real time at its rate |")
    print("|---|---:|---:|")
    for name, cost, rate in rows:
        share = f"{cost * rate:.2%}" if rate else f"vectorised is {cost / rows[0][1]:.1f} x faster"
        print(f"| {name} | {cost * 1e6:.0f} | {share} |")
    budget = sum(cost * rate for _, cost, rate in rows if rate)
    print(f"\nsum of the updates at their rates: {budget:.1%} of real time -> {1 / budget:.0f} x real time")

    sc = load_scenario("nominal")
    estimator = new_estimator(params, sc)
    trace = fly(Flight(sc, params, 1), estimator, until=args.flight)
    print(f"estimator over {trace.sim_time:.0f} s of the nominal flight (every reading, validation included): "
          f"**{trace.sim_time / trace.estimator_seconds:.0f} x real time**")
    return 0


if __name__ == "__main__":
    sys.exit(main())
