"""The main command, ``scripts/run_mission.py``: fly a scenario or a fleet through the node graph and record it.

Every option and file is checked first (uav_graph.checks): a bad one ends the command with one line and
exit code 2, before anything starts. Then :func:`uav_graph.runner.run_mission` flies it (``--direct``: the
direct loop, uav_direct.fleet_run), the headline is printed and the figures drawn (scripts/plot_mission.py).
"""
from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

from uav_direct import fleet_run
from uav_interfaces.contract import CLOUD_LATENCY
from uav_model.events import FlightResult
from uav_model.fleet import Fleet, load_fleet
from uav_model.link import LinkConfig
from uav_model.mission import ScenarioError
from uav_setup import env
from uav_setup.cli import OneLineParser
from uav_view.channels import DEFAULT_PORT, HOST
from uav_view.node import ViewError

from uav_graph.checks import check_inputs, shadowed_setting
from uav_graph.hosts import HostPair
from uav_graph.hosts import available as hosts_available
from uav_graph.run_config import WALL_TIMEOUT_PER_VEHICLE, Layout, MissionConfig, processes
from uav_graph.runner import run_mission


def parser() -> OneLineParser:
    """The main command's options (README: the options)."""
    parser = OneLineParser(description="Fly a scenario through the node graph and record it.")
    parser.add_argument("--scenario", required=True,
                        help="shipped scenario name or path to a YAML file (a fleet file: every vehicle, see README)")
    parser.add_argument("--out", required=True, type=Path, help="output folder (bag/, summary.json)")
    parser.add_argument("--seed", type=int, default=None, help="random seed (default: the scenario's)")
    parser.add_argument("--realtime", type=float, default=0.0, metavar="RATE",
                        help="run free at RATE x real time instead of deterministic lock-step")
    parser.add_argument("--in-process", action="store_true", help="all nodes in this process")
    parser.add_argument("--domain-id", type=int, default=None)
    parser.add_argument("--params-file", action="append", default=[], help="extra ROS parameter file(s)")
    parser.add_argument("--no-replan", action="store_true",
                        help="the cloud assesses the risk but never replans (experiments, campaign)")
    parser.add_argument("--no-cloud", action="store_true", help="fly without the cloud (the vehicle alone)")
    parser.add_argument("--no-plots", action="store_true", help="do not draw the figures (scripts/plot_mission.py)")
    parser.add_argument("--link-latency", type=float, default=None, metavar="S",
                        help="put a link relay between onboard and cloud with this one-way latency")
    parser.add_argument("--link-drop", type=float, default=0.0, metavar="P", help="the relay loses messages with P")
    parser.add_argument("--link-cut", type=float, nargs=2, default=None, metavar=("FROM", "UNTIL"),
                        help="the relay carries nothing from sim time FROM until UNTIL (inf: for good)")
    parser.add_argument("--kill", nargs=2, action="append", default=[], metavar=("PROCESS", "T"),
                        help="SIGKILL PROCESS (estimator or cloud; a fleet's estimators are estimator_uav1 ...) "
                             "at sim time T; the supervisor restarts it (repeatable)")
    parser.add_argument("--health-record", type=Path, default=None,
                        help="the vehicle's health record (JSON), read at start and updated at the end")
    parser.add_argument("--cloud-latency", type=float, default=CLOUD_LATENCY, metavar="S",
                        help=f"a cloud plan takes over S after its stamp; the cloud may lag the vehicle as much "
                             f"(default {CLOUD_LATENCY:g})")
    parser.add_argument("--view", type=int, nargs="?", const=DEFAULT_PORT, default=None, metavar="PORT",
                        help=f"serve the flight live to Foxglove / Lichtblick on ws://{HOST}:PORT (default "
                             f"{DEFAULT_PORT}; 0: any free port); layout: config/foxglove_layout.json, a fleet's "
                             f"OUT/foxglove_layout.json")
    parser.add_argument("--two-host", action="store_true",
                        help="vehicle and cloud in two network namespaces joined by a veth link (root); "
                             "--link-cut then takes that link down (needs --realtime)")
    parser.add_argument("--wall-timeout", type=float, default=None, metavar="S",
                        help=f"stop a run that has not ended after S of wall time (default "
                             f"{WALL_TIMEOUT_PER_VEHICLE:g} s per vehicle)")
    parser.add_argument("--direct", action="store_true",
                        help="fly the nodes' cores wired directly, without DDS or a bag (uav_direct/loop.py): "
                             "the campaigns' loop, for one vehicle or a fleet")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="a fleet: the Dask scheduler (tcp://HOST:8786) whose workers predict the cloud's "
                             "rounds (default: in the cloud's process)")
    parser.add_argument("--risk-budget", type=float, default=0.0, metavar="P",
                        help="the acceptable probability of losing the vehicle over the rest of the flight: the "
                             "cloud replans above it and searches for plans at or under it (docs: Replanning); "
                             "default 0: the scenario's risk_budget, or the paper's tau_fail and tau_safe")
    parser.add_argument("--dynamic-bound", action="store_true",
                        help="a fleet: dsafe between vehicles grows with their closing speed, the gusts and the "
                             "link latency (cloud_planner_node/traffic.py) instead of the static dsafe")
    return parser


def main(argv: list[str] | None = None) -> int:
    """The main command: check every input (one line and exit 2 on the first bad one), then fly through the
    graph, or the direct loop with ``--direct``; print the headline and draw the figures."""
    cli = parser()
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--inside-vehicle-host"]:  # the second half of a two-host run (runner.run_on_two_hosts)
        cfg = MissionConfig.from_json(Path(argv[1]).read_text())
        summary = run_mission(cfg, HostPair.for_domain(cfg.domain_id if cfg.domain_id is not None
                                                       else env.default_domain_id()))
        return 130 if summary["outcome"] == FlightResult.INTERRUPTED else 0
    args = cli.parse_args(argv)
    fleet, link = _checked(cli, args)
    if args.direct:
        summary = fleet_run.run_fleet(fleet, args.out, args.seed, cloud=not args.no_cloud, replan=not args.no_replan,
                                      link=link, dynamic_bound=args.dynamic_bound, risk_budget=args.risk_budget)
        print(json.dumps(fleet_run.headline(summary), indent=2))
        return 0
    kill = []
    killable = [name for name, module, _ in processes(Layout.of(fleet), not args.no_cloud) if module != "onboard"]
    for name, t in args.kill:
        if name not in killable:
            cli.error(f"--kill: process {name!r} is not one of {killable}")
        try:
            kill.append((name, float(t)))
        except ValueError:
            cli.error(f"--kill {name}: time {t!r} is not a number")
    if args.two_host:
        reason = hosts_available()
        if reason:
            cli.error(f"--two-host: {reason}")
    env.ensure()
    try:
        cfg = MissionConfig(args.scenario, args.out, args.seed, args.realtime, args.in_process, args.domain_id,
                            tuple(args.params_file), health_record=args.health_record, replan=not args.no_replan,
                            cloud=not args.no_cloud, kill=tuple(kill), link=link, two_host=args.two_host,
                            cloud_latency=args.cloud_latency, view=args.view, dynamic_bound=args.dynamic_bound,
                            scheduler=args.scheduler or "", risk_budget=args.risk_budget,
                            wall_timeout=args.wall_timeout or WALL_TIMEOUT_PER_VEHICLE * len(fleet))
    except ValueError as exc:
        cli.error(str(exc))
    shadowed = shadowed_setting(cfg, fleet)
    if shadowed:
        cli.error(shadowed)
    try:
        summary = run_mission(cfg)
    except ViewError as exc:  # the port was taken between the check and the start
        print(f"{cli.prog}: error: {exc}", file=sys.stderr)
        return 2
    if summary["stopped"]:
        print(f"{cli.prog}: stopped: {summary['stopped']} (--wall-timeout); {args.out}/summary.json holds what "
              f"was flown", file=sys.stderr)
        return 1
    if not fleet.single:
        print(json.dumps(fleet_run.headline(summary), indent=2))
    else:
        print(json.dumps({k: summary[k] for k in ("scenario", "seed", "outcome", "collided", "min_obstacle_distance_m",
                                                  "final_soc", "sim_time_s", "wall_time_s") if k in summary}, indent=2))
    if summary["outcome"] == FlightResult.INTERRUPTED:
        return 130
    if not args.no_plots and fleet.single:  # scripts/plot_mission.py draws one vehicle
        plots = Path(__file__).resolve().parents[1] / "scripts" / "plot_mission.py"
        subprocess.run([sys.executable, str(plots), str(args.out)], check=False)
    return 0


def _checked(parser: OneLineParser, args) -> tuple[Fleet, LinkConfig | None]:
    """The fleet of ``args.scenario`` and the link the options ask for, once every option and file is good."""
    if not math.isfinite(args.realtime) or args.realtime < 0:
        parser.error(f"--realtime must be >= 0, got {args.realtime}")
    if args.wall_timeout is not None and not args.wall_timeout > 0:
        parser.error(f"--wall-timeout must be > 0 s, got {args.wall_timeout}")
    if not 0.0 <= args.risk_budget < 1.0:
        parser.error(f"--risk-budget must be a probability in [0, 1), got {args.risk_budget}")
    if not 0.01 <= args.cloud_latency <= 10.0:
        parser.error(f"--cloud-latency must be within [0.01, 10] s, got {args.cloud_latency}")
    try:
        fleet = load_fleet(args.scenario)
    except ScenarioError as exc:
        parser.error(str(exc))
    if args.direct and (flag := fleet_run.unsupported(args)):
        parser.error(f"{flag}: the direct loop has no use for it")
    if fleet.single and args.dynamic_bound:
        parser.error(f"--dynamic-bound: {fleet.name} has one vehicle; the bound is between vehicles")
    if args.scheduler and (fleet.single or args.direct or args.no_cloud):
        parser.error(f"--scheduler: the cloud's predictions of a fleet's rounds run there; not with "
                     f"{'one vehicle' if fleet.single else '--direct' if args.direct else '--no-cloud'}")
    if args.scheduler:
        from cloud_planner_node.distributed import ClusterUnavailable, DaskPredictions

        try:
            DaskPredictions(args.scheduler).close()
        except ClusterUnavailable as exc:
            parser.error(f"--scheduler: {exc}")
    problem = check_inputs(args, fleet)
    if problem:
        parser.error(problem)
    link = None
    if args.link_latency is not None or args.link_drop or args.link_cut:
        cut = args.link_cut or (float("inf"), float("inf"))
        try:
            link = LinkConfig(args.link_latency or 0.0, args.link_drop, cut[0], cut[1], seed=args.seed or 0)
        except ValueError as exc:
            parser.error(str(exc))
    return fleet, link


if __name__ == "__main__":
    sys.exit(main())
