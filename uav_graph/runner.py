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
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from uav_interfaces.contract import CLOUD_TOPICS, ONBOARD_TOPICS, vehicle_id
from uav_interfaces.plan_auth import load_key, make_key
from uav_interfaces.work import cpu_seconds, summed
from uav_model.events import FlightResult
from uav_model.fleet import Fleet, load_fleet
from uav_setup import env
from uav_setup.node_config import shipped_ros_args
from uav_sim_node.world import fleet_seeds

from uav_graph.hosts import HostPair, LinkCut
from uav_graph.process import PUBLISHED_DIR, Reports, collect, published_by, work_by
from uav_graph.run_config import CHECKPOINT, RECORDER_ACK_PERIOD, Layout, MissionConfig, node_parameters, processes
from uav_graph.summary import cloud_summary, fleet_separation, refused_messages, vehicle_outcome
from uav_graph.supervisor import Supervisor

if TYPE_CHECKING:
    from uav_graph.progress import ProgressNode
    from uav_view.node import LiveViewNode

DRAIN_QUIET, DRAIN_LIMIT = 0.5, 10.0  # [s] of wall time


def run_mission(cfg: MissionConfig, hosts: HostPair | None = None) -> dict:
    """Fly ``cfg.scenario`` and return the summary (also written to ``cfg.out/summary.json``).

    ``hosts``: this process already runs in the vehicle's host of a two-host run (see :func:`run_on_two_hosts`).
    """
    fleet = load_fleet(cfg.scenario)  # a malformed file or key stops here, before anything starts
    layout = Layout.of(fleet)
    keys = {}
    for ns in layout.namespaces:  # a fleet's vehicle without a key gets a new one, as scripts/setup.sh made uav1's
        if not layout.single:
            make_key(vehicle_id(ns))
        keys[ns] = load_key(vehicle_id(ns))
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    domain = cfg.domain_id if cfg.domain_id is not None else env.default_domain_id()
    if cfg.two_host and hosts is None:
        return run_on_two_hosts(replace(cfg, domain_id=domain), domain)
    ros_args = _prepare_folder(cfg, fleet, layout, out)
    run = GraphRun(cfg, fleet, layout, keys, domain, hosts)
    run.start(ros_args)
    try:
        run.spin()
    finally:
        run.close()
    summary = run.summary()
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def _prepare_folder(cfg: MissionConfig, fleet: Fleet, layout: Layout, out: Path) -> list[str]:
    """Clear what a previous run in ``out`` left, copy each vehicle's health record as it starts, write the
    run's parameters; the ROS arguments every node starts with (the shipped files, the run's, the user's)."""
    for stale in (out / "bag", out / "published"):
        if stale.exists():
            shutil.rmtree(stale)
    for i in range(len(fleet)):
        layout.folder(out, i).mkdir(exist_ok=True)
        (layout.folder(out, i) / CHECKPOINT).unlink(missing_ok=True)
        record = layout.health_record(cfg.health_record, i)  # what each estimator starts from, for reruns
        if record is not None and record.exists():
            shutil.copy(record, layout.folder(out, i) / "health_start.json")
    if cfg.health_record is not None and not layout.single:
        Path(cfg.health_record).mkdir(parents=True, exist_ok=True)
    params_path = out / "params.yaml"
    params_path.write_text(yaml.safe_dump(node_parameters(cfg, fleet, cfg.seed, layout), sort_keys=False))
    ros_args = ["--ros-args", *shipped_ros_args(), "--params-file", str(params_path)]
    for extra in cfg.params_files:
        ros_args += ["--params-file", extra]
    return ros_args


class GraphRun:
    """The node graph of one run, seen from the runner's process: its context and executor, the recorder
    (which ends the run when every outcome is in), the live view, the progress line, the link relays, and
    the nodes in this process or the supervisor of their processes."""

    def __init__(self, cfg: MissionConfig, fleet: Fleet, layout: Layout, keys: dict[str, bytes], domain: int,
                 hosts: HostPair | None):
        self.cfg, self.fleet, self.layout, self.keys, self.domain, self.hosts = cfg, fleet, layout, keys, domain, hosts
        self.out = Path(cfg.out)
        self.profiles = hosts.profile_paths(self.out) if hosts is not None else {}  # written by run_on_two_hosts
        self.here = self.profiles.get(hosts.onboard) if hosts is not None else None  # the vehicle's host, or loopback
        os.environ.update(env.ros_environment(domain_id=domain, profile=self.here))
        self.interrupted: dict[str, object] = {"flag": False, "stopped": None}
        self.view: LiveViewNode | None = None
        self.progress: ProgressNode | None = None
        self.supervisor: Supervisor | None = None
        self.cut: LinkCut | None = None
        self.nodes: list = []
        self.relays: list = []

    def start(self, ros_args: list[str]) -> None:
        """Bring up the runner's own nodes, then the vehicle's and the cloud's (here, or as processes)."""
        import rclpy
        from rclpy.signals import SignalHandlerOptions

        from uav_bags.recorder import RecorderNode
        from uav_graph.progress import ProgressNode
        from uav_graph.shm import clean_stale_segments
        from uav_interfaces.executor import StaticSingleThreadedExecutor

        clean_stale_segments()
        self.wall0, self.cpu0 = time.monotonic(), cpu_seconds()
        self.context = context = rclpy.Context()
        rclpy.init(args=["run_mission", *ros_args], context=context, domain_id=self.domain,
                   signal_handler_options=SignalHandlerOptions.NO)
        # Ctrl-C stops the stepping, not the graph: what is in flight is still recorded before the bag closes
        self.restore_sigint = take_sigint(lambda *_: self.interrupted.update(flag=True))
        self.executor = StaticSingleThreadedExecutor(context=context)
        if self.cfg.view is not None:
            self._add_view()
        # the recorder holds the clock until it has found the publishers it must not miss, the cloud's among them
        expect = ONBOARD_TOPICS + (CLOUD_TOPICS if self.cfg.cloud else ())
        self.recorder = RecorderNode(str(self.out / "bag"), self.layout.node_namespace, expect=expect, keys=self.keys,
                                     ack_period=RECORDER_ACK_PERIOD, vehicles=self.layout.namespaces, context=context)
        self.executor.add_node(self.recorder)
        if sys.stderr.isatty():  # the progress line, only on a terminal
            self.progress = progress = ProgressNode(self.layout.namespaces[0], context=context)
            self.executor.add_node(progress)
        remaps = self._add_relays()
        try:
            self._start_vehicles(ros_args, remaps)
        except BaseException:
            self.close()
            raise

    def _add_view(self) -> None:
        import rclpy

        from uav_view import layout as view_layout
        from uav_view.channels import HOST
        from uav_view.node import LiveViewNode, ViewError

        layout, port = self.layout, self.cfg.view
        assert port is not None
        try:
            self.view = view = LiveViewNode(port, layout.node_namespace, layout.names, self.keys, context=self.context)
        except ViewError:
            self.restore_sigint()
            rclpy.try_shutdown(context=self.context)
            raise
        self.executor.add_node(view)
        panels = view_layout.LAYOUT_PATH
        if not layout.single:  # the fleet's own panels: each vehicle's topics
            panels = self.out / view_layout.LAYOUT_PATH.name
            panels.write_text(view_layout.layout(layout.names, layout.node_namespace))
        print(f"live view: ws://{HOST}:{view.port} (layout: {panels})", file=sys.stderr, flush=True)

    def _add_relays(self) -> list[str]:
        """Each vehicle's link relay (seeded seed + k, in its namespace), if the run has a link; the cloud's
        remappings onto the relayed topics. On two hosts the cut is the real link's, latency and loss the
        relay's."""
        from uav_graph.relay import LinkRelayNode, cloud_remaps

        link = self.cfg.link
        if self.hosts is not None and link is not None:
            self.cut = LinkCut(self.hosts, link.cut_from, link.cut_until)
            link = replace(link, cut_from=math.inf, cut_until=math.inf)
            link = None if link.perfect else link
        if link is None:
            return []
        self.relays = [LinkRelayNode(replace(link, seed=link.seed + k), self.keys[ns], namespace=ns,
                                     context=self.context)
                       for k, ns in enumerate(self.layout.namespaces)]
        for relay in self.relays:
            self.executor.add_node(relay)
        return cloud_remaps(self.layout.namespaces)

    def _start_vehicles(self, ros_args: list[str], remaps: list[str]) -> None:
        """The simulator, the estimators and the cloud: in this process (the runner then drives the clock
        to the end of the flight), or as supervised processes, the cloud on the other host of a two-host run."""
        cfg, layout = self.cfg, self.layout
        if cfg.in_process:
            from cloud_planner_node.node import CloudPlannerNode
            from estimator_node.node import EstimatorNode
            from uav_sim_node.node import UavSimNode, drive

            sim = UavSimNode(namespace=layout.node_namespace, context=self.context)
            self.nodes += [sim, *(EstimatorNode(namespace=ns, context=self.context) for ns in layout.namespaces)]
            if cfg.cloud:
                self.nodes.append(CloudPlannerNode(namespace=layout.node_namespace, context=self.context,
                                                   cli_args=["--ros-args", *remaps]))
            for node in self.nodes:
                self.executor.add_node(node)
            drive(self.executor, sim, stop=self.stop)
            return
        self.supervisor = supervisor = Supervisor(env.ros_environment(domain_id=self.domain, profile=self.here)
                                                  | {PUBLISHED_DIR: str(self.out / "published")})
        kills = dict(cfg.kill)
        for name, module, namespace in processes(layout, cfg.cloud):
            argv = [sys.executable, "-m", f"uav_graph.{module}_process", *ros_args, "-r", f"__ns:={namespace}",
                    *(remaps if module == "cloud" else [])]
            restarts, kill_at = 0 if module == "onboard" else cfg.restarts, kills.get(name)
            if self.hosts is not None and module == "cloud":  # on the other host, with that host's profile
                supervisor.start(name, self.hosts.command(self.hosts.cloud, argv), restarts, kill_at,
                                 env=env.ros_environment(supervisor.env, profile=self.profiles[self.hosts.cloud]))
            else:
                supervisor.start(name, argv, restarts, kill_at)

    def stop(self) -> bool:
        """Asked between steps: the progress line, and whether Ctrl-C or the wall timeout stops the run."""
        if self.progress is not None:
            self.progress.update(self.sim_time)
        if time.monotonic() - self.wall0 > self.cfg.wall_timeout:
            self.interrupted.update(stopped=f"no outcome after {self.cfg.wall_timeout:g} s of wall time")
        return bool(self.interrupted["flag"]) or self.interrupted["stopped"] is not None

    @property
    def sim_time(self) -> float:
        return self.recorder.sim_time_ns * 1e-9

    def spin(self) -> None:
        """Until every outcome is in, Ctrl-C or the wall timeout; the supervisor and the link cut follow sim time."""
        while self.context.ok() and not self.recorder.done and not self.stop():
            if self.supervisor is not None:
                self.supervisor.check(self.sim_time)
            if self.cut is not None:
                self.cut.update(self.sim_time)
            self.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        """Stop every process and node; what is still in flight is drained into the bag first. Every process
        reported what it published as it stopped, once and for all (in-process: every publisher is here,
        still publishing what it had left)."""
        import rclpy

        if self.progress is not None:
            self.progress.finish()
        self.restore_sigint()
        if self.supervisor is not None:
            self.supervisor.stop()
        self.reported: Reports | None = collect(self.out / "published") if self.supervisor is not None else None
        reported = self.reported
        published_now = (lambda: reported.published) if reported is not None else (lambda: published_by(self.nodes))
        drain(self.executor, self.recorder, published_now)
        self.published = published_now()
        self.counts = self.recorder.close()
        self.link_counts = [relay.counts() for relay in self.relays]
        for node in [self.recorder, *self.nodes, *self.relays, *(n for n in (self.progress, self.view) if n is not None)]:
            node.destroy_node()
        self.executor.shutdown()
        rclpy.try_shutdown(context=self.context)

    def summary(self) -> dict:
        """The run's summary: each vehicle's outcome and cloud summary, the run's mode, processes, link and
        hosts, and the messages published, recorded and taken."""
        cfg, layout, fleet = self.cfg, self.layout, self.fleet
        processes_, unreported = None, 0
        here_work = {"cpu": cpu_seconds() - self.cpu0, **work_by([self.recorder, *self.nodes])}
        taken = dict(self.executor.taken)  # what DDS delivered to this process's subscriptions
        # each process reported as it stopped; one killed with SIGKILL could not
        if self.supervisor is not None and self.reported is not None:
            processes_, unreported = self.supervisor.report(), self.supervisor.instances - self.reported.count
            work = {"runner": here_work, **self.reported.work}
            taken = summed([taken, self.reported.taken])
        else:
            work = {"in_process": here_work}
        wall = time.monotonic() - self.wall0
        # why the run stopped before every flight ended (Ctrl-C aside); None if every outcome came in meanwhile
        stopped = None if self.recorder.done else self.interrupted["stopped"]
        messages = {"published_messages": dict(sorted(self.published.items())) or None,
                    "recorded_messages": dict(sorted(self.counts.items())),
                    "taken_messages": dict(sorted(taken.items())), "unreported_processes": unreported,
                    "work_s": {name: {k: round(v, 3) for k, v in w.items()} for name, w in work.items()}}
        hosts = self.hosts
        run = {"wall_time_s": round(wall, 3), "replanning": cfg.replan if cfg.cloud else None, "processes": processes_,
               "link": (self.link_counts[0] if layout.single else dict(zip(layout.names, self.link_counts)))
               if self.relays else None,
               "two_host": None if hosts is None else {
                   "cut": self.cut and [self.cut.cut_at, self.cut.restored_at],
                   **{h.name: {"address": h.address, **hosts.counters(h)} for h in hosts.hosts}},
               "mode": "realtime" if cfg.realtime else "deterministic", "realtime_factor": cfg.realtime or None,
               "stopped": stopped}
        seeds = fleet_seeds(fleet, cfg.seed)
        vehicles = {}
        for i, (name, ns, scenario) in enumerate(zip(layout.names, layout.namespaces, fleet.scenarios)):
            vehicles[name] = {"scenario": scenario.name, "scenario_file": scenario.source, "seed": seeds[i],
                              **vehicle_outcome(self.recorder.outcomes.get(ns), self.sim_time),
                              **cloud_summary(self.out / "bag", self.keys[ns], ns),
                              "refused": refused_messages(self.out / "bag", self.keys[ns], ns)}
        if layout.single:
            return vehicles[layout.names[0]] | run | messages
        for i, (name, entry) in enumerate(vehicles.items()):
            (layout.folder(self.out, i) / "summary.json").write_text(json.dumps(entry, indent=2) + "\n")
        return {"fleet": fleet.name, "scenario_file": fleet.source, "framework": "on" if cfg.cloud else "off",
                "outcome": "ended" if self.recorder.done else FlightResult.INTERRUPTED, "vehicles": vehicles,
                **fleet_separation(layout.names, self.recorder.outcomes, layout.namespaces), **run, **messages}


def run_on_two_hosts(cfg: MissionConfig, domain: int) -> dict:
    """Set up the two hosts of ROS domain ``domain``, run the mission from inside the vehicle's (a process of
    its own, whose DDS binds only there), take them down again. Ctrl-C reaches that process, which ends the
    run cleanly."""
    hosts = HostPair.for_domain(domain)
    out = Path(cfg.out)
    hosts.create()
    try:
        (out / "mission.json").write_text(cfg.to_json() + "\n")
        profile = hosts.write_profiles(out)[hosts.onboard]
        argv = [sys.executable, "-m", "uav_graph.command", "--inside-vehicle-host", str(out / "mission.json")]
        child = subprocess.Popen(hosts.command(hosts.onboard, argv),
                                 env=env.ros_environment(domain_id=domain, profile=profile))
        restore_sigint = take_sigint(signal.SIG_IGN)
        try:
            code = child.wait()
        finally:
            restore_sigint()
        if code not in (0, 130):
            raise RuntimeError(f"the mission in host {hosts.onboard.name} exited with {code}")
        return json.loads((out / "summary.json").read_text())
    finally:
        hosts.delete()


def take_sigint(handler):
    """Make ``handler`` take SIGINT, when called in the main thread (only it takes signals); returns the
    function that puts the previous handler back."""
    if threading.current_thread() is not threading.main_thread():
        return lambda: None
    previous = signal.signal(signal.SIGINT, handler)
    return lambda: signal.signal(signal.SIGINT, previous)


def drain(executor, recorder, published) -> None:
    """Spin until the recorder holds every message ``published()`` counts and nothing more arrives for
    DRAIN_QUIET (Ctrl-C, late subscribers), or for DRAIN_LIMIT at most (a message lost for good)."""
    deadline, quiet = time.monotonic() + DRAIN_LIMIT, time.monotonic() + DRAIN_QUIET
    total = sum(recorder.bag.counts.values())
    while time.monotonic() < deadline and (recorder.missing(published()) or time.monotonic() < quiet):
        executor.spin_once(timeout_sec=0.05)
        now_total = sum(recorder.bag.counts.values())
        if now_total != total:
            total, quiet = now_total, time.monotonic() + DRAIN_QUIET
