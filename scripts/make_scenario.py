#!/usr/bin/env python3
"""Write a seeded random city and mission (or, with --fleet N, N vehicles' missions in one city) as a
scenario YAML file (uav_sim_node/citygen.py)."""
import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import sys
from pathlib import Path

import yaml

from uav_model.fleet import parse_fleet
from uav_model.mission import MAX_VEHICLES
from uav_sim_node.citygen import random_fleet, random_scenario
from uav_setup.cli import OneLineParser


def main() -> int:
    parser = OneLineParser(description=__doc__)
    parser.add_argument("--seed", type=int, required=True)
    parser.add_argument("--out", type=Path, required=True, help="YAML file to write")
    parser.add_argument("--no-faults", action="store_true", help="no motor fault")
    parser.add_argument("--healthy", action="store_true",
                        help="the same city and route with a full new pack, no wear and no fault")
    parser.add_argument("--fleet", type=int, default=0, metavar="N",
                        help="a fleet of N vehicles on random routes in one city (--no-faults, --healthy do not apply)")
    args = parser.parse_args()
    if not 0 <= args.fleet <= MAX_VEHICLES:
        parser.error(f"--fleet must be 1 to {MAX_VEHICLES} vehicles, got {args.fleet}")
    if args.fleet and (args.no_faults or args.healthy):
        parser.error("--fleet takes neither --no-faults nor --healthy")
    if args.fleet:
        data = random_fleet(args.seed, args.fleet)
    else:
        data = random_scenario(args.seed, faults=not args.no_faults, healthy=args.healthy)
    parse_fleet(data, data["name"])  # what is written reads back
    args.out.write_text(yaml.safe_dump(data, sort_keys=False))
    print(f"{args.out}: {data['description']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
