#!/usr/bin/env python3
"""How wide the cloud's prediction is against the flights it predicts (uav_studies/navigation_spread.py).

    python3 scripts/navigation_spread.py (--scenario NAME|PATH | --mission SEED) [--seeds 20] [--t0 5]
                                         [--times 10 20 30 40 60] [--samples M] [--floor M]

``--mission SEED`` is campaign mission SEED (uav_sim_node/citygen.py). Prints a markdown table.
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import argparse
import sys

import numpy as np

from cloud_planner_node.assessor import AssessorConfig
from cloud_planner_node.prediction import MEASURED_NAVIGATION_FLOOR
from uav_studies import navigation_spread
from uav_model.airframe import load_params
from uav_model.scenario import ScenarioError, load_scenario, parse_scenario
from uav_sim_node.citygen import random_scenario
from uav_setup.cli import OneLineParser


def main() -> int:
    parser = OneLineParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    which = parser.add_mutually_exclusive_group(required=True)
    which.add_argument("--scenario", help="a shipped scenario's name or a scenario file")
    which.add_argument("--mission", type=int, help="campaign mission SEED")
    parser.add_argument("--seeds", type=int, default=20, help="flight seeds (1 .. N)")
    parser.add_argument("--t0", type=float, default=5.0, help="the assessment's time [s] (5: the first, on the pad)")
    parser.add_argument("--times", type=float, nargs="+", default=[10.0, 20.0, 30.0, 40.0, 60.0])
    parser.add_argument("--samples", type=int, default=AssessorConfig().samples)
    parser.add_argument("--floor", type=float, default=MEASURED_NAVIGATION_FLOOR,
                        help="navigation_floor of the converging law [m] (default: the SPKF's in steady flight)")
    args = parser.parse_args()
    if args.seeds < 3 or args.samples < 2 or args.t0 < 0.0 or args.floor <= 0.0:
        parser.error(f"--seeds must be >= 3, --samples >= 2, --t0 >= 0 and --floor > 0, got {args.seeds}, "
                     f"{args.samples}, {args.t0} and {args.floor}")
    if not all(t > args.t0 for t in args.times):
        parser.error(f"--times must all come after --t0 {args.t0}, got {args.times}")
    try:
        scenario = (load_scenario(args.scenario) if args.scenario is not None
                    else parse_scenario(random_scenario(args.mission), f"random_{args.mission}"))
    except (ScenarioError, OSError) as e:
        print(f"navigation_spread.py: error: {e}", file=sys.stderr)
        return 2
    rows = navigation_spread.spread(scenario, load_params(), list(range(1, args.seeds + 1)), args.t0,
                                    np.asarray(args.times), args.samples, args.floor)
    print(navigation_spread.table(rows, args.floor))
    return 0


if __name__ == "__main__":
    sys.exit(main())
