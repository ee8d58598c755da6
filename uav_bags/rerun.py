"""Rerun the onboard estimator on a recorded flight and compare its outputs with the recorded ones.

The run folder holds ``bag/`` and the ``params.yaml`` the run's nodes were started with (and
``health_start.json``, the health record as it was at take-off, when the run had one). The replay
feeds the recorded sensor topics in lock-step to a fresh estimator with those parameters, a recorder
writes what it publishes to ``OUT/bag``, and every estimate message is compared byte for byte.
"""
from __future__ import annotations

import shutil
from pathlib import Path

import yaml

from uav_interfaces.contract import ESTIMATES, ESTIMATOR_NODE, NAMESPACE, qualified
from uav_setup.node_config import shipped_ros_args

def rerun_estimator(run_dir: Path, out: Path, domain_id: int) -> dict[str, dict[str, int]]:
    """Per estimate topic: messages recorded, rerun, and identical at the same position."""
    import rclpy

    from estimator_node.node import EstimatorNode
    from uav_interfaces.executor import StaticSingleThreadedExecutor

    from uav_bags.bag import read_raw
    from uav_bags.recorder import RecorderNode
    from uav_bags.replay import ReplayNode, drive

    run_dir, out = Path(run_dir), Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if (out / "bag").exists():
        shutil.rmtree(out / "bag")
    key = qualified(NAMESPACE, ESTIMATOR_NODE)
    params = yaml.safe_load((run_dir / "params.yaml").read_text())[key]["ros__parameters"]
    if (run_dir / "health_start.json").exists():
        shutil.copy(run_dir / "health_start.json", out / "health.json")
        params["health_record"] = str(out / "health.json")
    else:
        params["health_record"] = ""
    params["checkpoint"] = ""  # a fresh estimator, not a warm start from where the run ended
    (out / "params.yaml").write_text(yaml.safe_dump({key: {"ros__parameters": params}}))

    context = rclpy.Context()
    rclpy.init(args=["rerun", "--ros-args", *shipped_ros_args(), "--params-file", str(out / "params.yaml")], context=context,
               domain_id=domain_id)
    try:
        executor = StaticSingleThreadedExecutor(context=context)
        recorder = RecorderNode(str(out / "bag"), NAMESPACE, list(ESTIMATES), expect=ESTIMATES,
                                context=context)
        estimator = EstimatorNode(namespace=NAMESPACE, context=context)
        replay = ReplayNode(run_dir / "bag", NAMESPACE, peers=(recorder.get_fully_qualified_name(),
                                                               estimator.get_fully_qualified_name()),
                            context=context)
        for node in (recorder, estimator, replay):
            executor.add_node(node)
        drive(executor, replay)
        for _ in range(100):  # drain what is in flight
            executor.spin_once(timeout_sec=0.01)
        recorder.close()
        replay.close()
        for node in (replay, estimator, recorder):
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)

    topics = [qualified(NAMESPACE, t.name) for t in ESTIMATES]
    before, again = read_raw(run_dir / "bag", topics), read_raw(out / "bag", topics)
    return {t: {"recorded": len(before[t]), "rerun": len(again[t]),
                "identical": sum(a == b for a, b in zip(before[t], again[t]))} for t in topics}
