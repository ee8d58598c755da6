"""Only signed, fresh plans fly: a rogue node's unsigned, forged or replayed plans are rejected and reported."""
from __future__ import annotations

import numpy as np
import pytest

pytestmark = [pytest.mark.ros]


def test_forged_unsigned_and_stale_plans_are_rejected_and_a_signed_one_flies(domain_id):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from uav_msgs.msg import MissionPlan, MissionStatus

    from uav_graph.contract import TOPICS
    from uav_graph.plan_auth import load_key, sign
    from uav_graph.ros import topic_qos
    from uav_sim_node.flight import REASON_COLLISION_RISK, Plan
    from uav_sim_node.node import UavSimNode, plan_to_msg

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    try:
        executor = SingleThreadedExecutor(context=context)
        sim = UavSimNode(namespace="/uav1", context=context,
                         parameter_overrides=[rclpy.parameter.Parameter("plan_max_age", value=1.0)])
        rogue = Node("rogue", namespace="/uav1", context=context)
        pub = rogue.create_publisher(MissionPlan, "plan", topic_qos(TOPICS["plan"]))
        events: list[MissionStatus] = []
        rogue.create_subscription(MissionStatus, "mission/status", events.append, topic_qos(TOPICS["mission/status"]))
        for node in (sim, rogue):
            executor.add_node(node)
        while sim.flight.time < 5.0:
            sim.advance()
            executor.spin_once(timeout_sec=0.0)
        key, now = load_key(), sim.flight.time
        w = sim.flight.plan.waypoints.copy()
        w[1:-1, 0] += 1.0  # a slightly different route

        def plan(plan_id: int, stamp: float) -> MissionPlan:
            return plan_to_msg(Plan(plan_id, REASON_COLLISION_RISK, "rogue", w, 1.0, True), stamp)

        forged = sign(plan(1, now), b"0" * 64)
        unsigned = plan(2, now)
        stale = sign(plan(3, now - 3.0), key)
        altered = sign(plan(4, now), key)
        altered.cruise_speed = 5.0  # changed after signing
        good = sign(plan(5, now), key)
        for msg in (forged, unsigned, stale, altered, good):  # one at a time: the plan topic keeps the last
            pub.publish(msg)
            for _ in range(50):
                executor.spin_once(timeout_sec=0.002)
        for _ in range(100):
            sim.advance()
            executor.spin_once(timeout_sec=0.0)
    finally:
        rclpy.try_shutdown(context=context)
    verdicts = {e.plan_id: (e.event, e.detail) for e in events
                if e.event in (MissionStatus.PLAN_ACCEPTED, MissionStatus.PLAN_REJECTED) and e.plan_id > 0}
    rejected = {i for i, (kind, _) in verdicts.items() if kind == MissionStatus.PLAN_REJECTED}
    assert rejected == {1, 2, 3, 4} and verdicts[5][0] == MissionStatus.PLAN_ACCEPTED
    assert all("signature" in verdicts[i][1] for i in (1, 2, 4)) and "issued at" in verdicts[3][1]
    assert sim.rejected_plans == 4 and sim.flight.plan.plan_id == 5
    assert np.allclose(sim.flight.plan.waypoints, w)
