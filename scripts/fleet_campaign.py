#!/usr/bin/env python3
"""Fly N seeded random fleets of 2-10 vehicles with the cloud on and off, on Dask (uav_studies/fleet_campaign.py).

    .venv/bin/python scripts/fleet_campaign.py --missions 10 --seed 1 --workers 2 --out out/fleet_campaign

Rerunning the same command resumes an interrupted campaign; --scheduler tcp://HOST:8786 runs it on a cluster.
"""
import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import argparse
import sys
from pathlib import Path

from cloud_planner_node.assessor import AssessorConfig
from uav_studies import campaign
from uav_studies import cluster
from uav_studies import fleet_campaign
from uav_model.mission import MAX_VEHICLES
from uav_setup.cli import OneLineParser


def main() -> int:
    parser = OneLineParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--missions", type=int, required=True, help="number of random fleets (each flown twice)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the first fleet; fleet k has seed + k")
    parser.add_argument("--vehicles", type=int, nargs=2, default=fleet_campaign.SIZES, metavar=("MIN", "MAX"),
                        help="fleet sizes, taken in turn (default %(default)s)")
    parser.add_argument("--workers", type=int, default=1, help="parallel flights: the LocalCluster's worker processes")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on the Dask cluster at ADDRESS (tcp://HOST:8786) instead of a LocalCluster")
    parser.add_argument("--samples", type=int, default=AssessorConfig().samples,
                        help="the cloud's Monte Carlo samples per vehicle and assessment (default: the node's)")
    parser.add_argument("--dynamic-bound", action="store_true",
                        help="dsafe between vehicles grows with closing speed, gusts and latency (traffic.py)")
    parser.add_argument("--out", type=Path, required=True, help="output folder (flights.csv, table.md, missions/)")
    args = parser.parse_args()
    if args.missions < 1 or args.workers < 1 or args.samples < 2:
        parser.error("--missions and --workers must be >= 1, --samples >= 2")
    low, high = args.vehicles
    if not 2 <= low <= high <= MAX_VEHICLES:
        parser.error(f"--vehicles must be 2 <= MIN <= MAX <= {MAX_VEHICLES}, got {low} {high}")
    try:
        rows = fleet_campaign.run(args.missions, args.seed, args.out, args.workers, args.samples, (low, high),
                                  args.scheduler, args.dynamic_bound)
    except (campaign.CampaignError, cluster.ClusterError, ValueError) as e:
        print(f"fleet_campaign.py: error: {e}", file=sys.stderr)
        return 2
    seeds = set(range(args.seed, args.seed + args.missions))
    table = fleet_campaign.summarise([r for r in rows if int(r["mission_seed"]) in seeds])
    command = (f"scripts/fleet_campaign.py --missions {args.missions} --seed {args.seed} --vehicles {low} {high} "
               f"--workers {args.workers} --samples {args.samples}" + (" --dynamic-bound" if args.dynamic_bound else "")
               + f" --out {args.out}")
    (args.out / "table.md").write_text(f"`{command}`\n\n{table}\n")
    print(table)
    print(f"{args.out / 'flights.csv'}, {args.out / 'table.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
