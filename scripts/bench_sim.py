#!/usr/bin/env python3
"""Benchmark the vehicle model: one vehicle's real-time factor, and the batched model's throughput.

The batched model (model + cascaded controller + wind, one step for N vehicles at once) is compared, in
the same run and on the same input, with a plain loop that steps the same vehicles one at a time. The
flight kernel (uav_model.batch_flight.fly: reference, navigation error, controller, wind, model and
flight rules, the loop the simulator and the predictor run) is timed on one thread and with the
vehicles split over the cores, as the predictor splits its samples. Prints markdown tables; the README
quotes them.
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np


from uav_model.batch_flight import BatchFlight, NavigationError
from uav_model.control import CascadedController
from uav_model.flight_rules import FlightRules
from uav_model.airframe import load_params
from uav_model.scenario import load_scenario
from uav_model.trajectory import ReferenceBank, Trajectory
from uav_model.vehicle import Degradation, OctocopterModel, VehicleState
from uav_model.wind import DrydenTurbulence, low_altitude_scales
from uav_sim_node.flight import Flight
from uav_setup.cli import OneLineParser


class Batch:
    """N vehicles hovering in turbulence with scattered degradation: the predictor's workload."""

    def __init__(self, params, n: int, seed: int = 0):
        rng = np.random.default_rng(seed)
        self.params = params
        self.model, self.ctrl = OctocopterModel(params), CascadedController(params)
        start = np.column_stack([rng.normal(0, 1, (n, 2)), 10 + rng.normal(0, 0.3, n)])
        self.state = VehicleState.at_rest(params, start)
        self.state.motor_speed[:] = self.ctrl.hover_speed
        self.deg = Degradation.nominal(params, n)
        self.deg.motor_resistance *= rng.uniform(1.0, 1.5, (n, 8))
        self.wind = DrydenTurbulence(low_altitude_scales(10.0, 5.0), 2.0, params.step, n, rng)
        self.ref = np.tile([0.0, 0.0, 10.0], (n, 1))
        self.zero = np.zeros((n, 3))

    def step(self) -> None:
        dt = self.params.step
        u = self.ctrl(self.state, self.ref, self.zero, self.zero, 0.0, dt)
        self.model.step(self.state, self.deg, u, self.wind.advance(), dt)


def flight_kernel(params, city, n: int, steps: int, seed: int = 0) -> BatchFlight:
    """:class:`Batch`'s vehicles in a BatchFlight, each holding its position for ``steps`` steps of 50 ms
    (the predictor's step) among the buildings of ``city``."""
    b, dt = Batch(params, n, seed), 0.05
    hold = np.zeros((2, 3))
    reference = ReferenceBank([Trajectory(steps * dt, np.array([[0.0, 0.0, 10.0]] * 2), hold, hold, np.zeros(1))])
    wind = DrydenTurbulence(low_altitude_scales(10.0, 5.0), 2.0, dt, n, np.random.default_rng(seed))
    flight = BatchFlight(params, FlightRules.of(params, city, dt, collision_ends=False), b.state, b.deg, wind,
                         np.zeros(3), NavigationError(np.zeros((n, 4))), np.arange(n), np.ones(n), np.ones(n, bool),
                         np.inf)
    flight.fly_references(reference, np.zeros(n, dtype=np.int64), np.zeros(n), np.zeros(n, bool), np.zeros(n))
    return flight


def kernel_rate(params, city, n: int, threads: int, steps: int = 400, repeat: int = 5) -> tuple[float, float]:
    """Best and worst of ``repeat`` vehicle-steps per second of the flight kernel, the vehicles split over
    ``threads`` threads."""
    rates = []
    for _ in range(repeat):
        flight = flight_kernel(params, city, n, steps)
        parts = [flight.take(i) for i in np.array_split(np.arange(n), threads)]
        with ThreadPoolExecutor(threads) as pool:
            t0 = time.perf_counter()
            list(pool.map(lambda part: part.run(steps), parts))
            rates.append(n * steps / (time.perf_counter() - t0))
    return max(rates), min(rates)


def rate(make, steps: int, vehicles: int, repeat: int = 7) -> float:
    """Best of ``repeat`` vehicle-steps per second."""
    best = 0.0
    for _ in range(repeat):
        bench = make()
        t0 = time.perf_counter()
        for _ in range(steps):
            bench()
        best = max(best, vehicles * steps / (time.perf_counter() - t0))
    return best


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 100, 1000, 10000])
    parser.add_argument("--loop-vehicles", type=int, default=50, help="vehicles in the per-vehicle loop baseline")
    args = parser.parse_args()
    params = load_params()

    flight = Flight(load_scenario("nominal"), params, seed=1)
    t0 = time.perf_counter()
    while flight.time < 60.0:
        flight.step()
    rtf = 60.0 / (time.perf_counter() - t0)
    print(f"one vehicle (Flight: model, control, wind, faults, events; no ROS): {rtf:.1f} x real time\n")

    k = args.loop_vehicles
    singles = [Batch(params, 1, seed=i) for i in range(k)]
    loop = rate(lambda: (lambda: [b.step() for b in singles]), 100, k)
    print("| N | batched vehicle-steps/s | per-vehicle loop vehicle-steps/s | speed-up |")
    print("|---:|---:|---:|---:|")
    for n in args.sizes:
        steps = max(20, min(2000, 200000 // n))
        batched = rate(lambda: Batch(params, n).step, steps, n)
        print(f"| {n} | {batched:,.0f} | {loop:,.0f} | {batched / loop:.1f} |")

    city = load_scenario("motor_fault").city
    cores = os.cpu_count() or 1
    kernel_rate(params, city, 64, 1, steps=2)  # compile outside the timing
    print(f"\nflight kernel (uav_model.batch_flight.fly), 50 ms steps among motor_fault's {len(city.heights)} buildings;"
          " vehicle-steps/s, best (worst) of 5\n")
    print(f"| N | 1 thread | {cores} threads | speed-up |")
    print("|---:|---:|---:|---:|")
    for n in args.sizes:
        one, many = kernel_rate(params, city, n, 1), kernel_rate(params, city, n, cores)
        print(f"| {n} | {one[0]:,.0f} ({one[1]:,.0f}) | {many[0]:,.0f} ({many[1]:,.0f}) | {many[0] / one[0]:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
