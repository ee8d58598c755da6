"""uav_msgs/MissionPlan to and from the model's Plan (uav_model/plan.py)."""
from __future__ import annotations

import numpy as np
from std_msgs.msg import Header
from uav_msgs.msg import MissionPlan, Waypoint

from uav_model.plan import Plan

from .ros import seconds, stamp


def plan_to_msg(plan: Plan, issued: float, start: float | None = None) -> MissionPlan:
    """``start``: the sim time the plan's reference begins (the active plan), else the plan's own."""
    msg = MissionPlan()
    msg.header = Header(stamp=stamp(issued), frame_id="map")
    msg.plan_id, msg.reason, msg.planner = plan.plan_id, plan.reason, plan.planner
    msg.start_time = stamp(plan.start_time if start is None else start)
    times = plan.arrival_times if len(plan.arrival_times) == len(plan.waypoints) else np.zeros(len(plan.waypoints))
    for w, t in zip(plan.waypoints, times):
        wp = Waypoint(arrival_time=float(t))
        wp.position.x, wp.position.y, wp.position.z = map(float, w)
        msg.waypoints.append(wp)
    msg.cruise_speed = float(plan.cruise_speed)
    msg.ends_with_landing = plan.ends_with_landing
    msg.issuer = plan.issuer
    return msg


def plan_from_msg(msg: MissionPlan) -> Plan:
    w = np.array([[p.position.x, p.position.y, p.position.z] for p in msg.waypoints], dtype=float).reshape(-1, 3)
    return Plan(int(msg.plan_id), int(msg.reason), msg.planner, w, float(msg.cruise_speed),
                bool(msg.ends_with_landing), seconds(msg.start_time), msg.issuer,
                np.array([p.arrival_time for p in msg.waypoints], dtype=float))
