#!/usr/bin/env python3
"""Make a bag readable after its recorder was killed (kill -9): copy every complete chunk into a new bag.

    .venv/bin/python scripts/repair_bag.py out/run/bag            # writes out/run/bag_repaired
"""
import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import argparse
import sys
from pathlib import Path

from uav_bags.repair import find_mcap, salvage
from uav_setup.cli import OneLineParser


def main() -> int:
    parser = OneLineParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("bag", type=Path, help="the bag folder (or its .mcap file)")
    parser.add_argument("--out", type=Path, default=None, help="new bag folder (default: BAG_repaired)")
    args = parser.parse_args()
    out = args.out or args.bag.with_name(args.bag.name + "_repaired")
    if out.exists():
        parser.error(f"--out {out} exists; choose a new folder")
    try:
        mcap = find_mcap(args.bag)
        result = salvage(mcap, out)
    except (OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    total = sum(result.messages.values())
    print(f"{out}: {total} messages on {len(result.messages)} topics from {result.chunks} complete chunks; "
          f"{result.torn_bytes} torn bytes at the end left out")
    return 0


if __name__ == "__main__":
    sys.exit(main())
