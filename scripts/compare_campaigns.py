#!/usr/bin/env python3
"""The detector's outcomes of campaigns that flew the same missions' on-flights another way (another
tau_fail, battery policy or assessment parameter: campaign.py --assessor) against the off-flights they
share, one row per campaign (uav_graph/detector.py closed_loop).

    .venv/bin/python scripts/compare_campaigns.py "paper=docs/campaign_heldout" "path risk=out/campaign_path"
"""
import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import sys
from pathlib import Path

from uav_graph import campaign, detector
from uav_graph.cli import OneLineParser

RUN_COLUMNS = ("wall_s", "scenario_file")  # of how and where a flight ran, not what it flew


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("campaigns", nargs="+", metavar="LABEL=DIR", help="a campaign's folder (its flights.csv), "
                                                                          "under the label of its row")
    args = parser.parse_args()
    runs, off = {}, None
    for text in args.campaigns:
        label, sep, folder = text.partition("=")
        if not sep or not label:
            parser.error(f"{text!r} is not LABEL=DIR")
        rows = campaign.read_rows(Path(folder) / "flights.csv")
        if not rows:
            parser.error(f"{text}: no flights.csv with rows in {folder}")
        theirs = {tuple(sorted((k, v) for k, v in r.items() if k not in RUN_COLUMNS)) for r in rows
                  if r["framework"] == "off"}
        if off is not None and theirs != off:
            parser.error(f"{text}: its off-flights are not those of {args.campaigns[0]}")
        off, runs[label] = theirs, rows
    print(detector.closed_loop(runs, "campaign"), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
