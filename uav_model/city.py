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

    def segment_clearance(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Horizontal distance from each straight leg a[i] -> b[i] (points (S, 3)) to each building that
        reaches above the leg's lower end (inf for the others), (S, K) [m]; 0 where the leg crosses it."""
        r = self.rectangles[None, :, :]                               # (1, K, 4)
        pa, pb = a[:, None, :2], b[:, None, :2]                       # (S, 1, 2)
        ends = np.minimum(self.distance(a[:, :2]), self.distance(b[:, :2]))   # (S, K)
        corners = np.stack([r[..., [0, 2]], r[..., [1, 2]], r[..., [1, 3]], r[..., [0, 3]]], axis=-2)  # (1, K, 4, 2)
        d = (pb - pa)[:, :, None, :]                                  # (S, 1, 1, 2)
        length2 = np.maximum((d**2).sum(-1), 1e-12)
        u = np.clip(((corners - pa[:, :, None, :]) * d).sum(-1) / length2, 0.0, 1.0)
        nearest = pa[:, :, None, :] + u[..., None] * d
        to_corner = np.linalg.norm(corners - nearest, axis=-1).min(axis=-1)  # (S, K)
        # Liang-Barsky: does the leg cross the rectangle?
        lo, hi = np.zeros(ends.shape), np.ones(ends.shape)
        crosses = np.ones(ends.shape, dtype=bool)
        for axis, (low, high) in enumerate(((0, 1), (2, 3))):
            p0, dp = pa[..., axis], (pb - pa)[..., axis]
            still = np.abs(dp) < 1e-12
            crosses &= ~still | ((p0 >= r[..., low]) & (p0 <= r[..., high]))
            with np.errstate(divide="ignore", invalid="ignore"):
                t1, t2 = (r[..., low] - p0) / dp, (r[..., high] - p0) / dp
            lo = np.where(still, lo, np.maximum(lo, np.minimum(t1, t2)))
            hi = np.where(still, hi, np.minimum(hi, np.maximum(t1, t2)))
        crosses &= lo <= hi
        dist = np.where(crosses, 0.0, np.minimum(ends, to_corner))
        above = np.minimum(a[:, 2], b[:, 2])[:, None] >= self.heights
        return np.where(above, np.inf, dist)

    def inside_bounds(self, xy: np.ndarray) -> np.ndarray:
        b = self.bounds
        return (xy[..., 0] >= b[0]) & (xy[..., 0] <= b[1]) & (xy[..., 1] >= b[2]) & (xy[..., 1] <= b[3])
