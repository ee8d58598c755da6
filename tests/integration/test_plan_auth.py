"""Only plans signed for this vehicle and this flight fly: every other plan is rejected, counted and reported."""
from __future__ import annotations

import numpy as np
import pytest

pytestmark = [pytest.mark.ros]


def test_each_kind_of_hostile_plan_is_rejected_with_its_reason_and_a_genuine_one_flies(domain_id, tmp_path):
    import rclpy
    from rclpy.node import Node
    from uav_msgs.msg import MissionPlan, MissionStatus

    from uav_interfaces.contract import TOPICS
    from uav_interfaces.executor import StaticSingleThreadedExecutor
    from uav_interfaces.plan_auth import load_key, make_key, new_nonce, sign
    from uav_interfaces.plan_codec import plan_to_msg
    from uav_interfaces.ros import topic_qos
    from uav_model.plan import REASON_COLLISION_RISK, Plan
    from uav_sim_node.node import UavSimNode

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    try:
        executor = StaticSingleThreadedExecutor(context=context)
        sim = UavSimNode(namespace="/uav1", context=context,
                         parameter_overrides=[rclpy.parameter.Parameter("plan_max_age", value=1.0)])
        rogue = Node("rogue", namespace="/uav1", context=context)
        pub = rogue.create_publisher(MissionPlan, "plan", topic_qos(TOPICS["plan"]))
        events: list[MissionStatus] = []
        rogue.create_subscription(MissionStatus, "mission/status", events.append, topic_qos(TOPICS["mission/status"]))
        for node in (sim, rogue):
            executor.add_node(node)
        vehicle = sim.vehicles[0]
        while vehicle.flight.time < 5.0:
            sim.advance()
            executor.spin_once(timeout_sec=0.0)
        key, now = load_key("uav1"), vehicle.flight.time
        other_key = load_key("uav2", make_key("uav2", tmp_path / "uav2.key"))
        w = vehicle.flight.plan.waypoints.copy()
        w[1:-1, 0] += 1.0  # a slightly different route

        def plan(plan_id: int, stamp: float, vehicle: str = "uav1", nonce: bytes = vehicle.nonce) -> MissionPlan:
            msg = plan_to_msg(Plan(plan_id, REASON_COLLISION_RISK, "rogue", w, 1.0, True), stamp)
            msg.vehicle_id, msg.flight_nonce = vehicle, list(nonce)
            return msg

        sent = {1: sign(plan(1, now), other_key), 2: plan(2, now), 3: sign(plan(3, now - 3.0), key),
                4: sign(plan(4, now), key), 5: sign(plan(5, now, vehicle="uav2"), key),
                6: sign(plan(6, now, nonce=new_nonce()), key), 7: sign(plan(7, now), key)}
        sent[4].cruise_speed = 5.0  # changed after signing
        for i in sorted(sent):
            pub.publish(sent[i])
        for _ in range(300):
            executor.spin_once(timeout_sec=0.002)
        for _ in range(100):
            sim.advance()
            executor.spin_once(timeout_sec=0.0)
    finally:
        rclpy.try_shutdown(context=context)
    verdicts = {e.plan_id: (e.event, e.detail) for e in events
                if e.event in (MissionStatus.PLAN_ACCEPTED, MissionStatus.PLAN_REJECTED) and e.plan_id > 0}
    rejected = {i for i, (kind, _) in verdicts.items() if kind == MissionStatus.PLAN_REJECTED}
    assert rejected == {1, 2, 3, 4, 5, 6} and verdicts[7][0] == MissionStatus.PLAN_ACCEPTED
    assert all("signature" in verdicts[i][1] for i in (1, 2, 4))
    assert "header.stamp" in verdicts[3][1] and "vehicle_id 'uav2'" in verdicts[5][1]
    assert "flight_nonce" in verdicts[6][1]
    assert vehicle.plans.counts() == {"received": 7, "flown": 1, "queued": 0, "unreported": 0, "rejected/nonce": 1,
                                  "rejected/signature": 3, "rejected/stale": 1, "rejected/vehicle": 1}
    assert vehicle.flight.plan.plan_id == 7 and np.allclose(vehicle.flight.plan.waypoints, w)
