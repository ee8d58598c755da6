"""ROS conventions a user's own tools rely on: every node on sim time from the shipped graph parameters,
its ROS clock on /clock."""
from __future__ import annotations

import time

import pytest

from uav_setup.node_config import shipped_ros_args

pytestmark = pytest.mark.ros


def test_every_node_has_use_sim_time_and_its_ros_clock_follows_the_simulators_clock(tmp_path, domain_id):
    import rclpy
    from rclpy.context import Context

    from cloud_planner_node.node import CloudPlannerNode
    from estimator_node.node import EstimatorNode
    from uav_model.link import LinkConfig
    from uav_bags.recorder import RecorderNode
    from uav_graph.relay import LinkRelayNode
    from uav_interfaces.plan_auth import load_key
    from uav_interfaces.executor import StaticSingleThreadedExecutor
    from uav_sim_node.node import UavSimNode

    context = Context()
    rclpy.init(args=["test", "--ros-args", *shipped_ros_args()], context=context, domain_id=domain_id)
    try:
        sim = UavSimNode(namespace="/uav1", context=context)
        nodes = [sim, EstimatorNode(namespace="/uav1", context=context),
                 CloudPlannerNode(namespace="/uav1", context=context),
                 RecorderNode(str(tmp_path / "bag"), "/uav1", context=context),
                 LinkRelayNode(LinkConfig(latency=0.1), load_key("uav1"), namespace="/uav1", context=context)]
        executor = StaticSingleThreadedExecutor(context=context)
        for node in nodes:
            executor.add_node(node)
            assert node.get_parameter("use_sim_time").value is True, node.get_name()
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline and sim.clock_time < 0.5:
            sim.advance()
            executor.spin_once(timeout_sec=0.01)
        for _ in range(200):  # deliver the last ticks
            executor.spin_once(timeout_sec=0.005)
        assert sim.clock_time >= 0.5
        for node in nodes:
            assert node.get_clock().now().nanoseconds * 1e-9 == pytest.approx(sim.clock_time, abs=0.02), node.get_name()
        nodes[3].close()
        for node in nodes:
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
