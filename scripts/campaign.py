#!/usr/bin/env python3
"""Fly N seeded random missions with the framework on and off; CSV, markdown table, plots (uav_studies/campaign.py).

    .venv/bin/python scripts/campaign.py --missions 200 --seed 1 --workers 2 --out out/campaign

Rerunning the same command resumes an interrupted campaign; a larger --missions extends a finished one.
"""
import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import argparse
import sys
from pathlib import Path

from cloud_planner_node.assessor import AssessorConfig
from cloud_planner_node.battery_replan import POLICIES
from cloud_planner_node.planner import PlannerConfig
from uav_model.mission import TAU_SAFE_RATIO
from uav_studies import campaign
from uav_studies import cluster
from uav_studies.fault_report import DETECTORS
from uav_setup.cli import OneLineParser


def main() -> int:
    parser = OneLineParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--missions", type=int, required=True, help="number of random missions (each flown twice)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the first mission; mission k has seed + k")
    parser.add_argument("--workers", type=int, default=1, help="parallel flights: the LocalCluster's worker processes")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on the Dask cluster at ADDRESS (tcp://HOST:8786) instead of a LocalCluster")
    parser.add_argument("--samples", type=int, default=AssessorConfig().samples,
                        help="the cloud's Monte Carlo samples per assessment (default: the node's)")
    parser.add_argument("--battery-policy", choices=POLICIES, default=PlannerConfig().battery_policy,
                        help="where a battery replan lands (cloud_planner_node/battery_replan.py; default: the node's)")
    parser.add_argument("--tau-fail", type=float, default=None,
                        help=f"judge every mission at this tau_fail, tau_safe at the paper's ratio "
                             f"{TAU_SAFE_RATIO:g} to it (default: each mission's own)")
    parser.add_argument("--assessor", action="append", default=[], metavar="NAME=VALUE",
                        help="a cloud_planner assessment parameter other than the node's default (config/"
                             "cloud_planner.yaml: navigation_floor=0.6, path_risk=true, dsafe_from_hull=true); "
                             "repeatable")
    parser.add_argument("--battery-faults", action="store_true",
                        help="a battery fault in flight in a quarter of the missions besides "
                             "(uav_sim_node/citygen.py; their outcomes reported apart)")
    parser.add_argument("--vehicle-params", default="", metavar="FILE",
                        help="the vehicle's parameter file (default: uav_model/airframes/tarot_t18.yaml)")
    parser.add_argument("--detector", choices=tuple(DETECTORS), default="regression",
                        help="the estimator's motor fault detector (uav_studies/fault_report.py)")
    parser.add_argument("--out", type=Path, required=True, help="output folder (flights.csv, table.md, missions/)")
    args = parser.parse_args()
    if args.missions < 1 or args.workers < 1 or args.samples < 2:
        parser.error("--missions and --workers must be >= 1, --samples >= 2")
    if args.tau_fail is not None and not 0.0 < args.tau_fail < 1.0:
        parser.error(f"--tau-fail must lie in (0, 1), got {args.tau_fail}")
    if args.vehicle_params:
        parser.vehicle_params("--vehicle-params", args.vehicle_params)
    assessor = parser.settings(AssessorConfig, "--assessor", args.assessor,
                               {"samples": "--samples", "threads": "--workers"})
    try:
        rows = campaign.run(args.missions, args.seed, args.out, args.workers, args.samples, args.battery_policy,
                            args.tau_fail, args.scheduler, assessor, args.battery_faults, args.vehicle_params,
                            args.detector)
    except (campaign.CampaignError, cluster.ClusterError) as e:
        print(f"campaign.py: error: {e}", file=sys.stderr)
        return 2
    seeds = set(range(args.seed, args.seed + args.missions))
    rows = [r for r in rows if int(r["mission_seed"]) in seeds]
    table = campaign.summarise(rows)
    command = (f"scripts/campaign.py --missions {args.missions} --seed {args.seed} --workers {args.workers}"
               f" --samples {args.samples} --battery-policy {args.battery_policy}"
               + (f" --tau-fail {args.tau_fail}" if args.tau_fail is not None else "")
               + (" --battery-faults" if args.battery_faults else "")
               + (f" --vehicle-params {args.vehicle_params}" if args.vehicle_params else "")
               + (f" --detector '{args.detector}'" if args.detector != "regression" else "")
               + "".join(f" --assessor {name}={str(value).lower() if isinstance(value, bool) else value}"
                         for name, value in sorted(assessor.items()))
               + f" --out {args.out}")
    (args.out / "table.md").write_text(f"`{command}`\n\n{table}")
    campaign.plot(rows, args.out / "distributions.png")
    print(table)
    print(f"{args.out / 'flights.csv'}, {args.out / 'table.md'}, {args.out / 'distributions.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
