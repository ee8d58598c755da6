"""A mission plan as the vehicle flies it (the content of uav_msgs/MissionPlan), and why it was made."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

REASON_INITIAL, REASON_COLLISION_RISK, REASON_BATTERY_RISK, REASON_FAILSAFE, REASON_ROUTE = 0, 1, 2, 3, 4  # uav_msgs/MissionPlan REASON_*
REASON_NAMES = {REASON_INITIAL: "initial", REASON_COLLISION_RISK: "collision_risk", REASON_BATTERY_RISK: "battery_risk",
                REASON_FAILSAFE: "failsafe", REASON_ROUTE: "route"}


@dataclass(frozen=True)
class Plan:
    """A mission plan as the vehicle flies it (the content of uav_msgs/MissionPlan)."""

    plan_id: int
    reason: int
    planner: str
    waypoints: np.ndarray        # (W, 3) ENU control waypoints [m]
    cruise_speed: float          # [m/s]
    ends_with_landing: bool
    start_time: float = 0.0      # sim time the plan's reference starts; 0 (or later than now): on acceptance [s]
    issuer: str = ""
    arrival_times: np.ndarray = field(default_factory=lambda: np.zeros(0))


def emergency_landing(plan: Plan) -> bool:
    """The plan lands the vehicle away from its mission: the cloud's battery replan or the onboard failsafe."""
    return plan.ends_with_landing and plan.reason in (REASON_BATTERY_RISK, REASON_FAILSAFE)
