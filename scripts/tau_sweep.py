#!/usr/bin/env python3
"""The closed loop's trade-off as tau_fail moves: a campaign's missions flown again at each tau.

    .venv/bin/python scripts/tau_sweep.py --base out/campaign --taus 0.5 0.65 0.9 [--missions N] --workers 2 --out out/tau_sweep

``--base`` is a finished campaign (scripts/campaign.py) at the missions' own tau_fail. The off-flights do
not depend on tau (no cloud), so each tau's campaign (``OUT/tau_<tau>/``) starts from the base's
off-flights and flies only the on-flights, at that tau_fail and tau_safe at the paper's ratio 0.75 to it,
with the base's samples and battery policy. Rerunning resumes. Prints the table over the taus and the
base (uav_studies.detector.closed_loop) and writes it to OUT/table.md.
"""
import _bootstrap  # noqa: F401  (re-executes this script in .venv with the ROS environment)
import argparse
import csv
import re
import sys
from pathlib import Path

from uav_studies import campaign

from uav_studies import detector
from uav_model.mission import THRESHOLD_DEFAULTS
from uav_setup.cli import OneLineParser


def base_command(base: Path) -> dict[str, str]:
    """The options the base campaign was run with, from the command at the head of its table.md."""
    head = (base / "table.md").read_text().splitlines()[0] if (base / "table.md").exists() else ""
    return dict(re.findall(r"--([a-z-]+) (\S+)", head))


def main() -> int:
    parser = OneLineParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--base", type=Path, required=True, help="a finished campaign folder (flights.csv, table.md)")
    parser.add_argument("--taus", type=float, nargs="+", required=True, help="tau_fail values to fly, each in (0, 1)")
    parser.add_argument("--missions", type=int, default=None,
                        help="the base's first N missions only (default: all of them)")
    parser.add_argument("--workers", type=int, default=1, help="parallel flights")
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    args = parser.parse_args()
    options = base_command(args.base)
    if not {"missions", "seed", "samples"} <= options.keys():
        parser.error(f"--base {args.base}: no finished campaign there (its table.md names the command)")
    if not all(0.0 < t < 1.0 for t in args.taus) or args.workers < 1:
        parser.error(f"--taus must lie in (0, 1) and --workers be >= 1, got {args.taus} and {args.workers}")
    missions, seed, samples = int(options["missions"]), int(options["seed"]), int(options["samples"])
    if args.missions is not None:
        if not 1 <= args.missions <= missions:
            parser.error(f"--missions must lie in [1, {missions}] (the base's), got {args.missions}")
        missions = args.missions
    policy = options.get("battery-policy", "nearest")  # a campaign from before the policy flew the nearest spot
    base_rows = [r for r in campaign.read_rows(args.base / "flights.csv")
                 if seed <= int(r["mission_seed"]) < seed + missions]
    runs = {float(options.get("tau-fail", THRESHOLD_DEFAULTS["tau_fail"])): base_rows}
    for tau in args.taus:
        out = args.out / f"tau_{tau:g}"
        table = out / "flights.csv"
        if not table.exists():
            out.mkdir(parents=True, exist_ok=True)
            with table.open("w", newline="") as f:
                writer = csv.DictWriter(f, campaign.FIELDS)
                writer.writeheader()
                writer.writerows(r for r in base_rows if r["framework"] == "off")
        try:
            runs[tau] = campaign.run(missions, seed, out, args.workers, samples, policy, tau)
        except campaign.CampaignError as e:
            print(f"tau_sweep.py: error: {e}", file=sys.stderr)
            return 2
    text = detector.closed_loop({detector.tau_label(tau): runs[tau] for tau in sorted(runs)})
    command = (f"scripts/tau_sweep.py --base {args.base} --taus {' '.join(f'{t:g}' for t in args.taus)} "
               + (f"--missions {args.missions} " if args.missions is not None else "")
               + f"--workers {args.workers} --out {args.out}")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "table.md").write_text(f"`{command}` ({missions} missions from seed {seed}, M = {samples}, battery "
                                       f"policy {policy})\n\n{text}")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
