#!/usr/bin/env python3
"""The same missions without the cloud, under the paper's profile and under risk budgets: one row per profile
(uav_studies/profiles.py) as a CSV, and the losses-against-completions figure.

    .venv/bin/python scripts/risk_profiles.py "paper=docs/campaign_heldout_paper" \
        "budget 0.05=docs/campaign_heldout_budget005" "budget 0.01=docs/campaign_heldout_budget001" \
        --csv docs/studies/tables/risk-profiles.csv --figure docs/images/risk-profiles.png

Each LABEL=DIR is a campaign folder (its flights.csv) of the same missions, whose off-flights they share;
the off row comes from the first. Only the missions every campaign flew on are counted.
"""
import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import argparse
import csv
import sys
from pathlib import Path

from uav_setup.cli import OneLineParser
from uav_studies import campaign, profiles


def main() -> int:
    parser = OneLineParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("campaigns", nargs="+", metavar="LABEL=DIR", help="a campaign's folder under its row's label")
    parser.add_argument("--csv", type=Path, required=True, help="the table to write")
    parser.add_argument("--figure", type=Path, required=True, help="the figure to write (.png)")
    args = parser.parse_args()
    runs = {}
    for text in args.campaigns:
        label, sep, folder = text.partition("=")
        if not sep or not label or label == profiles.OFF:
            parser.error(f"{text!r} is not LABEL=DIR with a label other than {profiles.OFF!r}")
        rows = campaign.read_rows(Path(folder) / "flights.csv")
        if not profiles.flights(rows, label):
            parser.error(f"{folder}: no on-flights in its flights.csv")
        runs[label] = rows
    table = profiles.table(runs)
    args.csv.parent.mkdir(parents=True, exist_ok=True)
    with args.csv.open("w", newline="") as f:
        writer = csv.DictWriter(f, profiles.FIELDS)
        writer.writeheader()
        writer.writerows(table)
    args.figure.parent.mkdir(parents=True, exist_ok=True)
    profiles.plot(runs, args.figure)
    for r in table:
        print(" | ".join(str(v) for v in r.values()))
    print(f"wrote: {args.csv}, {args.figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
