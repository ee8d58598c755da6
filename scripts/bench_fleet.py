#!/usr/bin/env python3
"""Benchmark the fleet's cloud: one fleet assessment of V vehicles x M samples against V single-vehicle
assessments on the same beliefs, in the same run (uav_graph.fleet round: every vehicle predicted once,
then judged among the others' samples, cloud_planner_node.traffic), what one rollout call of V M samples
would save over V calls of M, and (``--fly``) the fleet flown in the direct loop against real time.
Prints markdown; the README quotes it.
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import sys
import time

from cloud_planner_node.assessor import AssessorConfig
from cloud_planner_node.traffic import SafetyBound, Traffic
from uav_direct.loop import DirectConfig, fly_fleet
from uav_direct.flown import flown_to
from uav_model.fleet import load_fleet
from uav_model.airframe import load_params
from uav_sim_node.world import fleet_seeds
from uav_setup.cli import OneLineParser


def best(fn, repeat: int) -> tuple[float, float]:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times), max(times)


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fleet", default="fleet10_random_7")
    parser.add_argument("--samples", type=int, default=AssessorConfig().samples)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--fly", action="store_true", help="also fly the fleet, cloud off and on (minutes)")
    args = parser.parse_args()
    params = load_params()
    fleet = load_fleet(args.fleet)
    armed = [flown_to(params, s, 3.0) for s in fleet.scenarios]  # every vehicle armed on its pad: whole routes
    v, m = len(fleet), args.samples
    beliefs, winds, assessors, plans = zip(*[(b, w, a, p) for _, _, b, w, a, p in armed])
    bound = SafetyBound(fleet.scenarios[0].thresholds["dsafe"])
    for k in range(v):
        assessors[k].assess(beliefs[k], winds[k], plans[k], 0, samples=8)  # compile outside the timing

    def singles():
        for k in range(v):
            assessors[k].assess(beliefs[k], winds[k], plans[k], k, samples=m)

    def fleet_round(shared: bool = True):
        predictions = [assessors[k].predictor.predict(beliefs[k], winds[k], [plans[k]], m, k) for k in range(v)]
        everyone = Traffic(fleet.names, tuple(predictions), params.frame.radius, bound)
        for k in range(v):
            traffic = everyone.without(fleet.names[k])
            if not shared:
                traffic = Traffic(traffic.names, traffic.predictions, traffic.radius, bound)
            assessors[k].judge(predictions[k], plans[k], traffic=traffic)

    def calls(n: int, size: int):
        return lambda: [assessors[0].predictor.predict(beliefs[0], winds[0], [plans[0]], size, j) for j in range(n)]

    t_single, w_single = best(singles, args.repeat)
    t_fleet, w_fleet = best(fleet_round, args.repeat)
    t_every, w_every = best(lambda: fleet_round(shared=False), args.repeat)
    t_many, _ = best(calls(v, m), args.repeat)
    t_one, _ = best(calls(1, v * m), args.repeat)
    print(f"{args.fleet}: {v} vehicles x {m} samples, every vehicle armed on its pad (whole routes), "
          f"{assessors[0].predictor.threads} threads\n")
    print("| | best [s] (worst) | ratio |\n|---|---:|---:|")
    print(f"| {v} single-vehicle assessments (no traffic) | {t_single:.2f} ({w_single:.2f}) | 1.00 |")
    print(f"| one fleet assessment ({v} predictions, {v} judged among {v - 1} others), each pair found twice | "
          f"{t_every:.2f} ({w_every:.2f}) | {t_every / t_single:.2f} |")
    print(f"| the same, each pair's risk found once for both vehicles | {t_fleet:.2f} ({w_fleet:.2f}) | "
          f"{t_fleet / t_single:.2f} |")
    print(f"| {fleet.names[0]}: {v} rollout calls of {m} samples | {t_many:.2f} | 1.00 |")
    print(f"| {fleet.names[0]}: one rollout call of {v * m} samples | {t_one:.2f} | {t_one / t_many:.2f} |")
    if args.fly:
        print("\n| the fleet in the direct loop | sim time [s] | wall [s] | x real time | vehicle collisions |")
        print("|---|---:|---:|---:|---:|")
        for cloud in (False, True):
            s = fly_fleet(fleet, params, fleet_seeds(fleet, None), DirectConfig(cloud=cloud))
            sim = max(x["sim_time_s"] for x in s["vehicles"].values())
            print(f"| cloud {'on' if cloud else 'off'} | {sim:.0f} | {s['wall_time_s']:.0f} | "
                  f"{sim / s['wall_time_s']:.2f} | {s['vehicle_collisions']} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
