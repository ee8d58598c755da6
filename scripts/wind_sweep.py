#!/usr/bin/env python3
"""The wind sweep (uav_studies/wind_sweep.py): nominal's route in a steady wind from the south, 0-16 m/s,
without gusts on the true state and with moderate turbulence and the estimator in the loop.

    python3 scripts/wind_sweep.py [--vehicle-params FILE] [--speeds 0 2 ...] [--seeds 1 2 ...] [--pad-samples M]
                                  [--workers 2] [--out out/wind_sweep.csv] [--before OTHER.csv]
                                  [--table TABLE.csv] [--losses LOSSES.csv]

Writes a row per flight as CSV (--out): each speed steady, and turbulent once per seed (default: nominal's
own, 1). With --table it also writes the page's table of the first seed's flights: each case's cross-track
mean and largest offset on the east leg, its landing error and outcome, its roll and pitch rates and its
largest tilt; with --losses, the turbulent flights lost per speed over the seeds and the cloud's f_mfail on
the pad (--pad-samples). Both set --before (another sweep's CSV, such as another vehicle file's) beside this one.
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import argparse
import csv
import dataclasses
import multiprocessing
from pathlib import Path

import numpy as np

from cloud_planner_node.assessor import AssessorConfig
from uav_model.airframe import DEFAULT_PARAMS, load_params
from uav_setup.cli import OneLineParser
from uav_studies import wind_sweep as study
from uav_studies.study_files import write_rows, write_table

FIELDS = [f.name for f in dataclasses.fields(study.WindResult) if f.name != "case"]


def one(args: tuple[study.WindCase, int, Path, dict]) -> study.WindResult:
    case, pad_samples, vehicle, assessor = args
    return study.run_case(case, load_params(vehicle), pad_samples, AssessorConfig(**assessor))


def read(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def first_seed(rows: list[dict[str, str]]) -> dict[str, dict[str, str]]:
    """The rows of the sweep's first seed, by case name."""
    first = rows[0]["seed"] if rows else ""
    return {row["case"]: row for row in rows if row["seed"] == first}


def losses(after: list[dict[str, str]], before: list[dict[str, str]]) -> list[list[str]]:
    """One row per turbulent speed over the seeds, before -> after: the flights completed and crashed, and the
    cloud's mean f_mfail on the pad."""

    def both(rows: list[dict[str, str]], case: str) -> tuple[str, str, str]:
        mine = [r for r in rows if r["case"] == case]
        if not mine:
            return "", "", ""
        risk = [float(r["pad_f_mfail"]) for r in mine if r.get("pad_f_mfail", "nan") != "nan"]
        return (f"{sum(r['outcome'] == 'completed' for r in mine)} / {len(mine)}",
                f"{sum(r['outcome'] == 'crashed' for r in mine)} / {len(mine)}", f"{np.mean(risk):.3f}" if risk else "")

    rows = [["mean wind, moderate gusts", "completed", "crashed", "f_mfail predicted on the pad (mean)"]]
    for case in dict.fromkeys(r["case"] for r in after if r["case"].endswith("turbulent")):
        was, now = both(before, case), both(after, case)
        rows.append([case.removesuffix(" turbulent"), *(f"{w} → {n}" if w else n for w, n in zip(was, now))])
    return rows


def table(after: dict[str, dict[str, str]], before: dict[str, dict[str, str]]) -> list[list[str]]:
    """One row per case: before -> after of each measure (before alone is left out if not given)."""

    def pair(name: str, key: str, form: str) -> str:
        now = format(float(after[name][key]), form) if key != "outcome" else after[name][key]
        if name not in before:
            return now
        was = format(float(before[name][key]), form) if key != "outcome" else before[name][key]
        return f"{was} → {now}"

    rows = [["wind", "cross-track mean [m]", "cross-track max [m]", "landing error [m]", "outcome",
             "roll / pitch rate RMS [rad/s]", "tilt max [deg]"]]
    for name in after:
        rows.append([name, pair(name, "cross_track_mean", ".2f"), pair(name, "cross_track_max", ".2f"),
                     pair(name, "landing_error", ".2f"), pair(name, "outcome", ""),
                     f"{pair(name, 'roll_rate_rms', '.3f')} / {pair(name, 'pitch_rate_rms', '.3f')}",
                     pair(name, "tilt_max", ".1f")])
    return rows


def main() -> int:
    parser = OneLineParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--speeds", type=float, nargs="+", default=list(study.SPEEDS), help="wind speeds [m/s]")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1], help="flight seeds of the turbulent cases")
    parser.add_argument("--pad-samples", type=int, default=0,
                        help="samples of the cloud's prediction on the pad in the turbulent cases (0: none)")
    parser.add_argument("--vehicle-params", type=Path, default=DEFAULT_PARAMS,
                        help="the vehicle parameter file flown (default: the Tarot T18's)")
    parser.add_argument("--assessor", action="append", default=[], metavar="NAME=VALUE",
                        help="a cloud parameter of the pad's prediction (config/cloud_planner.yaml), e.g. "
                             "rule_losses=true; repeatable")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("out/wind_sweep.csv"))
    parser.add_argument("--before", type=Path, default=None, help="an earlier sweep's CSV to set beside this one")
    parser.add_argument("--table", type=Path, default=None, help="also write the first seed's table as CSV here")
    parser.add_argument("--losses", type=Path, default=None, help="also write the losses per speed as CSV here")
    args = parser.parse_args()
    if args.workers < 1 or any(not 0.0 <= s <= 30.0 for s in args.speeds):
        parser.error(f"--workers must be >= 1 and every --speeds value within [0, 30] m/s, got {args.speeds}")
    if args.before is not None and not args.before.is_file():
        parser.error(f"--before: no such file: {args.before}")
    if any(k < 0 for k in args.seeds):
        parser.error(f"--seeds must be >= 0, got {args.seeds}")
    if args.pad_samples < 0:
        parser.error(f"--pad-samples must be >= 0, got {args.pad_samples}")
    parser.vehicle_params("--vehicle-params", args.vehicle_params)
    assessor = parser.settings(AssessorConfig, "--assessor", args.assessor, {"samples": "--pad-samples"})
    runs = [(case, args.pad_samples, args.vehicle_params, assessor) for case in study.cases(tuple(args.speeds), tuple(args.seeds))]
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
        results = pool.map(one, runs)
    write_rows(args.out, [{"case": r.case.name, "seed": r.case.seed, **{k: getattr(r, k) for k in FIELDS}}
                          for r in results])
    after, before = read(args.out), read(args.before) if args.before else []
    for path, rows in ((args.table, table(first_seed(after), first_seed(before))), (args.losses, losses(after, before))):
        write_table(path, rows)
        print()
    print(", ".join(str(p) for p in (args.out, args.table, args.losses) if p))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
