#!/usr/bin/env python3
"""The detector's outcomes of campaigns that flew the same missions' on-flights another way (another
tau_fail, battery policy or assessment parameter: campaign.py --assessor) against the off-flights they
share, one row per campaign (uav_studies/detector.py closed_loop), over the missions every one of them flew.

    .venv/bin/python scripts/compare_campaigns.py "paper=docs/campaign_heldout" "path risk=out/campaign_path"
"""
import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import sys
from pathlib import Path

from uav_studies import campaign

from uav_studies import detector
from uav_setup.cli import OneLineParser

RUN_COLUMNS = ("wall_s", "scenario_file")  # of how and where a flight ran, not what it flew


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("campaigns", nargs="+", metavar="LABEL=DIR", help="a campaign's folder (its flights.csv), "
                                                                          "under the label of its row")
    args = parser.parse_args()
    runs = {}
    for text in args.campaigns:
        label, sep, folder = text.partition("=")
        if not sep or not label:
            parser.error(f"{text!r} is not LABEL=DIR")
        runs[label] = campaign.read_rows(Path(folder) / "flights.csv")
        if not runs[label]:
            parser.error(f"{text}: no flights.csv with rows in {folder}")
    # the missions every campaign flew both ways: a run stopped early is compared over what it flew
    common = set.intersection(*({r["mission_seed"] for r in rows if r["framework"] == "on"} for rows in runs.values()))
    runs = {label: [r for r in rows if r["mission_seed"] in common] for label, rows in runs.items()}
    first = None
    for text, rows in zip(args.campaigns, runs.values()):
        off = {tuple(sorted((k, v) for k, v in r.items() if k not in RUN_COLUMNS)) for r in rows
               if r["framework"] == "off"}
        if first is not None and off != first:
            parser.error(f"{text}: its off-flights are not those of {args.campaigns[0]}")
        first = off
    print(f"{len(common)} missions flown by every campaign\n")
    print(detector.closed_loop(runs, "campaign"), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
