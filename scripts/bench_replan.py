#!/usr/bin/env python3
"""Benchmark the replanners: DE against scipy's differential_evolution on the motor_fault replan, and the
probabilistic roadmap's build and query times for 500, 1000 and 2000 nodes, each query (best and worst of 7)
beside the networkx query it replaced, in the same run and on the same roadmap.

DE: the same objective (F_c^max of each candidate by the batched predictor, 40 samples each), the same
population (20), mutation (0.6), crossover (0.9), bounds and generation budget, both from a random first
population (no member seeded with the current plan), stopping at tau_safe = 0.6; several seeds each.

Budget (``--parts budget``): the whole motor_fault replan as the real-time cloud runs it, its DE within a
wall-time budget (``--budgets``, default half of the risky assessment's T_avail) and the chosen plan's
assessment after it; each seed's total against the budget, to be run on a machine kept busy (beside the
test suite) as well as on a quiet one. ``--target 0`` keeps the DE searching until its budget stops it.
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import dataclasses
import sys
import time
from pathlib import Path

import networkx as nx
import numpy as np
from scipy.optimize import differential_evolution as scipy_de


from uav_direct.flown import flown_to

from cloud_planner_node import collision_replan
from cloud_planner_node.de import DEConfig, differential_evolution
from cloud_planner_node.prm import Roadmap, RoadmapConfig
from uav_model.airframe import load_params
from uav_model.scenario import load_scenario
from uav_setup.cli import OneLineParser
from uav_studies.study_files import write_table


def best_of(query, repeat: int = 7) -> tuple[tuple[float, float], object]:
    """(best, worst) wall time of ``repeat`` calls of ``query``, and its result."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = query()
        times.append(time.perf_counter() - t0)
    return (min(times), max(times)), result


def networkx_path(roadmap: Roadmap, start: np.ndarray, goal: np.ndarray) -> np.ndarray | None:
    """The roadmap query as it was before the sparse adjacency, the anchor: networkx's Dijkstra on a copy of
    the graph with the start and the goal joined to it."""
    graph = roadmap.graph.copy()
    graph.add_nodes_from(["start", "goal"])
    if (weight := roadmap._edge(start, goal)) is not None:
        graph.add_edge("start", "goal", weight=weight)
    for name, xy in (("start", start), ("goal", goal)):
        for j, w in zip(*roadmap._visible(xy)):
            graph.add_edge(name, int(j), weight=w)
    try:
        route = nx.dijkstra_path(graph, "start", "goal")
    except nx.NetworkXNoPath:
        return None
    return np.array([start if r == "start" else goal if r == "goal" else roadmap.nodes[r] for r in route])


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--generations", type=int, default=8)
    parser.add_argument("--parts", nargs="+", choices=("de", "prm", "budget"), default=["de", "prm"])
    parser.add_argument("--budgets", type=float, nargs="+", default=None,
                        help="[s] the replan's budgets (default: T_avail / 2)")
    parser.add_argument("--target", type=float, default=None,
                        help="budget: the DE's stop value (default: tau_safe; 0 searches to the budget)")
    parser.add_argument("--csv", type=Path, default=None, help="budget: also write its table as CSV here")
    args = parser.parse_args()
    if args.seeds < 1 or any(not b > 0.0 for b in args.budgets or ()):
        parser.error(f"--seeds must be >= 1 and every --budgets value > 0 s, got {args.seeds} and {args.budgets}")
    if "de" in args.parts:
        bench_de(args)
    if "prm" in args.parts:
        bench_prm()
    if "budget" in args.parts:
        bench_budget(args)
    return 0


def bench_budget(args) -> None:
    params = load_params()
    flight, _, belief, wind, assessor, plan = flown_to(params, "motor_fault", 32.0)
    risky, _, _ = assessor.assess(belief, wind, plan, 1)
    default = collision_replan.CollisionReplanConfig()
    print(f"\nmotor_fault at t = {belief.t:.1f} s: T_avail {risky.t_avail:.1f} s, DE target "
          f"{default.de.target if args.target is None else args.target}\n")
    table = [["budget [s]", "seed", "generations", "DE [s]", "total [s]", "total / budget", "F_c^max of the plan"]]
    for budget in args.budgets or [default.budget_fraction * risky.t_avail]:
        de = default.de if args.target is None else dataclasses.replace(default.de, target=args.target)
        config = dataclasses.replace(default, budget_fraction=budget / risky.t_avail, de=de)
        for seed in range(args.seeds):
            t0 = time.perf_counter()
            replan = collision_replan.replan_collision(assessor, belief, wind, plan, flight.plan, risky,
                                                       flight.time + 0.05, 1, seed, config, deterministic=False)
            total = time.perf_counter() - t0
            table.append([f"{budget:.2f}", str(seed), str(replan.search.generations), f"{replan.search.seconds:.2f}",
                          f"{total:.2f}", f"{total / budget:.2f}", f"{replan.assessment.fc_max:.3f}"])
    write_table(args.csv, table)


def bench_de(args) -> None:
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


def bench_prm() -> None:
    city = load_scenario("low_battery").city
    start, goal = np.array([0.0, 48.0]), np.array([160.0, 110.0])
    print("\n| PRM nodes | build [s] | edges | query, scipy on the sparse adjacency [ms] | query, networkx on a copy "
          "of the graph [ms] | speed-up | same path |")
    print("|---:|---:|---:|---:|---:|---:|---|")
    for n in (500, 1000, 2000):
        t0 = time.perf_counter()
        roadmap = Roadmap.build(city, RoadmapConfig(nodes=n))
        build = time.perf_counter() - t0
        fast, fast_path = best_of(lambda: roadmap.shortest_path(start, goal))
        slow, slow_path = best_of(lambda: networkx_path(roadmap, start, goal))
        print(f"| {n} | {build:.2f} | {roadmap.graph.number_of_edges()} | {fast[0] * 1e3:.1f} ({fast[1] * 1e3:.1f}) | "
              f"{slow[0] * 1e3:.1f} ({slow[1] * 1e3:.1f}) | {slow[0] / fast[0]:.1f} | "
              f"{np.array_equal(fast_path, slow_path)} |")


if __name__ == "__main__":
    sys.exit(main())
