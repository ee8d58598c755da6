#!/usr/bin/env python3
"""The fault study (uav_studies/fault_study.py): every motor, factor and onset of a motor fault on the
motor_fault mission; how well the cloud's prediction from the first fault report covers the flown path.

    python3 scripts/fault_study.py [--motors 1 2 ...] [--factors 1.5 2 ...] [--onsets early late]
                                   [--seeds 2 ...] [--samples M] [--workers 2] [--out out/fault_study.csv]
                                   [--assessor NAME=VALUE ...]

Prints a markdown table per case and flight seed (default: the mission's own seed), and the coverage per
case pooled over the seeds (the share of all its seeds' records inside the band); writes the rows as CSV.
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import argparse
import csv
import dataclasses
import multiprocessing
import sys
from pathlib import Path

import numpy as np

from cloud_planner_node.assessor import AssessorConfig
from uav_studies import fault_study
from uav_setup.cli import OneLineParser
from uav_model.airframe import load_params


def one(args: tuple[fault_study.FaultCase, int, int | None, dict]) -> fault_study.FaultResult:
    case, samples, seed, assessor = args
    return fault_study.run_case(case, load_params(), samples, seed, assessor=AssessorConfig(**assessor))


def main() -> int:
    parser = OneLineParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--motors", type=int, nargs="+", default=[m + 1 for m in fault_study.MOTORS],
                        choices=range(1, 9), metavar="1-8")
    parser.add_argument("--factors", type=float, nargs="+", default=list(fault_study.FACTORS))
    parser.add_argument("--onsets", nargs="+", default=list(fault_study.ONSETS), choices=list(fault_study.ONSETS))
    parser.add_argument("--seeds", type=int, nargs="+", default=None,
                        help="flight seeds of each case (default: the mission's own)")
    parser.add_argument("--samples", type=int, default=AssessorConfig().samples)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("out/fault_study.csv"))
    parser.add_argument("--assessor", action="append", default=[], metavar="NAME=VALUE",
                        help="a cloud_planner parameter of the prediction other than the node's default "
                             "(cloud_planner.yaml), e.g. height_hold_sd=0.05; repeatable")
    args = parser.parse_args()
    if args.samples < 10 or args.workers < 1 or any(not 1.0 < f <= 10.0 for f in args.factors):
        parser.error("--samples must be >= 10, --workers >= 1, each factor in (1, 10]")
    assessor = parser.settings(AssessorConfig, "--assessor", args.assessor, {"samples": "--samples"})
    cases = fault_study.cases([m - 1 for m in args.motors], args.factors, args.onsets)
    seeds = args.seeds or [None]
    runs = [(c, args.samples, seed, assessor) for c in cases for seed in seeds]
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
        results = pool.map(one, runs)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with args.out.open("w", newline="") as f:
        writer = csv.writer(f)
        fields = [x.name for x in dataclasses.fields(fault_study.FaultResult) if x.name != "case"]
        writer.writerow(["motor", "factor", "onset", "seed", *fields])
        for (_, _, seed, _), r in zip(runs, results):
            writer.writerow([r.case.motor + 1, r.case.factor, r.case.onset, "" if seed is None else seed,
                             *(getattr(r, k) for k in fields)])
    print("| motor | factor | onset | seed | reported [s] | coverage | offset at the pass: predicted / flown [m] | "
          "clearance: predicted / flown [m] | outcome |")
    print("|---|---|---|---|---|---|---|---|---|")
    for (_, _, seed, _), r in zip(runs, results):
        print(f"| {r.case.motor + 1} | {r.case.factor:g} | {r.case.onset} | {'mission' if seed is None else seed} | "
              f"{r.reported_at:.1f} | {r.coverage:.2f} | "
              f"{r.offset_predicted:+.2f} / {r.offset_flown:+.2f} | {r.clearance_predicted:.2f} / "
              f"{r.clearance_flown:.2f} | {r.outcome} |")
    pooled = []  # per case, the share of all its seeds' records inside the band
    for k in range(len(cases)):
        mine = [r for r in results[k * len(seeds):(k + 1) * len(seeds)] if r.records]
        inside = sum(r.coverage * r.records for r in mine)
        pooled.append(inside / sum(r.records for r in mine) if mine else np.nan)
    coverage = np.array(pooled)
    print(f"\ncoverage per case over {len(seeds)} seed(s): min {np.nanmin(coverage):.2f}, median "
          f"{np.nanmedian(coverage):.2f}; cases under 0.90: {int(np.sum(coverage < 0.9))} of {len(cases)}; "
          f"rows in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
