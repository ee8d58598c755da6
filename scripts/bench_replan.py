#!/usr/bin/env python3
"""Benchmark the replanners: DE against scipy's differential_evolution on the motor_fault replan, and the
probabilistic roadmap's build and query times for 500, 1000 and 2000 nodes.

DE: the same objective (F_c^max of each candidate by the batched predictor, 40 samples each), the same
population (20), mutation (0.6), crossover (0.9), bounds and generation budget, both from a random first
population (no member seeded with the current plan), stopping at tau_safe = 0.6; several seeds each.
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import argparse
import sys
import time

import numpy as np
from scipy.optimize import differential_evolution as scipy_de


from uav_graph.evaluation import flown_to

from cloud_planner_node import collision_replan
from cloud_planner_node.de import DEConfig, differential_evolution
from cloud_planner_node.prm import Roadmap, RoadmapConfig
from uav_model.params import load_params
from uav_model.scenario import load_scenario


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--generations", type=int, default=8)
    args = parser.parse_args()
    params = load_params()
    flight, _, belief, wind, assessor, plan = flown_to(params, "motor_fault", 32.0)
    risky, _, _ = assessor.assess(belief, wind, plan, 1)
    captured = {}

    def capture(objective, bounds, config, rng, budget=np.inf, x0=None):  # borrow the replan's objective
        captured["objective"], captured["bounds"] = objective, bounds
        return differential_evolution(objective, bounds, DEConfig(max_generations=0), rng, budget, x0)

    collision_replan.differential_evolution, original = capture, collision_replan.differential_evolution
    collision_replan.replan_collision(assessor, belief, wind, plan, flight.plan, risky, flight.time + 0.05, 1, 0)
    collision_replan.differential_evolution = original
    objective, bounds = captured["objective"], captured["bounds"]
    config = DEConfig(max_generations=args.generations)
    print(f"motor_fault at t = {belief.t:.1f} s: F_c^max of the active plan {risky.fc_max:.3f}; "
          f"{len(bounds)} decision variables, population 20, at most {args.generations} generations\n")
    print("| optimiser | seed | best F_c^max | generations | evaluations | wall time [s] | reached tau_safe |")
    print("|---|---:|---:|---:|---:|---:|---|")
    for seed in range(args.seeds):
        own = differential_evolution(objective, bounds, config, np.random.default_rng(seed))
        print(f"| own DE/rand/1/bin | {seed} | {own.value:.3f} | {own.generations} | {own.evaluations} | "
              f"{own.seconds:.1f} | {own.reached_target} |")
        calls = {"n": 0, "best": np.inf}

        def vectorised(x: np.ndarray) -> np.ndarray:  # scipy passes (D, S)
            values = objective(x.T)
            calls["n"] += len(values)
            calls["best"] = min(calls["best"], float(values.min()))
            return values

        t0 = time.perf_counter()
        res = scipy_de(vectorised, bounds, strategy="rand1bin", popsize=int(np.ceil(20 / len(bounds))),
                       mutation=0.6, recombination=0.9, maxiter=args.generations, tol=0.0, polish=False,
                       init="random", seed=seed, vectorized=True, updating="deferred",
                       callback=lambda *a, **k: calls["best"] < config.target)
        print(f"| scipy rand1bin | {seed} | {res.fun:.3f} | {res.nit} | {calls['n']} | "
              f"{time.perf_counter() - t0:.1f} | {bool(res.fun < config.target)} |")

    city = load_scenario("low_battery").city
    print("\n| PRM nodes | build [s] | edges | query to a landing spot [ms] |")
    print("|---:|---:|---:|---:|")
    for n in (500, 1000, 2000):
        t0 = time.perf_counter()
        roadmap = Roadmap.build(city, RoadmapConfig(nodes=n))
        build = time.perf_counter() - t0
        t0 = time.perf_counter()
        for _ in range(5):
            roadmap.shortest_path(np.array([0.0, 48.0]), np.array([160.0, 110.0]))
        query = (time.perf_counter() - t0) / 5
        print(f"| {n} | {build:.2f} | {roadmap.graph.number_of_edges()} | {query * 1e3:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
