"""The live view's drawing of replans: each authentic replan the cloud sent stays in the scene, labelled;
a forged or foreign one is refused and counted."""
from __future__ import annotations

import numpy as np
import pytest

from uav_model.plan import REASON_COLLISION_RISK, Plan

pytestmark = pytest.mark.fast
KEY = bytes(range(32))


def _replan(plan_id: int, nonce: bytes, key: bytes = KEY):
    from uav_interfaces.plan_auth import sign
    from uav_interfaces.plan_codec import plan_to_msg

    plan = Plan(plan_id, REASON_COLLISION_RISK, "DE", np.array([[0.0, 0.0, 10.0], [20.0, 5.0, 10.0], [40.0, 5.0, 10.0]]),
                1.0, True)
    msg = plan_to_msg(plan, 12.5)
    msg.vehicle_id, msg.flight_nonce, msg.issuer = "uav1", list(nonce), "/uav1/cloud_planner"
    return sign(msg, key)


def decoded(update):
    """A SceneUpdate as a Foxglove client reads it: protobuf, from the schema's own descriptors."""
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    pool = descriptor_pool.DescriptorPool()
    for f in descriptor_pb2.FileDescriptorSet.FromString(update.get_schema().data).file:
        pool.Add(f)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName("foxglove.SceneUpdate")).FromString(
        update.encode())


def test_a_replan_is_a_labelled_line_through_its_waypoints():
    from foxglove.messages import SceneUpdate

    from uav_view.scene import replan_entity

    entity = decoded(SceneUpdate(entities=[replan_entity(_replan(3, b"\x01" * 16))])).entities[0]
    assert entity.id == "replan/3" and entity.frame_id == "map"
    assert [(p.x, p.y) for p in entity.lines[0].points] == [(0.0, 0.0), (20.0, 5.0), (40.0, 5.0)]
    assert entity.texts[0].text == "plan 3: DE, collision_risk"


def test_only_an_authentic_replan_of_this_flight_is_drawn(domain_id):
    import rclpy
    from rclpy.context import Context

    from uav_view.node import LiveViewNode
    from uav_interfaces.plan_auth import sign

    nonce = b"\x07" * 16
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    try:
        view = LiveViewNode(0, "/uav1", keys={"/uav1": KEY}, context=context)
        (vehicle,) = view.vehicles
        active = _replan(0, nonce)
        view._on_active_plan(sign(active, KEY), vehicle)  # the vehicle announces its flight's nonce
        view._on_replan(_replan(1, nonce), vehicle)
        view._on_replan(_replan(2, nonce, key=bytes(32)), vehicle)  # another key
        view._on_replan(_replan(4, b"\x09" * 16), vehicle)  # another flight
        assert "replan/1" in view.latched and "replan/2" not in view.latched and "replan/4" not in view.latched
        assert view.refused_plans == 2
        view.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_a_fleet_shows_each_vehicle_under_its_name_and_draws_its_replans_with_its_own_key(domain_id):
    import rclpy
    from foxglove.messages import SceneUpdate
    from rclpy.context import Context

    from uav_view.node import LiveViewNode
    from uav_view.scene import replan_entity
    from uav_interfaces.plan_auth import sign

    other = bytes(range(1, 33))
    nonce = b"\x07" * 16
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    try:
        view = LiveViewNode(0, "/", ("uav1", "uav2"), {"/uav1": KEY, "/uav2": other}, context=context)
        first, second = view.vehicles
        assert (first.prefix, second.prefix) == ("uav1/", "uav2/")
        assert second.predicted.topic() == "/foxglove/uav2/predicted_poses"

        def theirs(plan_id: int, key: bytes):
            msg = _replan(plan_id, nonce, key)
            msg.vehicle_id, msg.issuer = "uav2", "/cloud_planner"
            return sign(msg, key)
        view._on_active_plan(theirs(0, other), second)
        view._on_replan(theirs(1, other), second)
        view._on_replan(theirs(2, KEY), second)  # uav1's key does not sign uav2's plans
        assert "uav2/replan/1" in view.latched and "uav2/replan/2" not in view.latched
        assert view.refused_plans == 1
        view.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    entity = decoded(SceneUpdate(entities=[replan_entity(theirs(3, other), "uav2/")])).entities[0]
    assert entity.id == "uav2/replan/3" and entity.texts[0].text == "uav2: plan 3: DE, collision_risk"
