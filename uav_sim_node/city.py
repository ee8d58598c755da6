"""The city map: axis-aligned rectangular buildings on the ENU ground plane (paper 5.3.1)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class City:
    """Buildings as rows [x_min, x_max, y_min, y_max] with heights, plus the map bounds."""

    rectangles: np.ndarray  # (K, 4) [m]
    heights: np.ndarray     # (K,) [m]
    names: tuple[str, ...]
    bounds: np.ndarray      # [x_min, x_max, y_min, y_max] [m]

    def distance(self, xy: np.ndarray) -> np.ndarray:
        """True horizontal point-to-rectangle distance, shape (..., K) [m]; 0 inside a building."""
        x, y = xy[..., 0:1], xy[..., 1:2]
        r = self.rectangles
        dx = np.maximum(np.maximum(r[:, 0] - x, x - r[:, 1]), 0.0)
        dy = np.maximum(np.maximum(r[:, 2] - y, y - r[:, 3]), 0.0)
        return np.hypot(dx, dy)

    def vertex_distance(self, xy: np.ndarray) -> np.ndarray:
        """The paper's distance d = |xi - nu_k| to the closest vertex nu_k of each rectangle, (..., K)."""
        r = self.rectangles
        vx = np.stack([r[:, 0], r[:, 1], r[:, 1], r[:, 0]], axis=1)  # (K, 4)
        vy = np.stack([r[:, 2], r[:, 2], r[:, 3], r[:, 3]], axis=1)
        d = np.hypot(xy[..., 0:1, None] - vx, xy[..., 1:2, None] - vy)
        return d.min(axis=-1)

    def clearance(self, position: np.ndarray) -> np.ndarray:
        """Horizontal distance to the nearest building that reaches above the point's altitude, (...,)."""
        if len(self.heights) == 0:
            return np.full(position.shape[:-1], np.inf)
        d = self.distance(position[..., :2])
        below = position[..., 2:3] >= self.heights
        return np.where(below, np.inf, d).min(axis=-1)

    def inside_bounds(self, xy: np.ndarray) -> np.ndarray:
        b = self.bounds
        return (xy[..., 0] >= b[0]) & (xy[..., 0] <= b[1]) & (xy[..., 1] >= b[2]) & (xy[..., 1] <= b[3])
