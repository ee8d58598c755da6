"""How much of its mission's route a flight flew: the route progress of a summary and the campaign.

The route (the mission's waypoints, take-off climb and landing included) is cut into pieces of at most
``SPACING``; a piece is flown once the vehicle has passed within ``ROUTE_CORRIDOR`` of its midpoint.
Progress is the flown share of the route's length, in [0, 1]. The corridor is the box within which the
collision replan may move a waypoint (cloud_planner_node.collision_replan takes its ``half_width`` from
here), so a DE plan still flies its mission's route, while a roadmap's way to a landing spot, or a
shortcut to the goal, does not.
"""
from __future__ import annotations

import numpy as np

ROUTE_CORRIDOR = 6.0  # [m]
SPACING = 1.0         # [m]
RATE = 10.0           # [Hz] of the observations: at cruise speed the vehicle moves well inside the corridor


class RouteProgress:
    def __init__(self, waypoints: np.ndarray, corridor: float = ROUTE_CORRIDOR, spacing: float = SPACING):
        points, lengths = [], []
        for a, b in zip(waypoints[:-1], waypoints[1:]):
            leg = float(np.linalg.norm(b - a))
            pieces = max(int(np.ceil(leg / spacing)), 1)
            s = (np.arange(pieces) + 0.5) / pieces
            points.append(a + s[:, None] * (b - a))
            lengths.append(np.full(pieces, leg / pieces))
        self.points = np.concatenate(points) if points else np.zeros((0, 3))
        self.lengths = np.concatenate(lengths) if lengths else np.zeros(0)
        self.flown = np.zeros(len(self.points), dtype=bool)
        self.corridor = corridor

    def observe(self, position: np.ndarray) -> None:
        """The vehicle is at ``position`` (3,): every piece within the corridor of it is flown."""
        self.flown |= np.sum((self.points - position) ** 2, axis=1) <= self.corridor**2

    @property
    def fraction(self) -> float:
        total = float(self.lengths.sum())
        return float(self.lengths[self.flown].sum()) / total if total > 0 else 1.0
