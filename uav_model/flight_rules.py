"""The rules that end or change a flight, shared by the simulator (uav_sim_node/flight.py) and the cloud's
prediction (cloud_planner_node/prediction.py, rollout.py)."""
from __future__ import annotations

import numpy as np

CRASH_TOUCHDOWN_SPEED = 2.0   # vertical speed at ground contact that breaks the vehicle [m/s]
CRASH_TILT = np.deg2rad(60.0)  # attitude beyond which the vehicle is lost [rad]
CUTOFF_HOLD = 1.0             # the pack protection opens after this long below cut-off [s]
LANDED_SPOT_RADIUS = 5.0      # a landing this close to a spot counts as on it [m]
