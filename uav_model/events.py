"""What a flight reports: the events of its mission as the vehicle sees them, and how it ended.

The vocabulary is the messages' (uav_msgs/MissionStatus's constants, MissionOutcome's ``outcome``), written
here once for the ROS-free layers, which cannot import uav_msgs; tests/uav_interfaces/test_message_constants.py
holds the two to each other. Both are ``StrEnum``: a member is its string, in summaries, CSVs and messages.
"""
from __future__ import annotations

from enum import StrEnum


class EventKind(StrEnum):
    """An event of the mission (uav_msgs/MissionStatus: ``event``, by the constant of the same name)."""

    TAKEOFF = "takeoff"
    WAYPOINT_REACHED = "waypoint_reached"
    PLAN_ACCEPTED = "plan_accepted"
    PLAN_REJECTED = "plan_rejected"
    LANDED = "landed"
    COLLIDED = "collided"
    CRASHED = "crashed"
    TIMEOUT = "timeout"
    FAULT_INJECTED = "fault_injected"
    FAILSAFE = "failsafe"  # the onboard battery failsafe reached a tier
    HELD_ON_PAD = "held_on_pad"  # the cloud refused the flight before take-off (detail: why)
    RECONFIGURED = "reconfigured"  # the allocation took the estimator's motor fault report (detail: which motors)


# the events an operator is warned of: the vehicle's log, the live view's events
WARNINGS = frozenset({EventKind.PLAN_REJECTED, EventKind.COLLIDED, EventKind.CRASHED, EventKind.TIMEOUT,
                      EventKind.FAULT_INJECTED, EventKind.FAILSAFE, EventKind.HELD_ON_PAD,
                      EventKind.RECONFIGURED})


class FlightResult(StrEnum):
    """How a flight ended (uav_msgs/MissionOutcome: ``outcome``), or that its run stopped before it did."""

    COMPLETED = "completed"                # landed at the goal, the route flown
    EMERGENCY_LANDED = "emergency_landed"  # landed anywhere else (a landing spot, or where the failsafe put it)
    CRASHED = "crashed"                    # a collision, a hard landing, lost control or power
    TIMEOUT = "timeout"                    # still flying at the scenario's timeout
    NOT_FLOWN = "not_flown"                # held on the pad: the cloud's check before take-off refused the flight
    INTERRUPTED = "interrupted"            # the run stopped (Ctrl-C, the wall timeout) before the outcome came


FLOWN = tuple(r for r in FlightResult if r is not FlightResult.INTERRUPTED)  # the outcomes a flight itself reports
