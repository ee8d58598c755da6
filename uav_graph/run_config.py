"""What one run of the node graph is: its configuration, where its vehicles and nodes sit, and their parameters.

:class:`MissionConfig` is a run as the main command asks for it; :class:`Layout` places a single vehicle
(everything in ``/uav1``) or a fleet (a namespace per vehicle, one simulator, cloud and recorder in ``/``);
:func:`node_parameters` writes what each node of the run is started with, on top of the shipped
``config/*.yaml``; :func:`processes` names the separate processes the supervisor starts.
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

from cloud_planner_node.assessor import AssessorConfig
from cloud_planner_node.cloud import over_link
from cloud_planner_node.planner import PlannerConfig
from uav_interfaces.contract import (CLEARANCE_TIMEOUT, CLOUD_LATENCY, CLOUD_NODE, ESTIMATOR_NODE, NAMESPACE, RECORDER_NODE, RELAY_NODE,
                                     SIM_NODE, qualified, vehicle_places)
from uav_model.fleet import Fleet
from uav_model.link import LinkConfig

WALL_TIMEOUT_PER_VEHICLE = 1800.0  # [s] the main command's default wall-time limit, per vehicle of the fleet
# How far the clock may run ahead of the recorder [s]: its queues hold 10000 messages a topic (100 s of the
# fastest), so it may take them in batches (uav_bags/recorder.py); it acknowledges every RECORDER_ACK_PERIOD.
RECORDER_WINDOW = 1.0
RECORDER_ACK_PERIOD = 0.1
CHECKPOINT = "estimator_checkpoint.json"        # the estimator's warm-start state, in the run folder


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
    wall_timeout: float = WALL_TIMEOUT_PER_VEHICLE  # [s] of wall time without every outcome: the run stops, the summary says so
    health_record: Path | None = None  # the vehicle's health record (default: none, a new vehicle)
    replan: bool = True                # False: the cloud assesses but never acts (--no-replan)
    cloud: bool = True                 # False: no cloud at all (the vehicle alone)
    restarts: int = 3                  # the supervisor restarts a dead estimator or cloud process this often
    kill: tuple[tuple[str, float], ...] = ()  # fault injection: (process, sim time [s]) to SIGKILL it at
    link: LinkConfig | None = None     # a link relay between onboard and cloud (uav_graph.relay)
    two_host: bool = False             # vehicle and cloud on two hosts joined by a veth link (uav_graph.hosts)
    view: int | None = None            # serve the live view on this port (0: any free one; uav_view)
    dynamic_bound: bool = False        # a fleet: the dynamic safety bound between vehicles (cloud_planner_node.traffic)
    scheduler: str = ""                # a fleet: the Dask scheduler the cloud's predictions run on (distributed.py)
    risk_budget: float = 0.0           # the cloud's risk budget (AssessorConfig.risk_budget); 0: the scenario's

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
    """Where a run's vehicles and nodes sit on the graph (docs: design, "A fleet"). Alone, the vehicle and every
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
    if cfg.risk_budget:
        cloud["risk_budget"] = float(cfg.risk_budget)
    if cfg.link is not None:  # the cloud waits out the uplink and counts it in T_avail
        assessor, planner = over_link(AssessorConfig(), PlannerConfig(), cfg.link.latency)
        cloud.update(input_delay=planner.input_delay, link_latency=assessor.link_latency)
    params = {layout.node(SIM_NODE): {"ros__parameters": {
        "scenario": fleet.source, "seed": -1 if seed is None else seed, "realtime_factor": float(cfg.realtime),
        "lockstep_peers": list(windows), "lockstep_windows": list(windows.values()),
        "lockstep_window": cfg.lockstep_window}}}
    budget = cfg.risk_budget or max(s.thresholds.get("risk_budget", 0.0) for s in fleet.scenarios)
    if cfg.cloud and cfg.replan and budget:  # the cloud checks the mission before take-off: the vehicle waits
        params[layout.node(SIM_NODE)]["ros__parameters"]["clearance_timeout"] = CLEARANCE_TIMEOUT
    for i, (estimator, scenario) in enumerate(zip(estimators, fleet.scenarios)):
        params[estimator] = {"ros__parameters": {
            "map_origin": [float(v) for v in scenario.origin],
            "map_bounds": [float(v) for v in scenario.city.bounds],
            "health_record": str(layout.health_record(cfg.health_record, i) or ""),
            "checkpoint": str(layout.folder(Path(cfg.out).resolve(), i) / CHECKPOINT),
            **({"frame_prefix": layout.frame_prefix(i)} if not layout.single else {})}}
    params[layout.node(CLOUD_NODE)] = {"ros__parameters": cloud}
    return params


def processes(layout: Layout, cloud: bool) -> list[tuple[str, str, str]]:
    """The separate processes of a run: (name, module uav_graph.<module>_process, namespace); one estimator per
    vehicle, named for it in a fleet."""
    estimators = [("estimator" if layout.single else f"estimator_{name}", "estimator", ns)
                  for name, ns in zip(layout.names, layout.namespaces)]
    return [("onboard", "onboard", layout.node_namespace), *estimators,
            *([("cloud", "cloud", layout.node_namespace)] if cloud else [])]
