#!/usr/bin/env python3
"""The battery fault study (uav_studies/battery_fault_study.py): r0 steps and ramps and capacity steps on the
bad_cell mission; the estimator against the truth, and the cloud's prediction against the flown end.

    python3 scripts/battery_fault_study.py [--seeds 1 2 ...] [--samples M] [--workers 2]
                                           [--out out/battery_fault_study.csv] [--table TABLE.csv]
                                           [--record new|previous] [--track | --healthy FIRST COUNT]

Writes a row per case and flight seed as CSV (--out) and, with --table, the cases pooled over the seeds as
the study page's table: the change test's median delay, the estimator's largest SoC error, the coverage of
the true SoC and terminal voltage by the samples' 95 % (records pooled), and how often the flown landing
SoC lies inside the predicted band. Every flight starts from a new vehicle's health record, or with --record
previous from the one the pack's previous mission wrote (bad_cell flown without a fault). With --track, nothing is predicted: a row per case, seed and moment
(10, 60 and 120 s after the onset) of the estimator against the truth. With --healthy FIRST COUNT, a row
per random mission (the campaign's, no battery fault in flight) flown alone: the change test's flags.
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import argparse
import dataclasses
import multiprocessing
from pathlib import Path

import numpy as np

from cloud_planner_node.assessor import AssessorConfig
from estimator_node.health_record import HealthRecord
from uav_model.airframe import load_params
from uav_setup.cli import OneLineParser
from uav_studies import battery_fault_study as study
from uav_studies.study_files import write_rows, write_table

FIELDS = [f.name for f in dataclasses.fields(study.BatteryResult) if f.name != "case"]


def one(args: tuple[study.BatteryCase, int, int | None, HealthRecord | None]) -> study.BatteryResult:
    case, samples, seed, record = args
    return study.run_case(case, load_params(), samples, seed, record=record)


def pooled(rows: list[dict]) -> list[list[str]]:
    """The table: one row per case over its seeds (the rows of the study's CSV)."""
    table = [["case", "flights", "flagged after [s] (median)", "SoC error, largest", "SoC coverage",
              "voltage coverage", "landing SoC inside the band", "landing SoC flown / predicted (mean)",
              "onboard minus estimated SoC (mean)"]]
    for name in dict.fromkeys(r["case"] for r in rows):
        mine = [r for r in rows if r["case"] == name]
        scored = [r for r in mine if int(r["records"]) > 0]
        records = sum(int(r["records"]) for r in scored)

        def share(key: str) -> str:
            return f"{sum(float(r[key]) * int(r['records']) for r in scored) / records:.2f}" if records else "-"

        delays = [float(r["flagged_at"]) - study.ONSETS[name.split()[-1]] for r in mine
                  if np.isfinite(float(r["flagged_at"]))]
        inside = sum(float(r["end_soc_low"]) <= float(r["end_soc_flown"]) <= float(r["end_soc_high"]) for r in scored)
        table.append([name, str(len(mine)), f"{np.median(delays):.1f} ({len(delays)}/{len(mine)})" if delays else
                      f"none (0/{len(mine)})", f"{max(float(r['soc_error_max']) for r in mine):.3f}",
                      share("soc_coverage"), share("voltage_coverage"), f"{inside}/{len(scored)}",
                      f"{np.mean([float(r['end_soc_flown']) for r in scored]):.3f} / "
                      f"{np.mean([float(r['end_soc_predicted']) for r in scored]):.3f}" if scored else "-",
                      f"{np.mean([float(r['onboard_minus_soc']) for r in scored]):+.3f}" if scored else "-"])
    return table


def on_workers(work, jobs, workers: int) -> list:
    """``work`` of every job, on ``workers`` processes of their own (spawned: no state of this one)."""
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        return pool.map(work, jobs)


def tracked(args: tuple[study.BatteryCase, int | None, HealthRecord | None]) -> list[study.TrackPoint]:
    case, seed, record = args
    return study.track(case, load_params(), seed, record=record)


def previous(seed: int | None) -> HealthRecord:
    return study.previous_mission_record(load_params(), seed)


def healthy(mission_seed: int) -> study.HealthyPack:
    return study.healthy_pack(mission_seed, load_params())


def main() -> int:
    parser = OneLineParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, nargs="+", default=None,
                        help="flight seeds of each case (default: the mission's own)")
    parser.add_argument("--samples", type=int, default=AssessorConfig().samples)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("out/battery_fault_study.csv"))
    parser.add_argument("--table", type=Path, default=None, help="also write the pooled table as CSV here")
    parser.add_argument("--record", choices=("new", "previous"), default="new",
                        help="the health record each flight starts from: a new vehicle's (default), or the one "
                             "the pack's previous mission wrote")
    parser.add_argument("--track", action="store_true",
                        help="instead, the estimator alone against the truth 10, 60 and 120 s after each onset")
    parser.add_argument("--healthy", type=int, nargs=2, default=None, metavar=("FIRST", "COUNT"),
                        help="instead, the change test's flags on COUNT random missions from seed FIRST, no "
                             "battery fault in flight")
    args = parser.parse_args()
    if args.samples < 10 or args.workers < 1:
        parser.error("--samples must be >= 10 and --workers >= 1")
    seeds = args.seeds or [None]
    if args.healthy:
        first, count = args.healthy
        packs = on_workers(healthy, range(first, first + count), args.workers)
        write_rows(args.out, [dataclasses.asdict(p) for p in packs])
        flagged = [p.mission_seed for p in packs if p.flags]
        set_aside = [p.mission_seed for p in packs if p.record_set_aside]
        print(f"\n{args.out}: {len(flagged)} of {len(packs)} healthy packs flagged {flagged}; largest sums "
              f"{max(p.largest_sum for p in packs):.1f} (falls), {max(p.largest_rise_sum for p in packs):.1f} (rises); "
              f"the record set aside on {len(set_aside)} {set_aside}, largest conflict "
              f"{max(p.largest_record_conflict for p in packs):.2f} sds")
        return 0
    records = dict(zip(seeds, on_workers(previous, seeds, args.workers) if args.record == "previous"
                       else [None] * len(seeds)))
    if args.track:
        jobs = [(case, seed, records[seed]) for case in study.cases() for seed in seeds]
        tracks = on_workers(tracked, jobs, args.workers)
        write_rows(args.out, [{"case": case.name, "seed": "" if seed is None else seed, **{
            f.name: getattr(p, f.name) for f in dataclasses.fields(p) if f.name != "case"}}
            for (case, seed, _), points in zip(jobs, tracks) for p in points])
        print(f"\n{args.out}")
        return 0
    runs = [(case, args.samples, seed, records[seed]) for case in study.cases() for seed in seeds]
    results = on_workers(one, runs, args.workers)
    rows = [{"case": r.case.name, "seed": "" if seed is None else seed, **{k: getattr(r, k) for k in FIELDS}}
            for (_, _, seed, _), r in zip(runs, results)]
    write_rows(args.out, rows)
    write_table(args.table, pooled([{k: str(v) for k, v in r.items()} for r in rows]))
    print(f"\n{args.out}" + (f", {args.table}" if args.table else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
