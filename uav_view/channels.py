"""What the live view serves: its address, its channels of Foxglove's own schemas, the graph's topics it
bridges as they are, and the colours the scene and the layout share."""
from __future__ import annotations

from uav_interfaces.contract import (DIAGNOSTICS, ESTIMATE_BATTERY, ESTIMATE_ODOMETRY, RISK, STATUS, TRUTH_ODOMETRY,
                                     VIZ_FLOWN_PATH, VIZ_PLAN, VIZ_PREDICTED_PATH)

DEFAULT_PORT = 8765  # Foxglove's own default
HOST = "127.0.0.1"
SCENE, TRANSFORMS, EVENTS = "/foxglove/scene", "/foxglove/transforms", "/foxglove/events"  # Foxglove's own schemas
BRIDGED = (ESTIMATE_ODOMETRY, TRUTH_ODOMETRY, RISK, ESTIMATE_BATTERY, STATUS, DIAGNOSTICS)  # as they are (CDR)
PATH_COLOURS = {VIZ_PLAN: "#2673f2", VIZ_FLOWN_PATH: "#1a1a1a", VIZ_PREDICTED_PATH: "#f57c1a"}  # the scene's, the layout's
REPLAN_COLOUR = "#d62728"  # a replan the cloud sent, before and after the vehicle takes it over


def predicted_poses_channel(prefix: str) -> str:
    """The channel of a vehicle's predicted poses: ``/foxglove/predicted_poses`` alone, one per vehicle in a
    fleet (``/foxglove/uav2/predicted_poses``)."""
    return f"/foxglove/{prefix}predicted_poses"


PREDICTED_POSES = predicted_poses_channel("")  # a single vehicle's
