"""Run one mission: start the node set, record every topic, stop cleanly, write ``summary.json``.

Simulator, estimator and cloud run as separate processes by default, or all in this process with
``in_process``; the recorder always runs here. The separate processes are supervised
(uav_graph/supervisor.py): a dead estimator or cloud is started again (up to ``restarts`` times each)
and picks up where its predecessor was (the estimator from its checkpoint; the cloud from the latched
plan, health and wind and the live estimates); in lock-step the vehicle waits for it meanwhile.
``kill`` SIGKILLs a process once at a sim time, to show this. Each process reports what it published
as it stops (uav_graph/process.py), so the summary compares published and recorded counts either way.

With ``two_host`` the vehicle and the cloud sit on two hosts joined by a real link (uav_graph/hosts.py):
this process sets them up and runs the mission from inside the vehicle's host, the cloud process is
started in the other one, and the link's cut (``link.cut_from`` .. ``cut_until``) takes the link down for
real; latency and loss, if asked for, still come from the relay.
"""
from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import yaml

from uav_interfaces.contract import CLOUD_LATENCY, CLOUD_NODE, ESTIMATOR_NODE, RECORDER_NODE, RELAY_NODE, NAMESPACE, qualified, vehicle_id, vehicle_places
from uav_interfaces.plan_auth import PlanKeyError, announced_by, authenticate, load_key, make_key
from uav_interfaces.work import cpu_seconds, summed
from uav_model.fleet import Fleet, load_fleet
from uav_model.mission import ScenarioError

from uav_sim_node.world import fleet_seeds

from uav_setup import env

from uav_direct import fleet_run
from uav_setup.cli import OneLineParser
from uav_direct.loop import separation_summary
from uav_graph.hosts import HostPair
from uav_graph.hosts import available as hosts_available
from uav_model.link import LinkConfig
from uav_setup.node_config import shipped_ros_args
from uav_graph.process import PUBLISHED_DIR, Reports, collect, published_by, work_by
from uav_graph.supervisor import Supervisor

VEHICLE = vehicle_id(NAMESPACE)
WALL_TIMEOUT_PER_VEHICLE = 1800.0  # [s] run_mission.py's default wall-time limit, per vehicle of the fleet
# How far the clock may run ahead of the recorder [s]: its queues hold 10000 messages a topic (100 s of the
# fastest), so it may take them in batches (uav_bags/recorder.py); it acknowledges every RECORDER_ACK_PERIOD.
RECORDER_WINDOW = 1.0
RECORDER_ACK_PERIOD = 0.1
CHECKPOINT = "estimator_checkpoint.json"        # the estimator's warm-start state, in the run folder
# Topics whose publishers must exist before the recorder acknowledges the first clock tick.
CLOUD_TOPICS = ("risk", "viz/predicted_path")
ONBOARD_TOPICS = ("imu", "mag", "gps/fix", "gps/vel", "battery", "esc", "truth/odometry", "truth/state",
                  "estimate/odometry", "estimate/battery", "estimate/health")


@dataclass(frozen=True)
class MissionConfig:
    scenario: str
    out: Path
    seed: int | None = None
    realtime: float = 0.0
    in_process: bool = False
    domain_id: int | None = None
    params_files: tuple[str, ...] = ()
    lockstep_window: float = 0.05     # the estimator's and the relay's window [s] (uav_interfaces/lockstep.py)
    cloud_latency: float = CLOUD_LATENCY  # a cloud plan takes over this long after its stamp [s]
    wall_timeout: float = 1800.0      # [s] of wall time without every outcome: the run stops, the summary says so
    health_record: Path | None = None  # the vehicle's health record (default: none, a new vehicle)
    replan: bool = True                # False: the cloud assesses but never acts (--no-replan)
    cloud: bool = True                 # False: no cloud at all (the vehicle alone)
    restarts: int = 3                  # the supervisor restarts a dead estimator or cloud process this often
    kill: tuple[tuple[str, float], ...] = ()  # fault injection: (process, sim time [s]) to SIGKILL it at
    link: LinkConfig | None = None     # a link relay between onboard and cloud (uav_graph.relay)
    two_host: bool = False             # vehicle and cloud on two hosts joined by a veth link (uav_graph.hosts)
    view: int | None = None            # serve the live view on this port (0: any free one; uav_view.live_view)
    dynamic_bound: bool = False        # a fleet: the dynamic safety bound between vehicles (cloud_planner_node.traffic)
    scheduler: str = ""                # a fleet: the Dask scheduler the cloud's predictions run on (distributed.py)

    def __post_init__(self) -> None:
        if self.two_host and self.view is not None:
            raise ValueError("--view serves on this host's loopback, and a two-host run's runner lives in the "
                             "vehicle's host: not with two_host")
        if self.two_host and self.in_process:
            raise ValueError("two_host runs the cloud on another host: it cannot be in_process")
        if self.two_host and not self.cloud:
            raise ValueError("two_host needs the cloud (the second host runs it)")
        if self.kill and self.in_process:
            raise ValueError("kill needs the separate processes: not with in_process")
        if self.two_host and self.realtime == 0 and self.link is not None and self.link.cut_from < math.inf:
            raise ValueError("a real link cut in lock-step would stop the vehicle waiting for the cut-off cloud: "
                             "set realtime > 0 with two_host and a link cut")

    def to_json(self) -> str:
        return json.dumps(asdict(self) | {"out": str(self.out), "health_record": self.health_record and
                                          str(self.health_record)})

    @classmethod
    def from_json(cls, text: str) -> MissionConfig:
        d = json.loads(text)
        return cls(**d | {"out": Path(d["out"]), "health_record": d["health_record"] and Path(d["health_record"]),
                          "params_files": tuple(d["params_files"]), "kill": tuple(map(tuple, d["kill"])),
                          "link": d["link"] and LinkConfig(**d["link"])})


@dataclass(frozen=True)
class Layout:
    """Where a run's vehicles and nodes sit on the graph (DESIGN.md "Fleet"). Alone, the vehicle and every
    node are in ``/uav1``, with the contract's frames. A fleet's vehicles are in ``/<name>`` each, with its
    estimator and its frames prefixed by its name; the simulator, the cloud and the recorder, one for all,
    are in ``/``."""

    names: tuple[str, ...]
    node_namespace: str

    @classmethod
    def of(cls, fleet: Fleet) -> Layout:
        return cls(fleet.names, NAMESPACE if fleet.single else "/")

    @property
    def namespaces(self) -> tuple[str, ...]:
        """Each vehicle's namespace, as the simulator and the cloud place them (contract.vehicle_places)."""
        return tuple(namespace for namespace, _ in vehicle_places(self.node_namespace, self.names))

    @property
    def single(self) -> bool:
        return len(self.names) == 1

    def node(self, name: str) -> str:
        """The fully qualified name of the run's node ``name`` (simulator, cloud, recorder, relay)."""
        return qualified(self.node_namespace, name)

    def frame_prefix(self, i: int) -> str:
        return vehicle_places(self.node_namespace, self.names)[i][1]

    def health_record(self, record: Path | None, i: int) -> Path | None:
        """Vehicle i's health record: ``record`` itself alone; in a fleet, ``record`` is a folder of records,
        one per vehicle (``record/<name>.json``)."""
        if record is None:
            return None
        return Path(record) if self.single else Path(record) / f"{self.names[i]}.json"

    def folder(self, out: Path, i: int) -> Path:
        """Vehicle i's own files (its checkpoint, its summary): the run's folder alone, a subfolder in a fleet."""
        return Path(out) if self.single else Path(out) / self.names[i]


def node_parameters(cfg: MissionConfig, fleet: Fleet, seed: int | None, layout: Layout | None = None) -> dict:
    """The ROS parameters of every node of the run, keyed as a ``--params-file`` expects; ``seed`` None: each
    vehicle's scenario's own."""
    layout = layout or Layout.of(fleet)
    estimators = [qualified(ns, ESTIMATOR_NODE) for ns in layout.namespaces]
    windows = {layout.node(RECORDER_NODE): RECORDER_WINDOW, **{e: cfg.lockstep_window for e in estimators}}
    if cfg.cloud:  # the cloud's plans take over cloud_latency after their stamp: it may lag the vehicle as much
        windows[layout.node(CLOUD_NODE)] = cfg.cloud_latency
    if cfg.link is not None:  # each vehicle's relay, in its namespace
        windows |= {qualified(ns, RELAY_NODE): cfg.lockstep_window for ns in layout.namespaces}
    # in lock-step the DE runs its fixed generations (reproducible); in real time it stops at its budget
    cloud = {"scenario": fleet.source, "seed": fleet.scenarios[0].seed if seed is None else seed,
             "replan": cfg.replan, "plan_delay": cfg.cloud_latency, "deterministic_budget": cfg.realtime == 0}
    if cfg.dynamic_bound:
        cloud["dynamic_bound"] = True
    if cfg.scheduler:
        cloud["prediction_scheduler"] = cfg.scheduler
    if cfg.link is not None:  # the cloud waits out the uplink and counts it in T_avail
        cloud.update(input_delay=cfg.link.latency + 0.5, link_latency=max(cfg.link.latency, 0.5))
    params = {layout.node("uav_sim"): {"ros__parameters": {
        "scenario": fleet.source, "seed": -1 if seed is None else seed, "realtime_factor": float(cfg.realtime),
        "lockstep_peers": list(windows), "lockstep_windows": list(windows.values()),
        "lockstep_window": cfg.lockstep_window}}}
    for i, (estimator, scenario) in enumerate(zip(estimators, fleet.scenarios)):
        params[estimator] = {"ros__parameters": {
            "map_origin": [float(v) for v in scenario.origin],
            "map_bounds": [float(v) for v in scenario.city.bounds],
            "health_record": str(layout.health_record(cfg.health_record, i) or ""),
            "checkpoint": str(layout.folder(Path(cfg.out).resolve(), i) / CHECKPOINT),
            **({"frame_prefix": layout.frame_prefix(i)} if not layout.single else {})}}
    params[layout.node(CLOUD_NODE)] = {"ros__parameters": cloud}
    return params


def default_domain_id() -> int:
    """ROS_DOMAIN_ID from the environment, else one derived from the process id (runs do not collide)."""
    if os.environ.get("ROS_DOMAIN_ID", "").isdigit():
        return int(os.environ["ROS_DOMAIN_ID"])
    return os.getpid() % 100 + 1


def run_mission(cfg: MissionConfig, hosts: HostPair | None = None) -> dict:
    """Fly ``cfg.scenario`` and return the summary (also written to ``cfg.out/summary.json``).

    ``hosts``: this process already runs in the vehicle's host of a two-host run (see :func:`_on_two_hosts`).
    """
    fleet = load_fleet(cfg.scenario)  # a malformed file or key stops here, before anything starts
    layout = Layout.of(fleet)
    seeds = fleet_seeds(fleet, cfg.seed)
    keys = {}
    for ns in layout.namespaces:  # a fleet's vehicle without a key gets a new one, as scripts/setup.sh made uav1's
        if not layout.single:
            make_key(vehicle_id(ns))
        keys[ns] = load_key(vehicle_id(ns))
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    domain = cfg.domain_id if cfg.domain_id is not None else default_domain_id()
    if cfg.two_host and hosts is None:
        return _on_two_hosts(replace(cfg, domain_id=domain), domain)
    for stale in (out / "bag", out / "published"):  # what a previous run in this folder left
        if stale.exists():
            shutil.rmtree(stale)
    for i in range(len(fleet)):
        layout.folder(out, i).mkdir(exist_ok=True)
        (layout.folder(out, i) / CHECKPOINT).unlink(missing_ok=True)
    for i in range(len(fleet)):  # what each estimator starts from, for reruns
        record = layout.health_record(cfg.health_record, i)
        if record is not None and record.exists():
            shutil.copy(record, layout.folder(out, i) / "health_start.json")
    if cfg.health_record is not None and not layout.single:
        Path(cfg.health_record).mkdir(parents=True, exist_ok=True)
    params_path = out / "params.yaml"
    params_path.write_text(yaml.safe_dump(node_parameters(cfg, fleet, cfg.seed, layout), sort_keys=False))
    # the shipped parameters, then this run's, then the user's
    ros_args = ["--ros-args", *shipped_ros_args(), "--params-file", str(params_path)]
    for extra in cfg.params_files:
        ros_args += ["--params-file", extra]
    profiles = hosts.profile_paths(out) if hosts is not None else {}  # written by _on_two_hosts
    here = profiles.get(hosts.onboard) if hosts is not None else None  # the vehicle's host, or loopback
    os.environ.update(env.ros_environment(domain_id=domain, profile=here))

    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from cloud_planner_node.node import CloudPlannerNode
    from estimator_node.node import EstimatorNode
    from uav_interfaces.executor import StaticSingleThreadedExecutor
    from uav_sim_node.node import UavSimNode, drive

    from uav_graph.progress import ProgressNode
    from uav_bags.recorder import RecorderNode
    from uav_graph.relay import LinkRelayNode, cloud_remaps
    from uav_graph.shm import clean_stale_segments

    clean_stale_segments()
    wall0, cpu0 = time.monotonic(), cpu_seconds()
    context = rclpy.Context()
    rclpy.init(args=["run_mission", *ros_args], context=context, domain_id=domain,
               signal_handler_options=SignalHandlerOptions.NO)
    # Ctrl-C stops the stepping, not the graph: what is in flight is still recorded before the bag closes
    interrupted: dict[str, object] = {"flag": False, "stopped": None}
    restore_sigint = _take_sigint(lambda *_: interrupted.update(flag=True))
    executor = StaticSingleThreadedExecutor(context=context)
    view = None
    if cfg.view is not None:
        from uav_view import live_view

        try:
            view = live_view.LiveViewNode(cfg.view, layout.node_namespace, layout.names, keys, context=context)
        except live_view.ViewError:
            restore_sigint()
            rclpy.try_shutdown(context=context)
            raise
        executor.add_node(view)
        panels = live_view.LAYOUT_PATH
        if not layout.single:  # the fleet's own panels: each vehicle's topics
            panels = out / live_view.LAYOUT_PATH.name
            panels.write_text(live_view.layout(layout.names, layout.node_namespace))
        print(f"live view: ws://{live_view.HOST}:{view.port} (layout: {panels})", file=sys.stderr, flush=True)
    # the recorder holds the clock until it has found the publishers it must not miss, the cloud's among them
    expect = ONBOARD_TOPICS + (CLOUD_TOPICS if cfg.cloud else ())
    recorder = RecorderNode(str(out / "bag"), layout.node_namespace, expect=expect, ack_period=RECORDER_ACK_PERIOD,
                            vehicles=layout.namespaces, context=context)
    executor.add_node(recorder)
    progress = ProgressNode(layout.namespaces[0], context=context) if sys.stderr.isatty() else None  # only on a terminal
    if progress is not None:
        executor.add_node(progress)

    def stop() -> bool:  # asked between steps: the progress line, and whether Ctrl-C or the wall timeout stops it
        if progress is not None:
            progress.update(recorder.sim_time_ns * 1e-9)
        if time.monotonic() - wall0 > cfg.wall_timeout:
            interrupted.update(stopped=f"no outcome after {cfg.wall_timeout:g} s of wall time")
        return bool(interrupted["flag"]) or interrupted["stopped"] is not None
    link, cut = cfg.link, None
    if hosts is not None and link is not None:  # the cut is the real link's, latency and loss the relay's
        cut = LinkCut(hosts, link.cut_from, link.cut_until)
        link = replace(link, cut_from=math.inf, cut_until=math.inf)
        link = None if link.perfect else link
    relays = []  # each vehicle's link (seeded seed + k), relayed in its namespace
    if link is not None:
        relays = [LinkRelayNode(replace(link, seed=link.seed + k), namespace=ns, context=context)
                  for k, ns in enumerate(layout.namespaces)]
        for relay in relays:
            executor.add_node(relay)
    remaps = cloud_remaps(layout.namespaces) if link is not None else []
    supervisor = None
    nodes = []
    try:
        if cfg.in_process:
            sim = UavSimNode(namespace=layout.node_namespace, context=context)
            nodes += [sim, *(EstimatorNode(namespace=ns, context=context) for ns in layout.namespaces)]
            if cfg.cloud:
                nodes.append(CloudPlannerNode(namespace=layout.node_namespace, context=context,
                                              cli_args=["--ros-args", *remaps]))
            for node in nodes:
                executor.add_node(node)
            drive(executor, sim, stop=stop)
        else:
            supervisor = Supervisor(env.ros_environment(domain_id=domain, profile=here)
                                    | {PUBLISHED_DIR: str(out / "published")})
            kills = dict(cfg.kill)
            for name, module, namespace in _processes(layout, cfg.cloud):
                argv = [sys.executable, "-m", f"uav_graph.{module}_process", *ros_args, "-r", f"__ns:={namespace}",
                        *(remaps if module == "cloud" else [])]
                restarts, kill_at = 0 if module == "onboard" else cfg.restarts, kills.get(name)
                if hosts is not None and module == "cloud":  # on the other host, with that host's profile
                    supervisor.start(name, hosts.command(hosts.cloud, argv), restarts, kill_at,
                                     env=env.ros_environment(supervisor.env, profile=profiles[hosts.cloud]))
                else:
                    supervisor.start(name, argv, restarts, kill_at)
        while context.ok() and not recorder.done and not stop():
            if supervisor is not None:
                supervisor.check(recorder.sim_time_ns * 1e-9)
            if cut is not None:
                cut.update(recorder.sim_time_ns * 1e-9)
            executor.spin_once(timeout_sec=0.05)
    finally:
        if progress is not None:
            progress.finish()
        restore_sigint()
        if supervisor is not None:
            supervisor.stop()
        # every process reported what it published as it stopped, once and for all (in-process: every
        # publisher is here, still publishing what it had left); what is still in flight is drained into the bag
        reported: Reports | None = collect(out / "published") if supervisor is not None else None
        published_now = (lambda: reported.published) if reported is not None else (lambda: published_by(nodes))
        _drain(executor, recorder, published_now)
        published = published_now()
        counts = recorder.close()
        link_counts = [relay.counts() for relay in relays]
        for node in [recorder, *nodes, *relays, *(n for n in (progress, view) if n is not None)]:
            node.destroy_node()
        executor.shutdown()
        rclpy.try_shutdown(context=context)
    processes, unreported = None, 0
    here_work = {"cpu": cpu_seconds() - cpu0, **work_by([recorder, *nodes])}
    taken = dict(executor.taken)  # what DDS delivered to this process's subscriptions
    # each process reported as it stopped; one killed with SIGKILL could not
    if supervisor is not None and reported is not None:
        processes, unreported = supervisor.report(), supervisor.instances - reported.count
        work = {"runner": here_work, **reported.work}
        taken = summed([taken, reported.taken])
    else:
        work = {"in_process": here_work}
    wall = time.monotonic() - wall0
    # why the run stopped before every flight ended (Ctrl-C aside); None if every outcome came in meanwhile
    stopped = None if recorder.done else interrupted["stopped"]
    messages = {"published_messages": dict(sorted(published.items())) or None,
                "recorded_messages": dict(sorted(counts.items())), "taken_messages": dict(sorted(taken.items())),
                "unreported_processes": unreported,
                "work_s": {name: {k: round(v, 3) for k, v in w.items()} for name, w in work.items()}}
    run = {"wall_time_s": round(wall, 3), "replanning": cfg.replan if cfg.cloud else None, "processes": processes,
           "link": (link_counts[0] if layout.single else dict(zip(layout.names, link_counts))) if relays else None,
           "two_host": None if hosts is None else {
               "cut": cut and [cut.cut_at, cut.restored_at],
               **{h.name: {"address": h.address, **hosts.counters(h)} for h in hosts.hosts}},
           "mode": "realtime" if cfg.realtime else "deterministic", "realtime_factor": cfg.realtime or None,
           "stopped": stopped}
    vehicles = {}
    for i, (name, ns, scenario) in enumerate(zip(layout.names, layout.namespaces, fleet.scenarios)):
        vehicles[name] = {"scenario": scenario.name, "scenario_file": scenario.source, "seed": seeds[i],
                          **vehicle_outcome(recorder.outcomes.get(ns), recorder.sim_time_ns * 1e-9),
                          **cloud_summary(out / "bag", keys[ns], ns)}
    if layout.single:
        summary = vehicles[layout.names[0]] | run | messages
    else:
        for i, (name, entry) in enumerate(vehicles.items()):
            (layout.folder(out, i) / "summary.json").write_text(json.dumps(entry, indent=2) + "\n")
        summary = {"fleet": fleet.name, "scenario_file": fleet.source, "framework": "on" if cfg.cloud else "off",
                   "outcome": "ended" if recorder.done else "interrupted", "vehicles": vehicles,
                   **fleet_separation(layout.names, recorder.outcomes, layout.namespaces), **run, **messages}
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def _processes(layout: Layout, cloud: bool) -> list[tuple[str, str, str]]:
    """The separate processes of a run: (name, module uav_graph.<module>, namespace); one estimator per
    vehicle, named for it in a fleet."""
    estimators = [("estimator" if layout.single else f"estimator_{name}", "estimator", ns)
                  for name, ns in zip(layout.names, layout.namespaces)]
    return [("onboard", "onboard", layout.node_namespace), *estimators,
            *([("cloud", "cloud", layout.node_namespace)] if cloud else [])]


def vehicle_outcome(o, sim_time: float) -> dict:
    """A vehicle's outcome (its truth/outcome), or ``interrupted`` at ``sim_time`` if it never came."""
    if o is None:  # interrupted (Ctrl-C) before the flight ended
        return {"outcome": "interrupted", "sim_time_s": round(sim_time, 6)}
    return {"outcome": o.outcome, "collided": bool(o.collided),
            "min_obstacle_distance_m": round(float(o.min_obstacle_distance), 6),
            "final_soc": round(float(o.final_soc), 6), "route_progress": round(float(o.route_progress), 4),
            "sim_time_s": round(float(o.sim_time), 6), "landing_spot": o.landing_spot or None}


def fleet_separation(names: tuple[str, ...], outcomes: dict, namespaces: tuple[str, ...]) -> dict:
    """Each pair's closest approach, from the vehicles' outcomes (the same table as the direct loop's)."""
    n = len(names)
    closest = np.full((n, n), np.inf)
    for i, ns in enumerate(namespaces):
        o = outcomes.get(ns)
        if o is not None:
            for other, d in zip(o.vehicles, o.vehicle_separation):
                closest[i, names.index(other)] = d
    return separation_summary(names, np.minimum(closest, closest.T))


def cloud_summary(bag: Path, key: bytes, namespace: str = NAMESPACE) -> dict:
    """The cloud's work for the vehicle of ``namespace``, as a summary reports it (see :func:`risk_summary`)."""
    risk = risk_summary(bag, key, namespace)
    return {"max_risk": risk["max_risk"], "first_assessment": risk["first"], "risk_assessments": risk["count"],
            "replan_decisions": risk["decisions"], "replans": risk["replans"], "plans": risk["plans"],
            "predicted_ends": risk["predicted_ends"]}


def risk_summary(bag: Path, key: bytes, namespace: str = NAMESPACE) -> dict:
    """The cloud's work in a run's bag: its assessments (count, the largest f_mfail, each decision to replan),
    the replans (time, reason, planner, compute time, risk before and after, whether the vehicle flew it),
    and the vehicle's account of every plan it received (``plans``: received, flown, rejected by reason).

    Replans are the plans on ``plan`` that the vehicle authenticated (its key, id and flight nonce, the
    nonce from its own signed active plan), the first of each id; anything else on that topic is rogue
    traffic, which ``plans`` counts. Flown: the vehicle announced it as its active plan.
    """
    from uav_model.plan import REASON_NAMES
    from uav_model.route_rules import MAX_WAYPOINTS

    from uav_bags.bag import read_messages
    from cloud_planner_node.report import assessment_entry, predicted_end_entry, reassessed, replan_budget

    vehicle = vehicle_id(namespace)
    names = {k: qualified(namespace, k) for k in ("risk", "plan", "mission/active_plan", "/diagnostics")}
    msgs = read_messages(bag, list(names.values()))
    risk, plans, active, diagnostics = (msgs[names[k]] for k in ("risk", "plan", "mission/active_plan", "/diagnostics"))

    def t(m) -> float:
        return round(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, 3)

    causes = {1: "collision", 2: "battery"}
    own = [m for m in active if announced_by(m, key, vehicle)]
    nonce = bytes(own[0].flight_nonce) if own else b""
    flown = {(m.plan_id, m.planner) for m in own}
    replans, seen = [], set()
    for p in plans:
        if p.plan_id in seen or authenticate(p, key, vehicle, nonce, MAX_WAYPOINTS):
            continue
        seen.add(p.plan_id)
        before = [m for m in risk if m.plan_id < p.plan_id and t(m) <= t(p)]
        of_plan = [m for m in risk if m.plan_id == p.plan_id]
        after = of_plan[0] if of_plan else None
        replans.append({"time": t(p), "plan_id": int(p.plan_id), "reason": REASON_NAMES.get(p.reason, str(p.reason)),
                        "planner": p.planner, "issuer": p.issuer, "compute_s": round(after.compute_time, 3) if after else None,
                        "risk_before": round(before[-1].f_mfail, 4) if before else None,
                        "risk_after": round(after.f_mfail, 4) if after else None,
                        "accepted": (p.plan_id, p.planner) in flown,
                        **reassessed([m.f_mfail for m in of_plan[1:]]),
                        **replan_budget(after.compute_time if after else None,
                                        before[-1].t_avail if before else None)})
    summary = {"count": len(risk), "max_risk": None, "first": None, "decisions": [], "replans": replans,
               "plans": _plan_counts(diagnostics, namespace),
               "predicted_ends": [predicted_end_entry(t(m), m.plan_id, m.end_outcome, m.end_outcome_share,
                                                      m.end_failsafe_tier, m.end_landing_spot, m.end_landing_share,
                                                      m.end_time) for m in risk]}
    if not risk:
        return summary
    worst = max(risk, key=lambda m: m.f_mfail)
    summary["first"] = assessment_entry(t(risk[0]), risk[0].f_mfail, risk[0].fc_max, risk[0].frul_max)
    summary["decisions"] = [{"time": t(m), "plan_id": int(m.plan_id), "cause": causes[m.decision],
                             "f_mfail": round(m.f_mfail, 4), "fc_max": round(m.fc_max, 4),
                             "frul_max": round(m.frul_max, 4), "t_avail": round(m.t_avail, 2),
                             "compute_s": round(m.compute_time, 3)} for m in risk if m.decision in causes]
    summary["max_risk"] = {"f_mfail": round(worst.f_mfail, 4), "fc_max": round(max(m.fc_max for m in risk), 4),
                           "frul_max": round(max(m.frul_max for m in risk), 4), "time": t(worst)}
    return summary


def _plan_counts(diagnostics: list, namespace: str) -> dict | None:
    """The vehicle's last report of the plans it received (uav_sim_node.plan_intake), from ``/diagnostics``."""
    name = f"{qualified(namespace, 'uav_sim')}: plans"
    last = next((s for m in reversed(diagnostics) for s in m.status if s.name == name), None)
    if last is None:
        return None
    values = {kv.key: int(kv.value) for kv in last.values if kv.key != "estimates_rejected"}
    rejected = {k.removeprefix("rejected/"): v for k, v in values.items() if k.startswith("rejected/")}
    return {"received": values["received"], "flown": values["flown"], "queued": values["queued"],
            "rejected": rejected, "rejected_total": sum(rejected.values()), "unreported": values["unreported"]}


class LinkCut:
    """Takes a two-host run's link down at sim time ``start`` and up again at ``end`` (inf: never)."""

    def __init__(self, hosts: HostPair, start: float, end: float):
        self.hosts, self.start, self.end = hosts, start, end
        self.cut_at: float | None = None
        self.restored_at: float | None = None

    def update(self, sim_time: float) -> None:
        if self.cut_at is None and sim_time >= self.start:
            self.hosts.cut()
            self.cut_at = round(sim_time, 6)
            print(f"link: cut at sim time {sim_time:.2f} s", file=sys.stderr)
        elif self.cut_at is not None and self.restored_at is None and sim_time >= self.end:
            self.hosts.restore()
            self.restored_at = round(sim_time, 6)
            print(f"link: restored at sim time {sim_time:.2f} s", file=sys.stderr)


def _on_two_hosts(cfg: MissionConfig, domain: int) -> dict:
    """Set up the two hosts of ROS domain ``domain``, run the mission from inside the vehicle's (a process of
    its own, whose DDS binds only there), take them down again. Ctrl-C reaches that process, which ends the
    run cleanly."""
    hosts = HostPair.for_domain(domain)
    out = Path(cfg.out)
    hosts.create()
    try:
        (out / "mission.json").write_text(cfg.to_json() + "\n")
        profile = hosts.write_profiles(out)[hosts.onboard]
        argv = [sys.executable, "-m", "uav_graph.mission", "--inside-vehicle-host", str(out / "mission.json")]
        child = subprocess.Popen(hosts.command(hosts.onboard, argv),
                                 env=env.ros_environment(domain_id=domain, profile=profile))
        restore_sigint = _take_sigint(signal.SIG_IGN)
        try:
            code = child.wait()
        finally:
            restore_sigint()
        if code not in (0, 130):
            raise RuntimeError(f"the mission in host {hosts.onboard.name} exited with {code}")
        return json.loads((out / "summary.json").read_text())
    finally:
        hosts.delete()


def _take_sigint(handler):
    """Make ``handler`` take SIGINT, when called in the main thread (only it takes signals); returns the
    function that puts the previous handler back."""
    if threading.current_thread() is not threading.main_thread():
        return lambda: None
    previous = signal.signal(signal.SIGINT, handler)
    return lambda: signal.signal(signal.SIGINT, previous)


DRAIN_QUIET, DRAIN_LIMIT = 0.5, 10.0  # [s] of wall time


def _drain(executor, recorder, published) -> None:
    """Spin until the recorder holds every message ``published()`` counts and nothing more arrives for
    DRAIN_QUIET (Ctrl-C, late subscribers), or for DRAIN_LIMIT at most (a message lost for good)."""
    deadline, quiet = time.monotonic() + DRAIN_LIMIT, time.monotonic() + DRAIN_QUIET
    total = sum(recorder.bag.counts.values())
    while time.monotonic() < deadline and (recorder.missing(published()) or time.monotonic() < quiet):
        executor.spin_once(timeout_sec=0.05)
        now_total = sum(recorder.bag.counts.values())
        if now_total != total:
            total, quiet = now_total, time.monotonic() + DRAIN_QUIET


def check_inputs(args, fleet: Fleet) -> str:
    """What is wrong with the files and folders a run would use, as one line, or ""; nothing is created."""
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        return f"--out {out}: exists and is not a folder"
    existing = next(p for p in [out, *out.resolve().parents] if p.exists())
    if not existing.is_dir() or not os.access(existing, os.W_OK | os.X_OK):
        return f"--out {out}: cannot write in {existing}"
    if args.domain_id is not None and not 0 <= args.domain_id <= env.MAX_DOMAIN_ID:
        return f"--domain-id {args.domain_id}: must be in [0, {env.MAX_DOMAIN_ID}] (Fast DDS refuses larger ids)"
    if args.seed is not None and not 0 <= args.seed < 2**32:
        return f"--seed {args.seed}: must be in [0, 2^32)"
    if getattr(args, "view", None) is not None:
        reason = _port_error(args.view)
        if reason:
            return f"--view {args.view}: {reason}"
    for path in args.params_file:
        reason = _params_file_error(Path(path))
        if reason:
            return f"--params-file {path}: {reason}"
    try:
        load_key(VEHICLE)
    except PlanKeyError as exc:
        return str(exc)
    if args.health_record is not None:
        from estimator_node.health_record import HealthRecord
        from uav_model.params import load_params

        layout = Layout.of(fleet)
        if not layout.single and args.health_record.exists() and not args.health_record.is_dir():
            return (f"--health-record {args.health_record}: a fleet keeps a folder of records, one per vehicle "
                    f"(<name>.json); this is a file")
        for i in range(len(layout.names)):
            record = layout.health_record(args.health_record, i)
            if record is not None and record.exists():
                try:
                    HealthRecord.load(record, load_params())
                except ValueError as exc:
                    return f"--health-record: {exc}"
    return ""


def _port_error(port: int) -> str:
    """Why the live view cannot serve on its host's ``port``, or ""."""
    import socket

    from uav_view.live_view import HOST

    if not 0 <= port <= 65535:
        return "a port must be in [0, 65535]"
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        try:
            sock.bind((HOST, port))
        except OSError as exc:
            return f"cannot serve on {HOST}:{port} ({exc.strerror})"
    return ""


def _params_file_error(path: Path) -> str:
    """Why ``path`` is not a ROS parameter file (``node: {ros__parameters: {...}}`` mappings), or ""."""
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return "no such file"
    except (OSError, UnicodeDecodeError) as exc:
        return f"unreadable ({getattr(exc, 'strerror', None) or exc})"
    except yaml.YAMLError as exc:
        return f"not valid YAML ({' '.join(str(exc).split())})"
    if not isinstance(data, dict) or not data:
        return f"must map node names to {{ros__parameters: ...}}, got {type(data).__name__}"
    from uav_setup.node_config import parameter_error

    for node, entry in data.items():
        if not isinstance(entry, dict) or not isinstance(entry.get("ros__parameters"), dict):
            return f"node {node!r} must hold a 'ros__parameters' mapping, got {entry!r}"
        for name, value in entry["ros__parameters"].items():
            reason = parameter_error(str(node), str(name), value)
            if reason:
                return reason
    return ""


def main(argv: list[str] | None = None) -> int:
    from uav_view.live_view import DEFAULT_PORT, HOST, ViewError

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
    parser.add_argument("--dynamic-bound", action="store_true",
                        help="a fleet: dsafe between vehicles grows with their closing speed, the gusts and the "
                             "link latency (cloud_planner_node/traffic.py) instead of the static dsafe")
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--inside-vehicle-host"]:  # the second half of a two-host run (_on_two_hosts)
        cfg = MissionConfig.from_json(Path(argv[1]).read_text())
        summary = run_mission(cfg, HostPair.for_domain(cfg.domain_id if cfg.domain_id is not None
                                                       else default_domain_id()))
        return 130 if summary["outcome"] == "interrupted" else 0
    args = parser.parse_args(argv)
    if not math.isfinite(args.realtime) or args.realtime < 0:
        parser.error(f"--realtime must be >= 0, got {args.realtime}")
    if args.wall_timeout is not None and not args.wall_timeout > 0:
        parser.error(f"--wall-timeout must be > 0 s, got {args.wall_timeout}")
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
    if args.direct:
        summary = fleet_run.run_fleet(fleet, args.out, args.seed, cloud=not args.no_cloud, replan=not args.no_replan,
                                      link=link, dynamic_bound=args.dynamic_bound)
        print(json.dumps(fleet_run.headline(summary), indent=2))
        return 0
    kill = []
    killable = [name for name, module, _ in _processes(Layout.of(fleet), not args.no_cloud) if module != "onboard"]
    for name, t in args.kill:
        if name not in killable:
            parser.error(f"--kill: process {name!r} is not one of {killable}")
        try:
            kill.append((name, float(t)))
        except ValueError:
            parser.error(f"--kill {name}: time {t!r} is not a number")
    if args.two_host:
        reason = hosts_available()
        if reason:
            parser.error(f"--two-host: {reason}")
    env.ensure()
    try:
        cfg = MissionConfig(args.scenario, args.out, args.seed, args.realtime, args.in_process, args.domain_id,
                            tuple(args.params_file), health_record=args.health_record, replan=not args.no_replan,
                            cloud=not args.no_cloud, kill=tuple(kill), link=link, two_host=args.two_host,
                            cloud_latency=args.cloud_latency, view=args.view, dynamic_bound=args.dynamic_bound,
                            scheduler=args.scheduler or "",
                            wall_timeout=args.wall_timeout or WALL_TIMEOUT_PER_VEHICLE * len(fleet))
    except ValueError as exc:
        parser.error(str(exc))
    try:
        summary = run_mission(cfg)
    except ViewError as exc:  # the port was taken between the check and the start
        print(f"{parser.prog}: error: {exc}", file=sys.stderr)
        return 2
    if summary["stopped"]:
        print(f"{parser.prog}: stopped: {summary['stopped']} (--wall-timeout); {args.out}/summary.json holds what "
              f"was flown", file=sys.stderr)
        return 1
    if not fleet.single:
        print(json.dumps(fleet_run.headline(summary), indent=2))
    else:
        print(json.dumps({k: summary[k] for k in ("scenario", "seed", "outcome", "collided", "min_obstacle_distance_m",
                                                  "final_soc", "sim_time_s", "wall_time_s") if k in summary}, indent=2))
    if summary["outcome"] == "interrupted":
        return 130
    if not args.no_plots and fleet.single:  # scripts/plot_mission.py draws one vehicle
        plots = Path(__file__).resolve().parents[1] / "scripts" / "plot_mission.py"
        subprocess.run([sys.executable, str(plots), str(args.out)], check=False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
