#!/usr/bin/env python3
"""Write a seeded random city and mission as a scenario YAML file (uav_sim_node/citygen.py)."""
import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import argparse
import sys
from pathlib import Path

import yaml

from uav_model.scenario import parse_scenario
from uav_sim_node.citygen import random_scenario


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seed", type=int, required=True)
    parser.add_argument("--out", type=Path, required=True, help="YAML file to write")
    parser.add_argument("--no-faults", action="store_true", help="no motor fault")
    parser.add_argument("--healthy", action="store_true",
                        help="the same city and route with a full new pack, no wear and no fault")
    args = parser.parse_args()
    data = random_scenario(args.seed, faults=not args.no_faults, healthy=args.healthy)
    parse_scenario(data, f"random_{args.seed}")  # what is written reads back
    args.out.write_text(yaml.safe_dump(data, sort_keys=False))
    print(f"{args.out}: {data['description']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
