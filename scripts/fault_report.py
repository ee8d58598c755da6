#!/usr/bin/env python3
"""How soon the estimator reports a motor fault, and its false flags (uav_studies/fault_report.py): the
resistance regression alone against the regression with the change test beside it; and the vehicle's
reflex on that report (uav_studies/reflex.py).

    python3 scripts/fault_report.py delays [--seeds 1 2 ...] [--factors ...] [--workers 2]
                                           [--out out/fault_report_delays.csv] [--table TABLE.csv]
    python3 scripts/fault_report.py healthy [--missions 200] [--seed 1001] [--workers 2]
                                            [--out out/fault_report_healthy.csv] [--table TABLE.csv]
    python3 scripts/fault_report.py reflex [--seeds 1 2 ...] [--factors ...] [--workers 2]
                                           [--out out/fault_report_reflex.csv] [--table TABLE.csv]
    python3 scripts/fault_report.py heldout --missions-of 1067 1177 ... [--workers 2]
                                            [--out out/fault_report_heldout.csv] [--table TABLE.csv]

``delays`` flies the fault study's cases (8 motors, each factor, both onsets) per seed and detector, and
tabulates the delay from the onset to the report per factor: median, 90th percentile and largest, and how
many were reported. ``healthy`` flies campaign missions ``--seed`` on without their motor fault and
tabulates the flights each detector flagged. ``reflex`` flies the fault study's cases per seed and
detector with every reflex, and tabulates per factor the flights each loses within 4 s of the onset.
``heldout`` flies the campaign missions named, framework on, with and without the reflex and with each
detector, and tabulates their outcomes (the missions' files are written to out/fault_report_missions/).
"""
from __future__ import annotations

import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import argparse
import dataclasses
import multiprocessing
from pathlib import Path

import numpy as np

from uav_model.airframe import load_params
from uav_setup.cli import OneLineParser
from uav_studies import fault_report as study
from uav_studies import fault_study
from uav_studies import reflex
from uav_studies.study_files import write_rows, write_table

MISSIONS = Path("out/fault_report_missions")  # heldout: the campaign missions' files


def one_delay(args: tuple[fault_study.FaultCase, int, str]) -> dict:
    case, seed, detector = args
    r = study.report_delay(case, load_params(), seed, detector)
    return {"motor": case.motor + 1, "factor": case.factor, "onset": case.onset, "seed": seed, "detector": detector,
            "delay": r.delay, "motor_right": r.motor_right}


def one_healthy(args: tuple[int, str]) -> dict:
    seed, detector = args
    return dataclasses.asdict(study.healthy_flight(seed, load_params(), detector))


def one_reflex(args: tuple[fault_study.FaultCase, int, str]) -> list[dict]:
    case, seed, detector = args
    return [{"motor": case.motor + 1, "factor": case.factor, "onset": case.onset, "seed": seed, "detector": detector,
             "reflex": r.reflex, "reported": r.reported, "lost": r.lost, "detail": r.detail}
            for r in reflex.reflex_case(case, load_params(), seed, detector)]


def one_heldout(args: tuple[int, bool, str]) -> dict:
    seed, reflex_on, detector = args
    return reflex.heldout_flight(seed, MISSIONS, reflex_on, detector)


def delay_table(rows: list[dict]) -> list[list[str]]:
    table = [["factor", "detector", "reported", "delay median [s]", "90th percentile [s]", "largest [s]",
              "the right motor alone"]]
    for factor in sorted({float(r["factor"]) for r in rows}):
        for detector in study.DETECTORS:
            mine = [r for r in rows if float(r["factor"]) == factor and r["detector"] == detector]
            d = np.array([float(r["delay"]) for r in mine])
            seen = d[np.isfinite(d)]
            right = sum(str(r["motor_right"]) == "True" for r in mine)
            table.append([f"x{factor:g}", detector, f"{len(seen)} / {len(mine)}",
                          *((f"{np.median(seen):.2f}", f"{np.percentile(seen, 90):.2f}", f"{seen.max():.2f}")
                            if len(seen) else ("-", "-", "-")), f"{right} / {len(mine)}"])
    return table


def healthy_table(rows: list[dict]) -> list[list[str]]:
    table = [["detector", "healthy flights", "flagged", "motors flagged", "flight time [h]"]]
    for detector in study.DETECTORS:
        mine = [r for r in rows if r["detector"] == detector]
        table.append([detector, str(len(mine)), str(sum(int(r["flagged"]) > 0 for r in mine)),
                      str(sum(int(r["flagged"]) for r in mine)), f"{sum(float(r['sim_time']) for r in mine) / 3600:.1f}"])
    return table


def reflex_table(rows: list[dict]) -> list[list[str]]:
    table = [["factor", "detector", "flights", *(f"lost within {reflex.LOSS_WINDOW:g} s: {name}" for name in reflex.REFLEXES)]]
    for factor in sorted({float(r["factor"]) for r in rows}):
        for detector in study.DETECTORS:
            mine = [r for r in rows if float(r["factor"]) == factor and r["detector"] == detector]
            lost = {name: sum(r["reflex"] == name and r["lost"] != "nan" for r in mine) for name in reflex.REFLEXES}
            table.append([f"x{factor:g}", detector, str(len(mine) // len(reflex.REFLEXES)),
                          *(str(lost[name]) for name in reflex.REFLEXES)])
    return table


def heldout_table(rows: list[dict]) -> list[list[str]]:
    table = [["mission", "onset [s]", *(f"{'reflex' if on == 'True' else 'no reflex'}, {detector}"
                                         for on in ("False", "True") for detector in study.DETECTORS)]]
    for seed in sorted({int(r["mission_seed"]) for r in rows}):
        mine = {(r["reflex"], r["detector"]): r for r in rows if int(r["mission_seed"]) == seed}
        cells = []
        for on in ("False", "True"):
            for detector in study.DETECTORS:
                r = mine.get((on, detector))
                cells.append("-" if r is None else r["outcome"].replace("_", " ")
                             + (f" {float(r['lost']):.1f} s after" if r["lost"] != "nan" else ""))
        table.append([str(seed), f"{float(next(iter(mine.values()))['onset']):.1f}", *cells])
    return table


def main() -> int:
    parser = OneLineParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("what", choices=("delays", "healthy", "reflex", "heldout"))
    parser.add_argument("--seeds", type=int, nargs="+", default=[1], help="delays, reflex: flight seeds of each case")
    parser.add_argument("--factors", type=float, nargs="+", default=list(fault_study.FACTORS))
    parser.add_argument("--missions", type=int, default=200, help="healthy: campaign missions flown")
    parser.add_argument("--seed", type=int, default=1001, help="healthy: the first campaign mission's seed")
    parser.add_argument("--missions-of", type=int, nargs="+", default=[], metavar="SEED",
                        help="heldout: the campaign missions flown")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=None, help="default: out/fault_report_<what>.csv")
    parser.add_argument("--table", type=Path, default=None, help="also write the table as CSV here")
    args = parser.parse_args()
    if args.workers < 1 or args.missions < 1 or any(not 1.0 < f <= 20.0 for f in args.factors):
        parser.error(f"--workers and --missions must be >= 1 and every --factors value in (1, 20], got "
                     f"{args.workers}, {args.missions}, {args.factors}")
    out = args.out or Path(f"out/fault_report_{args.what}.csv")
    work, tabulate = {"delays": (one_delay, delay_table), "healthy": (one_healthy, healthy_table),
                      "reflex": (one_reflex, reflex_table), "heldout": (one_heldout, heldout_table)}[args.what]
    if args.what in ("delays", "reflex"):  # the fault study's cases
        runs = [(case, seed, detector) for case in fault_study.cases(factors=tuple(args.factors))
                for seed in args.seeds for detector in study.DETECTORS]
    elif args.what == "heldout":
        if not args.missions_of:
            parser.error("heldout: --missions-of names the campaign missions to fly")
        runs = [(seed, on, detector) for seed in args.missions_of for on in (False, True) for detector in study.DETECTORS]
    else:
        runs = [(seed, detector) for seed in range(args.seed, args.seed + args.missions) for detector in study.DETECTORS]
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
        flown = pool.map(work, runs)
    rows = [row for rows in flown for row in rows] if args.what == "reflex" else flown
    write_rows(out, rows)
    write_table(args.table, tabulate([{k: str(v) for k, v in r.items()} for r in rows]))
    print(f"\n{out}" + (f", {args.table}" if args.table else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
