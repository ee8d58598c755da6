"""Run one mission: start the node set, record every topic, stop cleanly, write ``summary.json``.

Onboard (simulator, estimator) and cloud run as separate processes by default, or all in this process
with ``in_process``; the recorder always runs here. The cloud process is supervised: when it dies
during the mission it is started again (up to ``cloud_restarts`` times) and picks up the latched plan,
health and wind and the live estimates; in lock-step the vehicle waits for it meanwhile.
``kill_cloud_at`` kills it (SIGKILL) once at that sim time, to show this.
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import yaml

from uav_sim_node.scenario import Scenario, ScenarioError, load_scenario

from . import env
from .link import LinkConfig

NAMESPACE = "/uav1"
RECORDER = "recorder"
ESTIMATOR = "estimator"
CLOUD = "cloud_planner"
RELAY = "link_relay"
# Topics whose publishers must exist before the recorder acknowledges the first clock tick.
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
    lockstep_window: float = 0.05
    wall_timeout: float = 1800.0
    health_record: Path | None = None  # the vehicle's health record (default: none, a new vehicle)
    replan: bool = True                # False: the cloud assesses but never acts (--no-replan)
    cloud: bool = True                 # False: no cloud at all (the vehicle alone)
    cloud_restarts: int = 3            # the supervisor restarts a dead cloud process this often
    kill_cloud_at: float | None = None  # fault injection: SIGKILL the cloud process at this sim time [s]
    link: LinkConfig | None = None     # a link relay between onboard and cloud (uav_graph.relay)


def node_parameters(cfg: MissionConfig, scenario: Scenario, seed: int) -> dict:
    """The ROS parameters of every node of the run, keyed as a ``--params-file`` expects."""
    peers = [f"{NAMESPACE}/{RECORDER}", f"{NAMESPACE}/{ESTIMATOR}"] + ([f"{NAMESPACE}/{CLOUD}"] if cfg.cloud else [])
    peers += [f"{NAMESPACE}/{RELAY}"] if cfg.link is not None else []
    peers = peers if cfg.realtime == 0 else []
    cloud = {"scenario": scenario.source, "seed": seed, "replan": cfg.replan}
    if cfg.link is not None:  # the cloud waits out the uplink and counts it in T_avail
        cloud.update(input_delay=cfg.link.latency + 0.5, link_latency=max(cfg.link.latency, 0.5))
    return {
        f"{NAMESPACE}/uav_sim": {"ros__parameters": {
            "scenario": scenario.source, "seed": seed, "realtime_factor": float(cfg.realtime),
            "lockstep_peers": peers or [""], "lockstep_window": cfg.lockstep_window}},
        f"{NAMESPACE}/{ESTIMATOR}": {"ros__parameters": {
            "map_origin": [float(v) for v in scenario.origin],
            "map_bounds": [float(v) for v in scenario.city.bounds],
            "health_record": str(cfg.health_record or "")}},
        f"{NAMESPACE}/{CLOUD}": {"ros__parameters": cloud},
    }


def default_domain_id() -> int:
    """ROS_DOMAIN_ID from the environment, else one derived from the process id (runs do not collide)."""
    if os.environ.get("ROS_DOMAIN_ID", "").isdigit():
        return int(os.environ["ROS_DOMAIN_ID"])
    return os.getpid() % 100 + 1


def run_mission(cfg: MissionConfig) -> dict:
    """Fly ``cfg.scenario`` and return the summary (also written to ``cfg.out/summary.json``)."""
    scenario = load_scenario(cfg.scenario)  # a malformed file stops here, before anything starts
    seed = scenario.seed if cfg.seed is None else cfg.seed
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    if (out / "bag").exists():
        shutil.rmtree(out / "bag")
    if cfg.health_record is not None and Path(cfg.health_record).exists():
        shutil.copy(cfg.health_record, out / "health_start.json")  # what the estimator starts from, for reruns
    params_path = out / "params.yaml"
    params_path.write_text(yaml.safe_dump(node_parameters(cfg, scenario, seed), sort_keys=False))
    ros_args = ["--ros-args", "--params-file", str(params_path)]
    for extra in cfg.params_files:
        ros_args += ["--params-file", extra]
    domain = cfg.domain_id if cfg.domain_id is not None else default_domain_id()
    os.environ.update(env.ros_environment(domain_id=domain))

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from cloud_planner_node.node import CloudPlannerNode
    from estimator_node.node import EstimatorNode
    from uav_sim_node.node import UavSimNode, drive

    from .recorder import RecorderNode
    from .relay import LinkRelayNode, cloud_remaps
    from .shm import clean_stale_segments

    clean_stale_segments()
    wall0 = time.monotonic()
    context = rclpy.Context()
    rclpy.init(args=["run_mission", *ros_args], context=context, domain_id=domain,
               signal_handler_options=SignalHandlerOptions.NO)
    # Ctrl-C stops the stepping, not the graph: what is in flight is still recorded before the bag closes
    interrupted = {"flag": False}
    in_main = threading.current_thread() is threading.main_thread()  # only the main thread takes signals
    previous_handler = signal.signal(signal.SIGINT, lambda *_: interrupted.update(flag=True)) if in_main else None
    executor = SingleThreadedExecutor(context=context)
    recorder = RecorderNode(str(out / "bag"), NAMESPACE, expect=ONBOARD_TOPICS, context=context)
    executor.add_node(recorder)
    relay = None
    if cfg.link is not None:
        relay = LinkRelayNode(cfg.link, namespace=NAMESPACE, context=context)
        executor.add_node(relay)
    remaps = cloud_remaps() if cfg.link is not None else []
    children: dict[str, subprocess.Popen] = {}
    supervision = {"restarts": 0, "killed": None}
    nodes = []
    try:
        if cfg.in_process:
            sim = UavSimNode(namespace=NAMESPACE, context=context)
            nodes += [sim, EstimatorNode(namespace=NAMESPACE, context=context)]
            if cfg.cloud:
                nodes.append(CloudPlannerNode(namespace=NAMESPACE, context=context, cli_args=["--ros-args", *remaps]))
            for node in nodes:
                executor.add_node(node)
            drive(executor, sim, stop=lambda: interrupted["flag"])
        else:
            child_env = env.ros_environment(domain_id=domain)

            def start(module: str, extra: list[str] = ()) -> subprocess.Popen:
                return subprocess.Popen([sys.executable, "-m", module, *ros_args, "-r", f"__ns:={NAMESPACE}", *extra],
                                        env=child_env)
            children["onboard"] = start("uav_graph.onboard")
            if cfg.cloud:
                children["cloud"] = start("uav_graph.cloud", remaps)
        while context.ok() and recorder.outcome is None and not interrupted["flag"]:
            sim_time = recorder.sim_time_ns * 1e-9
            if cfg.kill_cloud_at is not None and "cloud" in children and sim_time >= cfg.kill_cloud_at \
                    and supervision["killed"] is None:
                children["cloud"].kill()
                supervision["killed"] = sim_time
            if children.get("onboard") is not None and children["onboard"].poll() is not None:
                raise RuntimeError(f"the onboard process exited with {children['onboard'].returncode}")
            cloud = children.get("cloud")
            if cloud is not None and cloud.poll() is not None:
                if supervision["restarts"] >= cfg.cloud_restarts:
                    raise RuntimeError(f"the cloud process exited with {cloud.returncode}, "
                                       f"restarted {supervision['restarts']} times already")
                print(f"supervisor: the cloud process exited with {cloud.returncode} at sim time "
                      f"{sim_time:.2f} s; restarting it", file=sys.stderr)
                cloud.wait()
                children["cloud"] = start("uav_graph.cloud", remaps)
                supervision["restarts"] += 1
            if time.monotonic() - wall0 > cfg.wall_timeout:
                raise TimeoutError(f"no outcome after {cfg.wall_timeout:g} s of wall time")
            executor.spin_once(timeout_sec=0.05)
        # drain what is still in flight before closing the bag
        deadline = time.monotonic() + (1.0 if interrupted["flag"] else 0.5)
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
    finally:
        if in_main:
            signal.signal(signal.SIGINT, previous_handler)
        _stop(list(children.values()))
        counts = recorder.close()
        published: dict[str, int] = {}
        for node in nodes:  # in-process: every publisher of the graph is here
            for topic, n in node.published().items():
                published[topic] = published.get(topic, 0) + n
        link_counts = relay.counts() if relay is not None else None
        for node in [recorder, *nodes, *([relay] if relay else [])]:
            node.destroy_node()
        executor.shutdown()
        rclpy.try_shutdown(context=context)
    wall = time.monotonic() - wall0
    o = recorder.outcome
    summary = {"scenario": scenario.name, "scenario_file": scenario.source, "seed": seed}
    messages = {"published_messages": dict(sorted(published.items())) or None,
                "recorded_messages": dict(sorted(counts.items()))}
    if o is None:  # interrupted (Ctrl-C) before the flight ended
        summary.update(outcome="interrupted", sim_time_s=round(recorder.sim_time_ns * 1e-9, 6),
                       wall_time_s=round(wall, 3), **messages)
        (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        return summary
    risk = risk_summary(out / "bag")
    summary |= {
        "outcome": o.outcome,
        "collided": bool(o.collided),
        "min_obstacle_distance_m": round(float(o.min_obstacle_distance), 6),
        "final_soc": round(float(o.final_soc), 6),
        "sim_time_s": round(float(o.sim_time), 6),
        "wall_time_s": round(wall, 3),
        "max_risk": risk["max_risk"],
        "risk_assessments": risk["count"],
        "replan_decisions": risk["decisions"],
        "replanning": cfg.replan if cfg.cloud else None,
        "replans": risk["replans"],
        "landing_spot": o.landing_spot or None,
        "cloud_restarts": supervision["restarts"],
        "link": link_counts,
        "cloud_killed_at": supervision["killed"],
        "mode": "realtime" if cfg.realtime else "deterministic",
        "realtime_factor": cfg.realtime or None,
        **messages,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def risk_summary(bag: Path) -> dict:
    """The cloud's work in a run's bag: its assessments (count, the largest f_mfail, each decision to replan)
    and the replans (time, reason, planner, compute time, risk before and after, accepted)."""
    from uav_msgs.msg import MissionStatus

    from .bag import read_messages

    names = {k: f"{NAMESPACE}/{k}" for k in ("risk", "plan", "mission/status")}
    msgs = read_messages(bag, list(names.values()))
    risk, plans, status = (msgs[names[k]] for k in ("risk", "plan", "mission/status"))

    def t(m) -> float:
        return round(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, 3)

    causes, reasons = {1: "collision", 2: "battery"}, {1: "collision_risk", 2: "battery_risk", 3: "failsafe"}
    verdict = {m.plan_id: m.event == MissionStatus.PLAN_ACCEPTED for m in status
               if m.event in (MissionStatus.PLAN_ACCEPTED, MissionStatus.PLAN_REJECTED)}
    replans = []
    for p in plans:
        before = [m for m in risk if m.plan_id < p.plan_id and t(m) <= t(p)]
        after = next((m for m in risk if m.plan_id == p.plan_id), None)
        replans.append({"time": t(p), "plan_id": int(p.plan_id), "reason": reasons.get(p.reason, str(p.reason)),
                        "planner": p.planner, "compute_s": round(after.compute_time, 3) if after else None,
                        "risk_before": round(before[-1].f_mfail, 4) if before else None,
                        "risk_after": round(after.f_mfail, 4) if after else None,
                        "accepted": verdict.get(p.plan_id, False)})
    if not risk:
        return {"count": 0, "max_risk": None, "decisions": [], "replans": replans}
    worst = max(risk, key=lambda m: m.f_mfail)
    decisions = [{"time": t(m), "plan_id": int(m.plan_id), "cause": causes[m.decision], "f_mfail": round(m.f_mfail, 4),
                  "fc_max": round(m.fc_max, 4), "frul_max": round(m.frul_max, 4), "t_avail": round(m.t_avail, 2),
                  "compute_s": round(m.compute_time, 3)} for m in risk if m.decision in causes]
    return {"count": len(risk), "decisions": decisions, "replans": replans,
            "max_risk": {"f_mfail": round(worst.f_mfail, 4), "fc_max": round(max(m.fc_max for m in risk), 4),
                         "frul_max": round(max(m.frul_max for m in risk), 4), "time": t(worst)}}


def _stop(children: list[subprocess.Popen]) -> None:
    for c in children:
        if c.poll() is None:
            c.send_signal(signal.SIGINT)
    for c in children:
        try:
            c.wait(timeout=10)
        except subprocess.TimeoutExpired:
            c.kill()
            c.wait()


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(description="Fly a scenario through the node graph and record it.")
    parser.add_argument("--scenario", required=True, help="shipped scenario name or path to a YAML file")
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
    parser.add_argument("--kill-cloud-at", type=float, default=None, metavar="T",
                        help="SIGKILL the cloud process at sim time T (the supervisor restarts it)")
    parser.add_argument("--health-record", type=Path, default=None,
                        help="the vehicle's health record (JSON), read at start and updated at the end")
    args = parser.parse_args(argv)
    if args.realtime < 0:
        parser.error(f"--realtime must be >= 0, got {args.realtime}")
    try:
        load_scenario(args.scenario)
    except ScenarioError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    link = None
    if args.link_latency is not None or args.link_drop or args.link_cut:
        cut = args.link_cut or (float("inf"), float("inf"))
        try:
            link = LinkConfig(args.link_latency or 0.0, args.link_drop, *cut, seed=args.seed or 0)
        except ValueError as exc:
            parser.error(str(exc))
    if args.kill_cloud_at is not None and args.in_process:
        parser.error("--kill-cloud-at needs the cloud in its own process (drop --in-process)")
    env.ensure()
    cfg = MissionConfig(args.scenario, args.out, args.seed, args.realtime, args.in_process, args.domain_id,
                        tuple(args.params_file), health_record=args.health_record, replan=not args.no_replan,
                        cloud=not args.no_cloud, kill_cloud_at=args.kill_cloud_at, link=link)
    summary = run_mission(cfg)
    print(json.dumps({k: summary[k] for k in ("scenario", "seed", "outcome", "collided", "min_obstacle_distance_m",
                                              "final_soc", "sim_time_s", "wall_time_s") if k in summary}, indent=2))
    if summary["outcome"] == "interrupted":
        return 130
    if not args.no_plots:
        plots = Path(__file__).resolve().parents[1] / "scripts" / "plot_mission.py"
        subprocess.run([sys.executable, str(plots), str(args.out)], check=False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
