#!/usr/bin/env python3
"""One scenario flown in the direct loop under the paper's profile and under each risk budget, one CSV row each.

    .venv/bin/python scripts/risk_budget_flights.py --scenario motor_fault --budgets 0.3 0.05 0.01 \
        --out docs/studies/tables/risk-budget-motor-fault.csv

Each row: the profile, the replans taken over (sim time, planner: f_mfail before -> after), how the flight
ended, its closest approach to a building, final state of charge and route progress. The paper's profile
comes first (no budget: tau_fail and tau_safe).
"""
import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import argparse
import csv
import sys
from pathlib import Path

from cloud_planner_node.assessor import AssessorConfig
from uav_direct.loop import DirectConfig, fly_direct
from uav_model.airframe import load_params
from uav_model.mission import THRESHOLD_DEFAULTS
from uav_model.scenario import ScenarioError, load_scenario
from uav_setup.cli import OneLineParser

FIELDS = ("profile", "replans (time, planner: f_mfail before -> after)", "outcome", "min clearance", "final SoC",
          "route progress")


def row(profile: str, s: dict) -> dict:
    replans = "; ".join(f"{r['time']:g} s, {r['planner']}: {r['risk_before']:.3f} -> {r['risk_after']:.3f}"
                        for r in s["replans"] if r["accepted"])
    return dict(zip(FIELDS, (profile, replans or "none", s["outcome"], f"{s['min_obstacle_distance_m']:.2f} m",
                             f"{s['final_soc']:.3f}", f"{s['route_progress']:.2f}")))


def main() -> int:
    parser = OneLineParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", required=True, help="a shipped scenario's name or a scenario file")
    parser.add_argument("--budgets", type=float, nargs="+", required=True, help="risk budgets, each in (0, 1)")
    parser.add_argument("--out", type=Path, required=True, help="the CSV to write")
    args = parser.parse_args()
    if not all(0.0 < b < 1.0 for b in args.budgets):
        parser.error(f"--budgets must each lie in (0, 1), got {args.budgets}")
    try:
        sc = load_scenario(args.scenario)
    except ScenarioError as e:
        parser.error(str(e))
    params = load_params()
    th = {**THRESHOLD_DEFAULTS, **sc.mission.thresholds}
    rows = [row(f"paper ({th['tau_fail']:g} / {th['tau_safe']:g})", fly_direct(sc, params, sc.seed))]
    for budget in args.budgets:
        config = DirectConfig(assessor=AssessorConfig(risk_budget=budget))
        rows.append(row(f"budget {budget:g}", fly_direct(sc, params, sc.seed, config)))
        print(rows[-1], flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with args.out.open("w", newline="") as f:
        writer = csv.DictWriter(f, FIELDS)
        writer.writeheader()
        writer.writerows(rows)
    print(f"wrote: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
