#!/usr/bin/env python3
"""Benchmark one full mission-failure assessment (paper 5.2-5.3) of the motor_fault mission from take-off.

The compiled batched flight kernel (uav_model.batch_flight) is compared, in the same run and on the same
belief, with a per-sample loop of the same model (one vehicle at a time through the simulator's
OctocopterModel and CascadedController at the predictor's step), timed on a few samples and scaled, and the
kernel on one thread with it on the predictor's threads (one per core). Prints a markdown table; the README
quotes it.
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import sys
import time

import numpy as np


from uav_direct.flown import flown_to

from uav_model.control import CascadedController
from uav_model.airframe import load_params
from uav_model.vehicle import Degradation, OctocopterModel, VehicleState
from uav_model.wind import DrydenTurbulence, low_altitude_scales
from uav_setup.cli import OneLineParser


def loop_rate(params, belief, wind, plan, dt: float, steps: int, vehicles: int) -> float:
    """Vehicle-steps per second of a plain per-sample loop: reference, controller, wind, model."""
    model, ctrl = OctocopterModel(params), CascadedController(params)
    rng = np.random.default_rng(0)
    t0 = time.perf_counter()
    for _ in range(vehicles):
        state = VehicleState.at_rest(params, belief.position[None], belief.euler[2], belief.soc)
        state.motor_speed[:] = ctrl.hover_speed
        deg = Degradation.nominal(params, 1)
        gusts = DrydenTurbulence(low_altitude_scales(10.0, wind.w20), wind.airspeed, dt, 1, rng)
        for k in range(steps):
            p, v, a = plan.trajectory.sample(np.array([belief.t - plan.t0 + k * dt]))
            u = ctrl(state, p, v, a, belief.euler[2], dt)
            model.step(state, deg, u, wind.nominal + gusts.advance(), dt)
    return vehicles * steps / (time.perf_counter() - t0)


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, nargs="+", default=[100, 500, 1000])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    params = load_params()
    _, _, belief, wind, assessor, plan = flown_to(params, "motor_fault", 3.0)  # armed on the pad: the whole route
    assessor.assess(belief, wind, plan, 0, samples=8)  # compile outside the timing
    dt = assessor.predictor.dt
    remaining = plan.trajectory.duration - (belief.t - plan.t0) + assessor.predictor.settle
    steps = int(np.ceil(remaining / dt))
    loop_rate(params, belief, wind, plan, dt, 2, 1)  # compile outside the timing
    loop = loop_rate(params, belief, wind, plan, dt, steps // 10, 3)
    print(f"motor_fault from t = {belief.t:.1f} s: {remaining:.0f} s of flight left, predictor step {dt * 1e3:.0f} ms, "
          f"{steps} steps per sample\n")
    threads = assessor.predictor.threads
    print(f"| M | assessment [s], {threads} threads: best (worst) | vehicle-steps/s | 1 thread [s] | speed-up of the "
          "threads | per-sample loop vehicle-steps/s | speed-up of the kernel | f_mfail |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    for m in args.samples:
        timing = {}
        for assessor.predictor.threads in (1, threads):
            times = []
            for seed in range(args.repeat):
                t0 = time.perf_counter()
                result, pred, _ = assessor.assess(belief, wind, plan, seed, samples=m)
                times.append(time.perf_counter() - t0)
            timing[assessor.predictor.threads] = (min(times), max(times))
        best, worst = timing[threads]
        flown = int((pred.end_index + 1).sum()) * assessor.predictor.stride  # steps actually simulated
        rate = flown / best
        print(f"| {m} | {best:.3f} ({worst:.3f}) | {rate:,.0f} | {timing[1][0]:.3f} | {timing[1][0] / best:.2f} | "
              f"{loop:,.0f} | {rate / loop:.0f} | {result.f_mfail:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
